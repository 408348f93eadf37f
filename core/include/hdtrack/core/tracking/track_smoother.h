#pragma once
// Fixed-lag smoothing of a track as it is written (beyond the paper). The tracker's
// per-frame estimates jitter about the motion; each output pose is the binomial
// weighted mean of the poses `lag` frames either side of it,
//   lag 1:  p'_t = (p_{t-1} + 2 p_t + p_{t+1}) / 4,
//   lag 2:  p'_t = (p_{t-2} + 4 p_{t-1} + 6 p_t + 4 p_{t+1} + p_{t+2}) / 16,
// over the neighbours that are `ok` rows of consecutive frames (the weights
// renormalised at a gap, a lost or no_person row, or the ends). Only `ok` rows are
// changed. Rows come out `lag` frames late and in order, so the CSV is still written
// row by row. On 17 unseen 45-degree segments (docs/BENCHMARKS.md) lag 1 lowers the
// pelvis-aligned error from 57.6 to 54.9 mm, lag 2 to 54.4.
#include <deque>
#include <optional>
#include <vector>

#include "hdtrack/core/io/track_csv.h"

namespace hdtrack {

class TrackSmoother {
 public:
  explicit TrackSmoother(int lag = 1);  // lag 0: rows pass through unchanged

  // Adds the next row (frames increasing); returns the row that became final, if any.
  std::optional<TrackRow> Push(const TrackRow& row);
  // At the end of the track: the rows still held, in order.
  std::vector<TrackRow> Flush();
  int Lag() const { return lag_; }

 private:
  TrackRow Smoothed(size_t index) const;  // rows_[index] with its neighbours
  bool Joins(size_t a, size_t b) const;   // a, b: ok rows with no gap between

  int lag_;
  std::vector<double> weights_;  // binomial, 2 lag + 1 taps
  std::deque<TrackRow> rows_;    // the last up to 2 lag + 1 rows; rows_[next_] is the next to emit
  size_t next_ = 0;
};

}  // namespace hdtrack
