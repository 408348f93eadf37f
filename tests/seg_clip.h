#pragma once
// A clip of the segmentation test scene (seg_scene.h) on disk, for the command-level
// tests: a figure walking right 8 px per frame over a 160x120 textured background.
#include <cstdio>
#include <filesystem>
#include <functional>
#include <random>
#include <string>

#include <opencv2/imgcodecs.hpp>

#include "hdtrack/core/io/video.h"
#include "seg_scene.h"

namespace hdtrack::test {

// Frames i with figure_in(i) show the figure (with its cast shadow when `shadow`); each
// frame's truth mask goes to dir/truth/NNNNNN.png. Returns the video's path.
inline std::string WriteWalkClip(const std::string& dir, int frames, unsigned seed,
                                 const std::function<bool(int)>& figure_in, bool shadow) {
  std::mt19937 rng(seed);
  const cv::Size size(160, 120);
  const cv::Mat background = TexturedBackground(size, 4);
  VideoWriter writer(dir + "/clip.avi", 25, size);
  std::filesystem::create_directories(dir + "/truth");
  for (int i = 0; i < frames; ++i) {
    const bool figure = figure_in(i);
    const Scene scene = MakeScene(background, rng, 2.0, figure, figure && shadow, {30 + 8 * i, 112}, 90);
    writer.Write(scene.frame);
    char name[32];
    std::snprintf(name, sizeof name, "/%06d.png", i);
    cv::imwrite(dir + "/truth" + name, scene.truth);
  }
  writer.Close();
  return writer.FinalPath();
}

}  // namespace hdtrack::test
