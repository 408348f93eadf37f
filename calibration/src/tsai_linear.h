#pragma once
// Tsai's linear stages (internal): the radial alignment constraint and the
// approximate f, Tz with kappa1 = 0.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "hdtrack/calibration/point_pairs.h"
#include "hdtrack/calibration/tsai.h"

namespace hdtrack::calib::detail {

struct LinearEstimate {
  Pose pose;            // orthonormal rotation; Tz from the approximate stage
  double f = 0;         // approximate focal length, same units as the sensor coordinates
  double sx_scale = 1;  // 3D targets: sx relative to the sx the sensor coordinates used
};

// `sensor[i]` are point i's sensor-plane coordinates (mm): distorted (Xd, Yd) for a
// calibration, or already undistorted when the lens is known. Throws hdtrack::Error
// naming `view_name` when the points cannot determine the pose.
LinearEstimate RadialAlignmentStage(const std::vector<PointPair>& points,
                                    const std::vector<Eigen::Vector2d>& sensor, bool coplanar,
                                    const std::string& view_name);

// The radial alignment constraint Xd / Yd = xc / yc, linear in
//   coplanar: U = (r1, r2, Tx, r4, r5) / Ty,   3D: U = (sx r1, sx r2, sx r3, sx Tx, r4, r5, r6) / Ty,
// solved by least squares; throws hdtrack::Error naming `view` when rank-deficient.
Eigen::VectorXd RadialAlignmentUnknowns(const std::vector<Eigen::Vector3d>& world,
                                        const std::vector<Eigen::Vector2d>& sensor, bool coplanar,
                                        const std::string& view);
// Ty from U; its sign makes the camera x, y of the point imaged farthest from the centre
// agree in sign with its Xd, Yd.
double TyFromUnknowns(const Eigen::VectorXd& u, const std::vector<Eigen::Vector3d>& world,
                      const std::vector<Eigen::Vector2d>& sensor, bool coplanar);
// Linear f and Tz with kappa1 = 0 (least squares over  f yc' - Tz Yd = zc' Yd,
// yc' = r4 x + r5 y + r6 z + Ty, zc' = r7 x + r8 y + r9 z).
Eigen::Vector2d ApproximateFocalAndTz(const std::vector<Eigen::Vector3d>& world,
                                      const std::vector<Eigen::Vector2d>& sensor, const Eigen::Matrix3d& r, double ty,
                                      const std::string& view);

// Nearest rotation matrix (SVD), determinant +1.
Eigen::Matrix3d NearestRotation(const Eigen::Matrix3d& m);

}  // namespace hdtrack::calib::detail
