// camera.yml reader; a loaded camera projects and back-projects a point.
#include "fuzz_input.h"
#include "hdtrack/core/body/camera.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hdtrack;
  const std::string& path = fuzz::WriteInput(data, size, ".yml");
  fuzz::ExpectReadOrError(path, [&] {
    const Camera camera = LoadCamera(path);
    const Eigen::Vector2d pixel = camera.Project(Eigen::Vector3d(100, 200, 900));
    if (pixel.allFinite()) camera.BackProjectToPlane(pixel, 0);
  });
  return 0;
}
