// Willson point-pair files (x y z Xf Yf a line; calibrate --points).
#include "fuzz_input.h"
#include "hdtrack/calibration/point_pairs.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = hdtrack::fuzz::WriteInput(data, size, ".dat");
  hdtrack::fuzz::ExpectReadOrError(path, [&] {
    const auto points = hdtrack::calib::LoadPointPairs(path);
    hdtrack::calib::IsCoplanarZ0(points);
  });
  return 0;
}
