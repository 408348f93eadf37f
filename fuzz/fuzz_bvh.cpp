// BVH reader: parse, forward kinematics of the first frames, and import as a clip.
#include <string_view>

#include "fuzz_input.h"
#include "hdtrack/core/io/mocap.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hdtrack;
  const std::string name = "fuzz.bvh";
  fuzz::ExpectReadOrError(name, [&] {
    const Bvh bvh = ParseBvhText(std::string_view(reinterpret_cast<const char*>(data), size), name);
    BvhPose pose;
    for (int f = 0; f < bvh.num_frames && f < 50; ++f) BvhForwardKinematics(bvh, f, pose);
    BvhToClip(bvh);
  });
  return 0;
}
