#include "shadow_texture.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "classify_kernel.h"

namespace hdtrack::seg::detail {
namespace {

inline bool IsCandidate(std::uint8_t value) {
  return value == kShadowCandidate || value == kTextureForeground || value == kTextureUncertain;
}

// Per-column sums over the window's rows of the candidates only, for one run of candidates.
// Values are taken relative to a reference level (the background at the run's start) so
// that float sums of products keep their precision.
struct ColumnSums {
  std::vector<float> count, f, fb, b, bb, noise;
  void Reset(size_t n) {
    for (auto* v : {&count, &f, &fb, &b, &bb, &noise}) v->assign(n, 0.0f);
  }
};

void SumColumns(const std::uint8_t* bgr, const std::uint8_t* mask, const TexturePlanes& planes, int row_first,
                int row_last, int col_first, int col_count, float reference, ColumnSums& sums) {
  sums.Reset(static_cast<size_t>(col_count));
  float* __restrict sc = sums.count.data();
  float* __restrict sf = sums.f.data();
  float* __restrict sfb = sums.fb.data();
  float* __restrict sb = sums.b.data();
  float* __restrict sbb = sums.bb.data();
  float* __restrict sn = sums.noise.data();
  for (int y = row_first; y <= row_last; ++y) {
    const std::ptrdiff_t start = static_cast<std::ptrdiff_t>(y) * planes.width + col_first;
    const std::uint8_t* pixel = bgr + 3 * start;
    const std::uint8_t* candidate = mask + start;
    const float* background = planes.background_sum + start;
    const float* noise = planes.noise_variance + start;
    for (int k = 0; k < col_count; ++k) {
      const float m = IsCandidate(candidate[k]) ? 1.0f : 0.0f;
      const float f = m * (static_cast<float>(pixel[3 * k] + pixel[3 * k + 1] + pixel[3 * k + 2]) - reference);
      const float b = m * (background[k] - reference);
      sc[k] += m;
      sf[k] += f;
      sfb[k] += f * b;
      sb[k] += b;
      sbb[k] += b * b;
      sn[k] += m * noise[k];
    }
  }
}

// Sums over the candidates of a window.
struct WindowSums {
  double n = 0, f = 0, fb = 0, b = 0, bb = 0, noise = 0;
  double reference = 0;
};

enum class Verdict { Shadow, Foreground, Undecided };

// The test at one candidate from its window's sums.
Verdict TextureVerdict(const WindowSums& w, const TextureParams& params) {
  if (w.n < params.min_pixels) return Verdict::Undecided;
  const double var_b = w.bb - w.b * w.b / w.n, cov = w.fb - w.f * w.b / w.n;
  const double mean_f = w.f / w.n + w.reference, mean_b = w.b / w.n + w.reference;
  if (mean_b <= 0 || var_b <= 0) return Verdict::Undecided;
  const double gain = std::max(mean_f, 0.0) / mean_b;  // the shadow's gain k
  const double texture = gain * gain * var_b;          // the background's texture as the shadow would show it
  // beta's noise, sqrt(mean noise / texture), above max_beta_sigma: this window cannot tell.
  if (texture * params.max_beta_sigma * params.max_beta_sigma < w.noise / w.n) return Verdict::Undecided;
  return cov >= params.min_texture_kept * gain * var_b ? Verdict::Shadow : Verdict::Foreground;  // beta = cov / (k var_b)
}

// The sums over the candidates of the window of `radius` about (x, y), directly (for the
// few candidates the small window cannot decide).
WindowSums SumWindow(const std::uint8_t* bgr, const std::uint8_t* mask, const TexturePlanes& planes, int x, int y,
                     int radius) {
  WindowSums w;
  w.reference = planes.background_sum[static_cast<std::ptrdiff_t>(y) * planes.width + x];
  for (int v = std::max(0, y - radius); v <= std::min(planes.height - 1, y + radius); ++v)
    for (int u = std::max(0, x - radius); u <= std::min(planes.width - 1, x + radius); ++u) {
      const std::ptrdiff_t i = static_cast<std::ptrdiff_t>(v) * planes.width + u;
      if (!IsCandidate(mask[i])) continue;
      const double f = bgr[3 * i] + bgr[3 * i + 1] + bgr[3 * i + 2] - w.reference;
      const double b = planes.background_sum[i] - w.reference;
      w.n += 1;
      w.f += f;
      w.fb += f * b;
      w.b += b;
      w.bb += b * b;
      w.noise += planes.noise_variance[i];
    }
  return w;
}

}  // namespace

bool TestShadowCandidates(const std::uint8_t* bgr, const TexturePlanes& planes, const TextureParams& params,
                          int row_begin, int row_end, std::uint8_t* mask, std::uint8_t* classes) {
  thread_local ColumnSums sums;  // grows to the widest run once per thread
  const int r = params.radius, width = planes.width;
  bool any = false;
  for (int y = row_begin; y < row_end; ++y) {
    std::uint8_t* row = mask + static_cast<std::ptrdiff_t>(y) * width;
    const int row_first = std::max(0, y - r), row_last = std::min(planes.height - 1, y + r);
    for (int x = 0; x < width;) {
      const std::uint8_t* found = std::find(row + x, row + width, kShadowCandidate);
      if (found == row + width) break;
      any = true;
      const int run_begin = static_cast<int>(found - row);
      int run_end = run_begin;
      while (run_end < width && row[run_end] == kShadowCandidate) ++run_end;
      const int col_first = std::max(0, run_begin - r), col_last = std::min(width - 1, run_end - 1 + r);
      const float reference = planes.background_sum[static_cast<std::ptrdiff_t>(y) * width + run_begin];
      SumColumns(bgr, mask, planes, row_first, row_last, col_first, col_last - col_first + 1, reference, sums);
      const std::uint8_t* pixels = bgr + 3 * static_cast<std::ptrdiff_t>(y) * width;
      const float* background = planes.background_sum + static_cast<std::ptrdiff_t>(y) * width;
      for (int c = run_begin; c < run_end; ++c) {
        const float brightness = static_cast<float>(pixels[3 * c] + pixels[3 * c + 1] + pixels[3 * c + 2]);
        if (brightness >= params.max_tested_gain * background[c]) continue;  // a faint shadow: stays shadow
        const int first = std::max(0, c - r) - col_first, last = std::min(width - 1, c + r) - col_first;
        WindowSums w;
        w.reference = reference;
        for (int k = first; k <= last; ++k) {
          w.n += sums.count[k];
          w.f += sums.f[k];
          w.fb += sums.fb[k];
          w.b += sums.b[k];
          w.bb += sums.bb[k];
          w.noise += sums.noise[k];
        }
        Verdict verdict = TextureVerdict(w, params);
        // Too few candidates or too little texture nearby: a window twice as wide (four
        // times the pixels, half the noise on beta); still undecided, the colour test stands.
        if (verdict == Verdict::Undecided)
          verdict = TextureVerdict(SumWindow(bgr, mask, planes, c, y, 2 * r), params);
        if (verdict != Verdict::Foreground) continue;
        const bool uncertain = brightness >= params.uncertain_gain * background[c];
        row[c] = uncertain ? kTextureUncertain : kTextureForeground;
        if (classes) classes[static_cast<std::ptrdiff_t>(y) * width + c] = uncertain ? 4 : 1;  // PixelClass
      }
      x = run_end;
    }
  }
  return any;
}

void FinishShadowCandidates(std::uint8_t* mask, std::uint8_t* uncertain, int width, int row_begin, int row_end) {
  const std::ptrdiff_t begin = static_cast<std::ptrdiff_t>(row_begin) * width;
  const std::ptrdiff_t end = static_cast<std::ptrdiff_t>(row_end) * width;
  if (uncertain)
    for (std::ptrdiff_t i = begin; i != end; ++i) uncertain[i] = mask[i] == kTextureUncertain ? 255 : 0;
  for (std::ptrdiff_t i = begin; i != end; ++i) {
    const std::uint8_t v = mask[i];
    mask[i] = (v == 255 || v == kTextureForeground || v == kTextureUncertain) ? 255 : 0;
  }
}

}  // namespace hdtrack::seg::detail
