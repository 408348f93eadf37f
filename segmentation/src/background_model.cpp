#include "hdtrack/segmentation/background_model.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <string>

#include <opencv2/imgproc.hpp>

#include "classify_kernel.h"
#include "shadow_texture.h"
#include "hdtrack/core/util/error.h"

namespace hdtrack::seg {
namespace {

// E is floored at half a grey level so alpha stays defined on black pixels (E = 0 would make
// sum_c E_c^2 / s_c^2 vanish).
constexpr double kMinMean = 0.5;
// a and b are floored at this fraction of the values the model's own noise predicts
// (a = 1 / sqrt(D), b = sqrt(2)): guards the divisions when training frames are identical.
constexpr double kRmsFloorFraction = 0.5;
// Histogram ranges of the normalised distortions. With N training frames a pixel's |alpha^|
// cannot exceed sqrt(N) (it is normalised by its own RMS), so the range covers N up to 1600;
// values beyond fall into the end bins.
constexpr double kHistogramRange = 40.0;
constexpr int kHistogramBins = 8000;

// Standard normal quantile by bisection on the CDF (only called a few times per model).
double NormalQuantile(double p) {
  double lo = -40, hi = 40;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// Thresholds of the Gaussian noise model at detection rate r: alpha^ ~ N(0, 1) and
// CD^ = CD / sqrt(2) with CD Rayleigh (CD^2 ~ chi^2 with 2 degrees of freedom), so
// P(CD^ > t) = exp(-t^2).
Thresholds GaussianThresholds(double r) {
  Thresholds t;
  t.tau_alpha_high = NormalQuantile(r);
  t.tau_alpha_low = -t.tau_alpha_high;
  t.tau_cd = std::sqrt(-std::log(1 - r));
  return t;
}

void CheckOptions(const ModelOptions& options) {
  if (!(options.detection_rate > 0.5 && options.detection_rate < 1))
    throw Error("detection rate " + std::to_string(options.detection_rate) + ": expected a value in (0.5, 1)");
  if (!(options.min_sigma > 0)) throw Error("min_sigma must be positive");
  if (!(options.max_highlight_brightness > 1))
    throw Error("max_highlight_brightness " + std::to_string(options.max_highlight_brightness) + ": expected > 1");
  if (!(options.min_shadow_brightness >= 0 && options.min_shadow_brightness < 1))
    throw Error("min_shadow_brightness " + std::to_string(options.min_shadow_brightness) + ": expected [0, 1)");
  const TextureTest& texture = options.texture;
  if (texture.radius < 1 || texture.radius > 15)
    throw Error("texture test radius " + std::to_string(texture.radius) + ": expected 1..15");
  if (!(texture.max_beta_sigma > 0) || !(texture.min_texture_kept > 0 && texture.min_texture_kept < 1) ||
      texture.min_pixels < 2 || !(texture.max_tested_gain > 0 && texture.max_tested_gain <= 1) ||
      !(texture.uncertain_gain > 0 && texture.uncertain_gain <= 1))
    throw Error("texture test: max_beta_sigma must be > 0, min_texture_kept in (0, 1), min_pixels >= 2, "
                "max_tested_gain and uncertain_gain in (0, 1]");
}

void ApplyDarkRule(const ModelOptions& options, Thresholds& t) {
  t.tau_alpha_dark = options.tau_alpha_dark ? *options.tau_alpha_dark : -std::numeric_limits<double>::infinity();
  t.min_shadow_brightness = options.min_shadow_brightness;
  t.max_highlight_brightness = options.max_highlight_brightness;
  t.texture = options.texture;
}

struct RawDistortion {
  double alpha, cd2;  // brightness distortion and squared chromaticity distortion
};

// alpha and CD^2 of colour I against (floored) mean E and inverse variances w = 1 / s^2:
//   alpha = sum_c I_c E_c w_c / sum_c E_c^2 w_c,  CD^2 = sum_c w_c (I_c - alpha E_c)^2.
inline RawDistortion Distortion(const cv::Vec3f& e, const cv::Vec3f& w, const cv::Vec3b& colour) {
  double numerator = 0, denominator = 0;
  for (int c = 0; c < 3; ++c) {
    numerator += double(colour[c]) * e[c] * w[c];
    denominator += double(e[c]) * e[c] * w[c];
  }
  const double alpha = numerator / denominator;
  double cd2 = 0;
  for (int c = 0; c < 3; ++c) {
    const double d = colour[c] - alpha * e[c];
    cd2 += w[c] * d * d;
  }
  return {alpha, cd2};
}

cv::Vec3f FlooredMean(const cv::Vec3f& mean) {
  return {std::max(mean[0], float(kMinMean)), std::max(mean[1], float(kMinMean)), std::max(mean[2], float(kMinMean))};
}

cv::Vec3f InverseVariance(const cv::Vec3f& spread) {
  return {1 / (spread[0] * spread[0]), 1 / (spread[1] * spread[1]), 1 / (spread[2] * spread[2])};
}

// 1 / sqrt(sum_c E_c^2 w_c): the standard deviation of alpha if the noise were independent
// Gaussian with the model's spreads.
double PredictedAlphaRms(const cv::Vec3f& floored_mean, const cv::Vec3f& inverse_variance) {
  double d = 0;
  for (int c = 0; c < 3; ++c) d += double(floored_mean[c]) * floored_mean[c] * inverse_variance[c];
  return 1 / std::sqrt(d);
}

void CheckFrame(const cv::Mat& frame, cv::Size size, long index, const char* what) {
  if (frame.type() != CV_8UC3)
    throw Error(std::string(what) + " " + std::to_string(index) + ": expected an 8-bit BGR image");
  if (frame.size() != size)
    throw Error(std::string(what) + " " + std::to_string(index) + ": size " + std::to_string(frame.cols) + "x" +
                std::to_string(frame.rows) + " differs from " + std::to_string(size.width) + "x" +
                std::to_string(size.height));
}

class Histogram {
 public:
  Histogram(double lo, double hi) : lo_(lo), scale_(kHistogramBins / (hi - lo)), counts_(kHistogramBins, 0) {}
  void Add(double v) {
    const int bin = std::clamp(static_cast<int>(std::floor((v - lo_) * scale_)), 0, kHistogramBins - 1);
    ++counts_[bin];
    ++total_;
  }
  // The value below which a share p of the samples lies (upper edge of the bin reaching p).
  double Quantile(double p) const {
    const double target = p * static_cast<double>(total_);
    double cumulative = 0;
    for (int bin = 0; bin < kHistogramBins; ++bin) {
      cumulative += static_cast<double>(counts_[bin]);
      if (cumulative >= target) return lo_ + (bin + 1) / scale_;
    }
    return lo_ + kHistogramBins / scale_;
  }

 private:
  double lo_, scale_;
  std::vector<long long> counts_;
  long long total_ = 0;
};

}  // namespace

// ---- training ----

BackgroundModel TrainBackground(const FrameReplay& frames, const ModelOptions& options) {
  CheckOptions(options);
  // Pass 1: per-pixel mean and standard deviation (sums in double: N * 255^2 overflows float precision).
  cv::Mat sum, sum_squares;
  cv::Size size;
  long n = 0;
  frames([&](const cv::Mat& frame) {
    if (n == 0) {
      size = frame.size();
      sum = cv::Mat::zeros(size, CV_64FC3);
      sum_squares = cv::Mat::zeros(size, CV_64FC3);
    }
    CheckFrame(frame, size, n, "background frame");
    cv::accumulate(frame, sum);
    cv::accumulateSquare(frame, sum_squares);
    ++n;
  });
  if (n < 2)
    throw Error("background training needs at least 2 frames, got " + std::to_string(n) +
                " (use a background image for a single frame)");
  cv::Mat mean_d = sum / static_cast<double>(n);
  cv::Mat variance = sum_squares / static_cast<double>(n) - mean_d.mul(mean_d);
  cv::Mat spread_d;
  cv::max(variance, cv::Scalar::all(0.0), variance);
  cv::sqrt(variance, spread_d);
  cv::max(spread_d, cv::Scalar::all(options.min_sigma), spread_d);
  cv::Mat mean, spread;
  mean_d.convertTo(mean, CV_32FC3);
  spread_d.convertTo(spread, CV_32FC3);

  // Per-pixel constants for the distortions: floored E and inverse variances 1 / s^2.
  cv::Mat floored_mean, inverse_variance;
  cv::max(mean, cv::Scalar::all(kMinMean), floored_mean);
  cv::divide(1.0, spread.mul(spread), inverse_variance);

  // Pass 2: per-pixel RMS of (alpha - 1) and of CD over the same frames.
  cv::Mat alpha_sq = cv::Mat::zeros(size, CV_64F), cd_sq = cv::Mat::zeros(size, CV_64F);
  frames([&](const cv::Mat& frame) {
    for (int y = 0; y < size.height; ++y) {
      const auto* e = floored_mean.ptr<cv::Vec3f>(y);
      const auto* w = inverse_variance.ptr<cv::Vec3f>(y);
      const auto* f = frame.ptr<cv::Vec3b>(y);
      auto* as = alpha_sq.ptr<double>(y);
      auto* cs = cd_sq.ptr<double>(y);
      for (int x = 0; x < size.width; ++x) {
        const RawDistortion d = Distortion(e[x], w[x], f[x]);
        as[x] += (d.alpha - 1) * (d.alpha - 1);
        cs[x] += d.cd2;
      }
    }
  });
  cv::Mat brightness_rms(size, CV_32F), chromaticity_rms(size, CV_32F);
  const double b_floor = kRmsFloorFraction * std::sqrt(2.0);
  for (int y = 0; y < size.height; ++y) {
    const auto* e = floored_mean.ptr<cv::Vec3f>(y);
    const auto* w = inverse_variance.ptr<cv::Vec3f>(y);
    for (int x = 0; x < size.width; ++x) {
      const double a_floor = kRmsFloorFraction * PredictedAlphaRms(e[x], w[x]);
      brightness_rms.ptr<float>(y)[x] = static_cast<float>(std::max(std::sqrt(alpha_sq.ptr<double>(y)[x] / n), a_floor));
      chromaticity_rms.ptr<float>(y)[x] = static_cast<float>(std::max(std::sqrt(cd_sq.ptr<double>(y)[x] / n), b_floor));
    }
  }

  // Pass 3: histograms of the normalised distortions; thresholds at the detection rate.
  // Each frame is measured against the statistics of the other N - 1 frames (leave one
  // out): its own value inside E, s, a and b would pull it towards the background (with a
  // pixel's own value inside its RMS, |alpha^| <= sqrt(N)), the quantiles would be
  // optimistic and the detection rate would not hold on new frames.
  Histogram alpha_hist(-kHistogramRange, kHistogramRange), cd_hist(0, kHistogramRange);
  Histogram abs_alpha_hist(0, kHistogramRange);
  const double inv_others = 1.0 / static_cast<double>(n - 1);
  const double min_variance = options.min_sigma * options.min_sigma;
  frames([&](const cv::Mat& frame) {
    for (int y = 0; y < size.height; ++y) {
      const auto* sums = sum.ptr<cv::Vec3d>(y);
      const auto* squares = sum_squares.ptr<cv::Vec3d>(y);
      const auto* e = floored_mean.ptr<cv::Vec3f>(y);
      const auto* w = inverse_variance.ptr<cv::Vec3f>(y);
      const auto* f = frame.ptr<cv::Vec3b>(y);
      const auto* a = brightness_rms.ptr<float>(y);
      const auto* b = chromaticity_rms.ptr<float>(y);
      const auto* as = alpha_sq.ptr<double>(y);
      const auto* cs = cd_sq.ptr<double>(y);
      for (int x = 0; x < size.width; ++x) {
        cv::Vec3f e_others, w_others;
        for (int c = 0; c < 3; ++c) {
          const double value = f[x][c];
          const double mean_others = (sums[x][c] - value) * inv_others;
          const double variance = (squares[x][c] - value * value) * inv_others - mean_others * mean_others;
          e_others[c] = static_cast<float>(std::max(mean_others, kMinMean));
          w_others[c] = static_cast<float>(1.0 / std::max(variance, min_variance));
        }
        const RawDistortion own = Distortion(e[x], w[x], f[x]);
        const double a2_others = std::max(as[x] - (own.alpha - 1) * (own.alpha - 1), 0.0) * inv_others;
        const double b2_others = std::max(cs[x] - own.cd2, 0.0) * inv_others;
        const double a_floor = a[x] * kRmsFloorFraction, b_floor_px = b[x] * kRmsFloorFraction;
        const RawDistortion d = Distortion(e_others, w_others, f[x]);
        const double alpha_hat = (d.alpha - 1) / std::max(std::sqrt(a2_others), a_floor);
        alpha_hist.Add(alpha_hat);
        abs_alpha_hist.Add(std::abs(alpha_hat));
        cd_hist.Add(std::sqrt(d.cd2 / std::max(b2_others, b_floor_px * b_floor_px)));
      }
    }
  });
  const double r = options.detection_rate;
  // Never tighter than the Gaussian quantiles: with few frames the per-pixel normalisation
  // bounds |alpha^| by sqrt(N), so the histogram cannot reach the tail a new frame will.
  const Thresholds gaussian = GaussianThresholds(r);
  Thresholds t;
  t.tau_cd = std::max(cd_hist.Quantile(r), gaussian.tau_cd);
  t.tau_alpha_high = std::max(alpha_hist.Quantile(r), gaussian.tau_alpha_high);
  t.tau_alpha_low = std::min(alpha_hist.Quantile(1 - r), gaussian.tau_alpha_low);
  t.median_abs_alpha_hat = abs_alpha_hist.Quantile(0.5);
  t.median_cd_hat = cd_hist.Quantile(0.5);
  ApplyDarkRule(options, t);
  return BackgroundModel::FromStatistics(mean, spread, brightness_rms, chromaticity_rms, t, static_cast<int>(n));
}

BackgroundModel TrainBackground(const std::vector<cv::Mat>& frames, const ModelOptions& options) {
  return TrainBackground(
      [&frames](const FrameVisitor& visit) {
        for (const cv::Mat& frame : frames) visit(frame);
      },
      options);
}

BackgroundModel BackgroundFromImage(const cv::Mat& image_bgr, const cv::Vec3d& noise_sigma,
                                    const ModelOptions& options) {
  CheckOptions(options);
  CheckFrame(image_bgr, image_bgr.size(), 0, "background image");
  cv::Scalar sigma;
  for (int c = 0; c < 3; ++c) sigma[c] = std::max(noise_sigma[c], options.min_sigma);
  cv::Mat mean, spread(image_bgr.size(), CV_32FC3, sigma);
  image_bgr.convertTo(mean, CV_32FC3);
  cv::Mat brightness_rms(image_bgr.size(), CV_32F);
  cv::Mat chromaticity_rms(image_bgr.size(), CV_32F, cv::Scalar(std::sqrt(2.0)));
  for (int y = 0; y < mean.rows; ++y)
    for (int x = 0; x < mean.cols; ++x)
      brightness_rms.at<float>(y, x) = static_cast<float>(
          PredictedAlphaRms(FlooredMean(mean.at<cv::Vec3f>(y, x)), InverseVariance(spread.at<cv::Vec3f>(y, x))));
  Thresholds t = GaussianThresholds(options.detection_rate);
  ApplyDarkRule(options, t);
  return BackgroundModel::FromStatistics(mean, spread, brightness_rms, chromaticity_rms, t, 1);
}

BackgroundModel BackgroundFromImage(const cv::Mat& image_bgr, const ModelOptions& options) {
  return BackgroundFromImage(image_bgr, cv::Vec3d::all(options.image_noise_sigma), options);
}

// ---- the model ----

BackgroundModel BackgroundModel::FromStatistics(const cv::Mat& mean, const cv::Mat& spread,
                                                const cv::Mat& brightness_rms, const cv::Mat& chromaticity_rms,
                                                const Thresholds& thresholds, int training_frames) {
  BackgroundModel model;
  model.mean_ = mean.clone();
  model.spread_ = spread.clone();
  model.brightness_rms_ = brightness_rms.clone();
  model.chromaticity_rms_ = chromaticity_rms.clone();
  model.thresholds_ = thresholds;
  model.training_frames_ = training_frames;
  model.PrecomputePlanes();
  return model;
}

void BackgroundModel::PrecomputePlanes() {
  for (int c = 0; c < 3; ++c) {
    m_[c].create(Size(), CV_32F);
    w_[c].create(Size(), CV_32F);
  }
  dn_.create(Size(), CV_32F);
  inv_a_.create(Size(), CV_32F);
  const int n = Width() * Height();
  for (int i = 0; i < n; ++i) PrecomputePixel(i);
  cv::transform(mean_, background_sum_, cv::Matx13f(1, 1, 1));
  cv::transform(spread_.mul(spread_), noise_variance_, cv::Matx13f(1, 1, 1));
}

void BackgroundModel::PrecomputePixel(int i) {
  const cv::Vec3f e = FlooredMean(mean_.ptr<cv::Vec3f>()[i]);
  const cv::Vec3f w = InverseVariance(spread_.ptr<cv::Vec3f>()[i]);
  const double b = chromaticity_rms_.ptr<float>()[i];
  double d = 0;
  for (int c = 0; c < 3; ++c) d += double(e[c]) * e[c] * w[c];
  for (int c = 0; c < 3; ++c) {
    m_[c].ptr<float>()[i] = static_cast<float>(e[c] * w[c] / d);
    w_[c].ptr<float>()[i] = static_cast<float>(w[c] / (b * b));
  }
  dn_.ptr<float>()[i] = static_cast<float>(d / (b * b));
  inv_a_.ptr<float>()[i] = 1.0f / brightness_rms_.ptr<float>()[i];
}

void BackgroundModel::Classify(const cv::Mat& frame_bgr, cv::Mat& mask, cv::Mat* classes, bool parallel,
                               cv::Mat* uncertain) const {
  if (Empty()) throw Error("background model is empty (not trained)");
  CheckFrame(frame_bgr, Size(), 0, "frame");
  const cv::Mat frame = frame_bgr.isContinuous() ? frame_bgr : frame_bgr.clone();
  mask.create(Size(), CV_8U);
  if (classes) classes->create(Size(), CV_8U);
  if (uncertain) {
    uncertain->create(Size(), CV_8U);
    uncertain->setTo(0);
  }
  const detail::KernelPlanes planes{m_[0].ptr<float>(), m_[1].ptr<float>(), m_[2].ptr<float>(),
                                    w_[0].ptr<float>(), w_[1].ptr<float>(), w_[2].ptr<float>(),
                                    dn_.ptr<float>(),   inv_a_.ptr<float>()};
  const Thresholds& t = thresholds_;
  const detail::KernelThresholds kt{static_cast<float>(t.tau_cd * t.tau_cd), static_cast<float>(t.tau_alpha_low),
                                    static_cast<float>(t.tau_alpha_high), static_cast<float>(t.tau_alpha_dark),
                                    static_cast<float>(t.min_shadow_brightness),
                                    static_cast<float>(t.max_highlight_brightness),
                                    t.texture.enabled ? detail::kShadowCandidate : std::uint8_t{0}};
  const detail::TexturePlanes texture_planes{background_sum_.ptr<float>(), noise_variance_.ptr<float>(), Width(),
                                             Height()};
  const detail::TextureParams texture{t.texture.radius, static_cast<float>(t.texture.max_beta_sigma),
                                      static_cast<float>(t.texture.min_texture_kept), t.texture.min_pixels,
                                      static_cast<float>(t.texture.max_tested_gain),
                                      static_cast<float>(t.texture.uncertain_gain)};
  const std::uint8_t* pixels = frame.ptr<std::uint8_t>();
  std::uint8_t* mask_out = mask.ptr<std::uint8_t>();
  std::uint8_t* classes_out = classes ? classes->ptr<std::uint8_t>() : nullptr;
  const std::ptrdiff_t width = Width();
  // Three passes, each over row bands: classify; test the shadow candidates (their windows
  // reach into the neighbouring bands, so every band must be classified first); finish.
  auto classify = [&](int row_begin, int row_end) {
    detail::ClassifyRange(pixels, planes, kt, row_begin * width, row_end * width, mask_out, classes_out);
  };
  std::atomic<int> first_row{Height()}, last_row{-1};  // rows with candidates
  auto test_texture = [&](int row_begin, int row_end) {
    if (!detail::TestShadowCandidates(pixels, texture_planes, texture, row_begin, row_end, mask_out, classes_out))
      return;
    for (int v = first_row.load(); row_begin < v && !first_row.compare_exchange_weak(v, row_begin);) {}
    for (int v = last_row.load(); row_end - 1 > v && !last_row.compare_exchange_weak(v, row_end - 1);) {}
  };
  auto finish = [&] {
    if (last_row.load() >= first_row.load())
      detail::FinishShadowCandidates(mask_out, uncertain ? uncertain->ptr<std::uint8_t>() : nullptr, Width(),
                                     first_row.load(), last_row.load() + 1);
  };
  if (!parallel) {
    classify(0, Height());
    if (!t.texture.enabled) return;
    test_texture(0, Height());
    finish();
    return;
  }
  // Row bands; a few per thread so an interrupted thread does not hold up the frame.
  const double bands = std::max(1, cv::getNumThreads()) * 4;
  cv::parallel_for_(cv::Range(0, Height()), [&](const cv::Range& rows) { classify(rows.start, rows.end); }, bands);
  if (!t.texture.enabled) return;
  cv::parallel_for_(cv::Range(0, Height()), [&](const cv::Range& rows) { test_texture(rows.start, rows.end); }, bands);
  finish();
}

PixelDistortion BackgroundModel::Evaluate(const cv::Vec3b& bgr, int x, int y) const {
  const RawDistortion raw =
      Distortion(FlooredMean(mean_.at<cv::Vec3f>(y, x)), InverseVariance(spread_.at<cv::Vec3f>(y, x)), bgr);
  PixelDistortion d;
  d.alpha = raw.alpha;
  d.cd = std::sqrt(raw.cd2);
  d.alpha_hat = (raw.alpha - 1) / brightness_rms_.at<float>(y, x);
  d.cd_hat = d.cd / chromaticity_rms_.at<float>(y, x);
  const Thresholds& t = thresholds_;
  if (d.cd_hat > t.tau_cd || d.alpha_hat < t.tau_alpha_dark || d.alpha < t.min_shadow_brightness ||
      (d.alpha > t.max_highlight_brightness && d.alpha_hat >= t.tau_alpha_high))
    d.pixel_class = PixelClass::Foreground;
  else if (d.alpha_hat > t.tau_alpha_low && d.alpha_hat < t.tau_alpha_high)
    d.pixel_class = PixelClass::Background;
  else
    d.pixel_class = d.alpha_hat < 0 ? PixelClass::Shadow : PixelClass::Highlight;
  return d;
}

Recalibration BackgroundModel::Recalibrate(const cv::Mat& frame_bgr) {
  CheckFrame(frame_bgr, Size(), 0, "frame");
  const cv::Mat frame = frame_bgr.isContinuous() ? frame_bgr : frame_bgr.clone();
  const int n = Width() * Height();
  std::vector<float> abs_alpha_hat(n), cd_hat(n);
  const std::uint8_t* f = frame.ptr<std::uint8_t>();
  for (int i = 0; i < n; ++i) {
    float alpha = 0, cd2 = 0;
    for (int c = 0; c < 3; ++c) {
      const float v = f[3 * i + c];
      alpha += m_[c].ptr<float>()[i] * v;
      cd2 += w_[c].ptr<float>()[i] * v * v;
    }
    cd2 -= alpha * alpha * dn_.ptr<float>()[i];
    abs_alpha_hat[i] = std::abs(alpha - 1) * inv_a_.ptr<float>()[i];
    cd_hat[i] = std::sqrt(std::max(cd2, 0.0f));
  }
  auto median = [](std::vector<float>& v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return static_cast<double>(v[v.size() / 2]);
  };
  Recalibration r;
  r.brightness_scale = std::max(1.0, median(abs_alpha_hat) / thresholds_.median_abs_alpha_hat);
  r.chromaticity_scale = std::max(1.0, median(cd_hat) / thresholds_.median_cd_hat);
  if (r.brightness_scale > 1 || r.chromaticity_scale > 1) {
    brightness_rms_ *= r.brightness_scale;
    chromaticity_rms_ *= r.chromaticity_scale;
    PrecomputePlanes();
  }
  return r;
}

void BackgroundModel::Update(const cv::Mat& frame_bgr, const cv::Mat& classes, double rate) {
  CheckFrame(frame_bgr, Size(), 0, "frame");
  if (classes.size() != Size() || classes.type() != CV_8U) throw Error("background update: classes image mismatch");
  const float keep = static_cast<float>(1 - rate), take = static_cast<float>(rate);
  const int n = Width() * Height();
  const cv::Mat frame = frame_bgr.isContinuous() ? frame_bgr : frame_bgr.clone();
  const auto* f = frame.ptr<std::uint8_t>();
  const auto* k = classes.ptr<std::uint8_t>();
  auto* e = mean_.ptr<cv::Vec3f>();
  float* m[3] = {m_[0].ptr<float>(), m_[1].ptr<float>(), m_[2].ptr<float>()};
  const float* w[3] = {w_[0].ptr<float>(), w_[1].ptr<float>(), w_[2].ptr<float>()};
  float* dn = dn_.ptr<float>();
  float* background_sum = background_sum_.ptr<float>();
  for (int i = 0; i < n; ++i) {
    if (k[i] != static_cast<std::uint8_t>(PixelClass::Background)) continue;
    // Only E changes: with w'_c = 1 / (s_c b)^2 kept, Dn = sum_c E_c^2 w'_c and
    // m_c = E_c w'_c / Dn (the b^2 cancels), so no division by s or b is redone.
    float d = 0, floored[3];
    for (int c = 0; c < 3; ++c) {
      e[i][c] = keep * e[i][c] + take * f[3 * i + c];
      floored[c] = std::max(e[i][c], static_cast<float>(kMinMean));
      d += floored[c] * floored[c] * w[c][i];
    }
    dn[i] = d;
    for (int c = 0; c < 3; ++c) m[c][i] = floored[c] * w[c][i] / d;
    background_sum[i] = e[i][0] + e[i][1] + e[i][2];
  }
}

cv::Vec3d EstimateNoiseSigma(const cv::Mat& background_bgr, const cv::Mat& frame_bgr) {
  CheckFrame(background_bgr, background_bgr.size(), 0, "background image");
  CheckFrame(frame_bgr, background_bgr.size(), 0, "frame");
  cv::Vec3d sigma;
  std::vector<float> residuals(background_bgr.total());
  for (int c = 0; c < 3; ++c) {
    size_t i = 0;
    for (int y = 0; y < frame_bgr.rows; ++y) {
      const auto* f = frame_bgr.ptr<cv::Vec3b>(y);
      const auto* b = background_bgr.ptr<cv::Vec3b>(y);
      for (int x = 0; x < frame_bgr.cols; ++x) residuals[i++] = float(f[x][c]) - float(b[x][c]);
    }
    auto median_of = [](std::vector<float> v) {
      std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
      return static_cast<double>(v[v.size() / 2]);
    };
    const double centre = median_of(residuals);
    std::vector<float> deviations(residuals.size());
    for (size_t j = 0; j < residuals.size(); ++j) deviations[j] = std::abs(residuals[j] - static_cast<float>(centre));
    // 1.4826 MAD, then a trimmed RMS at 3 sigma (MAD alone is coarse on integer residuals);
    // E[d^2 | |d| < 3 sigma] = 0.97334 sigma^2 for a Gaussian.
    double s = std::max(1.4826 * median_of(deviations), 0.5);
    for (int iteration = 0; iteration < 5; ++iteration) {
      double sum = 0;
      long count = 0;
      for (float d : deviations)
        if (d < 3 * s) {
          sum += double(d) * d;
          ++count;
        }
      if (count == 0) break;
      s = std::max(std::sqrt(sum / count / 0.97334), 1e-3);
    }
    sigma[c] = s;
  }
  return sigma;
}

const char* ClassifierInstructionSet() { return detail::ClassifyKernelIsa(); }

void ColouriseClasses(const cv::Mat& classes, cv::Mat& colour_bgr) {
  static const cv::Mat lut = [] {
    cv::Mat table(1, 256, CV_8UC3, cv::Scalar(255, 0, 255));  // magenta: not a class code
    table.at<cv::Vec3b>(0, int(PixelClass::Background)) = {0, 0, 0};
    table.at<cv::Vec3b>(0, int(PixelClass::Foreground)) = {255, 255, 255};
    table.at<cv::Vec3b>(0, int(PixelClass::Shadow)) = {200, 60, 0};
    table.at<cv::Vec3b>(0, int(PixelClass::Highlight)) = {0, 230, 255};
    table.at<cv::Vec3b>(0, int(PixelClass::Uncertain)) = {0, 128, 255};
    return table;
  }();
  cv::Mat classes3;
  cv::cvtColor(classes, classes3, cv::COLOR_GRAY2BGR);
  cv::LUT(classes3, lut, colour_bgr);
}

}  // namespace hdtrack::seg
