#include "hdtrack/core/tracking/shape_estimate.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <vector>

#include "hdtrack/core/util/error.h"

namespace hdtrack {
namespace {

constexpr int kProbes = 2 * kShapeParameters + 1;

// The directions searched, in factor space (person_shape.h order): the leg's length (thigh
// and shank together) and its split (thigh against shank, the leg's length kept), the torso,
// the arm's length and its split, then one factor each. Along the leg and the arm the
// single factors are coupled (a longer thigh with a shorter shank casts nearly the same
// silhouette), which a search along each factor alone crosses in small zigzags.
constexpr int kDirections = kShapeParameters;
using Direction = std::array<double, kShapeParameters>;
constexpr std::array<Direction, kDirections> kSearch = {{
    {1, 1, 0, 0, 0, 0, 0, 0, 0, 0},
    {1, -1, 0, 0, 0, 0, 0, 0, 0, 0},
    {0, 0, 1, 0, 0, 0, 0, 0, 0, 0},
    {0, 0, 0, 1, 1, 0, 0, 0, 0, 0},
    {0, 0, 0, 1, -1, 0, 0, 0, 0, 0},
    {0, 0, 0, 0, 0, 1, 0, 0, 0, 0},
    {0, 0, 0, 0, 0, 0, 1, 0, 0, 0},
    {0, 0, 0, 0, 0, 0, 0, 1, 0, 0},
    {0, 0, 0, 0, 0, 0, 0, 0, 1, 0},
    {0, 0, 0, 0, 0, 0, 0, 0, 0, 1},
}};
constexpr int kFirstWidthDirection = 7;

// theta + t * direction, every factor within its range; false when a factor would leave it.
bool Along(const PersonShape& theta, const Direction& direction, double t, PersonShape& out) {
  out = theta;
  for (int p = 0; p < kShapeParameters; ++p) {
    if (direction[p] == 0) continue;
    double& value = ShapeParameter(out, p);
    value += t * direction[p];
    if (value < ShapeParameterMin(p) - 1e-12 || value > ShapeParameterMax(p) + 1e-12) return false;
  }
  return true;
}

struct Probe {
  PersonShape shape;
  BoneLengths lengths;
};

}  // namespace

ShapeEstimateResult EstimateShape(const BoneLengths& reference, std::span<const Pose> poses,
                                  std::span<const int> slots, const PersonShape& start, PoseScorer& scorer,
                                  const ShapeEstimateOptions& options) {
  if (poses.empty() || poses.size() != slots.size())
    throw Error("EstimateShape: " + std::to_string(poses.size()) + " poses and " + std::to_string(slots.size()) +
                " observation slots (expected as many, at least one)");
  const int frames = static_cast<int>(poses.size());
  std::array<Probe, kProbes> probes;
  std::vector<Pose> candidates(kProbes);
  std::vector<WidthScales> widths(kProbes);
  std::vector<double> frame_costs(kProbes);
  std::vector<double> costs(static_cast<size_t>(frames) * kProbes);  // frame-major
  std::vector<char> used(frames, 1);
  std::array<double, kDirections> steps;
  for (int d = 0; d < kDirections; ++d) steps[d] = d < kFirstWidthDirection ? options.length_step : options.width_step;
  std::array<char, kProbes> valid{};

  // Costs of `count` probes on every frame (into costs, frame-major).
  auto weigh = [&](int count) {
    for (int q = 0; q < count; ++q) probes[q].lengths = ShapeBoneLengths(reference, probes[q].shape);
    for (int f = 0; f < frames; ++f) {
      for (int q = 0; q < count; ++q) {
        candidates[q] = ApplyBoneLengths(poses[f], probes[q].lengths, options.keep_feet);
        widths[q] = probes[q].shape.widths;
      }
      scorer.ScoreKept(slots[f], std::span<const Pose>(candidates.data(), count),
                       std::span<const WidthScales>(widths.data(), count), std::span<double>(frame_costs.data(), count));
      std::copy_n(frame_costs.begin(), count, costs.begin() + static_cast<size_t>(f) * kProbes);
    }
  };
  int frames_used = frames;
  // The prior: options.prior_px per frame used at one ShapeParameterSigma from the average build.
  auto prior = [&](const PersonShape& shape) {
    double sum = 0;
    for (int p = 0; p < kShapeParameters; ++p) {
      const double z = (ShapeParameter(shape, p) - 1) / ShapeParameterSigma(p);
      sum += z * z;
    }
    return options.prior_px * frames_used * sum;
  };
  auto total = [&](int q) {
    double sum = 0;
    for (int f = 0; f < frames; ++f)
      if (used[f]) sum += costs[static_cast<size_t>(f) * kProbes + q];
    return sum + prior(probes[q].shape);
  };

  ShapeEstimateResult result;
  PersonShape theta = ClampShape(start);
  PersonShape best_probe = theta;  // the best shape weighed so far, and its cost
  double best_cost = INFINITY;
  std::array<double, kProbes> totals{};
  for (int iteration = 0; iteration < options.iterations; ++iteration) {
    probes[0].shape = theta;
    valid[0] = 1;
    for (int d = 0; d < kDirections; ++d)
      for (int sign = 0; sign < 2; ++sign)
        valid[1 + 2 * d + sign] = Along(theta, kSearch[d], sign == 0 ? steps[d] : -steps[d], probes[1 + 2 * d + sign].shape);
    for (int q = 1; q < kProbes; ++q)
      if (!valid[q]) probes[q].shape = theta;  // weighed all the same (one batch), never chosen
    weigh(kProbes);
    if (iteration == 0) {
      // Leave out the worst frames at the start shape.
      std::vector<int> order(frames);
      std::iota(order.begin(), order.end(), 0);
      std::stable_sort(order.begin(), order.end(),
                       [&](int a, int b) { return costs[static_cast<size_t>(a) * kProbes] < costs[static_cast<size_t>(b) * kProbes]; });
      const int dropped = std::min(frames - 1, static_cast<int>(std::floor(options.trim * frames)));
      for (int i = frames - dropped; i < frames; ++i) used[order[i]] = 0;
      result.frames_used = frames_used = frames - dropped;
      result.start_cost = total(0);
    }
    for (int q = 0; q < kProbes; ++q) totals[q] = total(q);
    if (iteration > 0 && totals[0] > best_cost) {
      // The combined move was worse than the best probe of the last iteration: take that.
      theta = best_probe;
      for (double& step : steps) step *= 0.5;
      continue;
    }
    int best = 0;
    for (int q = 1; q < kProbes; ++q)
      if (valid[q] && totals[q] < totals[best]) best = q;
    best_probe = probes[best].shape;
    best_cost = totals[best];
    PersonShape moved = theta;
    for (int d = 0; d < kDirections; ++d) {
      const double h = steps[d];
      const double j0 = totals[0], jp = totals[1 + 2 * d], jm = totals[2 + 2 * d];
      const bool up = valid[1 + 2 * d], down = valid[2 + 2 * d];
      double delta = 0;
      if (!(up && down)) {  // at a bound: the better side or stay
        if (up && jp < j0) delta = h;
        if (down && jm < j0) delta = -h;
      } else {
        const double curvature = (jp + jm - 2 * j0) / (h * h), slope = (jp - jm) / (2 * h);
        if (curvature > 0)
          delta = std::clamp(-slope / curvature, -h, h);
        else if (std::min(jp, jm) < j0)
          delta = jp < jm ? h : -h;
        if (jp >= j0 && jm >= j0) steps[d] *= 0.5;  // the minimum is within the step
      }
      for (int p = 0; p < kShapeParameters; ++p) ShapeParameter(moved, p) += delta * kSearch[d][p];
    }
    theta = ClampShape(moved);
  }
  // The last move, weighed against the best probe.
  probes[0].shape = theta;
  weigh(1);
  const double final_cost = total(0);
  if (final_cost <= best_cost || !std::isfinite(best_cost)) {
    result.shape = theta;
    result.cost = final_cost;
  } else {
    result.shape = best_probe;
    result.cost = best_cost;
  }
  return result;
}

}  // namespace hdtrack
