#pragma once
// A small test-scene generator for the segmentation tests and benchmarks: a textured
// background (or a real photograph), a person-like figure, a cast shadow beside its feet,
// and Gaussian sensor noise, with the ground-truth mask (shadow counted as background).
#include <filesystem>
#include <optional>
#include <random>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace hdtrack::test {

// A photograph shipped by Debian's opencv-doc (installed by scripts/setup.sh).
inline std::filesystem::path OpencvDocImage(const std::string& name) {
  return std::filesystem::path("/usr/share/doc/opencv-doc/examples/data") / name;
}

// Smooth colour gradients with rectangles of other colours, away from 0 and 255.
inline cv::Mat TexturedBackground(cv::Size size, unsigned seed = 1) {
  cv::Mat image(size, CV_8UC3);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x)
      image.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<uchar>(60 + 120 * x / size.width),
                                            static_cast<uchar>(90 + 80 * y / size.height),
                                            static_cast<uchar>(150 - 70 * (x + y) / (size.width + size.height)));
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> colour(40, 210), px(0, size.width - 1), py(0, size.height - 1);
  for (int i = 0; i < 40; ++i) {
    const cv::Point a(px(rng), py(rng)), b(px(rng), py(rng));
    cv::rectangle(image, cv::Rect(a, b), cv::Scalar(colour(rng), colour(rng), colour(rng)), cv::FILLED);
  }
  cv::GaussianBlur(image, image, cv::Size(3, 3), 0);
  return image;
}

// The photograph resized to `size`, or the textured background when it is not installed.
inline cv::Mat PhotoBackground(cv::Size size, const std::string& name = "building.jpg") {
  cv::Mat photo = cv::imread(OpencvDocImage(name).string(), cv::IMREAD_COLOR);
  if (photo.empty()) return TexturedBackground(size);
  cv::resize(photo, photo, size, 0, 0, cv::INTER_AREA);
  return photo;
}

inline void AddNoise(cv::Mat& frame, double sigma, std::mt19937& rng) {
  if (sigma <= 0) return;
  cv::Mat noise(frame.size(), CV_32FC3);
  cv::RNG cv_rng(rng());  // OpenCV's generator is much faster; seeded for reproducibility
  cv_rng.fill(noise, cv::RNG::NORMAL, 0, sigma);
  cv::Mat f;
  frame.convertTo(f, CV_32FC3);
  f += noise;
  f.convertTo(frame, CV_8UC3);  // rounds and saturates
}

// A dark grey floor with a fine grain (a rubber floor's speckle, ~4 grey levels RMS) and a
// slow brightness gradient: dark clothes over it match its chromaticity, not its texture.
inline cv::Mat DarkTexturedFloor(cv::Size size, unsigned seed = 1) {
  cv::Mat grain(size, CV_32F);
  cv::RNG rng(seed);
  rng.fill(grain, cv::RNG::NORMAL, 0, 10);
  cv::GaussianBlur(grain, grain, cv::Size(0, 0), 0.7);
  cv::Mat image(size, CV_8UC3);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) {
      const float level = 62 + 20.0f * y / size.height + grain.at<float>(y, x);
      image.at<cv::Vec3b>(y, x) = {cv::saturate_cast<uchar>(level + 2), cv::saturate_cast<uchar>(level),
                                   cv::saturate_cast<uchar>(level + 4)};
    }
  return image;
}

// An upright figure `height` pixels tall standing with its feet at `feet` (bottom centre):
// head, torso, two arms, two legs (one stepping), in a clothing colour; the trousers in
// their own colour when given (else a darker shade of the top).
inline void DrawFigure(cv::Mat& image, cv::Point feet, int height, const cv::Scalar& colour,
                       const std::optional<cv::Scalar>& trousers_colour = std::nullopt) {
  const double h = height;
  auto P = [&](double dx, double up) { return cv::Point(feet.x + int(dx * h), feet.y - int(up * h)); };
  cv::circle(image, P(0, 0.93), int(0.065 * h), colour * 0.8 + cv::Scalar(40, 60, 80) * 0.5, cv::FILLED);
  cv::ellipse(image, P(0, 0.68), cv::Size(int(0.09 * h), int(0.19 * h)), 0, 0, 360, colour, cv::FILLED);
  cv::line(image, P(-0.07, 0.82), P(-0.14, 0.52), colour, std::max(2, int(0.045 * h)));
  cv::line(image, P(0.07, 0.82), P(0.13, 0.53), colour, std::max(2, int(0.045 * h)));
  const cv::Scalar trousers = trousers_colour ? *trousers_colour : colour * 0.6 + cv::Scalar(60, 40, 20);
  cv::line(image, P(-0.04, 0.5), P(-0.11, 0.03), trousers, std::max(2, int(0.06 * h)));
  cv::line(image, P(0.04, 0.5), P(0.09, 0.03), trousers, std::max(2, int(0.06 * h)));
}

struct Scene {
  cv::Mat frame;  // BGR
  cv::Mat truth;   // CV_8U 0/255: the figure only
  cv::Mat shadow;  // CV_8U 0/255: the cast shadow where the figure does not cover it
};

// A frame of the scene: background, optional figure, optional cast shadow (a dark
// parallelogram on the ground beside the feet, brightness x shadow_factor), and noise.
inline Scene MakeScene(const cv::Mat& background, std::mt19937& rng, double noise_sigma, bool figure, bool shadow,
                       cv::Point feet, int height, double shadow_factor = 0.55,
                       const cv::Scalar& colour = cv::Scalar(60, 70, 170),
                       const std::optional<cv::Scalar>& trousers = std::nullopt) {
  Scene scene;
  scene.frame = background.clone();
  scene.truth = cv::Mat::zeros(background.size(), CV_8U);
  scene.shadow = cv::Mat::zeros(background.size(), CV_8U);
  if (shadow) {
    const int w = height / 2, d = height / 8;
    const std::vector<cv::Point> quad = {feet + cv::Point(-w / 4, 0), feet + cv::Point(w, -d),
                                         feet + cv::Point(w + w / 3, d / 2), feet + cv::Point(0, d)};
    cv::Mat region = cv::Mat::zeros(background.size(), CV_8U);
    cv::fillConvexPoly(region, quad, 255);
    cv::Mat darker;
    scene.frame.convertTo(darker, -1, shadow_factor);
    darker.copyTo(scene.frame, region);
    scene.shadow = region;
  }
  if (figure) {
    DrawFigure(scene.frame, feet, height, colour, trousers);
    cv::Mat figure_only = cv::Mat::zeros(background.size(), CV_8UC3);
    DrawFigure(figure_only, feet, height, cv::Scalar(255, 255, 255));
    cv::cvtColor(figure_only, scene.truth, cv::COLOR_BGR2GRAY);
    cv::threshold(scene.truth, scene.truth, 0, 255, cv::THRESH_BINARY);
    scene.shadow &= ~scene.truth;
  }
  AddNoise(scene.frame, noise_sigma, rng);
  return scene;
}

// N empty background frames with noise.
inline std::vector<cv::Mat> NoisyFrames(const cv::Mat& background, int n, double sigma, std::mt19937& rng) {
  std::vector<cv::Mat> frames;
  for (int i = 0; i < n; ++i) {
    frames.push_back(background.clone());
    AddNoise(frames.back(), sigma, rng);
  }
  return frames;
}

}  // namespace hdtrack::test
