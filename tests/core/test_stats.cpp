// One of each helper: the median and quantile (core/util/stats.h), the atomic write
// (core/util/atomic_file.h), and the one stature of a pose sequence (core/io/mocap.h StatureMm),
// which the tracker's model stature uses.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "hdtrack/core/util/atomic_file.h"
#include "hdtrack/core/util/error.h"
#include "hdtrack/core/model/gait.h"
#include "hdtrack/core/model/hierarchical_model.h"
#include "hdtrack/core/io/mocap.h"
#include "hdtrack/core/util/stats.h"
#include "hdtrack/core/tracking/tracker.h"
#include "test_support.h"

namespace hdtrack {
namespace {

TEST(Stats, MedianOfOddEvenAndEmptyInput) {
  EXPECT_EQ(Median({5, 1, 3}), 3);
  EXPECT_EQ(Median({4, 1, 3, 2}), 3);          // even: the upper middle value
  EXPECT_EQ(MidpointMedian({4, 1, 3, 2}), 2.5);  // even: the mean of the two middles
  EXPECT_EQ(MidpointMedian({7, 1, 3}), 3);
  EXPECT_TRUE(std::isnan(Median({})));
  EXPECT_TRUE(std::isnan(MidpointMedian({})));
  std::vector<double> buffer = {9, 8, 7, 6, 5};
  EXPECT_EQ(MedianInPlace(buffer), 7);
  EXPECT_TRUE(std::isnan(MedianInPlace({})));
}

TEST(Stats, QuantileIsTheNearestRank) {
  const std::vector<double> values = {10, 20, 30, 40, 50};
  EXPECT_EQ(Quantile(values, 0), 10);
  EXPECT_EQ(Quantile(values, 1), 50);
  EXPECT_EQ(Quantile(values, 0.3), 20);   // index floor(0.3 x 4 + 0.5) = 1
  EXPECT_EQ(Quantile(values, 0.4), 30);   // index floor(1.6 + 0.5) = 2: no interpolation
  EXPECT_EQ(Quantile(values, -1), 10);    // clamped
  EXPECT_TRUE(std::isnan(Quantile({}, 0.5)));
}

TEST(AtomicFile, WritesUnderThePartialNameThenRenames) {
  test::TempDir dir;
  const std::string path = dir / "out.txt";
  EXPECT_EQ(PartialPath(path), path + ".partial");
  EXPECT_EQ(PartialPathKeepingExtension(dir / "overlay.mp4"), dir / ".overlay.partial.mp4");
  WriteFileAtomically(path, "first\n");
  WriteFileAtomically(path, "second\n");
  std::ifstream in(path);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text, "second\n");
  EXPECT_FALSE(std::filesystem::exists(PartialPath(path)));

  const cv::Mat image(4, 6, CV_8UC3, cv::Scalar(10, 20, 30));
  WriteImageAtomically(dir / "a.png", image);
  EXPECT_EQ(cv::imread(dir / "a.png").cols, 6);
  EXPECT_FALSE(std::filesystem::exists(PartialPath(dir / "a.png")));
}

TEST(AtomicFile, BadPathsAreErrorsNamingThePath) {
  test::TempDir dir;
  try {
    WriteFileAtomically(dir / "missing/out.txt", "x");
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("missing/out.txt: cannot write: folder"), std::string::npos) << e.what();
  }
  try {
    WriteImageAtomically(dir / "plot.nosuchformat", cv::Mat(4, 4, CV_8UC3, cv::Scalar(0, 0, 0)));
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("plot.nosuchformat: cannot write the image: expected a .png"),
              std::string::npos)
        << e.what();
  }
}

// The tracker's chain stature before it became StatureMm(..., StatureGround::EachPose),
// written out here: a model without a recorded training stature keeps its exact scale.
double FormerChainStatureMm(const PoseSequence& poses) {
  auto median_distance = [&](Joint a, Joint b) {
    std::vector<double> d;
    for (const Pose& p : poses) d.push_back((p.col(J(a)) - p.col(J(b))).norm());
    return Median(d);
  };
  std::vector<double> ankle_heights, pelvis_above_hips;
  for (const Pose& p : poses) {
    const double lowest =
        std::min({p(2, J(Joint::LAnkle)), p(2, J(Joint::LToe)), p(2, J(Joint::RAnkle)), p(2, J(Joint::RToe))});
    ankle_heights.push_back(std::min(p(2, J(Joint::LAnkle)), p(2, J(Joint::RAnkle))) - lowest);
    pelvis_above_hips.push_back(p(2, J(Joint::Pelvis)) - 0.5 * (p(2, J(Joint::LHip)) + p(2, J(Joint::RHip))));
  }
  const double legs = 0.5 * (median_distance(Joint::LAnkle, Joint::LKnee) + median_distance(Joint::LKnee, Joint::LHip) +
                             median_distance(Joint::RAnkle, Joint::RKnee) + median_distance(Joint::RKnee, Joint::RHip));
  const double chain = Median(ankle_heights) + legs + Median(pelvis_above_hips) +
                       median_distance(Joint::Pelvis, Joint::Thorax) + median_distance(Joint::Thorax, Joint::Neck) +
                       median_distance(Joint::Neck, Joint::Head);
  return chain / (1.0 - kHeadRadiusFraction);
}

TEST(Stature, OneFunctionForClipsAndTheModelsPoses) {
  // Poses off the floor (pelvis at 0, as the model's): EachPose is the former chain exactly.
  PoseSequence poses = SynthesizeWalk(RandomGait(11), 40, 30);
  for (Pose& p : poses) p = p.colwise() - Eigen::Vector3d(p.col(J(Joint::Pelvis)));
  EXPECT_EQ(StatureMm(poses, {}, true, StatureGround::EachPose), FormerChainStatureMm(poses));
  // On the floor the two grounds agree within the foot's lift over a stride (a few mm).
  PoseSequence standing = SynthesizeWalk(RandomGait(11), 40, 30);
  const double floor = StatureMm(standing, {}, true, StatureGround::Floor);
  const double each = StatureMm(standing, {}, true, StatureGround::EachPose);
  EXPECT_GT(floor, 1000);
  EXPECT_NEAR(floor, each, 30);

  // A model trained without a recorded stature: the tracker's stature is that of its means.
  ModelOptions options;
  options.clusters = 4;
  const HierarchicalModel model =
      HierarchicalModel::Train({{"walker", NormalisePoses(SynthesizeWalk(RandomGait(3), 60, 30))}}, options);
  ASSERT_EQ(model.Provenance().import_settings.count("stature_mm"), 0u);
  const Tracker tracker(model, TrackerOptions{});
  EXPECT_GT(tracker.ModelStatureMm(), 1000);
  EXPECT_LT(tracker.ModelStatureMm(), 2300);
}

}  // namespace
}  // namespace hdtrack
