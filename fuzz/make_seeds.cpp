// Writes the fuzz targets' seed corpora with the project's own writers, so the
// seeds follow the current formats: make_seeds <folder> makes <folder>/<target>/.
#include <filesystem>
#include <fstream>
#include <iostream>

#include "hdtrack/core/io/bvh_export.h"
#include "hdtrack/core/body/camera.h"
#include "hdtrack/core/util/error.h"
#include "hdtrack/core/model/gait.h"
#include "hdtrack/core/model/hierarchical_model.h"
#include "hdtrack/core/io/mocap.h"
#include "hdtrack/core/io/track_csv.h"

namespace fs = std::filesystem;
using namespace hdtrack;

namespace {

void WriteFile(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out << bytes;
  if (!out) throw Error(path.string() + ": cannot write seed");
}

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

PoseSequence Walk(int frames, std::uint64_t seed) { return SynthesizeWalk(RandomGait(seed), frames, 30.0); }

void BvhSeeds(const fs::path& dir) {
  WriteBvh((dir / "walk.bvh").string(), Walk(6, 1), 30.0);
  WriteFile(dir / "tiny.bvh",
            "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation "
            "Yrotation\n  JOINT LeftUpLeg\n  {\n    OFFSET 10 -5 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n"
            "    End Site\n    {\n      OFFSET 0 -40 0\n    }\n  }\n}\nMOTION\nFrames: 2\nFrame Time: 0.0333333\n"
            "0 90 0 0 0 0 0 0 0\n1 90 0 5 -3 2 10 0 0\n");
}

void CameraSeeds(const fs::path& dir) {
  const Eigen::Matrix3d rotation = (Eigen::Matrix3d() << 1, 0, 0, 0, 0, -1, 0, 1, 0).finished();
  Camera pinhole = Camera::Pinhole(640, 480, 600, 600, 320, 240, rotation, Eigen::Vector3d(0, 1000, 4000));
  pinhole.distortion << -0.1, 0.01, 0.001, -0.001, 0;
  SaveCamera(pinhole, (dir / "pinhole.yml").string());
  TsaiIntrinsics tsai;
  tsai.f_mm = 8;
  tsai.kappa1 = 1e-3;
  tsai.cx = 320;
  tsai.cy = 240;
  tsai.ncx = tsai.nfx = 640;
  tsai.dx = tsai.dy = tsai.dpx = tsai.dpy = 0.01;
  Camera with_tsai = Camera::FromTsai(640, 480, tsai, rotation, Eigen::Vector3d(0, 1000, 4000));
  with_tsai.reprojection_rms_px = 0.4;
  SaveCamera(with_tsai, (dir / "tsai.yml").string());
}

// Each model twice: first byte 0 (as is) and 1 (checksum recomputed by the target).
void ModelSeeds(const fs::path& dir) {
  std::vector<TrainingClip> clips;
  for (int c = 0; c < 3; ++c) {
    TrainingClip clip;
    clip.source = "walk-" + std::to_string(c);
    clip.poses = NormalisePoses(Walk(40, 10 + c));
    clips.push_back(std::move(clip));
  }
  ModelOptions options;
  options.clusters = 3;
  options.em_iterations = 20;
  options.hmm_iterations = 5;
  options.root_energy = options.part_energy = 0.9;
  for (int dims : {3, 2}) {
    options.dims = dims;
    options.view = dims == 3 ? ModelView::ThreeD : ModelView::Side;
    const fs::path model = dir / ("model" + std::to_string(dims) + "d.tmp");
    SaveModel(HierarchicalModel::Train(clips, options), model.string());
    const std::string bytes = ReadFile(model);
    fs::remove(model);
    WriteFile(dir / ("model" + std::to_string(dims) + "d_raw"), std::string(1, '\0') + bytes);
    WriteFile(dir / ("model" + std::to_string(dims) + "d_fixed"), std::string(1, '\1') + bytes);
  }
}

void CsvSeeds(const fs::path& track_dir, const fs::path& landmarks_dir) {
  const PoseSequence poses = Walk(3, 2);
  {
    TrackCsvWriter writer((track_dir / "track.csv").string());
    writer.Write({0, 0.0, TrackStatus::Ok, 0.8, poses[0]});
    writer.Write({1, 1 / 30.0, TrackStatus::Lost, std::nullopt, poses[1]});
    writer.Write({3, 3 / 30.0, TrackStatus::NoPerson, std::nullopt, std::nullopt});
    writer.Close();
  }
  {
    LandmarksCsvWriter writer((landmarks_dir / "landmarks.csv").string());
    LandmarkRow row;
    for (int j = 0; j < kNumJoints; ++j) row.uv.col(j) = Eigen::Vector2d(300 + 3 * j, 100 + 10 * j);
    writer.Write(row);
    row.frame = 2;
    row.uv.col(5).setConstant(std::numeric_limits<double>::quiet_NaN());
    writer.Write(row);
    writer.Close();
  }
  WriteFile(landmarks_dir / "subset.csv", "frame,r_knee_u,r_knee_v,head_u,head_v\n0,10,20,30,40\n1,11.5,21,,\n");
}

void PointSeeds(const fs::path& dir) {
  WriteFile(dir / "coplanar_cd.dat",
            "# x y z Xf Yf\n0 0 0 100.5 200.25\n50 0 0 150 201\n0 50 0 99 250\n50 50 0 149.5 251\n\n25 25 0 125 225\n");
  WriteFile(dir / "cube_cd.dat", "0 0 0 10 20\n100 0 50 110 -20\n0 100 100 5e1 2.5e2\n-10 -20 30 -1 -2\n");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: make_seeds <folder>\n";
    return 2;
  }
  const fs::path root = argv[1];
  try {
    for (const char* target : {"bvh", "camera", "model", "track_csv", "landmarks_csv", "points"}) {
      fs::remove_all(root / target);
      fs::create_directories(root / target);
    }
    BvhSeeds(root / "bvh");
    CameraSeeds(root / "camera");
    ModelSeeds(root / "model");
    CsvSeeds(root / "track_csv", root / "landmarks_csv");
    PointSeeds(root / "points");
  } catch (const std::exception& e) {
    std::cerr << "make_seeds: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
