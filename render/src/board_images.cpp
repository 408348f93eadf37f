#include "hdtrack/render/board_images.h"

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <random>

#include "hdtrack/core/util/error.h"

namespace hdtrack::render {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kBlack = 25, kWhite = 230, kTable = 110;

// Grey level of the world point (x, y) on the plane z = 0.
double BoardGrey(const BoardPattern& board, double x, double y) {
  const double a = x / board.square_mm, b = y / board.square_mm;  // in squares, inner corners at integers
  if (a < -2 || a > board.columns + 1 || b < -2 || b > board.rows + 1) return kTable;
  if (a < -1 || a > board.columns || b < -1 || b > board.rows) return kWhite;  // the margin
  const long square = static_cast<long>(std::floor(a)) + static_cast<long>(std::floor(b));
  return square % 2 == 0 ? kBlack : kWhite;
}

bool SeesEveryCorner(const Camera& camera, const BoardPattern& board) {
  const double mx = 0.05 * camera.width, my = 0.05 * camera.height;
  for (int j = -1; j <= board.rows; ++j)
    for (int i = -1; i <= board.columns; ++i) {
      const Eigen::Vector2d p = camera.Project({i * board.square_mm, j * board.square_mm, 0});
      if (!(p.x() >= mx && p.x() <= camera.width - mx && p.y() >= my && p.y() <= camera.height - my)) return false;
    }
  return true;
}

}  // namespace

cv::Mat RenderBoardImage(const Camera& camera, const BoardPattern& board, int supersample) {
  if (camera.width <= 0 || camera.height <= 0) throw Error("RenderBoardImage: the camera has no image size");
  if (board.columns < 2 || board.rows < 2 || !(board.square_mm > 0))
    throw Error("RenderBoardImage: BoardPattern needs at least 2 x 2 inner corners and a square > 0 mm");
  const int n = std::max(1, supersample);
  const Eigen::Vector3d centre = camera.Centre();
  const Eigen::Matrix3d to_world = camera.rotation.transpose();
  cv::Mat image(camera.height, camera.width, CV_8U);
  for (int v = 0; v < camera.height; ++v) {
    auto* row = image.ptr<unsigned char>(v);
    for (int u = 0; u < camera.width; ++u) {
      double sum = 0;
      for (int sy = 0; sy < n; ++sy)
        for (int sx = 0; sx < n; ++sx) {
          // Pixel (u, v) covers [u - 0.5, u + 0.5] x [v - 0.5, v + 0.5] (OpenCV's convention).
          const Eigen::Vector2d pixel(u - 0.5 + (sx + 0.5) / n, v - 0.5 + (sy + 0.5) / n);
          const Eigen::Vector2d normalised = camera.Undistort(pixel);
          const Eigen::Vector3d ray = to_world * Eigen::Vector3d(normalised.x(), normalised.y(), 1);
          const double t = -centre.z() / ray.z();
          if (!(t > 0)) {
            sum += kTable;
            continue;
          }
          const Eigen::Vector3d hit = centre + t * ray;
          sum += BoardGrey(board, hit.x(), hit.y());
        }
      row[u] = cv::saturate_cast<unsigned char>(sum / (n * n));
    }
  }
  return image;
}

std::vector<Camera> BoardViews(const Camera& intrinsics, const BoardPattern& board, int count, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uniform(0, 1);
  const Eigen::Vector3d board_centre(0.5 * (board.columns - 1) * board.square_mm,
                                     0.5 * (board.rows - 1) * board.square_mm, 0);
  // The board's width with its margin, seen across half the image.
  const double board_width = (board.columns + 3) * board.square_mm;
  const double base_distance = intrinsics.fx * board_width / (0.55 * intrinsics.width);
  std::vector<Camera> views;
  for (int attempt = 0; static_cast<int>(views.size()) < count; ++attempt) {
    if (attempt > 1000 * count) throw Error("BoardViews: no placement sees the whole board (the camera's field of view is too narrow)");
    const double tilt = (10 + 35 * uniform(rng)) * kPi / 180;
    const double azimuth = 2 * kPi * uniform(rng);
    const double distance = base_distance * (0.85 + 0.35 * uniform(rng));
    const double roll = (uniform(rng) - 0.5) * 0.6;
    // Above the board (z > 0): the board's z axis points towards the camera, as calibrate's frame does.
    const Eigen::Vector3d centre =
        board_centre + distance * Eigen::Vector3d(std::sin(tilt) * std::cos(azimuth), std::sin(tilt) * std::sin(azimuth),
                                                  std::cos(tilt));
    // Looking past the board's centre by up to a third of its size, so that over the views
    // the board covers the image out to its corners (where the lens bends most).
    const Eigen::Vector3d target =
        board_centre + Eigen::Vector3d((uniform(rng) - 0.5) * 0.7 * board_width,
                                       (uniform(rng) - 0.5) * 0.7 * (board.rows + 3) * board.square_mm, 0);
    Camera camera = intrinsics;
    camera.rotation = LookAtRotation(centre, target, Eigen::Vector3d::UnitY(), roll);  // the board's y up the image
    camera.translation = -camera.rotation * centre;
    if (SeesEveryCorner(camera, board)) views.push_back(camera);
  }
  return views;
}

}  // namespace hdtrack::render
