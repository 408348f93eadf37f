// OpenCV's MOG2 (default parameters, one thread) on the frames of a video, the yardstick
// every speed figure is given against (docs/BENCHMARKS.md): decodes every frame first, then
// times apply() over them `repeat` times and prints the frames per second of the best pass.
//   hdtrack_mog2_rate VIDEO [REPEAT]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <opencv2/core/utility.hpp>
#include <opencv2/video/background_segm.hpp>
#include <opencv2/videoio.hpp>
#include <vector>

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s VIDEO [REPEAT]\n", argv[0]);
    return 2;
  }
  const int repeat = argc > 2 ? std::max(1, std::atoi(argv[2])) : 3;
  cv::setNumThreads(1);
  cv::VideoCapture capture(argv[1]);
  std::vector<cv::Mat> frames;
  cv::Mat frame;
  while (capture.read(frame)) frames.push_back(frame.clone());
  if (frames.empty()) {
    std::fprintf(stderr, "%s: no frames could be decoded (expected a video file)\n", argv[1]);
    return 1;
  }
  double best = 0;
  cv::Mat mask;
  for (int r = 0; r < repeat; ++r) {
    const cv::Ptr<cv::BackgroundSubtractorMOG2> mog2 = cv::createBackgroundSubtractorMOG2();
    const auto start = std::chrono::steady_clock::now();
    for (const cv::Mat& f : frames) mog2->apply(f, mask);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    best = std::max(best, static_cast<double>(frames.size()) / seconds);
  }
  std::printf("MOG2 %dx%d, %zu frames, one thread: %.1f frames/s\n", frames.front().cols, frames.front().rows,
              frames.size(), best);
  return 0;
}
