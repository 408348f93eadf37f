#!/usr/bin/env bash
# The sanitizer pass of CI (.ci/run): builds the asan preset (ASan + UBSan, -O1 -g1
# -fno-var-tracking, asserts on) and runs the unit test suites in it. Any sanitizer
# report fails the pass: UBSan aborts (-fno-sanitize-recover=undefined), ASan and
# LeakSanitizer exit non-zero. The suites' command-level cases run the asan hdtrack
# binary as a child process, and a test expecting it to fail would not tell a report
# from an error exit: ASan's and LeakSanitizer's reports are therefore also written to
# files under build/asan/sanitizer-reports/ (log_path), and the pass fails when any is
# there. g++ 12's UBSan, linked with ASan, ignores log_path and prints to the child's
# stderr; every report exits 97 instead (exitcode), which tests/test_support.h RunChild
# turns into a test failure quoting the child's log.
# The suites: test_core, test_calib, test_readers, test_seg (the readers, the models,
# core's numerical code, calibration, segmentation). Left out: test_app and
# test_render, whose end-to-end train/track/synth runs spend most of their time in
# llvmpipe (uninstrumented) and would add about half an hour under ASan on two cores,
# and the benchmarks. Extra arguments go to ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
suites=(test_core test_calib test_readers test_seg)
cmake --preset asan
cmake --build --preset asan --target "${suites[@]}"
reports="$PWD/build/asan/sanitizer-reports"
rm -rf "$reports" && mkdir -p "$reports"
# exitcode 97 (tests/test_support.h kSanitizerReportExit): a child's report fails the test that
# ran it, with the child's log quoted, even where the test expects the child to fail.
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:log_path=$reports/ubsan:exitcode=97"
export ASAN_OPTIONS="detect_leaks=1:strict_string_checks=1:log_path=$reports/asan:exitcode=97"
# OpenCV's gphoto2 back-end, probed when a file fails to open with CAP_ANY (tests of
# unreadable videos), leaks in libgphoto2's USB port module while autodetecting
# cameras; its frames have no frame pointers, so LeakSanitizer's fast unwinder stops at
# "<unknown module>" and no suppression can name it. The pass turns that back-end off
# (it is for digital still cameras; hdtrack reads files through FFmpeg).
export OPENCV_VIDEOIO_PRIORITY_GPHOTO2=0
export LSAN_OPTIONS="suppressions=$PWD/scripts/lsan.supp:print_suppressions=0"
status=0
# Suites not in the list are not built: their CTest placeholders (<suite>_NOT_BUILT, one per
# suite, whatever suites are added later) are excluded; a listed suite that fails to build
# has already stopped the script above.
ctest --preset asan -j2 -E '_NOT_BUILT$' "$@" || status=$?
if compgen -G "$reports/*" > /dev/null; then
  echo "sanitize.sh: sanitizer reports:" >&2
  for f in "$reports"/*; do echo "== $f" >&2; cat "$f" >&2; done
  status=1
fi
if [ "$status" -ne 0 ]; then echo "sanitize.sh: FAILED" >&2; else echo "sanitize.sh: no sanitizer report"; fi
exit "$status"
