#!/usr/bin/env bash
# Fresh machine to green tests: installs the Debian packages, builds (release
# preset), runs every test with CTest. Tests needing ../shared/data skip when it is absent.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake --preset release
cmake --build --preset release
ctest --preset release "$@"
