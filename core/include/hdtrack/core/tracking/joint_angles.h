#pragma once
// Sagittal joint angles of each frame, the figures gait labs look at first
// (`hdtrack track --angles angles.csv --angles-plot angles.png`, `hdtrack eval`).
//
// All angles are in degrees, in the body's sagittal plane: its axes are up = world
// +z and forward = the horizontal direction perpendicular to the hip line
// (left hip - right hip), pointing the way the person faces (left x up). Every
// segment is projected on that plane (its sideways component is dropped):
//   segment angle   thigh (hip->knee), shank (knee->ankle): angle from straight
//                   down, positive when the distal end is forward;
//   trunk lean      pelvis (hip midpoint) -> neck from straight up, positive leaning forward;
//   foot elevation  ankle -> toe above the horizontal, positive toe up.
// Then, per side:
//   hip flexion     = thigh angle + trunk lean (the thigh against the trunk's line
//                     continued downwards); positive flexion, negative extension;
//   knee flexion    = thigh angle - shank angle; 0 straight, positive flexed;
//   ankle dorsiflexion = foot elevation - shank angle; 0 when the ankle->toe line
//                     is perpendicular to the shank, positive dorsiflexion (toes
//                     towards the shin), negative plantarflexion. The toe landmark
//                     lies below the ankle, so a person standing upright reads about
//                     -15 to -20 degrees; subtract a standing frame's value for a
//                     clinical neutral.
// NaN where the pose is missing or degenerate (hips on top of each other).
#include <array>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "hdtrack/core/body/skeleton.h"
#include "hdtrack/core/io/track_csv.h"

namespace hdtrack {

enum class GaitAngle : int {
  LHipFlexion, LKneeFlexion, LAnkleDorsiflexion, RHipFlexion, RKneeFlexion, RAnkleDorsiflexion, TrunkLean,
};
inline constexpr int kNumGaitAngles = 7;
using GaitAngles = std::array<double, kNumGaitAngles>;  // degrees, GaitAngle order

// Column names: l_hip_flexion, ..., trunk_lean.
std::string_view GaitAngleName(int angle);
GaitAngles ComputeGaitAngles(const Pose& world_mm);
// NaN everywhere when the row has no pose.
GaitAngles ComputeGaitAngles(const TrackRow& row);

// Mean absolute angle difference (degrees) per angle over the frames where both the
// truth and the estimate have a pose (matched by frame index; `hdtrack eval`).
struct GaitAngleErrors {
  GaitAngles mean_abs_deg{};  // NaN when no frame is shared
  long frames = 0;
};
GaitAngleErrors CompareGaitAngles(const std::vector<TrackRow>& truth, const std::vector<TrackRow>& estimate);

// The angles CSV: '#' lines defining every angle and its sign, then
// "frame,time_s,status,l_hip_flexion,...,trunk_lean", one row per frame, angle cells
// empty where there is no estimate. Flushed row by row like the track CSV.
class GaitAnglesCsvWriter {
 public:
  explicit GaitAnglesCsvWriter(const std::string& path);
  void Write(const TrackRow& row, const GaitAngles& angles);
  void Close() { file_.Close(); }
  const std::string& Path() const { return file_.Path(); }

 private:
  FlushedCsvFile file_;
  std::string line_;
};

struct GaitAnglesRow {
  long frame = 0;
  double time_s = 0;
  GaitAngles angles{};  // NaN where empty
};
// Reads an angles CSV (skipping '#' lines). Errors name the file and line.
std::vector<GaitAnglesRow> ReadGaitAnglesCsv(const std::string& path);

// A PNG of the angles over time: hip, knee, ankle (left and right) and trunk lean
// panels. Written through a temporary file; Error naming the file on failure.
void WriteGaitAnglesPlot(const std::string& path, const std::vector<GaitAnglesRow>& rows);

}  // namespace hdtrack
