#pragma once
// The per-pixel classification loop of the Horprasert model. classify_kernel.cpp is compiled
// three times at -O3 (x86-64-v2 = SSE4.2, v3 = AVX2/FMA, v4 = AVX-512) and ClassifyRange picks
// the widest the CPU runs, so the baseline build still uses wide vectors where it can.
// (GCC 12's target_clones fails to vectorise the class loop, hence separate objects.)
#include <cstddef>
#include <cstdint>

namespace hdtrack::seg::detail {

// Folded per-pixel constants (see BackgroundModel), one float per pixel each.
struct KernelPlanes {
  const float* m0;
  const float* m1;
  const float* m2;
  const float* w0;
  const float* w1;
  const float* w2;
  const float* dn;
  const float* inv_a;
};

struct KernelThresholds {
  float cd2;             // tau_CD^2 (CD^2 is compared, no square root)
  float alpha_low;       // tau_alpha_low
  float alpha_high;      // tau_alpha_high
  float alpha_dark_hat;  // tau_alpha_dark on alpha^ (-inf when unset)
  float min_brightness;  // dark-pixel rule on raw alpha
  float max_brightness;  // bright-pixel rule on raw alpha (with alpha^ at or above alpha_high)
  // Mask value of a shadow candidate: 0 (shadow is background), or kShadowCandidate for the
  // texture test (shadow_texture.h) to resolve to 0 or 255.
  std::uint8_t shadow_mark;
};

inline constexpr std::uint8_t kShadowCandidate = 128;

// Classifies pixels [begin, end) of a continuous BGR frame. mask gets 0/255 (shadow candidates
// shadow_mark); classes (may be null) gets PixelClass codes. All pointers address pixel 0 of their image.
using ClassifyRangeFn = void (*)(const std::uint8_t* bgr, const KernelPlanes& planes,
                                 const KernelThresholds& thresholds, std::ptrdiff_t begin, std::ptrdiff_t end,
                                 std::uint8_t* mask, std::uint8_t* classes);
void ClassifyRange(const std::uint8_t* bgr, const KernelPlanes& planes, const KernelThresholds& thresholds,
                   std::ptrdiff_t begin, std::ptrdiff_t end, std::uint8_t* mask, std::uint8_t* classes);
// The instruction set ClassifyRange runs with ("avx512", "avx2" or "sse4.2").
const char* ClassifyKernelIsa();

// The per-instruction-set variants (classify_kernel.cpp).
void ClassifyRangeV2(const std::uint8_t*, const KernelPlanes&, const KernelThresholds&, std::ptrdiff_t,
                     std::ptrdiff_t, std::uint8_t*, std::uint8_t*);
void ClassifyRangeV3(const std::uint8_t*, const KernelPlanes&, const KernelThresholds&, std::ptrdiff_t,
                     std::ptrdiff_t, std::uint8_t*, std::uint8_t*);
void ClassifyRangeV4(const std::uint8_t*, const KernelPlanes&, const KernelThresholds&, std::ptrdiff_t,
                     std::ptrdiff_t, std::uint8_t*, std::uint8_t*);

}  // namespace hdtrack::seg::detail
