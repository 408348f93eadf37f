#pragma once
// The texture test on shadow candidates (BackgroundModel, "texture test"): resolves the
// pixels the classification kernel marked kShadowCandidate to shadow (0) or foreground (255).
#include <cstddef>
#include <cstdint>

namespace hdtrack::seg::detail {

// A candidate whose texture test failed, until FinishShadowCandidates: still a candidate for
// its neighbours' windows.
inline constexpr std::uint8_t kTextureForeground = 130;
// The same for a candidate that keeps at least TextureParams::uncertain_gain of the light.
inline constexpr std::uint8_t kTextureUncertain = 131;

struct TexturePlanes {
  const float* background_sum;  // E_B + E_G + E_R per pixel
  const float* noise_variance;  // s_B^2 + s_G^2 + s_R^2 per pixel (the noise of a channel sum)
  int width, height;
};

struct TextureParams {
  int radius;              // window (2 radius + 1)^2
  float max_beta_sigma;    // beta's noise above this: the test cannot tell, the pixel stays shadow
  float min_texture_kept;  // shadow when beta >= this
  int min_pixels;          // fewer candidates in the window: the pixel stays shadow
  float max_tested_gain;   // a candidate at least this bright against the background stays shadow untested
  float uncertain_gain;    // a failing candidate at least this bright: kTextureUncertain (PixelClass::Uncertain)
};

// Tests the candidates of rows [row_begin, row_end) of `mask` (continuous, width x height)
// against the continuous BGR frame, over the candidates in their window; a failing one
// becomes kTextureForeground and, in `classes` (may be null), Foreground (kTextureUncertain and
// Uncertain at or above uncertain_gain). Reads mask rows
// outside the range, writes only rows inside it (so bands run in parallel). Returns whether
// the range had a candidate.
bool TestShadowCandidates(const std::uint8_t* bgr, const TexturePlanes& planes, const TextureParams& params,
                          int row_begin, int row_end, std::uint8_t* mask, std::uint8_t* classes);

// After every band's test: candidates become 0 (shadow) or 255 (kTextureForeground,
// kTextureUncertain); `uncertain` (may be null) gets 255 where the mask had kTextureUncertain
// and 0 elsewhere in the rows.
void FinishShadowCandidates(std::uint8_t* mask, std::uint8_t* uncertain, int width, int row_begin, int row_end);

}  // namespace hdtrack::seg::detail
