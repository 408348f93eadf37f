#!/usr/bin/env bash
# The sanitizer pass of CI: builds the asan preset (ASan + UBSan) and runs the unit
# test suites in it; a sanitizer report fails its test (UBSan halts, ASan and
# LeakSanitizer exit non-zero). The suites: test_core, test_calib, test_readers,
# test_seg (their command-level cases run the asan hdtrack binary too). Left out:
# test_app and test_render, whose end-to-end train/track/synth runs spend most of
# their time in llvmpipe (uninstrumented) and would add about half an hour under
# ASan on two cores, and the benchmarks. Extra arguments go to ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
suites=(test_core test_calib test_readers test_seg)
cmake --preset asan
cmake --build --preset asan --target "${suites[@]}"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
export ASAN_OPTIONS="detect_leaks=1:strict_string_checks=1"
export LSAN_OPTIONS="suppressions=$PWD/scripts/lsan.supp:print_suppressions=0"
ctest --preset asan -j2 "$@"
