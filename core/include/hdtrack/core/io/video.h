#pragma once
// Streamed video I/O over OpenCV's FFmpeg backend, with the errors a user needs:
// which file, which frame, what was expected. Frames are never all held.
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>
#include <string>

namespace hdtrack {

class VideoReader {
 public:
  // Throws Error when the file is missing, cannot be opened or has no frame.
  explicit VideoReader(const std::string& path);
  // Next frame (BGR, CV_8UC3); false at the end of the stream.
  bool Read(cv::Mat& frame);
  // Frames returned so far; the last one read has index FramesRead() - 1.
  long FramesRead() const { return frames_read_; }
  // The container's frame count (-1 when it does not say).
  long FrameCountHint() const { return frame_count_hint_; }
  // True when the stream ended well before the container's frame count: a truncated file.
  bool EndedEarly() const;
  double Fps() const { return fps_; }
  int Width() const { return width_; }
  int Height() const { return height_; }
  const std::string& Path() const { return path_; }

 private:
  std::string path_;
  cv::VideoCapture capture_;
  cv::Mat first_;  // the frame read to validate the file, returned by the first Read
  long frames_read_ = 0;
  long frame_count_hint_ = -1;
  bool at_end_ = false;
  double fps_ = 0;
  int width_ = 0, height_ = 0;
};

// Writes MP4 (mp4v) through FFmpeg; when MP4 cannot be written, MJPG AVI beside
// it with a warning. Frames go to a partial file renamed to the final name by
// Close(), so a file at the final name is always complete.
class VideoWriter {
 public:
  VideoWriter(const std::string& path, double fps, cv::Size size);
  ~VideoWriter();  // without Close(): the partial file is kept under its partial name
  void Write(const cv::Mat& frame);  // BGR CV_8UC3 of the given size
  void Close();
  // The path the video ends up at (differs from the request after the AVI fallback).
  const std::string& FinalPath() const { return final_path_; }
  long FramesWritten() const { return frames_written_; }

 private:
  cv::VideoWriter writer_;
  std::string final_path_, partial_path_;
  cv::Size size_;
  long frames_written_ = 0;
  bool closed_ = false;
};

}  // namespace hdtrack
