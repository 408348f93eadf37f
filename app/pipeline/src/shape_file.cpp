#include "hdtrack/pipeline/shape_file.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "hdtrack/core/util/atomic_file.h"
#include "hdtrack/core/util/error.h"

namespace hdtrack::pipeline {
namespace {

constexpr int kShapeFileVersion = 1;

std::string_view SourceName(ShapeSource source) {
  switch (source) {
    case ShapeSource::Estimated: return "estimated";
    case ShapeSource::Given: return "given";
    default: return "model";
  }
}

double Bone(const BoneLengths& bones, Joint child) { return bones[J(child) - 1]; }

struct MainLengths {
  double thigh, shank, leg, torso, upper_arm, forearm, shoulder_width, hip_width;
};

// Left and right averaged; widths are the two sides' bones from the neck or the pelvis.
MainLengths Lengths(const BoneLengths& b) {
  MainLengths m{};
  m.thigh = 0.5 * (Bone(b, Joint::LKnee) + Bone(b, Joint::RKnee));
  m.shank = 0.5 * (Bone(b, Joint::LAnkle) + Bone(b, Joint::RAnkle));
  m.leg = m.thigh + m.shank;
  m.torso = Bone(b, Joint::Thorax) + Bone(b, Joint::Neck) + Bone(b, Joint::Head);
  m.upper_arm = 0.5 * (Bone(b, Joint::LElbow) + Bone(b, Joint::RElbow));
  m.forearm = 0.5 * (Bone(b, Joint::LWrist) + Bone(b, Joint::RWrist));
  m.shoulder_width = Bone(b, Joint::LShoulder) + Bone(b, Joint::RShoulder);
  m.hip_width = Bone(b, Joint::LHip) + Bone(b, Joint::RHip);
  return m;
}

}  // namespace

std::string DescribeShape(const ShapeRecord& record) {
  const PersonShape& s = record.shape;
  const MainLengths m = Lengths(record.bones_mm);
  char text[512];
  std::snprintf(text, sizeof text,
                "thigh %.0f mm (x%.3f), shank %.0f (x%.3f), leg %.0f, torso %.0f (x%.3f), upper arm %.0f (x%.3f), "
                "forearm %.0f (x%.3f), shoulders %.0f (x%.3f), hips %.0f (x%.3f); widths: legs x%.3f, arms x%.3f, "
                "torso x%.3f",
                m.thigh, s.thigh, m.shank, s.shank, m.leg, m.torso, s.torso, m.upper_arm, s.upper_arm, m.forearm,
                s.forearm, m.shoulder_width, s.shoulder_width, m.hip_width, s.hip_width, s.widths.legs, s.widths.arms,
                s.widths.torso);
  return text;
}

void WriteShapeJson(const std::string& path, const ShapeRecord& record) {
  nlohmann::ordered_json json;
  json["format"] = "hdtrack-shape";
  json["version"] = kShapeFileVersion;
  json["source"] = std::string(SourceName(record.source));
  json["stature_mm"] = std::lround(record.stature_mm);
  json["windows"] = record.windows;
  json["frames_used"] = record.frames_used;
  auto round3 = [](double v) { return std::round(v * 1000) / 1000; };
  auto round1 = [](double v) { return std::round(v * 10) / 10; };
  for (int p = 0; p < kShapeParameters; ++p)
    json["factors"][std::string(ShapeParameterName(p))] = round3(ShapeParameter(record.shape, p));
  const MainLengths m = Lengths(record.bones_mm);
  auto& lengths = json["lengths_mm"];
  lengths["thigh"] = round1(m.thigh);
  lengths["shank"] = round1(m.shank);
  lengths["leg"] = round1(m.leg);
  lengths["torso"] = round1(m.torso);
  lengths["upper_arm"] = round1(m.upper_arm);
  lengths["forearm"] = round1(m.forearm);
  lengths["shoulder_width"] = round1(m.shoulder_width);
  lengths["hip_width"] = round1(m.hip_width);
  const auto bones = Bones();
  for (std::size_t b = 0; b < bones.size(); ++b)
    json["bones_mm"][std::string(JointName(bones[b].child))] = round1(record.bones_mm[b]);
  WriteFileAtomically(path, json.dump(2) + "\n");
}

PersonShape ReadShapeJson(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open the shape file");
  nlohmann::json json;
  try {
    json = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw Error(path + ": not JSON (" + e.what() + ")");
  }
  if (!json.is_object() || json.value("format", "") != "hdtrack-shape")
    throw Error(path + ": not an hdtrack shape file (expected \"format\": \"hdtrack-shape\")");
  if (!json.contains("version") || !json["version"].is_number_integer() || json["version"].get<int>() != kShapeFileVersion)
    throw Error(path + ": shape file version " + (json.contains("version") ? json["version"].dump() : "missing") +
                ", expected " + std::to_string(kShapeFileVersion));
  if (!json.contains("factors") || !json["factors"].is_object()) throw Error(path + ": no \"factors\" object");
  PersonShape shape;
  for (int p = 0; p < kShapeParameters; ++p) {
    const std::string name(ShapeParameterName(p));
    const auto& factors = json["factors"];
    if (!factors.contains(name) || !factors[name].is_number())
      throw Error(path + ": factors." + name + " is missing or not a number");
    ShapeParameter(shape, p) = factors[name].get<double>();
  }
  std::string why;
  if (!ShapeIsPlausible(shape, &why)) throw Error(path + ": " + why);
  return shape;
}

std::string ShapePathBeside(const std::string& csv_path) {
  std::filesystem::path path(csv_path);
  path.replace_extension(".shape.json");
  return path.string();
}

}  // namespace hdtrack::pipeline
