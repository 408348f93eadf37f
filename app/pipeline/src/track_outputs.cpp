#include "hdtrack/pipeline/track_outputs.h"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "hdtrack/core/util/atomic_file.h"
#include "hdtrack/core/body/person_shape.h"
#include "hdtrack/core/io/bvh_export.h"
#include "hdtrack/core/util/error.h"
#include "hdtrack/core/util/log.h"
#include "hdtrack/render/overlay.h"
#include "hdtrack/render/silhouette.h"

namespace hdtrack::pipeline {

void BvhOutput::Write(const TrackRow& row, const cv::Mat&) { poses_.push_back(row.pose ? *row.pose : Pose::Constant(NAN)); }

void BvhOutput::Close() {
  bool any = false;
  for (const Pose& pose : poses_) any = any || std::isfinite(pose(0, 0));
  if (any && bone_lengths_)
    for (Pose& pose : poses_)
      if (std::isfinite(pose(0, 0))) pose = ApplyBoneLengths(pose, *bone_lengths_, /*keep_feet=*/true);
  if (any)
    WriteBvh(path_, poses_, fps_);
  else
    LogWarning(path_ + " not written: no frame has an estimate");
}

OverlayOutput::OverlayOutput(std::string path) : path_(std::move(path)) {}
OverlayOutput::~OverlayOutput() { Stop(); }

void OverlayOutput::Begin(const TrackStart& start) {
  if (!start.projection) throw Error(path_ + ": the overlay needs TrackStart::projection");
  fps_ = start.fps;
  stature_mm_ = start.stature_mm;
  projection_ = *start.projection;
  if (start.camera) camera_ = *start.camera;
  thread_ = std::thread([this] { Loop(); });
}

void OverlayOutput::Loop() {
  try {
    if (camera_)
      renderer_ = std::make_unique<render::SilhouetteRenderer>(*camera_, render::BodyShape{.stature_mm = stature_mm_, .ratios = {}});
    while (true) {
      std::unique_lock lock(mutex_);
      changed_.wait(lock, [&] { return closing_ || !queue_.empty(); });
      if (queue_.empty()) break;  // closing, all drawn
      auto [row, image] = std::move(queue_.front());
      queue_.pop_front();
      lock.unlock();
      changed_.notify_all();  // room in the queue
      Draw(row, image);
    }
    if (writer_) writer_->Close();
  } catch (...) {
    std::lock_guard lock(mutex_);
    error_ = std::current_exception();
    queue_.clear();
  }
  renderer_.reset();  // its context, on this thread
  changed_.notify_all();
}

void OverlayOutput::ThrowIfFailed() {
  if (error_) std::rethrow_exception(error_);  // each time: the thread has ended
}

void OverlayOutput::Stop() {
  {
    std::lock_guard lock(mutex_);
    closing_ = true;
  }
  changed_.notify_all();
  if (thread_.joinable()) thread_.join();
}

// Figure colours of the overlay (BGR): tint and outline of the fitted silhouette.
const cv::Scalar kOverlayTint(60, 200, 255), kOverlayOutline(0, 220, 255), kEmptyPanel(40, 40, 40);
constexpr double kOverlayTintAlpha = 0.3;

void OverlayOutput::Write(const TrackRow& row, const cv::Mat& image) {
  if (image.empty()) return;
  std::unique_lock lock(mutex_);
  ThrowIfFailed();
  if (!thread_.joinable()) throw Error(path_ + ": OverlayOutput::Write before Begin");
  changed_.wait(lock, [&] { return queue_.size() < kQueuedFrames || error_; });
  ThrowIfFailed();
  queue_.emplace_back(row, image);  // the session hands over each image once (a clone of the frame)
  lock.unlock();
  changed_.notify_all();
}

void OverlayOutput::Draw(const TrackRow& row, const cv::Mat& image) {
  cv::Mat canvas = image.clone();
  if (row.pose) {
    if (renderer_) {
      renderer_->Render(*row.pose, mask_);
      render::TintMask(canvas, mask_, kOverlayTint, kOverlayTintAlpha);
      render::DrawMaskOutline(canvas, mask_, kOverlayOutline, 1);
    }
    render::DrawSkeleton(canvas, *projection_, *row.pose, 2);
  }
  char label[96];
  std::snprintf(label, sizeof label, "frame %ld  %s", row.frame, std::string(TrackStatusName(row.status)).c_str());
  std::string text = label;
  if (row.fitness) {
    std::snprintf(label, sizeof label, "  fitness %.2f", *row.fitness);
    text += label;
  }
  render::DrawLabel(canvas, text);
  const cv::Size panel_size(canvas.rows * 3 / 4, canvas.rows);
  cv::Mat side = row.pose ? render::SideViewPanel(*row.pose, panel_size, stature_mm_)
                          : cv::Mat(panel_size, CV_8UC3, kEmptyPanel);
  const cv::Mat composed = render::SideBySide(canvas, side);
  if (!writer_) writer_ = std::make_unique<VideoWriter>(path_, fps_, composed.size());
  writer_->Write(composed);
}

void OverlayOutput::Close() {
  Stop();
  std::lock_guard lock(mutex_);
  ThrowIfFailed();
}

void TrcOutput::Begin(const TrackStart& start) { writer_ = std::make_unique<TrcWriter>(path_, start.fps); }

void TrcOutput::Close() {
  if (!writer_) return;
  writer_->Close();
  LogVerbose("OpenSim markers written to " + writer_->Path());
}

GaitAnglesOutput::GaitAnglesOutput(const std::string& csv_path, std::string plot_path) : plot_path_(std::move(plot_path)) {
  if (!csv_path.empty()) csv_ = std::make_unique<GaitAnglesCsvWriter>(csv_path);
}

void GaitAnglesOutput::Write(const TrackRow& row, const cv::Mat&) {
  const GaitAngles angles = ComputeGaitAngles(row);
  if (csv_) csv_->Write(row, angles);
  if (!plot_path_.empty()) plot_rows_.push_back({row.frame, row.time_s, angles});
}

void GaitAnglesOutput::Close() {
  if (csv_) csv_->Close();
  if (!plot_path_.empty() && !plot_rows_.empty()) WriteGaitAnglesPlot(plot_path_, plot_rows_);
}

void WriteTrackInfo(const std::string& csv_path, const StatureEstimate& stature, long frames,
                    long frames_walking_backwards) {
  std::filesystem::path path(csv_path);
  path.replace_extension(".json");
  nlohmann::json info;
  info["stature_mm"] = std::lround(stature.stature_mm);
  info["stature_source"] = std::string(StatureSourceName(stature.source));
  info["stature_frames_used"] = stature.frames_used;
  info["stature_frames_rejected"] = stature.frames_rejected;
  if (!stature.why_fallback.empty()) info["stature_why_fallback"] = stature.why_fallback;
  info["frames"] = frames;
  info["frames_walking_backwards"] = frames_walking_backwards;
  WriteFileAtomically(path.string(), info.dump(2) + "\n");
}

}  // namespace hdtrack::pipeline
