// Compiled once per instruction set with HDTRACK_KERNEL_NAME set to ClassifyRangeV2/V3/V4.
// Only <cstdint>-level headers here: an inline function from a library header emitted in
// this object could be picked by the linker for the whole program and fault on older CPUs.
#include "classify_kernel.h"

#ifndef HDTRACK_KERNEL_NAME
#error "compile with -DHDTRACK_KERNEL_NAME=ClassifyRangeVn"
#endif

namespace hdtrack::seg::detail {
namespace {

// Brightness and chromaticity distortions of one pixel from the folded constants.
struct Distortions {
  float alpha, alpha_hat, cd2;
};

inline Distortions Distort(const KernelPlanes& p, std::ptrdiff_t i, float b, float g, float r) {
  const float alpha = p.m0[i] * b + p.m1[i] * g + p.m2[i] * r;
  const float cd2 = p.w0[i] * b * b + p.w1[i] * g * g + p.w2[i] * r * r - alpha * alpha * p.dn[i];
  return {alpha, (alpha - 1.0f) * p.inv_a[i], cd2};
}

inline bool IsForeground(const Distortions& d, const KernelThresholds& t) {
  return (d.cd2 > t.cd2) | (d.alpha_hat < t.alpha_dark_hat) | (d.alpha < t.min_brightness) |
         ((d.alpha > t.max_brightness) & (d.alpha_hat >= t.alpha_high));
}

// 255 foreground, shadow_mark for a shadow (not foreground, alpha^ at or below tau_alpha_low), else 0.
inline std::uint8_t MaskValue(const Distortions& d, const KernelThresholds& t, bool foreground) {
  const int shadow = !foreground & (d.alpha_hat <= t.alpha_low);
  return static_cast<std::uint8_t>(-static_cast<int>(foreground) | (-shadow & t.shadow_mark));
}

}  // namespace

void HDTRACK_KERNEL_NAME(const std::uint8_t* __restrict bgr, const KernelPlanes& planes,
                         const KernelThresholds& thresholds, std::ptrdiff_t begin, std::ptrdiff_t end,
                         std::uint8_t* __restrict mask, std::uint8_t* __restrict classes) {
  const KernelPlanes p = planes;  // local copies: no aliasing with the outputs
  const KernelThresholds t = thresholds;
  if (classes == nullptr) {
    for (std::ptrdiff_t i = begin; i < end; ++i) {
      const Distortions d = Distort(p, i, bgr[3 * i], bgr[3 * i + 1], bgr[3 * i + 2]);
      mask[i] = MaskValue(d, t, IsForeground(d, t));
    }
    return;
  }
  for (std::ptrdiff_t i = begin; i < end; ++i) {
    const Distortions d = Distort(p, i, bgr[3 * i], bgr[3 * i + 1], bgr[3 * i + 2]);
    const bool foreground = IsForeground(d, t);
    const bool background = (d.alpha_hat > t.alpha_low) & (d.alpha_hat < t.alpha_high);
    // PixelClass: Background 0, Foreground 1, Shadow 2, Highlight 3.
    // Branch-free so the loop vectorises: 1 for foreground, else 0 for background,
    // else 2 (shadow, alpha^ < 0) or 3 (highlight).
    const int other = !foreground & !background;
    const int highlight = d.alpha_hat >= 0.0f;
    classes[i] = static_cast<std::uint8_t>(foreground + other * (2 + highlight));
    mask[i] = MaskValue(d, t, foreground);
  }
}

}  // namespace hdtrack::seg::detail
