#pragma once
// The person's shape written with the track and read back (`track --shape FILE`): a small
// JSON (core/body/person_shape.h), written atomically:
//   {"format": "hdtrack-shape", "version": 1, "source": "estimated" | "given" | "model",
//    "stature_mm": 1712, "windows": 2, "frames_used": 96,
//    "factors": {"thigh": 1.03, ..., "torso_width": 0.95},   (person_shape.h, in its order)
//    "lengths_mm": {"thigh": 421, "shank": 404, "leg": 825, "torso": 520, "upper_arm": 290,
//                   "forearm": 248, "shoulder_width": 352, "hip_width": 181},
//    "bones_mm": {"l_hip": 90.5, ...}}                        (each bone by its child joint)
// Reading takes the factors (relative to the tracking model's build at the person's
// stature) and checks each is in its plausible range.
#include <string>

#include "hdtrack/core/body/person_shape.h"

namespace hdtrack::pipeline {

enum class ShapeSource { Model, Estimated, Given };

struct ShapeRecord {
  PersonShape shape;
  ShapeSource source = ShapeSource::Model;
  double stature_mm = 0;
  int windows = 0;
  long frames_used = 0;
  BoneLengths bones_mm{};  // the person's, at stature_mm
};

// One line for logs: the factors and the main lengths in mm.
std::string DescribeShape(const ShapeRecord& record);
void WriteShapeJson(const std::string& path, const ShapeRecord& record);
// Error naming the file and the field when it is not a shape file or a factor is implausible.
PersonShape ReadShapeJson(const std::string& path);
// Where the shape goes beside track.csv: `track.shape.json`.
std::string ShapePathBeside(const std::string& csv_path);

}  // namespace hdtrack::pipeline
