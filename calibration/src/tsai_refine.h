#pragma once
// Tsai's non-linear stages (internal): one least-squares problem over shared
// intrinsics and per-view poses, any subset of whose parameters can be held fixed.
// Packed parameters: f, kappa1, Cx, Cy, sx, then per view a rotation vector and T.
#include <Eigen/Core>
#include <vector>

#include "hdtrack/calibration/point_pairs.h"
#include "hdtrack/calibration/tsai.h"

namespace hdtrack::calib::detail {

enum TsaiParameter { kF = 0, kKappa1, kCx, kCy, kSx, kNumIntrinsics };
constexpr int kPoseParameters = 6;  // rotation vector (3), translation (3)

class TsaiProblem {
 public:
  TsaiProblem(const std::vector<View>& views, double dpx, double dpy, TsaiObjective objective);

  static int PoseIndex(int view, int k) { return kNumIntrinsics + kPoseParameters * view + k; }
  int NumViews() const { return num_views_; }
  int NumResiduals() const { return 2 * static_cast<int>(observations_.size()); }

  Eigen::VectorXd Pack(const TsaiIntrinsics& intrinsics, const std::vector<Pose>& poses) const;
  // Writes f, kappa1, Cx, Cy, sx into `intrinsics` (its sensor values are kept) and the poses.
  void Unpack(const Eigen::VectorXd& params, TsaiIntrinsics* intrinsics, std::vector<Pose>* poses) const;

  // Levenberg-Marquardt over the packed indices in `free`; the others stay as they are.
  // Returns the number of iterations.
  int Minimise(const std::vector<int>& free, Eigen::VectorXd* params) const;

  void Residuals(const Eigen::VectorXd& params, Eigen::VectorXd* residuals) const;
  // Jacobian columns for the packed indices in `free` (column j <-> free[j]).
  void Jacobian(const Eigen::VectorXd& params, const std::vector<int>& free, Eigen::MatrixXd* jacobian) const;

 private:
  struct Observation {
    int view;
    Eigen::Vector3d world;
    Eigen::Vector2d image;
  };
  std::vector<Observation> observations_;
  int num_views_;
  double dpx_, dpy_;
  TsaiObjective objective_;
};

}  // namespace hdtrack::calib::detail
