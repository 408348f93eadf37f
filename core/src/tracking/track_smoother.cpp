#include "hdtrack/core/tracking/track_smoother.h"

#include "hdtrack/core/util/error.h"

namespace hdtrack {

TrackSmoother::TrackSmoother(int lag) : lag_(lag) {
  if (lag < 0 || lag > 10) throw Error("track smoothing: lag must be 0..10 frames, got " + std::to_string(lag));
  // Binomial coefficients C(2 lag, k).
  weights_.assign(1, 1.0);
  for (int n = 0; n < 2 * lag; ++n) {
    std::vector<double> next(weights_.size() + 1, 0.0);
    for (size_t k = 0; k < weights_.size(); ++k) {
      next[k] += weights_[k];
      next[k + 1] += weights_[k];
    }
    weights_ = std::move(next);
  }
}

bool TrackSmoother::Joins(size_t a, size_t b) const {
  const TrackRow& first = rows_[std::min(a, b)];
  const TrackRow& last = rows_[std::max(a, b)];
  if (first.status != TrackStatus::Ok || last.status != TrackStatus::Ok || !first.pose || !last.pose) return false;
  // Consecutive frames all the way: rows are in frame order, so the frame gap equals the index gap.
  return last.frame - first.frame == static_cast<long>(std::max(a, b) - std::min(a, b));
}

TrackRow TrackSmoother::Smoothed(size_t index) const {
  TrackRow row = rows_[index];
  if (lag_ == 0 || row.status != TrackStatus::Ok || !row.pose) return row;
  Pose sum = weights_[lag_] * *row.pose;
  double weight = weights_[lag_];
  // Each side stops at the first neighbour that breaks the run of ok rows.
  for (int offset = 1; offset <= lag_ && index >= static_cast<size_t>(offset) && Joins(index - offset, index); ++offset) {
    sum += weights_[lag_ - offset] * *rows_[index - offset].pose;
    weight += weights_[lag_ - offset];
  }
  for (int offset = 1; offset <= lag_ && index + offset < rows_.size() && Joins(index, index + offset); ++offset) {
    sum += weights_[lag_ + offset] * *rows_[index + offset].pose;
    weight += weights_[lag_ + offset];
  }
  row.pose = sum / weight;
  return row;
}

std::optional<TrackRow> TrackSmoother::Push(const TrackRow& row) {
  if (!rows_.empty() && row.frame <= rows_.back().frame)
    throw Error("track smoothing: frame " + std::to_string(row.frame) + " after frame " +
                std::to_string(rows_.back().frame));
  rows_.push_back(row);
  if (rows_.size() <= next_ + static_cast<size_t>(lag_)) return std::nullopt;  // its later neighbours are not in yet
  TrackRow out = Smoothed(next_);
  ++next_;
  // Keep `lag` rows before the next one to emit.
  while (next_ > static_cast<size_t>(lag_)) {
    rows_.pop_front();
    --next_;
  }
  return out;
}

std::vector<TrackRow> TrackSmoother::Flush() {
  std::vector<TrackRow> out;
  for (; next_ < rows_.size(); ++next_) out.push_back(Smoothed(next_));
  rows_.clear();
  next_ = 0;
  return out;
}

}  // namespace hdtrack
