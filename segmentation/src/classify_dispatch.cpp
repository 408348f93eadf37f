#include "classify_kernel.h"

namespace hdtrack::seg::detail {
namespace {

struct Variant {
  ClassifyRangeFn function;
  const char* isa;
};

Variant ChooseVariant() {
  __builtin_cpu_init();
  if (__builtin_cpu_supports("x86-64-v4")) return {ClassifyRangeV4, "avx512"};
  if (__builtin_cpu_supports("x86-64-v3")) return {ClassifyRangeV3, "avx2"};
  return {ClassifyRangeV2, "sse4.2"};
}

const Variant& Chosen() {
  static const Variant variant = ChooseVariant();
  return variant;
}

}  // namespace

void ClassifyRange(const std::uint8_t* bgr, const KernelPlanes& planes, const KernelThresholds& thresholds,
                   std::ptrdiff_t begin, std::ptrdiff_t end, std::uint8_t* mask, std::uint8_t* classes) {
  Chosen().function(bgr, planes, thresholds, begin, end, mask, classes);
}

const char* ClassifyKernelIsa() { return Chosen().isa; }

}  // namespace hdtrack::seg::detail
