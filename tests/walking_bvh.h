#pragma once
// A small walking BVH written by the tests themselves, so that synth tests need no shared data.
#include <cmath>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>

#include "test_support.h"

namespace hdtrack::test {

// A small LAFAN1-style BVH (centimetres, Y up, facing +Z) walking along +Z at 1.2 m/s
// with swinging legs and arms: synth tests need no shared data.
inline std::string WalkingBvh(int frames) {
  struct JointSpec { const char* name; int parent; double x, y, z; };
  const JointSpec joints[] = {
      {"Hips", -1, 0, 0, 0},           {"LeftUpLeg", 0, 9, -3, 0},     {"LeftLeg", 1, 0, -43, 0},
      {"LeftFoot", 2, 0, -43, 0},      {"LeftToe", 3, 0, -6, 14},      {"RightUpLeg", 0, -9, -3, 0},
      {"RightLeg", 5, 0, -43, 0},      {"RightFoot", 6, 0, -43, 0},    {"RightToe", 7, 0, -6, 14},
      {"Spine", 0, 0, 8, 0},           {"Spine1", 9, 0, 12, 0},        {"Spine2", 10, 0, 12, 0},
      {"Neck", 11, 0, 22, 0},          {"Head", 12, 0, 10, 0},         {"LeftShoulder", 11, 4, 18, 0},
      {"LeftArm", 14, 14, 0, 0},       {"LeftForeArm", 15, 0, -30, 0}, {"LeftHand", 16, 0, -25, 0},
      {"RightShoulder", 11, -4, 18, 0}, {"RightArm", 18, -14, 0, 0},   {"RightForeArm", 19, 0, -30, 0},
      {"RightHand", 20, 0, -25, 0}};
  constexpr int kJoints = sizeof(joints) / sizeof(joints[0]);
  std::ostringstream out;
  out << "HIERARCHY\n";
  // Depth-first: children follow their parent in the table, so recursion prints the file order.
  std::function<void(int, int)> write = [&](int j, int depth) {
    const std::string pad(2 * depth, ' ');
    out << pad << (j == 0 ? "ROOT " : "JOINT ") << joints[j].name << "\n" << pad << "{\n";
    out << pad << "  OFFSET " << joints[j].x << " " << joints[j].y << " " << joints[j].z << "\n";
    out << pad << "  CHANNELS " << (j == 0 ? "6 Xposition Yposition Zposition " : "3 ") << "Zrotation Xrotation Yrotation\n";
    bool leaf = true;
    for (int c = 0; c < kJoints; ++c)
      if (joints[c].parent == j) write(c, depth + 1), leaf = false;
    if (leaf) out << pad << "  End Site\n" << pad << "  {\n" << pad << "    OFFSET 0 " << (j == 13 ? 18 : -5) << " 0\n" << pad << "  }\n";
    out << pad << "}\n";
  };
  write(0, 0);
  out << "MOTION\nFrames: " << frames << "\nFrame Time: 0.0333333\n";
  for (int f = 0; f < frames; ++f) {
    const double phase = 0.3 + 2 * M_PI * 0.9 * f / 30.0;
    for (int j = 0; j < kJoints; ++j) {
      double rx = 0;
      const std::string name = joints[j].name;
      if (name == "LeftUpLeg") rx = -25 * std::sin(phase);
      if (name == "RightUpLeg") rx = 25 * std::sin(phase);
      if (name == "LeftLeg") rx = 30 * std::max(0.0, std::sin(phase + 1.2)) + 3;
      if (name == "RightLeg") rx = 30 * std::max(0.0, -std::sin(phase + 1.2)) + 3;
      if (name == "LeftArm") rx = 18 * std::sin(phase);
      if (name == "RightArm") rx = -18 * std::sin(phase);
      if (name == "LeftForeArm" || name == "RightForeArm") rx = -15.5;
      if (j == 0) out << 0.25 << " " << 93.5 + 1.5 * std::cos(2 * phase) << " " << 4.0 * f << " ";
      out << 0.1 << " " << rx << " " << 0.2 << (j + 1 < kJoints ? " " : "\n");
    }
  }
  return out.str();
}

inline std::string WriteWalkingBvh(const TempDir& dir, int frames) {
  const std::string path = dir / "walk.bvh";
  std::ofstream(path) << WalkingBvh(frames);
  return path;
}

}  // namespace hdtrack::test
