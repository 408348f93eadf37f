// hdtrack train and hdtrack model-eval, end to end on real walks.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "hdtrack/core/model/hierarchical_model.h"
#include "test_support.h"

namespace hdtrack {
namespace {

const char* kWalks = "mocap/bandai-namco/dataset-2";

std::string Walk(const std::string& name) { return (test::SharedData() / kWalks / name).string(); }

// Three walks, small mixtures: quick, yet every stage of training runs.
std::string ThreeWalks() {
  return Walk("dataset-2_walk_normal_001.bvh") + " " + Walk("dataset-2_walk_active_002.bvh") + " " +
         Walk("dataset-2_walk_feminine_003.bvh");
}

TEST(TrainCommand, WritesAModelThatLoads) {
  HDTRACK_REQUIRE_DATA(kWalks);
  test::TempDir dir;
  const std::string model_path = dir / "walks.hdm";
  const std::string log = dir / "train.log";
  ASSERT_EQ(test::RunHdtrack("train --mocap " + ThreeWalks() + " --clusters 12 --em-iters 40 --hmm-iters 8 --seed 3 "
                             "--out " + model_path, log), 0)
      << test::ReadFile(log);
  const std::string text = test::ReadFile(log);
  for (const char* node : {"root", "left_leg", "right_leg", "left_arm", "right_arm", "torso_head"})
    EXPECT_NE(text.find(std::string("\n") + node + " "), std::string::npos) << node << "\n" << text;
  EXPECT_NE(text.find("Baum-Welch log-likelihood per iteration"), std::string::npos) << text;
  EXPECT_NE(text.find("(uniform A)"), std::string::npos) << text;
  EXPECT_NE(text.find("model written to " + model_path), std::string::npos) << text;

  const HierarchicalModel model = LoadModel(model_path);
  EXPECT_EQ(model.View(), ModelView::ThreeD);
  EXPECT_EQ(model.Provenance().sources.size(), 3u);
  EXPECT_EQ(model.Provenance().options.clusters, 12);
  EXPECT_EQ(model.Provenance().options.seed, 3u);
  EXPECT_EQ(model.Provenance().import_settings.at("fps"), "30");
  EXPECT_LE(model.Root().Mixture().Components(), 12);
  EXPECT_GE(model.Root().Space().EnergyKept(), 0.90);
  EXPECT_GE(model.Node(Part::LeftLeg).Space().EnergyKept(), 0.95);
  // Real walks: the body stands about a metre above and below the pelvis.
  const Pose mean = model.MeanPose();
  EXPECT_LT(mean(2, J(Joint::LAnkle)), -700);
  EXPECT_GT(mean(2, J(Joint::Head)), 400);
  EXPECT_GT(mean(1, J(Joint::LShoulder)), 0);  // left is +y in the normalised pose

  // model-eval on a held-out walk: the part eigenspaces reconstruct it better than the root.
  const std::string eval_log = dir / "eval.json";
  ASSERT_EQ(test::RunHdtrack("model-eval --json --model " + model_path + " --mocap " +
                             Walk("dataset-2_walk_masculine_004.bvh"), eval_log), 0)
      << test::ReadFile(eval_log);
  const nlohmann::json eval = nlohmann::json::parse(test::ReadFile(eval_log));
  EXPECT_GT(eval["frames"].get<int>(), 100);
  const double root_only = eval["mean_joint_error_mm"]["root_only"].get<double>();
  const double hierarchy = eval["mean_joint_error_mm"]["hierarchy"].get<double>();
  EXPECT_LT(hierarchy, root_only);
  EXPECT_GT(root_only, 5.0);
  EXPECT_LT(root_only, 200.0);
}

TEST(TrainCommand, MirroredAndVariedCopiesAreTrainedOnAndRecorded) {
  HDTRACK_REQUIRE_DATA(kWalks);
  test::TempDir dir;
  const std::string model_path = dir / "augmented.hdm";
  const std::string log = dir / "train.log";
  ASSERT_EQ(test::RunHdtrack("train --mocap " + Walk("dataset-2_walk_normal_001.bvh") +
                                 " --mirror --augment 2 --clusters 8 --em-iters 20 --hmm-iters 4 --out " + model_path,
                             log),
            0)
      << test::ReadFile(log);
  // The HMM learns from the walk and its mirror image; the part nodes from all six.
  EXPECT_NE(test::ReadFile(log).find("root HMM: 8 states, 2 sequences"), std::string::npos) << test::ReadFile(log);
  const HierarchicalModel model = LoadModel(model_path);
  std::vector<std::string> sources;
  for (const auto& source : model.Provenance().sources) sources.push_back(source.file);
  ASSERT_EQ(sources.size(), 6u);
  EXPECT_TRUE(sources[1].ends_with("(mirrored)")) << sources[1];
  EXPECT_TRUE(sources[5].ends_with("(mirrored) (varied 2)")) << sources[5];
  EXPECT_EQ(model.Provenance().import_settings.at("augment"), "mirrored, 2 varied copies per clip (part nodes only)");
  // Mirrored walks make the mean pose symmetric.
  const Pose mean = model.MeanPose();
  EXPECT_NEAR(mean(1, J(Joint::LShoulder)), -mean(1, J(Joint::RShoulder)), 1e-6);
  EXPECT_NEAR(mean(0, J(Joint::LWrist)), mean(0, J(Joint::RWrist)), 1e-6);

  EXPECT_NE(test::RunHdtrack("train --mocap " + Walk("dataset-2_walk_normal_001.bvh") + " --augment -1 --out " +
                             (dir / "bad.hdm"), log), 0);
}

TEST(TrainCommand, TrainsATwoDimensionalFrontViewModel) {
  HDTRACK_REQUIRE_DATA(kWalks);
  test::TempDir dir;
  const std::string log = dir / "train.log";
  ASSERT_EQ(test::RunHdtrack("train --mocap " + Walk("dataset-2_walk_normal_001.bvh") + " " +
                             Walk("dataset-2_walk_normal_002.bvh") +
                             " --dims 2 --view front --clusters 8 --em-iters 30 --hmm-iters 5 --out " + (dir / "f.hdm"),
                             log), 0)
      << test::ReadFile(log);
  const HierarchicalModel model = LoadModel(dir / "f.hdm");
  EXPECT_EQ(model.View(), ModelView::Front);
  EXPECT_EQ(model.Root().VectorSize(), 36);
  EXPECT_TRUE(model.MeanPose().row(2).isZero());
}

TEST(TrainCommand, MissingOrMalformedInputIsAnErrorNamingTheFile) {
  test::TempDir dir;
  const std::string missing = dir / "no-such-walk.bvh";
  const std::string log = dir / "missing.log";
  EXPECT_NE(test::RunHdtrack("train --mocap " + missing + " --out " + (dir / "m.hdm"), log), 0);
  EXPECT_NE(test::ReadFile(log).find(missing), std::string::npos) << test::ReadFile(log);
  EXPECT_FALSE(std::filesystem::exists(dir / "m.hdm"));

  const std::string bad = dir / "broken.bvh";
  std::ofstream(bad) << "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 zero\n";
  EXPECT_NE(test::RunHdtrack("train --mocap " + bad + " --out " + (dir / "m.hdm"), log), 0);
  EXPECT_NE(test::ReadFile(log).find(bad), std::string::npos) << test::ReadFile(log);
  EXPECT_FALSE(std::filesystem::exists(dir / "m.hdm"));

  EXPECT_NE(test::RunHdtrack("model-eval --model " + (dir / "absent.hdm") + " --mocap " + bad, log), 0);
  EXPECT_NE(test::ReadFile(log).find("absent.hdm: no such model file"), std::string::npos) << test::ReadFile(log);
}

}  // namespace
}  // namespace hdtrack
