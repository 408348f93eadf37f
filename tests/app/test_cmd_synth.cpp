#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <sstream>

#include "hdtrack/core/body/camera.h"
#include "hdtrack/core/io/mocap.h"
#include "hdtrack/core/io/track_csv.h"
#include "hdtrack/core/io/video.h"
#include "hdtrack/render/board_images.h"
#include "hdtrack/render/silhouette.h"
#include "hdtrack/render/varied_body.h"
#include "test_support.h"
#include "walking_bvh.h"

namespace hdtrack {
namespace {

namespace fs = std::filesystem;
using test::WalkingBvh;
using test::WriteWalkingBvh;

std::string SynthCommand(const std::string& bvh, const test::TempDir& dir, const std::string& extra) {
  return "synth --mocap " + bvh + " --out " + (dir / "video.mp4") + " --truth " + (dir / "truth.csv") + " " + extra;
}

cv::Mat ReadPng(const fs::path& path, int flags = cv::IMREAD_UNCHANGED) {
  const cv::Mat image = cv::imread(path.string(), flags);
  EXPECT_FALSE(image.empty()) << path;
  return image;
}

double MaxAbsDifference(const Pose& a, const Pose& b) { return (a - b).cwiseAbs().maxCoeff(); }

// synth's truth against an independent forward kinematics of the BVH: every distance
// between two landmarks (within a frame, and each pelvis to the first frame's) equals
// the raw BVH distance times the file's unit (rigid placement), the walking direction
// keeps the BVH's (BVH z -> world x, BVH x -> world y), the ground is z = 0, and it
// equals core/io/mocap.h's clip exactly.
void ExpectTruthIsTheForwardKinematics(const std::string& bvh_path, double mm_per_unit, int bvh_frames_per_output,
                                       int frames) {
  test::TempDir dir;
  ASSERT_EQ(test::RunHdtrack(SynthCommand(bvh_path, dir, "--view side --size 160x120 --antialias 1 --frames " +
                                                             std::to_string(frames)),
                             dir / "log.txt"),
            0);
  const std::vector<TrackRow> truth = ReadTrackCsv(dir / "truth.csv");
  ASSERT_EQ(truth.size(), static_cast<size_t>(frames));

  MocapOptions options;
  options.target_fps = 30;
  const MocapClip clip = LoadBvhClip(bvh_path, options);
  const Bvh bvh = ParseBvh(bvh_path);
  const JointMapping mapping = DetectJointMapping(bvh);
  const int first_bvh_frame = clip.dropped_reference_frame ? 1 : 0;
  BvhPose raw0, raw;
  BvhForwardKinematics(bvh, first_bvh_frame, raw0);
  for (int k = 0; k < frames; ++k) {
    const TrackRow& row = truth[k];
    EXPECT_EQ(row.frame, k);
    EXPECT_NEAR(row.time_s, k / 30.0, 1e-6);
    ASSERT_TRUE(row.pose.has_value());
    const Pose& pose = *row.pose;
    EXPECT_LT(MaxAbsDifference(pose, clip.poses[k]), 1e-3) << "frame " << k;
    BvhForwardKinematics(bvh, first_bvh_frame + k * bvh_frames_per_output, raw);
    // Landmarks as BVH joints; the pelvis is the hip midpoint and the head a head centre.
    auto raw_landmark = [&](const BvhPose& fk, int j) -> Eigen::Vector3d {
      if (mapping.bvh_joint[j] != kHipMidpoint) return fk.position[mapping.bvh_joint[j]];
      return 0.5 * (fk.position[mapping.bvh_joint[J(Joint::LHip)]] + fk.position[mapping.bvh_joint[J(Joint::RHip)]]);
    };
    for (int a = 0; a < kNumJoints; ++a) {
      if (a == J(Joint::Head)) continue;
      for (int b = a + 1; b < kNumJoints; ++b) {
        if (b == J(Joint::Head)) continue;
        const double expected = (raw_landmark(raw, a) - raw_landmark(raw, b)).norm() * mm_per_unit;
        EXPECT_NEAR((pose.col(a) - pose.col(b)).norm(), expected, 0.01) << JointName(a) << "-" << JointName(b);
      }
    }
    const int pelvis = J(Joint::Pelvis);
    const Eigen::Vector3d raw_travel = (raw_landmark(raw, pelvis) - raw_landmark(raw0, pelvis)) * mm_per_unit;
    const Eigen::Vector3d travel = pose.col(J(Joint::Pelvis)) - truth[0].pose->col(J(Joint::Pelvis));
    EXPECT_NEAR(travel.norm(), raw_travel.norm(), 0.01);
    if (raw_travel.norm() > 300) {  // heading kept: BVH (x, z) ground plane -> world (y, x)
      const Eigen::Vector2d raw_ground(raw_travel.z(), raw_travel.x());
      EXPECT_GT(raw_ground.normalized().dot(travel.head<2>().normalized()), std::cos(2.0 * M_PI / 180));
    }
  }
  // Ground: the lowest foot landmark over the clip at z = 0.
  double lowest = 1e9;
  for (const Pose& pose : clip.poses)
    for (int j : {J(Joint::LAnkle), J(Joint::LToe), J(Joint::RAnkle), J(Joint::RToe)}) lowest = std::min(lowest, pose(2, j));
  // (0 at the capture rate; resampling to 30 fps may skip the lowest frame by a few mm)
  EXPECT_GE(lowest, -1e-6);
  EXPECT_LT(lowest, 10);
}

TEST(SynthCommand, TruthIsTheForwardKinematicsOfABandaiNamcoWalk) {
  const std::string rel = "mocap/bandai-namco/dataset-2/dataset-2_walk_normal_001.bvh";
  HDTRACK_REQUIRE_DATA(rel);
  ExpectTruthIsTheForwardKinematics((test::SharedData() / rel).string(), 10.0, 1, 30);  // cm, 30 fps
}

TEST(SynthCommand, TruthIsTheForwardKinematicsOfTheCmuWalk) {
  const std::string rel = "mocap/cmu/07_01.bvh";
  HDTRACK_REQUIRE_DATA(rel);
  ExpectTruthIsTheForwardKinematics((test::SharedData() / rel).string(), 25.4 / 0.45, 4, 30);  // 120 fps -> 30
}

TEST(SynthCommand, TruthOfAGeneratedWalk) {
  test::TempDir dir;
  ExpectTruthIsTheForwardKinematics(WriteWalkingBvh(dir, 40), 10.0, 1, 24);
}

TEST(SynthCommand, StatureScalesTheMotionUniformly) {
  test::TempDir dir;
  const std::string bvh = WriteWalkingBvh(dir, 20);
  ASSERT_EQ(test::RunHdtrack(SynthCommand(bvh, dir, "--size 96x72 --antialias 1 --stature-mm 1600"), dir / "log.txt"), 0);
  const std::vector<TrackRow> truth = ReadTrackCsv(dir / "truth.csv");
  MocapOptions options;
  options.target_fps = 30;
  const MocapClip clip = LoadBvhClip(bvh, options);
  ASSERT_EQ(truth.size(), clip.poses.size());
  for (size_t k = 0; k < truth.size(); ++k)
    EXPECT_LT(MaxAbsDifference(*truth[k].pose, clip.poses[k] * (1600 / clip.stature_mm)), 1e-3);
  EXPECT_NE(test::RunHdtrack(SynthCommand(bvh, dir, "--stature-mm 900"), dir / "bad.txt"), 0);
}

TEST(SynthCommand, SameSeedGivesIdenticalFramesAndAnotherSeedDoesNot) {
  test::TempDir dir;
  const std::string bvh = WriteWalkingBvh(dir, 12);
  const std::string common = "--view oblique:30 --size 128x96 --noise 3 --texture 0.3 --shadow ";
  for (const char* run : {"a", "b", "c"}) {
    const std::string seed = std::string(run) == "c" ? "8" : "7";
    ASSERT_EQ(test::RunHdtrack(SynthCommand(bvh, dir, common + "--seed " + seed + " --png-frames " + (dir / run)),
                               dir / (std::string(run) + ".txt")),
              0);
  }
  for (int k = 0; k < 12; ++k) {
    char name[16];
    std::snprintf(name, sizeof name, "%06d.png", k);
    const cv::Mat a = ReadPng(dir.path() / "a" / name), b = ReadPng(dir.path() / "b" / name),
                  c = ReadPng(dir.path() / "c" / name);
    ASSERT_EQ(a.size(), cv::Size(128, 96));
    EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0) << "frame " << k;
    EXPECT_GT(cv::norm(a, c, cv::NORM_L1), 0) << "frame " << k;
  }
}

TEST(SynthCommand, MasksMatchTheRenderedFigure) {
  test::TempDir dir;
  const std::string bvh = WriteWalkingBvh(dir, 10);
  ASSERT_EQ(test::RunHdtrack(SynthCommand(bvh, dir, "--view side --size 320x240 --background 0,0,0 --texture 0 "
                                                    "--masks " + (dir / "masks") + " --png-frames " + (dir / "frames") +
                                                    " --camera-out " + (dir / "camera.yml") + " --background-out " +
                                                    (dir / "background.png") + " --landmarks2d " + (dir / "lm.csv")),
                             dir / "log.txt"),
            0);
  const Camera camera = LoadCamera(dir / "camera.yml");
  const std::vector<TrackRow> truth = ReadTrackCsv(dir / "truth.csv");
  const std::vector<LandmarkRow> landmarks = ReadLandmarksCsv(dir / "lm.csv");
  ASSERT_EQ(truth.size(), 10u);
  ASSERT_EQ(landmarks.size(), 10u);
  const cv::Mat background = ReadPng(dir.path() / "background.png");
  EXPECT_EQ(cv::countNonZero(background.reshape(1)), 0);  // the black scene
  // The scoring geometry sampled where the 2x2 anti-aliasing samples are, then the
  // same half-coverage rule: it should give the mask.
  render::SilhouetteRenderer silhouettes(camera, render::BodyShape{.stature_mm = [&] {
    MocapOptions o;
    o.target_fps = 30;
    return LoadBvhClip(bvh, o).stature_mm;
  }()}, 640, 480);
  cv::Mat scoring;
  for (int k = 0; k < 10; ++k) {
    char name[16];
    std::snprintf(name, sizeof name, "%06d.png", k);
    const cv::Mat mask = ReadPng(dir.path() / "masks" / name), frame = ReadPng(dir.path() / "frames" / name);
    ASSERT_EQ(mask.type(), CV_8UC1);
    ASSERT_EQ(mask.size(), cv::Size(320, 240));
    // Over black, the figure is every pixel the frame lights up; anti-aliased edge pixels
    // under half covered are lit but not in the mask, so compare inside a 1-pixel band.
    cv::Mat lit;
    cv::cvtColor(frame, lit, cv::COLOR_BGR2GRAY);
    lit = lit > 0;
    cv::Mat eroded, dilated;
    cv::erode(lit, eroded, cv::Mat());
    cv::dilate(lit, dilated, cv::Mat());
    EXPECT_EQ(cv::countNonZero(eroded & ~mask), 0) << "frame " << k;
    EXPECT_EQ(cv::countNonZero(mask & ~dilated), 0) << "frame " << k;
    EXPECT_GT(cv::countNonZero(mask), 1000);
    // And the scoring geometry of the truth pose agrees with it.
    render::DownsampleMask(silhouettes.Render(*truth[k].pose), 320, 240, scoring);
    const double iou = static_cast<double>(cv::countNonZero(scoring & mask)) / cv::countNonZero(scoring | mask);
    EXPECT_GT(iou, 0.99) << "frame " << k;
    // 2D landmarks are the camera's projections of the truth.
    for (int j = 0; j < kNumJoints; ++j)
      EXPECT_LT((landmarks[k].uv.col(j) - camera.Project(truth[k].pose->col(j))).norm(), 2e-3);
  }
  // The video is there and decodes to the same number of frames.
  VideoReader video(dir / "video.mp4");
  cv::Mat frame;
  int count = 0;
  while (video.Read(frame)) ++count;
  EXPECT_EQ(count, 10);
}

TEST(SynthCommand, PlacedViewKeepsTheFigureInFrameAtAboutSixtyPercent) {
  test::TempDir dir;
  const std::string bvh = WriteWalkingBvh(dir, 30);
  for (const char* view : {"side", "front", "oblique:45"}) {
    ASSERT_EQ(test::RunHdtrack(SynthCommand(bvh, dir, std::string("--view ") + view + " --size 160x120 --antialias 1 "
                                                      "--background black --masks " + (dir / view)),
                               dir / "log.txt"),
              0)
        << view;
    int lowest_row = 0, highest_row = 120, middle_height = 0;
    for (int k = 0; k < 30; ++k) {
      char name[16];
      std::snprintf(name, sizeof name, "%06d.png", k);
      const cv::Mat mask = ReadPng(dir.path() / view / name);
      const cv::Rect box = cv::boundingRect(mask);
      ASSERT_GT(box.area(), 0) << view << " frame " << k;
      EXPECT_GT(box.x, 0) << view;
      EXPECT_LT(box.x + box.width, 160) << view;
      lowest_row = std::max(lowest_row, box.y + box.height);
      highest_row = std::min(highest_row, box.y);
      if (k == 15) middle_height = box.height;
    }
    EXPECT_LT(lowest_row, 120) << view;
    EXPECT_GT(highest_row, 0) << view;
    EXPECT_NEAR(middle_height / 120.0, 0.6, 0.08) << view;
  }
}

// The colour of a limb in a rendered frame: the median chromaticity (B, G, R over their sum,
// so Lambert shading cancels) and brightness in a 3x3 patch at the middle of a bone.
struct LimbColour {
  cv::Vec3d chromaticity;
  double brightness = 0;
};

LimbColour ColourAtBoneMiddle(const cv::Mat& frame, const LandmarkRow& lm, Joint from, Joint to) {
  const Eigen::Vector2d middle = 0.5 * (lm.uv.col(J(from)) + lm.uv.col(J(to)));
  const cv::Point centre(static_cast<int>(std::lround(middle.x())), static_cast<int>(std::lround(middle.y())));
  LimbColour colour;
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      const cv::Vec3b bgr = frame.at<cv::Vec3b>(centre + cv::Point(dx, dy));
      const double sum = std::max(1.0, double(bgr[0]) + bgr[1] + bgr[2]);
      for (int c = 0; c < 3; ++c) colour.chromaticity[c] += bgr[c] / sum / 9;
      colour.brightness += sum / 3 / 9;
    }
  return colour;
}

// Renders 4 frames from the front (both legs and arms in view) over black; the colour of
// each limb in frame 2: left thigh, shank, upper arm, then the same on the right.
std::vector<LimbColour> RenderedLimbColours(const std::string& bvh, const test::TempDir& dir, const std::string& run,
                                            const std::string& extra) {
  const std::string frames = dir / ("frames-" + run), lm = dir / ("lm-" + run + ".csv");
  EXPECT_EQ(test::RunHdtrack(SynthCommand(bvh, dir, "--view front --size 320x240 --background 0,0,0 --texture 0 "
                                                    "--frames 4 --png-frames " + frames + " --landmarks2d " + lm + " " +
                                                    extra),
                             dir / ("log-" + run + ".txt")),
            0);
  const cv::Mat frame = ReadPng(fs::path(frames) / "000002.png");
  const LandmarkRow row = ReadLandmarksCsv(lm).at(2);
  return {ColourAtBoneMiddle(frame, row, Joint::LHip, Joint::LKnee),
          ColourAtBoneMiddle(frame, row, Joint::LKnee, Joint::LAnkle),
          ColourAtBoneMiddle(frame, row, Joint::LShoulder, Joint::LElbow),
          ColourAtBoneMiddle(frame, row, Joint::RHip, Joint::RKnee),
          ColourAtBoneMiddle(frame, row, Joint::RKnee, Joint::RAnkle),
          ColourAtBoneMiddle(frame, row, Joint::RShoulder, Joint::RElbow)};
}

double ChromaticityDistance(const LimbColour& a, const LimbColour& b) { return cv::norm(a.chromaticity - b.chromaticity); }

// synth's default clothes are everyday ones: left and right alike, the outfit drawn by the
// seed. Part colours (the diagnostic option) differ left and right by ~0.3 in chromaticity.
TEST(SynthCommand, DefaultClothesAreAlikeLeftAndRightAndTheSeedDrawsTheOutfit) {
  test::TempDir dir;
  const std::string bvh = WriteWalkingBvh(dir, 4);
  const std::vector<LimbColour> seed1 = RenderedLimbColours(bvh, dir, "s1", "--seed 1");
  const std::vector<LimbColour> seed2 = RenderedLimbColours(bvh, dir, "s2", "--seed 2");
  const std::vector<LimbColour> parts = RenderedLimbColours(bvh, dir, "parts", "--seed 1 --clothes parts");
  for (int limb = 0; limb < 3; ++limb) {
    for (const auto* colours : {&seed1, &seed2}) {
      EXPECT_GT((*colours)[limb].brightness, 10) << "limb " << limb << " not drawn at its bone";
      EXPECT_LT(ChromaticityDistance((*colours)[limb], (*colours)[limb + 3]), 0.02) << "limb " << limb;
    }
    EXPECT_GT(ChromaticityDistance(parts[limb], parts[limb + 3]), 0.1) << "limb " << limb;
  }
  // Another seed, another outfit: the trousers (thigh) or the shirt (upper arm) differ.
  EXPECT_GT(std::max(ChromaticityDistance(seed1[0], seed2[0]), ChromaticityDistance(seed1[2], seed2[2])), 0.05);
}

// The varied body changes the surface only: the truth has the same joints, the masks
// differ by more than an outline's pixels, and the log names the build drawn.
TEST(SynthCommand, TheVariedBodyKeepsTheJointsAndChangesTheFigure) {
  test::TempDir dir;
  const std::string bvh = WriteWalkingBvh(dir, 6);
  std::map<std::string, std::string> logs;
  for (const std::string body : {"cones", "varied"}) {
    const std::string run = dir / body;
    fs::create_directories(run);
    ASSERT_EQ(test::RunHdtrack("synth --mocap " + bvh + " --out " + run + "/video.mp4 --truth " + run +
                                   "/truth.csv --view side --size 320x240 --masks " + run + "/masks --body " + body,
                               run + "/log.txt"),
              0);
    std::ifstream log(run + "/log.txt");
    logs[body].assign(std::istreambuf_iterator<char>(log), {});
  }
  const std::vector<TrackRow> cones_truth = ReadTrackCsv(dir / "cones/truth.csv"),
                              varied_truth = ReadTrackCsv(dir / "varied/truth.csv");
  ASSERT_EQ(cones_truth.size(), 6u);
  ASSERT_EQ(varied_truth.size(), 6u);
  for (size_t k = 0; k < cones_truth.size(); ++k)
    EXPECT_EQ(*cones_truth[k].pose, *varied_truth[k].pose) << "frame " << k;
  EXPECT_NE(logs["varied"].find("body: varied (seed 1): girth"), std::string::npos) << logs["varied"];
  EXPECT_EQ(logs["cones"].find("body: varied"), std::string::npos);
  for (const char* name : {"000000.png", "000005.png"}) {
    const cv::Mat cones = ReadPng(dir.path() / "cones/masks" / name), varied = ReadPng(dir.path() / "varied/masks" / name);
    const double iou = static_cast<double>(cv::countNonZero(cones & varied)) / cv::countNonZero(cones | varied);
    EXPECT_GT(iou, 0.5) << name;
    EXPECT_LT(iou, 0.85) << name;
  }
}

// Everyday clothes on the varied body: still left and right alike, for builds with
// trousers and with a skirt.
TEST(SynthCommand, EverydayClothesOnTheVariedBodyAreAlikeLeftAndRight) {
  test::TempDir dir;
  const std::string bvh = WriteWalkingBvh(dir, 4);
  std::set<bool> skirts_tried;
  for (unsigned seed = 1; seed <= 8 && skirts_tried.size() < 2; ++seed) {
    if (!skirts_tried.insert(render::DrawPersonBuild(seed).legwear == render::LegWear::Skirt).second) continue;
    const std::vector<LimbColour> colours =
        RenderedLimbColours(bvh, dir, "v" + std::to_string(seed), "--body varied --seed " + std::to_string(seed));
    for (int limb = 0; limb < 3; ++limb) {
      EXPECT_GT(colours[limb].brightness, 10) << "seed " << seed << " limb " << limb << " not drawn at its bone";
      EXPECT_LT(ChromaticityDistance(colours[limb], colours[limb + 3]), 0.02) << "seed " << seed << " limb " << limb;
    }
  }
  EXPECT_EQ(skirts_tried.size(), 2u) << "the first 8 seeds' builds are all skirts or none";
}

TEST(SynthCommand, BadArgumentsAreErrors) {
  test::TempDir dir;
  const std::string bvh = WriteWalkingBvh(dir, 5);
  EXPECT_NE(test::RunHdtrack(SynthCommand(bvh, dir, "--view diagonal"), dir / "a.txt"), 0);
  EXPECT_NE(test::RunHdtrack(SynthCommand(bvh, dir, "--size 640by480"), dir / "b.txt"), 0);
  EXPECT_NE(test::RunHdtrack(SynthCommand(bvh, dir, "--background not-a-colour"), dir / "c.txt"), 0);
  EXPECT_NE(test::RunHdtrack(SynthCommand(bvh, dir, "--clothes pyjamas"), dir / "e.txt"), 0);
  EXPECT_NE(test::RunHdtrack(SynthCommand(bvh, dir, "--body blob"), dir / "f.txt"), 0);
  std::ofstream(dir / "broken.bvh") << "HIERARCHY\nROOT Hips\n{\n";
  EXPECT_NE(test::RunHdtrack(SynthCommand(dir / "broken.bvh", dir, ""), dir / "d.txt"), 0);
  std::ifstream log(dir / "c.txt");
  std::stringstream text;
  text << log.rdbuf();
  EXPECT_NE(text.str().find("not-a-colour"), std::string::npos) << text.str();
}

// A camera straight above the board: each square's centre has the square's colour, and the
// squares alternate.
TEST(BoardImages, SquaresAlternateWhereTheCameraProjectsThem) {
  const render::BoardPattern board{9, 6, 25};
  const Eigen::Vector3d centre(100, 62.5, 600);
  Eigen::Matrix3d r;  // looking straight down (-z), image x along world x, image y along -y
  r << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  const Camera camera = Camera::Pinhole(640, 480, 600, 600, 319.5, 239.5, r, -r * centre);
  const cv::Mat image = render::RenderBoardImage(camera, board);
  ASSERT_EQ(image.type(), CV_8U);
  for (int j = -1; j < board.rows; ++j)
    for (int i = -1; i < board.columns; ++i) {
      const Eigen::Vector2d p = camera.Project({(i + 0.5) * 25, (j + 0.5) * 25, 0});
      const int grey = image.at<unsigned char>(static_cast<int>(std::lround(p.y())), static_cast<int>(std::lround(p.x())));
      const bool black = ((i + 2) + (j + 2)) % 2 == 0;  // square (floor a) + (floor b) even is black
      EXPECT_EQ(grey, black ? 25 : 230) << "square " << i << "," << j;
    }
  // The white margin, then the table.
  const Eigen::Vector2d margin = camera.Project({-1.5 * 25, 2 * 25, 0}), table = camera.Project({-3 * 25, 2 * 25, 0});
  EXPECT_EQ(image.at<unsigned char>(std::lround(margin.y()), std::lround(margin.x())), 230);
  EXPECT_EQ(image.at<unsigned char>(std::lround(table.y()), std::lround(table.x())), 110);
}

// synth --board, then calibrate on its images: the camera comes back.
TEST(SynthCommand, BoardImagesCalibrateBackToTheirCamera) {
  test::TempDir dir;
  ASSERT_EQ(test::RunHdtrack("synth --board 9x6 --square 25 --images 10 --noise 2 --seed 3 --out " + (dir / "boards") +
                                 " --camera-out " + (dir / "truth.yml"),
                             dir / "synth.txt"),
            0);
  int images = 0;
  for (const auto& entry : fs::directory_iterator(dir / "boards")) images += entry.path().extension() == ".png";
  EXPECT_EQ(images, 10);
  const Camera truth = LoadCamera(dir / "truth.yml");
  for (const std::string method : {"zhang", "tsai"}) {
    const std::string out = dir / (method + ".yml");
    ASSERT_EQ(test::RunHdtrack("calibrate --images " + (dir / "boards") + " --board 9x6 --square 25 --method " + method +
                                   " --out " + out,
                               dir / (method + ".txt")),
              0)
        << method;
    const Camera estimate = LoadCamera(out);
    // Corner detection to about 0.1 px over 10 views: the focal length within 1 %, the centre
    // within 4 px, the first view's distance to the board within 1 %.
    EXPECT_NEAR(estimate.fx, truth.fx, 0.01 * truth.fx) << method;
    EXPECT_NEAR(estimate.fy, truth.fy, 0.01 * truth.fy) << method;
    EXPECT_NEAR(estimate.cx, truth.cx, 4) << method;
    EXPECT_NEAR(estimate.cy, truth.cy, 4) << method;
    EXPECT_NEAR(estimate.ToCamera(Eigen::Vector3d::Zero()).norm(), truth.ToCamera(Eigen::Vector3d::Zero()).norm(),
                0.01 * truth.ToCamera(Eigen::Vector3d::Zero()).norm())
        << method;
    EXPECT_LT(estimate.reprojection_rms_px, 0.3) << method;
    // The lens: where the truth's barrel distortion moves a point near the corner by about 6 px, the estimate
    // moves it within 1 px of that.
    const Eigen::Vector2d corner(0.45, 0.33);
    EXPECT_NEAR((estimate.Distort(corner) - truth.Distort(corner)).norm(), 0, 1.0) << method;
  }
  EXPECT_NE(test::RunHdtrack("synth --board 9by6 --out " + (dir / "bad"), dir / "bad.txt"), 0);
  EXPECT_NE(test::RunHdtrack("synth --out " + (dir / "none.mp4"), dir / "none.txt"), 0);
}

}  // namespace
}  // namespace hdtrack
