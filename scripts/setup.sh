#!/usr/bin/env bash
# Installs every Debian package hdtrack needs to build, test and run.
# Non-interactive and idempotent: a fresh machine runs it once, later runs are quick.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config ccache
  libopencv-dev opencv-doc          # OpenCV with FFmpeg video I/O; opencv-doc ships vtest.avi, left*.jpg
  libeigen3-dev libglm-dev
  libosmesa6-dev                    # off-screen Mesa (llvmpipe) for silhouette rendering
  libcli11-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present"
  exit 0
fi
echo "setup: installing ${missing[*]}"
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
