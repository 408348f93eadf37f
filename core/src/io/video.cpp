#include "hdtrack/core/io/video.h"

#include <filesystem>

#include "hdtrack/core/util/atomic_file.h"
#include "hdtrack/core/util/error.h"
#include "hdtrack/core/util/log.h"

namespace hdtrack {
namespace fs = std::filesystem;

VideoReader::VideoReader(const std::string& path) : path_(path) {
  if (!fs::exists(path)) throw Error(path + ": video file not found");
  if (!capture_.open(path, cv::CAP_FFMPEG) && !capture_.open(path, cv::CAP_ANY))
    throw Error(path + ": cannot open video (expected a video file OpenCV/FFmpeg can decode)");
  if (!capture_.read(first_) || first_.empty())
    throw Error(path + ": frame 0: no decodable frame (empty, truncated or not a video)");
  if (first_.type() != CV_8UC3)
    throw Error(path + ": frame 0: expected 8-bit colour frames");
  width_ = first_.cols;
  height_ = first_.rows;
  fps_ = capture_.get(cv::CAP_PROP_FPS);
  if (!(fps_ > 0 && fps_ < 1000)) fps_ = 30;
  const double count = capture_.get(cv::CAP_PROP_FRAME_COUNT);
  frame_count_hint_ = count > 0 ? static_cast<long>(count) : -1;
}

bool VideoReader::Read(cv::Mat& frame) {
  if (at_end_) return false;
  if (frames_read_ == 0) {
    frame = first_;
    first_.release();
  } else if (!capture_.grab()) {
    at_end_ = true;
    return false;
  } else if (!capture_.retrieve(frame) || frame.empty()) {
    // A packet that does not decode or convert: corrupt data, or (FFmpeg's scaler
    // refuses it) a frame size that changes mid-stream.
    throw Error(path_ + ": frame " + std::to_string(frames_read_) + ": cannot be decoded as a " +
                std::to_string(width_) + "x" + std::to_string(height_) +
                " frame like the first (corrupt data, or a frame size that changes mid-stream)");
  }
  if (frame.cols != width_ || frame.rows != height_)
    throw Error(path_ + ": frame " + std::to_string(frames_read_) + ": size " + std::to_string(frame.cols) + "x" +
                std::to_string(frame.rows) + " differs from the first frame's " + std::to_string(width_) + "x" +
                std::to_string(height_));
  ++frames_read_;
  return true;
}

bool VideoReader::EndedEarly() const {
  // Containers' counts can be off by a frame or two; a larger gap is a truncated file.
  return at_end_ && frame_count_hint_ > 0 && frames_read_ + 2 < frame_count_hint_;
}

VideoWriter::VideoWriter(const std::string& path, double fps, cv::Size size) : final_path_(path), size_(size) {
  const fs::path p(path);
  // FFmpeg picks the container by the name's extension: the partial name keeps it.
  partial_path_ = PartialPathKeepingExtension(path);
  std::string ext = p.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(c));
  if (ext == ".mp4" || ext == ".m4v" || ext == ".mov")
    writer_.open(partial_path_, cv::CAP_FFMPEG, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), fps, size);
  else if (ext == ".avi")
    writer_.open(partial_path_, cv::CAP_FFMPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps, size);
  if (!writer_.isOpened()) {
    fs::path avi = p;
    avi.replace_extension(".avi");
    final_path_ = avi.string();
    partial_path_ = PartialPathKeepingExtension(avi.string());
    writer_.open(partial_path_, cv::CAP_ANY, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps, size);
    if (!writer_.isOpened()) throw Error(path + ": cannot write video (neither MP4 nor MJPG AVI)");
    LogWarning(path + ": MP4 cannot be written here; writing MJPG AVI " + final_path_ + " instead");
  }
}

VideoWriter::~VideoWriter() {
  if (!closed_) writer_.release();
}

void VideoWriter::Write(const cv::Mat& frame) {
  if (frame.size() != size_ || frame.type() != CV_8UC3)
    throw Error(final_path_ + ": frame " + std::to_string(frames_written_) + ": expected a " +
                std::to_string(size_.width) + "x" + std::to_string(size_.height) + " BGR frame");
  writer_.write(frame);
  ++frames_written_;
}

void VideoWriter::Close() {
  if (closed_) return;
  closed_ = true;
  writer_.release();
  CommitPartialFile(partial_path_, final_path_);
}

}  // namespace hdtrack
