// Segmentation: the Horprasert model, cleanup and blob, the origin cue, `hdtrack segment`.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <tuple>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "hdtrack/core/body/camera.h"
#include "hdtrack/core/util/error.h"
#include "hdtrack/core/io/video.h"
#include "hdtrack/segmentation/background_model.h"
#include "hdtrack/segmentation/components.h"
#include "hdtrack/segmentation/evaluation.h"
#include "hdtrack/segmentation/origin_cue.h"
#include "hdtrack/segmentation/segmenter.h"
#include "seg_scene.h"
#include "test_support.h"

namespace hdtrack {
namespace {

using seg::PixelClass;
const cv::Size kSize(320, 240);

// Share of the pixels inside `region` (non-zero) whose class is `wanted`.
double ClassShare(const cv::Mat& classes, const cv::Mat& region, PixelClass wanted) {
  cv::Mat is_class = classes == static_cast<int>(wanted);
  return static_cast<double>(cv::countNonZero(is_class & region)) / cv::countNonZero(region);
}

class SegModel : public ::testing::Test {
 protected:
  void SetUp() override {
    background_ = test::TexturedBackground(kSize);
    model_ = seg::TrainBackground(test::NoisyFrames(background_, 20, 2.0, rng_));
    region_ = cv::Mat::zeros(kSize, CV_8U);
    cv::rectangle(region_, cv::Rect(60, 40, 200, 150), 255, cv::FILLED);
  }
  std::mt19937 rng_{7};
  cv::Mat background_, region_;
  seg::BackgroundModel model_;
};

TEST_F(SegModel, GlobalDarkeningOfBackgroundIsShadowNotForeground) {
  cv::Mat frame;
  background_.convertTo(frame, -1, 0.6);  // brightness x0.6 everywhere: a shadow over the whole scene
  test::AddNoise(frame, 2.0, rng_);
  cv::Mat mask, classes;
  model_.Classify(frame, mask, &classes);
  const cv::Mat all = cv::Mat(kSize, CV_8U, cv::Scalar(255));
  EXPECT_GT(ClassShare(classes, all, PixelClass::Shadow), 0.99);
  EXPECT_LT(cv::countNonZero(mask) / double(mask.total()), 0.005);
  // The per-pixel view agrees: alpha near 0.6, normalised brightness far below tau_alpha_low.
  const seg::PixelDistortion d = model_.Evaluate(frame.at<cv::Vec3b>(100, 100), 100, 100);
  EXPECT_NEAR(d.alpha, 0.6, 0.05);
  EXPECT_LT(d.alpha_hat, model_.GetThresholds().tau_alpha_low);
  EXPECT_EQ(d.pixel_class, PixelClass::Shadow);
}

TEST_F(SegModel, BrighteningIsHighlightAndTooDarkIsForeground) {
  cv::Mat brighter, too_dark, mask, classes;
  background_.convertTo(brighter, -1, 1.25);
  test::AddNoise(brighter, 2.0, rng_);
  model_.Classify(brighter, mask, &classes);
  EXPECT_GT(ClassShare(classes, region_, PixelClass::Highlight), 0.97);
  // x0.15: same chromaticity, but darker than any shadow: the rule for dark pixels.
  background_.convertTo(too_dark, -1, 0.15);
  model_.Classify(too_dark, mask, &classes);
  EXPECT_GT(ClassShare(classes, region_, PixelClass::Foreground), 0.99);
}

TEST_F(SegModel, ChromaticChangeIsForeground) {
  cv::Mat frame = background_.clone();
  // Same brightness, different hue inside the region: swap the blue and red channels and shift green.
  for (int y = 0; y < kSize.height; ++y)
    for (int x = 0; x < kSize.width; ++x) {
      if (!region_.at<uchar>(y, x)) continue;
      cv::Vec3b& p = frame.at<cv::Vec3b>(y, x);
      p = cv::Vec3b(p[2], cv::saturate_cast<uchar>(p[1] + 40), p[0]);
    }
  test::AddNoise(frame, 2.0, rng_);
  cv::Mat mask, classes;
  model_.Classify(frame, mask, &classes);
  EXPECT_GT(ClassShare(classes, region_, PixelClass::Foreground), 0.98);
  const cv::Mat outside = ~region_;
  EXPECT_GT(ClassShare(classes, outside, PixelClass::Background), 0.99);
}

TEST_F(SegModel, VectorisedClassesMatchThePerPixelDefinition) {
  test::Scene scene = test::MakeScene(background_, rng_, 2.0, true, true, {160, 220}, 180);
  cv::Mat mask, classes, parallel_mask;
  // Row bands give the same mask, the texture test's windows crossing the bands included.
  cv::Mat uncertain, parallel_uncertain;
  model_.SetTextureTest(seg::TextureTest{.uncertain_gain = 0.5});
  model_.Classify(scene.frame, mask, &classes, false, &uncertain);
  model_.Classify(scene.frame, parallel_mask, nullptr, true, &parallel_uncertain);
  EXPECT_EQ(cv::countNonZero(mask != parallel_mask), 0);
  EXPECT_EQ(cv::countNonZero(uncertain != parallel_uncertain), 0);
  EXPECT_EQ(cv::countNonZero(uncertain != (classes == static_cast<int>(PixelClass::Uncertain))), 0);
  EXPECT_EQ(cv::countNonZero(mask != ((classes == static_cast<int>(PixelClass::Foreground)) | uncertain)), 0);
  // Evaluate is the colour test alone.
  model_.SetTextureTest(seg::TextureTest{.enabled = false});
  model_.Classify(scene.frame, mask, &classes);
  int disagree = 0;
  for (int y = 0; y < kSize.height; ++y)
    for (int x = 0; x < kSize.width; ++x)
      disagree += model_.Evaluate(scene.frame.at<cv::Vec3b>(y, x), x, y).pixel_class !=
                  static_cast<PixelClass>(classes.at<uchar>(y, x));
  EXPECT_LT(disagree, 10) << "float kernel vs double definition (only threshold ties may differ)";
}

// A shadow candidate without the floor's grain fails the texture test: foreground when it keeps
// less than TextureTest::uncertain_gain of the light (dark clothes), of uncertain class when it
// keeps more (a contact shadow whose grain compression removed); the segmenter reports the
// latter in SegmentResult::uncertain, inside its foreground.
TEST(SegTexture, AFlatPatchDimmedLessThanClothesDimIsUncertain) {
  std::mt19937 rng(5);
  const cv::Mat floor = test::DarkTexturedFloor(kSize);
  seg::ModelOptions options;
  options.texture.uncertain_gain = 0.5;
  seg::BackgroundModel model = seg::TrainBackground(test::NoisyFrames(floor, 20, 2.0, rng), options);
  const cv::Scalar mean_floor = cv::mean(floor);
  cv::Mat frame = floor.clone();
  const cv::Rect dark(60, 150, 50, 60), dim(200, 150, 50, 60);
  frame(dark).setTo(mean_floor * 0.35);  // flat: no grain under it
  frame(dim).setTo(mean_floor * 0.65);
  cv::Mat mask, classes, uncertain;
  model.Classify(frame, mask, &classes, false, &uncertain);
  const cv::Rect dark_inside(dark.x + 8, dark.y + 8, dark.width - 16, dark.height - 16);
  const cv::Rect dim_inside(dim.x + 8, dim.y + 8, dim.width - 16, dim.height - 16);
  EXPECT_GT(cv::countNonZero(mask(dark_inside)), 0.95 * dark_inside.area());
  EXPECT_GT(cv::countNonZero(mask(dim_inside)), 0.95 * dim_inside.area());
  EXPECT_LT(cv::countNonZero(uncertain(dark_inside)), 0.05 * dark_inside.area());
  EXPECT_GT(cv::countNonZero(uncertain(dim_inside)), 0.95 * dim_inside.area());
  // Off (the default): the dim patch is plain foreground.
  model.SetTextureTest(seg::TextureTest{});
  model.Classify(frame, mask, &classes, false, &uncertain);
  EXPECT_EQ(cv::countNonZero(uncertain), 0);
  EXPECT_GT(cv::countNonZero(mask(dim_inside)), 0.95 * dim_inside.area());

  model.SetTextureTest(options.texture);
  seg::Segmenter segmenter(model, seg::SegmenterOptions{.recalibrate = false});
  const seg::SegmentResult& result = segmenter.Segment(frame);
  EXPECT_GT(cv::countNonZero(result.uncertain(dim_inside)), 0.95 * dim_inside.area());
  EXPECT_EQ(cv::countNonZero(result.uncertain & ~result.foreground), 0);
}

// Dark clothes on a dark floor have the floor's chromaticity and are darker: the colour test
// calls them shadow. The texture test keeps them (the floor's grain is not under them) and
// still removes the cast shadow on the same floor (the grain is under it, dimmed).
TEST(SegTexture, KeepsADarkFigureOnADarkFloorAndRemovesItsShadow) {
  std::mt19937 rng(21);
  const cv::Mat floor = test::DarkTexturedFloor(kSize);
  seg::BackgroundModel model = seg::TrainBackground(test::NoisyFrames(floor, 20, 2.0, rng));
  const cv::Scalar top(30, 28, 28), trousers(26, 25, 27);
  const test::Scene scene = test::MakeScene(floor, rng, 2.0, true, true, {140, 225}, 190, 0.5, top, trousers);
  ASSERT_GT(cv::countNonZero(scene.shadow), 1500);
  cv::Mat inside;  // the trousers (below the hips) without their outline (edge pixels mix figure and floor)
  cv::erode(scene.truth, inside, cv::Mat());
  inside(cv::Rect(0, 0, kSize.width, 225 - 95)).setTo(0);
  cv::Mat mask, classes;
  model.SetTextureTest(seg::TextureTest{.enabled = false});
  model.Classify(scene.frame, mask, &classes);
  const double recall_colour_only = ClassShare(classes, inside, PixelClass::Foreground);
  EXPECT_LT(recall_colour_only, 0.5) << "the colour test alone should call the dark figure shadow";
  model.SetTextureTest(seg::TextureTest{});
  model.Classify(scene.frame, mask, &classes);
  EXPECT_GT(ClassShare(classes, inside, PixelClass::Foreground), 0.95);  // measured 0.963
  EXPECT_GT(ClassShare(classes, scene.shadow, PixelClass::Shadow), 0.9);
  EXPECT_LT(ClassShare(classes, scene.shadow, PixelClass::Foreground), 0.05);
  // The whole pipeline: F of the cleaned mask against the truth.
  seg::Segmenter segmenter(model);
  seg::MaskScore score;
  score.Add(segmenter.Segment(scene.frame).foreground, scene.truth);
  EXPECT_GT(score.F(), 0.95) << "precision " << score.Precision() << " recall " << score.Recall();
}

TEST_F(SegModel, SlowUpdateFollowsTheBackgroundButNotThePerson) {
  cv::Mat drifted;
  background_.convertTo(drifted, -1, 1.0, 3.0);  // the scene brightens by 3 grey levels
  seg::SegmenterOptions options;
  options.update_rate = 0.2;
  seg::Segmenter segmenter(model_, options);
  test::Scene scene;
  for (int i = 0; i < 25; ++i) {
    scene = test::MakeScene(drifted, rng_, 2.0, true, false, {160, 230}, 200);
    segmenter.Segment(scene.frame);
  }
  const cv::Mat& mean = segmenter.Model().Mean();
  const cv::Point outside(20, 20), inside(160, 100);  // background; the figure's torso
  ASSERT_EQ(scene.truth.at<uchar>(inside), 255);
  EXPECT_NEAR(mean.at<cv::Vec3f>(outside)[1], drifted.at<cv::Vec3b>(outside)[1], 1.0);
  EXPECT_NEAR(mean.at<cv::Vec3f>(inside)[1], model_.Mean().at<cv::Vec3f>(inside)[1], 0.01);
}

// A global lighting change (a step to x0.7, then a drift down to x0.5) is measured and
// divided out before classification: the person is segmented as under the training light,
// and a person standing still through it all stays foreground (nothing is learnt into the
// model). Without the compensation the texture test calls parts of the dimmed scene
// foreground and parts of the figure shadow.
TEST_F(SegModel, GlobalLightingIsCompensatedAndAStillPersonStays) {
  seg::Segmenter segmenter(model_);
  const test::Scene scene = test::MakeScene(background_, rng_, 2.0, true, false, {160, 230}, 200);
  seg::MaskScore lit;
  lit.Add(segmenter.Segment(scene.frame).foreground, scene.truth);
  EXPECT_FALSE(segmenter.Segment(scene.frame).gain_compensated);
  EXPECT_NEAR(segmenter.Segment(scene.frame).gain, 1.0, 0.02);
  for (int k = 0; k < 120; ++k) {
    const double gain = k < 20 ? 0.7 : 0.7 - 0.2 * (k - 20) / 99.0;
    cv::Mat frame;
    scene.frame.convertTo(frame, -1, gain);
    test::AddNoise(frame, 1.0, rng_);
    const seg::SegmentResult& result = segmenter.Segment(frame);
    EXPECT_TRUE(result.gain_compensated) << "frame " << k;
    EXPECT_NEAR(result.gain, gain, 0.03) << "frame " << k;
    seg::MaskScore dimmed;
    dimmed.Add(result.foreground, scene.truth);
    EXPECT_GT(dimmed.F(), lit.F() - 0.05) << "frame " << k << ": precision " << dimmed.Precision() << " recall "
                                          << dimmed.Recall();
    ASSERT_TRUE(result.person.has_value()) << "frame " << k;
    EXPECT_GT(result.person->area, 0.9 * cv::countNonZero(scene.truth)) << "frame " << k;
  }
  // Off: the same x0.7 frame is classified as it comes.
  seg::SegmenterOptions off;
  off.gain_tolerance = 0;
  seg::Segmenter plain(model_, off);
  cv::Mat frame;
  scene.frame.convertTo(frame, -1, 0.7);
  EXPECT_FALSE(plain.Segment(frame).gain_compensated);
  EXPECT_EQ(plain.Segment(frame).gain, 1.0);
}

// Noisier training must widen the thresholds in grey levels: a chromatic perturbation of
// fixed size is foreground against a quiet model and background against a noisy one.
TEST(SegThresholds, FollowTheTrainingNoise) {
  std::mt19937 rng(3);
  const cv::Mat background = test::TexturedBackground(kSize, 5);
  const seg::BackgroundModel quiet = seg::TrainBackground(test::NoisyFrames(background, 20, 1.5, rng));
  const seg::BackgroundModel noisy = seg::TrainBackground(test::NoisyFrames(background, 20, 6.0, rng));
  EXPECT_GT(cv::mean(noisy.Spread())[0], 3 * cv::mean(quiet.Spread())[0]);
  EXPECT_GT(cv::mean(noisy.BrightnessRms())[0], 2.5 * cv::mean(quiet.BrightnessRms())[0]);

  // A perpendicular-to-E colour change of 14 grey levels, without noise.
  cv::Mat frame = background.clone();
  for (auto it = frame.begin<cv::Vec3b>(); it != frame.end<cv::Vec3b>(); ++it) {
    const cv::Vec3d e((*it)[0], (*it)[1], (*it)[2]);
    const cv::Vec3d perpendicular = cv::normalize(e.cross(cv::Vec3d(1, -1, 0.5)));
    for (int c = 0; c < 3; ++c) (*it)[c] = cv::saturate_cast<uchar>(e[c] + 14 * perpendicular[c]);
  }
  cv::Mat quiet_mask, noisy_mask;
  quiet.Classify(frame, quiet_mask);
  noisy.Classify(frame, noisy_mask);
  EXPECT_GT(cv::countNonZero(quiet_mask) / double(frame.total()), 0.95);
  EXPECT_LT(cv::countNonZero(noisy_mask) / double(frame.total()), 0.05);

  // The thresholds themselves come from the training histograms at the detection rate.
  const seg::Thresholds& t = quiet.GetThresholds();
  EXPECT_GT(t.tau_cd, 2.0);
  EXPECT_LT(t.tau_cd, 6.0);
  EXPECT_LT(t.tau_alpha_low, -2.5);
  EXPECT_GT(t.tau_alpha_high, 2.5);
  seg::ModelOptions looser;
  looser.detection_rate = 0.99999;
  const seg::BackgroundModel loose = seg::TrainBackground(test::NoisyFrames(background, 20, 1.5, rng), looser);
  EXPECT_GT(loose.GetThresholds().tau_cd, t.tau_cd);
}

// A background recorded apart from the video, quieter than the video: the first frame
// widens the normalisers, and the empty scene stops reading as foreground.
TEST(SegThresholds, RecalibrationWidensAQuietModelToANoisierVideo) {
  std::mt19937 rng(21);
  const cv::Mat background = test::TexturedBackground(kSize, 8);
  seg::BackgroundModel model = seg::TrainBackground(test::NoisyFrames(background, 20, 1.5, rng));
  cv::Mat frame = background.clone(), mask;
  test::AddNoise(frame, 4.5, rng);
  model.Classify(frame, mask);
  EXPECT_GT(cv::countNonZero(mask) / double(mask.total()), 0.05);
  const seg::Recalibration r = model.Recalibrate(frame);
  EXPECT_NEAR(r.chromaticity_scale, 3.0, 0.4);
  EXPECT_NEAR(r.brightness_scale, 3.0, 0.4);
  cv::Mat next = background.clone();
  test::AddNoise(next, 4.5, rng);
  model.Classify(next, mask);
  EXPECT_LT(cv::countNonZero(mask) / double(mask.total()), 0.005);
  // A video as quiet as the training leaves the model alone.
  seg::BackgroundModel same = seg::TrainBackground(test::NoisyFrames(background, 20, 1.5, rng));
  cv::Mat quiet = background.clone();
  test::AddNoise(quiet, 1.5, rng);
  const seg::Recalibration unchanged = same.Recalibrate(quiet);
  EXPECT_LT(unchanged.chromaticity_scale, 1.1);
  EXPECT_LT(unchanged.brightness_scale, 1.1);
}

TEST(SegThresholds, TooFewTrainingFramesIsAnError) {
  const std::vector<cv::Mat> one = {test::TexturedBackground(kSize)};
  EXPECT_THROW(seg::TrainBackground(one), Error);
}

TEST(SegImageModel, NoiseIsEstimatedFromTheFirstFrame) {
  std::mt19937 rng(11);
  const cv::Mat background = test::PhotoBackground(kSize);
  test::Scene scene = test::MakeScene(background, rng, 4.0, true, true, {150, 225}, 190);
  const cv::Vec3d sigma = seg::EstimateNoiseSigma(background, scene.frame);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(sigma[c], 4.0, 0.4);

  seg::SegmenterOptions options;
  seg::Segmenter segmenter(seg::BackgroundFromImage(background, options.model), background, options);
  const seg::SegmentResult& result = segmenter.Segment(scene.frame);
  EXPECT_NEAR(segmenter.Model().Spread().at<cv::Vec3f>(0, 0)[0], 4.0, 0.4);
  seg::MaskScore score;
  score.Add(result.foreground, scene.truth);
  EXPECT_GT(score.F(), 0.95) << "precision " << score.Precision() << " recall " << score.Recall();
}

TEST(SegSegmenter, EmptySceneGivesNoBlob) {
  std::mt19937 rng(5);
  const cv::Mat background = test::PhotoBackground(kSize);
  seg::Segmenter segmenter(seg::TrainBackground(test::NoisyFrames(background, 15, 3.0, rng)));
  for (int i = 0; i < 3; ++i) {
    test::Scene scene = test::MakeScene(background, rng, 3.0, false, false, {160, 220}, 150);
    const seg::SegmentResult& result = segmenter.Segment(scene.frame);
    EXPECT_FALSE(result.person.has_value());
    EXPECT_LT(result.foreground_fraction, 0.001);
  }
}

// The self-made scene: figure plus cast shadow plus noise over a photograph.
TEST(SegSegmenter, FindsThePersonAndLeavesTheShadowOut) {
  std::mt19937 rng(9);
  const cv::Mat background = test::PhotoBackground(kSize);
  seg::SegmenterOptions options;
  options.classes = true;
  seg::Segmenter segmenter(seg::TrainBackground(test::NoisyFrames(background, 20, 3.0, rng)), options);
  seg::MaskScore score;
  for (int step = 0; step < 4; ++step) {
    const cv::Point feet(90 + 40 * step, 225);
    test::Scene scene = test::MakeScene(background, rng, 3.0, true, true, feet, 180);
    const seg::SegmentResult& result = segmenter.Segment(scene.frame);
    score.Add(result.foreground, scene.truth);
    ASSERT_TRUE(result.person.has_value());
    const cv::Rect truth_box = cv::boundingRect(scene.truth);
    EXPECT_NEAR(result.person->box.y, truth_box.y, 2);
    EXPECT_NEAR(result.person->Bottom(), truth_box.y + truth_box.height, 2);
    EXPECT_NEAR(result.person->centroid.x(), feet.x, 6);
    EXPECT_GT(cv::countNonZero(result.classes == static_cast<int>(PixelClass::Shadow)), 500);
  }
  EXPECT_GT(score.F(), 0.95) << "precision " << score.Precision() << " recall " << score.Recall();
}

// The run-length labelling against OpenCV's: same components, areas, boxes and centroids.
TEST(SegBlob, ComponentsMatchOpenCv) {
  std::mt19937 rng(13);
  cv::Mat mask = cv::Mat::zeros(kSize, CV_8U);
  cv::Mat speckle(kSize, CV_8U);
  cv::RNG(rng()).fill(speckle, cv::RNG::UNIFORM, 0, 256);
  mask.setTo(255, speckle > 235);                                // isolated pixels and small clusters
  cv::ellipse(mask, {160, 120}, {40, 90}, 20, 0, 360, 255, cv::FILLED);
  cv::line(mask, {0, 0}, {319, 239}, 255, 1);                    // a diagonal: 8-connected only
  cv::rectangle(mask, cv::Rect(300, 0, 20, 240), 255, cv::FILLED);  // touching the right edge
  cv::Mat labels, stats, centroids;
  const int count = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  seg::ComponentLabeller labeller;
  std::vector<seg::Component> ours = labeller.Label(mask);
  ASSERT_EQ(static_cast<int>(ours.size()), count - 1);
  auto key = [](const cv::Rect& b, int area) { return std::make_tuple(b.y, b.x, b.width, b.height, area); };
  std::vector<std::tuple<int, int, int, int, int>> a, b;
  std::vector<std::pair<double, double>> ca, cb;
  for (const seg::Component& c : ours) a.push_back(key(c.box, c.area));
  for (int l = 1; l < count; ++l)
    b.push_back(key(cv::Rect(stats.at<int>(l, 0), stats.at<int>(l, 1), stats.at<int>(l, 2), stats.at<int>(l, 3)),
                    stats.at<int>(l, cv::CC_STAT_AREA)));
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  EXPECT_EQ(a, b);
  for (const seg::Component& c : ours) ca.emplace_back(std::round(c.centroid.x() * 1e6), std::round(c.centroid.y() * 1e6));
  for (int l = 1; l < count; ++l)
    cb.emplace_back(std::round(centroids.at<double>(l, 0) * 1e6), std::round(centroids.at<double>(l, 1) * 1e6));
  std::sort(ca.begin(), ca.end());
  std::sort(cb.begin(), cb.end());
  EXPECT_EQ(ca, cb);
  // Erasing a component clears exactly its pixels.
  const int biggest = static_cast<int>(std::max_element(ours.begin(), ours.end(), [](auto& x, auto& y) {
                                         return x.area < y.area;
                                       }) - ours.begin());
  const int before = cv::countNonZero(mask);
  labeller.Erase(biggest, mask);
  EXPECT_EQ(cv::countNonZero(mask), before - ours[biggest].area);
}

TEST(SegBlob, NearestToThePreviousBlobWinsOverALargerOne) {
  seg::BlobFinder finder({0, 0, 0}, {});
  cv::Mat mask = cv::Mat::zeros(kSize, CV_8U), cleaned;
  cv::rectangle(mask, cv::Rect(20, 50, 30, 100), 255, cv::FILLED);
  ASSERT_TRUE(finder.Find(mask, cleaned).has_value());
  cv::rectangle(mask, cv::Rect(200, 40, 40, 120), 255, cv::FILLED);  // a larger newcomer
  const std::optional<seg::Blob> blob = finder.Find(mask, cleaned);
  ASSERT_TRUE(blob.has_value());
  EXPECT_NEAR(blob->centroid.x(), 34.5, 0.01);
  EXPECT_EQ(blob->area, 3000);
  finder.Reset();
  EXPECT_NEAR(finder.Find(mask, cleaned)->centroid.x(), 219.5, 0.01);
}

TEST(SegBlob, DetachedHeadIsMergedIntoThePerson) {
  seg::BlobFinder finder({0, 0, 0}, {});
  cv::Mat mask = cv::Mat::zeros(kSize, CV_8U), cleaned;
  cv::rectangle(mask, cv::Rect(100, 60, 30, 140), 255, cv::FILLED);  // body
  cv::circle(mask, cv::Point(115, 45), 10, 255, cv::FILLED);         // head, 4 px above
  const std::optional<seg::Blob> blob = finder.Find(mask, cleaned);
  ASSERT_TRUE(blob.has_value());
  EXPECT_EQ(blob->components, 2);
  EXPECT_EQ(blob->box.y, 35);
  EXPECT_EQ(blob->Bottom(), 200);
}

// ---- origin cue ----

// A camera at `centre` looking along +y, pitched down by `pitch_deg`.
Camera LookingAlongY(const Eigen::Vector3d& centre, double pitch_deg) {
  const double p = pitch_deg * M_PI / 180;
  Eigen::Matrix3d level;  // world -> camera: x right, y down (-z), z forward (+y)
  level << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  Eigen::Matrix3d pitch;  // rotate about the camera x axis so the view tilts down
  pitch << 1, 0, 0, 0, std::cos(p), -std::sin(p), 0, std::sin(p), std::cos(p);
  const Eigen::Matrix3d rotation = pitch * level;
  return Camera::Pinhole(640, 480, 800, 800, 320, 240, rotation, -rotation * centre);
}

// The blob an upright box from the floor to `stature` at `feet` projects to.
seg::Blob UprightBoxBlob(const Camera& camera, const Eigen::Vector3d& feet, double stature, double width) {
  Eigen::Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
  for (double dx : {-width / 2, width / 2})
    for (double dy : {-width / 4, width / 4})
      for (double z : {0.0, stature}) {
        const Eigen::Vector2d p = camera.Project(feet + Eigen::Vector3d(dx, dy, z));
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
  seg::Blob blob;
  blob.box = cv::Rect(cv::Point(int(std::lround(lo.x())), int(std::lround(lo.y()))),
                      cv::Point(int(std::lround(hi.x())) + 1, int(std::lround(hi.y())) + 1));
  blob.centroid = camera.Project(feet + Eigen::Vector3d(0, 0, 0.5 * stature));
  blob.area = blob.box.area();
  return blob;
}

TEST(SegOrigin, UprightBoxAtKnownDepthIsWithinThreePercent) {
  const double stature = 1750;
  const Camera camera = LookingAlongY({0, -6000, 1000}, 0);
  const Eigen::Vector3d feet(400, 0, 0);
  const double depth = 6000;
  const std::optional<seg::OriginCue> cue = seg::EstimateOrigin(UprightBoxBlob(camera, feet, stature, 1), camera, stature);
  ASSERT_TRUE(cue.has_value());
  // Paper: depth from the box height.
  EXPECT_NEAR(cue->paper_depth_mm, depth, 0.03 * depth);
  const Eigen::Vector3d paper_truth = feet + Eigen::Vector3d(0, 0, (1 - 5.0 / 12.0) * stature);
  EXPECT_LT((cue->paper_origin_mm - paper_truth).norm(), 0.03 * depth) << cue->paper_origin_mm.transpose();
  // Ground: feet on z = 0, origin at the pelvis.
  ASSERT_TRUE(cue->ground_valid);
  const Eigen::Vector3d pelvis = feet + Eigen::Vector3d(0, 0, seg::OriginCueOptions{}.origin_height_ratio * stature);
  EXPECT_LT((cue->ground_origin_mm - pelvis).norm(), 0.03 * depth) << cue->ground_origin_mm.transpose();
  EXPECT_NEAR(cue->feet_mm.z(), 0, 1e-6);
  EXPECT_NEAR(cue->apparent_stature_mm, stature, 0.03 * stature);
  // Fused: between the two, nearer the better-conditioned one.
  EXPECT_LT((cue->origin_mm - pelvis).norm(), 0.03 * depth);
  EXPECT_GT(cue->ground_mm_per_px, cue->paper_mm_per_px);  // level camera at 6 m: the box height is the better measure
  EXPECT_LT((cue->origin_mm - cue->paper_origin_mm).norm(), (cue->origin_mm - cue->ground_origin_mm).norm());
}

TEST(SegOrigin, GroundVariantHoldsUnderATiltedCamera) {
  const double stature = 1700;
  const Camera camera = LookingAlongY({0, -5000, 2500}, 18);
  const Eigen::Vector3d feet(-300, 500, 0);
  const double distance = (camera.Centre() - (feet + Eigen::Vector3d(0, 0, 900))).norm();
  const std::optional<seg::OriginCue> cue =
      seg::EstimateOrigin(UprightBoxBlob(camera, feet, stature, 300), camera, stature);
  ASSERT_TRUE(cue.has_value());
  const Eigen::Vector3d pelvis = feet + Eigen::Vector3d(0, 0, seg::OriginCueOptions{}.origin_height_ratio * stature);
  EXPECT_LT((cue->ground_origin_mm - pelvis).norm(), 0.03 * distance) << cue->ground_origin_mm.transpose();
  EXPECT_NEAR(cue->apparent_stature_mm, stature, 0.05 * stature);
  EXPECT_LT((cue->origin_mm - pelvis).norm(), 0.03 * distance);
}

TEST(SegOrigin, NoCueForATinyBoxOrAFeetRayAboveTheHorizon) {
  const Camera camera = LookingAlongY({0, -6000, 1000}, 0);
  seg::Blob tiny;
  tiny.box = cv::Rect(300, 200, 3, 4);
  tiny.centroid = {301, 202};
  EXPECT_FALSE(seg::EstimateOrigin(tiny, camera, 1750).has_value());
  seg::Blob high;  // the box bottom above the horizon (row 240): no ground intersection
  high.box = cv::Rect(300, 50, 20, 100);
  high.centroid = {310, 100};
  const std::optional<seg::OriginCue> cue = seg::EstimateOrigin(high, camera, 1750);
  ASSERT_TRUE(cue.has_value());
  EXPECT_FALSE(cue->ground_valid);
  EXPECT_EQ(cue->origin_mm, cue->paper_origin_mm);
}

}  // namespace
}  // namespace hdtrack
