#pragma once
// The statistical background model of Horprasert, Harwood & Davis (1999), "A statistical
// approach for real-time robust background subtraction and shadow detection".
//
// Each pixel i has an expected colour E_i (mean over N background frames) and a per-channel
// spread s_i (standard deviation). A new colour I is compared with E along two axes, each
// measured in units of s (so noisy channels count less):
//   brightness distortion   alpha = argmin_a sum_c ((I_c - a E_c) / s_c)^2
//                                 = (sum_c I_c E_c / s_c^2) / (sum_c E_c^2 / s_c^2)
//   chromaticity distortion CD    = sqrt(sum_c ((I_c - alpha E_c) / s_c)^2)
// Both are normalised by their own per-pixel RMS over the training frames,
//   a_i = RMS(alpha - 1),  b_i = RMS(CD),  alpha^ = (alpha - 1) / a_i,  CD^ = CD / b_i,
// so one set of global thresholds fits every pixel. The thresholds come from the training
// frames' histograms of alpha^ and CD^ at a target detection rate r, and each pixel is:
//   foreground  if CD^ > tau_CD, or alpha^ < tau_alpha_dark (a very dark pixel: the rule for
//               dark pixels, whose chromaticity is unreliable and would read as shadow), or
//               alpha above max_highlight_brightness with alpha^ >= tau_alpha_high (far brighter
//               than light alone makes a surface: white soles on a dark floor);
//   background  else if tau_alpha_low < alpha^ < tau_alpha_high;
//   shadow      else if alpha^ < 0 (same chromaticity, darker);
//   highlight   otherwise (same chromaticity, brighter).
//
// Texture test (after Horprasert): a shadow dims the light but leaves the surface, so the
// background's texture must still be there under a shadow candidate; dark clothes over a
// dark floor match its chromaticity but not its texture. For each candidate, over the n
// candidates W in its (2 r + 1)^2 window (lit and foreground pixels left out, so the edge of
// a shadow or of the figure does not enter), with channel sums F (frame) and B (background
// mean) and the model's noise variance s^2 = s_B^2 + s_G^2 + s_R^2:
//   k     = mean_W(F) / mean_W(B)                  (the shadow's gain)
//   beta  = cov_W(F, B) / (k var_W(B))             (the share of the background's texture kept)
//   sigma = sqrt(mean_W(s^2) / (k^2 n var_W(B)))   (beta's noise under a shadow)
// A shadow (F = k B + noise) gives beta = 1 +- sigma; an object's own surface, unrelated to
// the floor's texture, beta = 0 +- sigma. With n >= min_pixels and sigma <= max_beta_sigma
// the candidate is a shadow if beta >= min_texture_kept, else foreground; otherwise (too few
// candidates, or too little texture above the noise) the same test over a window twice as
// wide (4 r + 1)^2, and if that cannot tell either, the colour test stands (shadow). A faint
// candidate (frame / background brightness at or above max_tested_gain) is not tested: shadow. beta is invariant to the
// shadow's darkness. Only candidates are tested (runs of them along a row share per-column
// sums), so a frame without shadow candidates costs nothing extra.
//
// Classification is the per-frame hot path: the model keeps per-pixel constants folded into
// float planes (structure of arrays) so that a frame costs a few multiply-adds per pixel,
// vectorised, without a division, a square root or an allocation.
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

namespace hdtrack::seg {

// Uncertain: a shadow candidate the texture test called foreground although it keeps as much of
// the background's light as a shadow can (TextureTest::uncertain_gain); it counts as foreground
// in masks, and the tracker weighs it as neither (SegmentResult::uncertain).
enum class PixelClass : std::uint8_t { Background = 0, Foreground = 1, Shadow = 2, Highlight = 3, Uncertain = 4 };

// The texture test on shadow candidates (above).
struct TextureTest {
  bool enabled = true;
  int radius = 3;                   // 7x7 window
  double max_beta_sigma = 0.2;      // beta's noise above this: the test cannot tell, the pixel stays shadow
  double min_texture_kept = 0.5;    // beta at or above: shadow
  int min_pixels = 12;              // fewer candidates in the window: the pixel stays shadow
  // A candidate keeping at least this share of the background's brightness (frame / background,
  // channel sums) stays shadow untested: dark clothes dim a floor far more (the sidewalk clip's
  // black trousers keep 0.16-0.49 of it), while soft real shadows keep 0.84-0.97, and on
  // compressed video the floor's fine grain under such a faint shadow is too unstable for the
  // test (it called them foreground). 0.7 lost 0.03 of F on synth's photo walks (grey clothes over
  // grey), 0.8 0.01. 1: every candidate tested.
  double max_tested_gain = 0.8;
  // A candidate that fails the test but keeps at least this share of the background's brightness
  // is foreground of uncertain class (PixelClass::Uncertain), which the tracker weighs as neither
  // foreground nor background: on compressed video the contact shadow under a shoe on a dark floor
  // keeps 0.54-0.79 of the floor's light (the sidewalk clip) and loses its fine grain, so the test
  // calls it foreground, while the black trousers keep 0.16-0.49. Off by default (1): on that clip
  // 0.5 and 0.65 moved the 2D error within its seed-to-seed spread and cost trouser edges (docs/
  // BENCHMARKS.md, "Uncertain pixels"). At or above max_tested_gain: none.
  double uncertain_gain = 1.0;
};

struct ModelOptions {
  // r: the share of training (background) pixels each threshold keeps inside the background
  // class. tau_CD is the r-quantile of CD^; tau_alpha_high the r-quantile and tau_alpha_low
  // the (1 - r)-quantile of alpha^.
  double detection_rate = 0.999;
  // Floor on the per-channel spread s, in grey levels: covers quantisation and pixels that
  // never changed over the training frames (s = 0 would divide by zero).
  double min_sigma = 1.0;
  // Spread assumed for every pixel of a single background image, where none can be measured.
  double image_noise_sigma = 2.0;
  // The rule for dark pixels, in raw brightness: a pixel darker than this fraction of the
  // background's brightness (alpha below it) is foreground even with matching chromaticity.
  // Shadows seldom remove more than ~70 % of the light; dark clothing over a pale wall does.
  double min_shadow_brightness = 0.3;
  // The same rule in the paper's normalised units (tau_alpha_lo on alpha^), when given;
  // both apply (a pixel is foreground when either says so).
  std::optional<double> tau_alpha_dark;
  // The rule for bright pixels, in raw brightness: a highlight brighter than this multiple of
  // the background is foreground (the sidewalk clip's white soles are 1.2-1.8 times the floor;
  // a lamp or the sun brightening a surface by half is rarer than an object that is lighter).
  // Infinity: off.
  double max_highlight_brightness = 1.5;
  TextureTest texture;
};

// The global thresholds on the normalised distortions.
struct Thresholds {
  double tau_cd = 0;          // CD^ above: foreground
  double tau_alpha_low = 0;   // alpha^ between low and high: background (low < 0 < high)
  double tau_alpha_high = 0;
  double tau_alpha_dark = 0;  // alpha^ below: foreground (the dark-pixel rule; -inf when unset)
  double min_shadow_brightness = 0;  // raw alpha below: foreground
  double max_highlight_brightness = std::numeric_limits<double>::infinity();  // raw alpha above (a highlight): foreground
  // The training frames' typical values (the Gaussian model's for an image): the median of
  // |alpha^| and of CD^, against which Recalibrate compares a new video.
  double median_abs_alpha_hat = 0.6745;
  double median_cd_hat = 0.8326;
  TextureTest texture;
};

// How much Recalibrate widened the normalisers a and b (1 = unchanged).
struct Recalibration {
  double brightness_scale = 1, chromaticity_scale = 1;
};

// The distortions of one pixel, for inspection and tests.
struct PixelDistortion {
  double alpha = 1, cd = 0;           // raw brightness and chromaticity distortion
  double alpha_hat = 0, cd_hat = 0;   // normalised
  PixelClass pixel_class = PixelClass::Background;
};

class BackgroundModel {
 public:
  BackgroundModel() = default;

  int Width() const { return mean_.cols; }
  int Height() const { return mean_.rows; }
  cv::Size Size() const { return mean_.size(); }
  bool Empty() const { return mean_.empty(); }
  int TrainingFrames() const { return training_frames_; }
  const Thresholds& GetThresholds() const { return thresholds_; }
  void SetTextureTest(const TextureTest& texture) { thresholds_.texture = texture; }

  // Per-pixel statistics: E and s (CV_32FC3, BGR), a and b (CV_32F).
  const cv::Mat& Mean() const { return mean_; }
  const cv::Mat& Spread() const { return spread_; }
  const cv::Mat& BrightnessRms() const { return brightness_rms_; }
  const cv::Mat& ChromaticityRms() const { return chromaticity_rms_; }

  // Classifies a BGR CV_8UC3 frame of the model's size, with the texture test when enabled.
  // `mask` becomes CV_8U 0/255 (255 = foreground; shadow and highlight count as background); `classes`, when given,
  // CV_8U PixelClass codes. Outputs are reused when already of the right size and type.
  // parallel: split the frame into row bands over OpenCV's thread pool (cv::parallel_for_);
  // otherwise this thread only. `uncertain`, when given, becomes CV_8U 0/255: the mask's
  // foreground pixels of class Uncertain.
  void Classify(const cv::Mat& frame_bgr, cv::Mat& mask, cv::Mat* classes = nullptr, bool parallel = false,
                cv::Mat* uncertain = nullptr) const;

  // The distortions and colour-test class of one pixel of a frame (slow; for tests and tools;
  // without the texture test, which needs the pixel's neighbours).
  PixelDistortion Evaluate(const cv::Vec3b& bgr, int x, int y) const;

  // Checks the model against a frame of the video to be segmented, mostly empty scene: where
  // its median |alpha^| or median CD^ exceeds the training frames', a or b is widened by that
  // ratio (never narrowed). A background recorded or encoded apart from the video (another
  // clip, another compression pass) varies less frame to frame than it differs from the
  // video; without this, every edge of the person would gain a halo of false foreground.
  Recalibration Recalibrate(const cv::Mat& frame_bgr);

  // Slow update of the background: E <- (1 - rate) E + rate I on pixels classified
  // background (classes from Classify); s, a and b stay as trained.
  void Update(const cv::Mat& frame_bgr, const cv::Mat& classes, double rate);

  // Built from per-pixel statistics (the training functions below call this).
  static BackgroundModel FromStatistics(const cv::Mat& mean, const cv::Mat& spread, const cv::Mat& brightness_rms,
                                        const cv::Mat& chromaticity_rms, const Thresholds& thresholds,
                                        int training_frames);

 private:
  void PrecomputePlanes();
  void PrecomputePixel(int index);

  cv::Mat mean_, spread_, brightness_rms_, chromaticity_rms_;
  Thresholds thresholds_;
  int training_frames_ = 0;
  // Folded per-pixel constants, CV_32F each, so that for a colour (B, G, R):
  //   alpha  = m0 B + m1 G + m2 R                      (m_c = E_c / s_c^2 / D)
  //   CD^2   = w0 B^2 + w1 G^2 + w2 R^2 - alpha^2 Dn   (w_c = 1 / (s_c b)^2, Dn = D / b^2)
  //   alpha^ = (alpha - 1) inv_a
  // with D = sum_c E_c^2 / s_c^2; the CD^2 identity follows from alpha D = sum_c I_c E_c / s_c^2.
  cv::Mat m_[3], w_[3], dn_, inv_a_;
  // For the texture test: E_B + E_G + E_R and s_B^2 + s_G^2 + s_R^2 per pixel (CV_32F).
  cv::Mat background_sum_, noise_variance_;
};

// Replays the training frames (BGR CV_8UC3, all one size) to the visitor, in order; training
// calls it three times (means and spreads; RMS of the distortions; threshold histograms), so
// a video is streamed three times instead of being held in memory.
using FrameVisitor = std::function<void(const cv::Mat& frame_bgr)>;
using FrameReplay = std::function<void(const FrameVisitor& visit)>;

// Trains on N >= 2 background frames. Throws hdtrack::Error when there are fewer.
BackgroundModel TrainBackground(const FrameReplay& frames, const ModelOptions& options = {});
BackgroundModel TrainBackground(const std::vector<cv::Mat>& frames, const ModelOptions& options = {});

// One clean background image: s_c = max(noise_sigma_c, min_sigma) at every pixel, and a, b
// and the thresholds from that Gaussian noise model (a = 1 / sqrt(sum_c E_c^2 / s_c^2),
// b = sqrt(2): CD^2 has two degrees of freedom; alpha^ ~ N(0, 1), CD^ Rayleigh).
BackgroundModel BackgroundFromImage(const cv::Mat& image_bgr, const cv::Vec3d& noise_sigma,
                                    const ModelOptions& options = {});
// The same with options.image_noise_sigma on every channel.
BackgroundModel BackgroundFromImage(const cv::Mat& image_bgr, const ModelOptions& options = {});

// Robust per-channel noise standard deviation of `frame` about `background` (a trimmed RMS
// of the residuals about their median, insensitive to the person covering part of the frame).
cv::Vec3d EstimateNoiseSigma(const cv::Mat& background_bgr, const cv::Mat& frame_bgr);

// The instruction set the classification loop runs with on this CPU ("avx512", "avx2", "sse4.2").
const char* ClassifierInstructionSet();

// Colour image of PixelClass codes: background black, foreground white, shadow blue,
// highlight yellow, uncertain orange.
void ColouriseClasses(const cv::Mat& classes, cv::Mat& colour_bgr);

}  // namespace hdtrack::seg
