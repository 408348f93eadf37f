#!/usr/bin/env bash
# CI, after scripts/test.sh built build/release: installs hdtrack into a temporary
# prefix, builds samples/track_frames.cpp (the pipeline library's TrackSession) against it
# with find_package(hdtrack), runs
# it on the sample clip and checks its rows; builds the Debian packages (cpack -G DEB),
# checks that apt can install the binary one on this machine and that its hdtrack,
# unpacked, reports the CMake version and runs `hdtrack demo`.
set -euo pipefail
cd "$(dirname "$0")/.."
build=build/release
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
version="$(sed -n 's/^CMAKE_PROJECT_VERSION:STATIC=//p' "$build/CMakeCache.txt")"
fail() { echo "ci_install_check: FAIL: $*" >&2; exit 1; }

echo "== install into $work/prefix"
cmake --install "$build" --prefix "$work/prefix" > "$work/install.log"
for f in bin/hdtrack lib/libhdtrack_core.a lib/libhdtrack_pipeline.a include/hdtrack/core/tracking/tracker.h \
         include/hdtrack/pipeline/track_session.h include/hdtrack/core/util/version.h \
         lib/cmake/hdtrack/hdtrackConfig.cmake lib/cmake/hdtrack/hdtrackTargets.cmake; do
  [ -e "$work/prefix/$f" ] || fail "not installed: $f"
done
[ "$("$work/prefix/bin/hdtrack" --version)" = "hdtrack $version" ] || fail "installed hdtrack --version is not 'hdtrack $version'"

echo "== the sample program against the installed package"
cmake -S samples -B "$work/sample" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$work/prefix" > "$work/sample-configure.log"
cmake --build "$work/sample" > "$work/sample-build.log" || { cat "$work/sample-build.log"; fail "sample build"; }
"$work/prefix/bin/hdtrack" --quiet train --mocap samples/walkers --out "$work/model.hdm"
"$work/sample/track_frames" samples/clip.mp4 samples/camera.yml "$work/model.hdm" samples/background.png 1750 > "$work/rows.csv"
frames=$(( $(wc -l < samples/truth.csv) - 1 ))
rows=$(( $(wc -l < "$work/rows.csv") - 1 ))
ok=$(grep -c '^[0-9]*,ok,' "$work/rows.csv" || true)
echo "track_frames: $rows rows for $frames frames, $ok ok"
[ "$rows" -eq "$frames" ] || fail "track_frames wrote $rows rows for the $frames frames of samples/clip.mp4"
[ $(( ok * 10 )) -ge $(( frames * 8 )) ] || fail "track_frames tracked only $ok of $frames frames (expected 80 %)"

echo "== Debian packages"
(cd "$build" && cpack -G DEB -B "$work/deb" > "$work/cpack.log") || { cat "$work/cpack.log"; fail "cpack"; }
deb="$work/deb/hdtrack_${version}_$(dpkg --print-architecture).deb"
[ -f "$deb" ] || fail "no $deb ($(ls "$work/deb"))"
[ -f "$work/deb/hdtrack-dev_${version}_$(dpkg --print-architecture).deb" ] || fail "no hdtrack-dev package"
dpkg-deb -f "$deb" Depends | grep -q libopencv || fail "$deb: Depends lacks the OpenCV libraries"
apt-get install --simulate --no-install-recommends "$deb" > "$work/apt.log" 2>&1 || { cat "$work/apt.log"; fail "apt cannot install $deb"; }
dpkg-deb -x "$deb" "$work/root"
[ "$("$work/root/usr/bin/hdtrack" --version)" = "hdtrack $version" ] || fail "packaged hdtrack --version"
"$work/root/usr/bin/hdtrack" --quiet demo --out "$work/demo" --walkers 3 --frames 20 --particles 40 \
  || fail "the packaged hdtrack demo failed"
[ -s "$work/demo/track.csv" ] || fail "the packaged hdtrack demo wrote no track.csv"
echo "ci_install_check: OK (hdtrack $version: installed, sample built and run, $(basename "$deb") runs hdtrack demo)"
