#include "hdtrack/core/tracking/tracker.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <numbers>

#include "hdtrack/core/util/error.h"
#include "hdtrack/core/util/log.h"
#include "hdtrack/core/io/mocap.h"
#include "hdtrack/core/util/stats.h"
#include "hdtrack/core/tracking/shape_estimate.h"

namespace hdtrack {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr std::array<int, 4> kFeetJoints = {J(Joint::LAnkle), J(Joint::LToe), J(Joint::RAnkle), J(Joint::RToe)};

double LowestFootZ(const Pose& pose) {
  double lowest = pose(2, kFeetJoints[0]);
  for (int j : kFeetJoints) lowest = std::min(lowest, pose(2, j));
  return lowest;
}

// A model trained on poses scaled to one stature (body_build.h; its import settings say
// which) has that stature exactly, in mocap.h's definition, the one a person's stature
// is given in. Older models: the skeleton chain over the component means, which reads a
// few per cent off (walking poses bend), so the scale and the stature estimate are biased.
double TrainedStatureMm(const HierarchicalModel& model, const PoseSequence& means) {
  const auto& settings = model.Provenance().import_settings;
  if (const auto it = settings.find("stature_mm"); it != settings.end()) {
    const double stature = std::strtod(it->second.c_str(), nullptr);
    if (stature > 0) return stature;
  }
  // The model's poses are the landmarks (head column = head centre), pelvis at the origin.
  return StatureMm(means, {}, true, StatureGround::EachPose);
}

double WrapAngle(double angle) { return std::remainder(angle, 2 * kPi); }

// Index of the first cumulative entry >= u (cumulative ends at 1).
int SearchCumulative(const Eigen::Ref<const Eigen::VectorXd>& cumulative, int size, double u) {
  const double* begin = cumulative.data();
  const double* found = std::lower_bound(begin, begin + size, u);
  return std::min(static_cast<int>(found - begin), size - 1);
}

// The time-reversed chain of `transition` (row k = p(next | k)), transposed like
// transition_t_: p_rev(j | k) = pi_j a_jk / pi_k, pi the stationary distribution
// (power iteration from uniform). A state the chain never reaches keeps its forward row.
Eigen::MatrixXd ReverseTransitionsT(const Eigen::MatrixXd& transition) {
  const int k = static_cast<int>(transition.rows());
  Eigen::VectorXd stationary = Eigen::VectorXd::Constant(k, 1.0 / k);
  for (int iteration = 0; iteration < 1000; ++iteration) {
    Eigen::VectorXd next = transition.transpose() * stationary;
    next /= next.sum();
    const double change = (next - stationary).cwiseAbs().sum();
    stationary = next;
    if (change < 1e-12) break;
  }
  Eigen::MatrixXd reverse_t(k, k);  // column from = p_rev(. | from)
  for (int from = 0; from < k; ++from) {
    double sum = 0;
    for (int to = 0; to < k; ++to) sum += reverse_t(to, from) = stationary[to] * transition(to, from);
    if (stationary[from] > 1e-12 && sum > 0)
      reverse_t.col(from) /= sum;
    else
      reverse_t.col(from) = transition.row(from).transpose();
  }
  return reverse_t;
}

}  // namespace

Tracker::Tracker(const HierarchicalModel& model, const TrackerOptions& options)
    : model_(model), options_(options), rng_(options.seed) {
  options.Check();
  const GaussianMixture& mixture = model.Root().Mixture();
  n_ = options.particles;
  k_ = mixture.Components();
  dims_ = model.Root().Dims();
  recovery_ = n_ >= 2 * k_ ? k_ : std::min(k_, n_ / 4);

  // Model stature, as mocap.h measures a clip's (posture independent, from the
  // skeleton chain), over the component means: each is close to a real pose.
  PoseSequence means(k_);
  Pose pose;
  for (int c = 0; c < k_; ++c) {
    model.PoseFromRoot(mixture.Mean(c), pose);
    ModelPoseToNormalised(pose, means[c]);
  }
  model_stature_mm_ = TrainedStatureMm(model, means);
  std::vector<double> heights;
  for (const Pose& mean : means) heights.push_back(mean.row(2).maxCoeff() - mean.row(2).minCoeff());
  landmark_height_per_stature_ = Median(heights) / model_stature_mm_;
  if (!(model_stature_mm_ > 500)) throw Error("tracker: the model's poses give an implausible stature");
  model_lengths_ = MedianBoneLengths(means);
  lengths_ = model_lengths_;
  if (options.shape_frames > 0) {
    shape_window_.assign(options.shape_frames, Pose::Zero());
    shape_slots_.resize(options.shape_frames);
    for (int f = 0; f < options.shape_frames; ++f) shape_slots_[f] = f;
  }

  coords_.resize(dims_, n_);
  next_coords_.resize(dims_, n_);
  offsets_.resize(3, n_);
  next_offsets_.resize(3, n_);
  headings_.resize(n_);
  next_headings_.resize(n_);
  prior_ = Eigen::VectorXd::Ones(n_);
  next_prior_ = Eigen::VectorXd::Ones(n_);
  int max_part_dims = 0;
  for (int node = 1; node < model.NodeCount(); ++node) max_part_dims = std::max(max_part_dims, model.Node(node).Dims());
  const int batch = std::max({n_, options.part_samples + 1, options.placement_samples + 1, 2 * max_part_dims + 1,
                              kPlacementPolishCandidates, 2 * k_});
  placement_offsets_.resize(3, std::max(options.placement_samples + 1, kPlacementPolishCandidates));
  placement_headings_.resize(std::max(options.placement_samples + 1, kPlacementPolishCandidates));
  costs_.resize(batch);
  fitness_.resize(batch);
  estimate_weights_.resize(n_);
  cumulative_.resize(batch);
  sorted_costs_.resize(batch);
  candidates_.assign(batch, Pose::Zero());
  transition_t_ = model.RootHmm().Transition().transpose();
  reverse_transition_t_ = ReverseTransitionsT(model.RootHmm().Transition());
  memberships_.resize(k_, n_);
  weighted_membership_.resize(k_);
  next_state_.resize(k_);
  int max_components = k_;
  for (int node = 1; node < model.NodeCount(); ++node)
    max_components = std::max(max_components, model.Node(node).Mixture().Components());
  membership_.resize(max_components);
  component_cumulative_.resize(max_components);
  component_order_.reserve(k_);
  z_.resize(kMaxModelDims);
  sample_.resize(kMaxModelDims);
  velocity_ = ModelVector::Zero(dims_);
  previous_root_ = ModelVector::Zero(dims_);
  part_coords_.resize(HierarchicalModel::kNodeCount);
  for (int node = 1; node < model.NodeCount(); ++node) {
    const ModelNode& part = model.Node(node);
    part_coords_[node].resize(part.Dims(), std::max(options.part_samples + 1, 2 * part.Dims() + 1));
  }
}

void Tracker::ModelPoseToNormalised(const Pose& model_pose, Pose& normalised) const {
  switch (model_.View()) {
    case ModelView::ThreeD: normalised = model_pose; break;
    case ModelView::Side:  // (u, v) = (x, z)
      normalised.row(0) = model_pose.row(0);
      normalised.row(1).setZero();
      normalised.row(2) = model_pose.row(1);
      break;
    case ModelView::Front:  // (u, v) = (y, z)
      normalised.row(0).setZero();
      normalised.row(1) = model_pose.row(0);
      normalised.row(2) = model_pose.row(1);
      break;
  }
}

double Tracker::StatureMm() const {
  if (options_.stature_mm > 0) return options_.stature_mm;
  if (estimated_stature_mm_ > 0) return estimated_stature_mm_;
  return options_.default_stature_mm;
}

void Tracker::UpdateStature(const FrameObservation& observation) {
  if (options_.stature_mm > 0 || !observation.stature_mm || !std::isfinite(*observation.stature_mm)) return;
  if (static_cast<int>(stature_samples_.size()) >= options_.stature_frames) return;
  stature_samples_.push_back(*observation.stature_mm);
  estimated_stature_mm_ = Median(stature_samples_);  // at most stature_frames entries, first frames only
}

std::optional<double> HeadingFromTrack(const std::deque<Eigen::Vector2d>& positions, double min_travel_mm) {
  if (positions.size() < 2) return std::nullopt;
  const Eigen::Vector2d travel = positions.back() - positions.front();
  if (travel.norm() < min_travel_mm) return std::nullopt;
  // Principal direction of the positions (least-squares line), oriented along the travel.
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : positions) mean += p;
  mean /= static_cast<double>(positions.size());
  Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
  for (const auto& p : positions) scatter += (p - mean) * (p - mean).transpose();
  const double angle = 0.5 * std::atan2(2 * scatter(0, 1), scatter(0, 0) - scatter(1, 1));
  Eigen::Vector2d direction(std::cos(angle), std::sin(angle));
  if (direction.dot(travel) < 0) direction = -direction;
  return std::atan2(direction.y(), direction.x());
}

void Tracker::UpdateMotionHeading(const Eigen::Vector2d& position) {
  cue_history_.push_back(position);
  while (static_cast<int>(cue_history_.size()) > options_.heading_window) cue_history_.pop_front();
  if (const auto heading = HeadingFromTrack(cue_history_, options_.heading_motion_min_mm)) motion_heading_ = heading;
}

void Tracker::SetMotionHeadingHint(double heading, bool exact) {
  motion_heading_ = WrapAngle(heading);
  motion_heading_exact_ = exact;
  heading_checked_ = started_;
}

double Tracker::StartHeading(int index) {
  if (model_.View() == ModelView::Front) return 0;
  if (model_.View() == ModelView::Side) return motion_heading_ && std::cos(*motion_heading_) < 0 ? kPi : 0;
  if (!options_.estimate_heading) return options_.fixed_heading_rad;
  if (start_heading_) return WrapAngle(*start_heading_ + options_.start_heading_sigma_rad * normal_(rng_));
  if (motion_heading_) return WrapAngle(FacingTarget() + options_.start_heading_sigma_rad * normal_(rng_));
  // Unknown direction: spread over the circle (golden-ratio sequence, so every
  // Gaussian's block of samples covers it).
  constexpr double kGolden = 0.6180339887498949;
  return WrapAngle(2 * kPi * (std::fmod(index * kGolden + heading_phase_, 1.0)) - kPi);
}

double Tracker::FacingTarget() const {
  const double motion = motion_heading_.value_or(estimate_heading_);
  return facing_against_motion_ ? WrapAngle(motion + kPi) : motion;
}

bool Tracker::HeadingIsEstimated() const {
  return model_.View() == ModelView::ThreeD && options_.estimate_heading;
}

void Tracker::ModelPoseToWorld(const Pose& model_pose, const Eigen::Vector3d& offset, double heading, Pose& world) {
  ModelPoseToNormalised(model_pose, normalised_scratch_);
  normalised_scratch_ *= scale_;
  if (shape_applied_) normalised_scratch_ = Retarget(normalised_scratch_, lengths_);
  Eigen::Vector3d pelvis = cue_ + Eigen::Vector3d(offset.x(), offset.y(), 0);
  pelvis.z() = options_.ground_contact ? offset.z() - LowestFootZ(normalised_scratch_) : cue_.z() + offset.z();
  PlacePose(normalised_scratch_, pelvis, heading, world);
}

void Tracker::StartParticles() {
  const GaussianMixture& mixture = model_.Root().Mixture();
  heading_phase_ = uniform_(rng_);
  prior_.setOnes();
  // n / k samples per Gaussian, the remainder (or, with n < k, all) to the heaviest.
  std::vector<int>& order = component_order_;
  order.resize(k_);
  for (int c = 0; c < k_; ++c) order[c] = c;
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return mixture.Weight(a) > mixture.Weight(b); });
  int slot = 0;
  const int per_component = n_ / k_, remainder = n_ % k_;
  for (int rank = 0; rank < k_; ++rank) {
    const int count = per_component + (rank < remainder ? 1 : 0);
    for (int i = 0; i < count; ++i, ++slot) {
      auto r = coords_.col(slot);
      mixture.Sample(order[rank], rng_, r);
      offsets_.col(slot) = Eigen::Vector3d(options_.start_offset_sigma_mm * normal_(rng_),
                                           options_.start_offset_sigma_mm * normal_(rng_),
                                           options_.height_sigma_mm * normal_(rng_));
      headings_[slot] = StartHeading(slot);
    }
  }
  heading_checked_ = motion_heading_.has_value();
  start_heading_.reset();
  facing_frames_ = 0;
  lost_run_ = 0;
  have_previous_root_ = have_velocity_ = false;
}

void Tracker::PredictParticles() {
  const GaussianMixture& mixture = model_.Root().Mixture();
  // Membership of every current sample, and the likelihood of the next pose
  // belonging to each Gaussian: L = A^T (M f).
  for (int i = 0; i < n_; ++i) mixture.Membership(coords_.col(i), memberships_.col(i));
  weighted_membership_.noalias() = memberships_ * fitness_.head(n_);
  const Eigen::MatrixXd& transition_t = facing_against_motion_ ? reverse_transition_t_ : transition_t_;
  next_state_.noalias() = transition_t * weighted_membership_;

  // n - recovery samples by fitness (systematic resampling).
  const int resampled = n_ - recovery_;
  next_prior_.head(resampled).setOnes();
  cumulative_[0] = fitness_[0];
  for (int i = 1; i < n_; ++i) cumulative_[i] = cumulative_[i - 1] + fitness_[i];
  const double total = cumulative_[n_ - 1];
  const double start = uniform_(rng_);
  const bool heading_moves = HeadingIsEstimated();
  for (int s = 0; s < resampled; ++s) {
    const int i = SearchCumulative(cumulative_, n_, total * (start + s) / resampled);
    // Current cluster k' ~ p(k' | r_i), next cluster j ~ a_k'j.
    const int from = SampleCategorical(memberships_.col(i));
    const int to = SampleCategorical(transition_t.col(from));
    auto r = next_coords_.col(s);
    r = coords_.col(i);
    if (options_.hmm_drift && to != from) r += mixture.Mean(to) - mixture.Mean(from);
    if (options_.momentum > 0 && have_velocity_) r += options_.momentum * velocity_.head(dims_);
    for (int d = 0; d < dims_; ++d) z_[d] = normal_(rng_);
    r.noalias() += options_.diffusion * (mixture.CholeskyFactor(to) * z_.head(dims_));
    next_offsets_.col(s) = offsets_.col(i) + Eigen::Vector3d(options_.offset_sigma_mm * normal_(rng_),
                                                             options_.offset_sigma_mm * normal_(rng_),
                                                             options_.height_sigma_mm * normal_(rng_));
    double heading = headings_[i];
    if (heading_moves) {
      if (motion_heading_ && motion_heading_exact_ && !facing_undecided_)
        heading += options_.heading_motion_pull * WrapAngle(FacingTarget() - heading);
      heading += options_.heading_sigma_rad * normal_(rng_);
    }
    next_headings_[s] = WrapAngle(heading);
  }

  // Recovery: one sample from each Gaussian (or from the most likely next ones).
  int slot = resampled;
  if (recovery_ == k_) {
    for (int c = 0; c < k_; ++c) DrawRecoverySample(c, slot++);
  } else if (recovery_ > 0) {
    std::vector<int>& order = component_order_;
    order.resize(k_);
    for (int c = 0; c < k_; ++c) order[c] = c;
    std::partial_sort(order.begin(), order.begin() + recovery_, order.end(),
                      [&](int a, int b) { return next_state_[a] > next_state_[b]; });
    for (int rank = 0; rank < recovery_; ++rank) DrawRecoverySample(order[rank], slot++);
  }
  coords_.swap(next_coords_);
  offsets_.swap(next_offsets_);
  headings_.swap(next_headings_);
  prior_.swap(next_prior_);
}

void Tracker::DrawRecoverySample(int component, int slot) {
  // Its prior: how likely the HMM makes its Gaussian next, relative to uniform.
  next_prior_[slot] = std::clamp(k_ * next_state_[component] / next_state_.sum(), options_.recovery_prior_floor, 1.0);
  auto r = next_coords_.col(slot);
  model_.Root().Mixture().Sample(component, rng_, r);
  next_offsets_.col(slot) = estimate_offset_ + Eigen::Vector3d(2 * options_.offset_sigma_mm * normal_(rng_),
                                                               2 * options_.offset_sigma_mm * normal_(rng_),
                                                               options_.height_sigma_mm * normal_(rng_));
  double heading = estimate_heading_;
  if (HeadingIsEstimated()) heading += 3 * options_.heading_sigma_rad * normal_(rng_);
  next_headings_[slot] = WrapAngle(heading);
}

int Tracker::SampleCategorical(const Eigen::Ref<const Eigen::VectorXd>& probabilities) {
  const int size = static_cast<int>(probabilities.size());
  double sum = 0;
  for (int c = 0; c < size; ++c) component_cumulative_[c] = sum += probabilities[c];
  return SearchCumulative(component_cumulative_, size, uniform_(rng_) * sum);
}

double Tracker::ComputeFitness(int count) {
  auto costs = costs_.head(count);
  auto fitness = fitness_.head(count);
  double min_cost = INFINITY;
  for (int i = 0; i < count; ++i) min_cost = std::min(min_cost, costs[i]);
  info_.min_cost = min_cost;
  if (!std::isfinite(min_cost)) {  // nothing scored a finite weight: uniform
    fitness.setConstant(1.0 / count);
    info_.effective_samples = count;
    return INFINITY;
  }
  auto fitness_for = [&](double c) {
    for (int i = 0; i < count; ++i) fitness[i] = std::isfinite(costs[i]) ? std::exp(-(costs[i] - min_cost) / c) : 0.0;
    const double sum = fitness.sum();
    fitness /= sum;
    return 1.0 / fitness.squaredNorm();  // effective sample size
  };
  double c = 0;
  switch (options_.fitness_scale) {
    case FitnessScale::Fixed: c = options_.c_fixed; break;
    case FitnessScale::Spread: {
      int finite = 0;
      for (int i = 0; i < count; ++i)
        if (std::isfinite(costs[i])) sorted_costs_[finite++] = costs[i];
      c = options_.c_spread * (MedianInPlace({sorted_costs_.data(), static_cast<size_t>(finite)}) - min_cost);
      break;
    }
    case FitnessScale::TargetEss: {
      // ESS grows with C: bisect on log C between the smallest and largest gaps.
      const double target = std::max(1.0, options_.c_target_ess * count);
      double spread = 0;
      for (int i = 0; i < count; ++i)
        if (std::isfinite(costs[i])) spread = std::max(spread, costs[i] - min_cost);
      double lo = std::log(std::max(spread, 1e-12) * 1e-6), hi = std::log(std::max(spread, 1e-12) * 1e3);
      for (int iteration = 0; iteration < 40; ++iteration) {
        const double mid = 0.5 * (lo + hi);
        (fitness_for(std::exp(mid)) < target ? lo : hi) = mid;
      }
      c = std::exp(hi);
      break;
    }
  }
  if (!(c > 0)) {  // all weights equal: every sample is as good
    fitness.setConstant(1.0 / count);
    info_.effective_samples = count;
    return 0;
  }
  info_.effective_samples = fitness_for(c);
  return c;
}

void Tracker::WeighParticles(PoseScorer& scorer) {
  for (int i = 0; i < n_; ++i) {
    model_.PoseFromRoot(coords_.col(i), scratch_pose_);
    ModelPoseToWorld(scratch_pose_, offsets_.col(i), headings_[i], candidates_[i]);
  }
  scorer.RootScorer().Score(std::span<const Pose>(candidates_.data(), n_), std::span<double>(costs_.data(), n_));
  info_.scored += n_;
  info_.fitness_c = ComputeFitness(n_);
  if (options_.recovery_prior_floor < 1) {
    auto fitness = fitness_.head(n_);
    fitness.array() *= prior_.array();
    fitness /= fitness.sum();
  }
}

void Tracker::EstimateFromParticles() {
  auto fitness = estimate_weights_.head(n_);
  fitness = fitness_.head(n_);
  if (options_.mode_estimate) {
    // Only the mode the best sample is in: fitness x a Gaussian kernel of one
    // cluster-sigma (Mahalanobis, in the best sample's most probable Gaussian)
    // around the best sample, so two poses that both fit (which leg is in front,
    // seen from the side) are not averaged into a third that fits neither.
    const GaussianMixture& mixture = model_.Root().Mixture();
    int best = 0;
    for (int i = 1; i < n_; ++i)
      if (fitness_[i] > fitness_[best]) best = i;
    auto membership = membership_.head(k_);
    mixture.Membership(coords_.col(best), membership);
    int cluster = 0;
    membership.maxCoeff(&cluster);
    const auto factor = mixture.CholeskyFactor(cluster).triangularView<Eigen::Lower>();
    z_.resize(dims_);
    for (int i = 0; i < n_; ++i) {
      z_ = coords_.col(i) - coords_.col(best);
      factor.solveInPlace(z_);
      fitness[i] *= std::exp(-0.5 * z_.squaredNorm() / (options_.mode_kernel_sigmas * options_.mode_kernel_sigmas));
    }
    fitness /= fitness.sum();
    z_.resize(kMaxModelDims);
  }
  sample_.resize(dims_);
  sample_.noalias() = coords_ * fitness;
  model_.PoseFromRoot(sample_, estimate_model_);
  estimate_offset_ = offsets_ * fitness;
  double sin_sum = 0, cos_sum = 0;
  for (int i = 0; i < n_; ++i) {
    sin_sum += fitness[i] * std::sin(headings_[i]);
    cos_sum += fitness[i] * std::cos(headings_[i]);
  }
  estimate_heading_ = std::atan2(sin_sum, cos_sum);
}

void Tracker::UpdateVelocity() {
  // Smoothed velocity of the root estimate in the eigenspace (per frame).
  if (have_previous_root_) {
    const auto step = sample_.head(dims_) - previous_root_.head(dims_);
    if (have_velocity_)
      velocity_.head(dims_) = 0.5 * velocity_.head(dims_) + 0.5 * step;
    else
      velocity_.head(dims_) = step;
    have_velocity_ = true;
  }
  previous_root_.head(dims_) = sample_.head(dims_);
  have_previous_root_ = true;
}

void Tracker::RefinePart(int node_index, PoseScorer& scorer, int pass) {
  const bool local = pass > 0;
  const double local_scale = options_.part_local_scale * std::pow(0.5, std::max(0, pass - 1));
  const ModelNode& node = model_.Node(node_index);
  const GaussianMixture& mixture = node.Mixture();
  const int dims = node.Dims(), components = mixture.Components();
  Eigen::MatrixXd& samples = part_coords_[node_index];
  const int count = options_.part_samples + 1;

  // The estimate projected into the node's eigenspace, and its membership per cluster.
  auto projected = samples.col(0);
  node.ProjectPose(estimate_model_, projected);
  auto membership = membership_.head(components);
  mixture.Membership(projected, membership);
  // Samples per cluster in proportion to the membership (systematic allocation).
  double sum = 0;
  for (int c = 0; c < components; ++c) component_cumulative_[c] = sum += membership[c];
  const double start = uniform_(rng_);
  for (int s = 0; s < options_.part_samples; ++s) {
    const int c = SearchCumulative(component_cumulative_, components, sum * (start + s) / options_.part_samples);
    auto r = samples.col(s + 1);
    if (options_.part_sampling == PartSampling::Cluster && !local) {
      mixture.Sample(c, rng_, r);
    } else {
      for (int d = 0; d < dims; ++d) z_[d] = normal_(rng_);
      r = projected;
      r.noalias() += local_scale * (mixture.CholeskyFactor(c) * z_.head(dims));
    }
  }
  WeighPartSamples(node, samples, count, scorer);
  ComputeFitness(count);
  sample_.resize(dims);
  sample_.noalias() = samples.leftCols(count) * fitness_.head(count);
  node.ReconstructIntoPose(sample_, estimate_model_);
}

// The first `count` columns of `samples` (coordinates in `node`'s eigenspace), each
// composed into the whole-body estimate and placed, weighed as whole bodies into costs_.
void Tracker::WeighPartSamples(const ModelNode& node, const Eigen::MatrixXd& samples, int count, PoseScorer& scorer) {
  for (int s = 0; s < count; ++s) {
    scratch_pose_ = estimate_model_;
    node.ReconstructIntoPose(samples.col(s), scratch_pose_);
    ModelPoseToWorld(scratch_pose_, estimate_offset_, estimate_heading_, candidates_[s]);
  }
  scorer.Score(std::span<const Pose>(candidates_.data(), count), std::span<double>(costs_.data(), count));
  info_.scored += count;
}

// Beyond the paper: a deterministic pattern search from the refined estimate in
// the part's eigenspace. The centre r and its 2 d neighbours r +- h_k e_k, with
// h_k = polish_step * sqrt(lambda_k) (the training spread along eigen axis k),
// are weighed in one batch; the best neighbour becomes the centre, or, when the
// centre is best, every step halves. The cluster samples find the right basin;
// this finds its bottom, which a fitness-weighted mean of a few samples misses.
void Tracker::PolishPart(int node_index, PoseScorer& scorer) {
  const ModelNode& node = model_.Node(node_index);
  const int dims = node.Dims(), count = 2 * dims + 1;
  Eigen::MatrixXd& samples = part_coords_[node_index];
  auto centre = samples.col(0);
  node.ProjectPose(estimate_model_, centre);
  ModelVector steps = options_.polish_step * node.Space().Eigenvalues().cwiseMax(0).cwiseSqrt();  // no heap
  for (int iteration = 0; iteration < options_.polish_iterations; ++iteration) {
    for (int k = 0; k < dims; ++k) {
      samples.col(1 + 2 * k) = centre;
      samples(k, 1 + 2 * k) += steps[k];
      samples.col(2 + 2 * k) = centre;
      samples(k, 2 + 2 * k) -= steps[k];
    }
    WeighPartSamples(node, samples, count, scorer);
    int best = 0;
    costs_.head(count).minCoeff(&best);  // the first of equal minima: the centre wins ties
    if (best == 0)
      steps *= 0.5;
    else
      centre = samples.col(best);
  }
  node.ReconstructIntoPose(centre, estimate_model_);
}

// The same pattern search over the placement: offset x, y, z and the heading.
void Tracker::PolishPlacement(PoseScorer& scorer) {
  const bool heading_moves = HeadingIsEstimated();
  Eigen::Vector4d steps(options_.offset_sigma_mm, options_.offset_sigma_mm, options_.height_sigma_mm,
                        heading_moves ? options_.heading_sigma_rad : 0.0);
  auto& offsets = placement_offsets_;
  auto& headings = placement_headings_;
  for (int iteration = 0; iteration < options_.polish_iterations; ++iteration) {
    for (int s = 0; s < kPlacementPolishCandidates; ++s) {
      offsets.col(s) = estimate_offset_;
      headings[s] = estimate_heading_;
      if (s == 0) continue;
      const int axis = (s - 1) / 2;
      const double step = (s % 2 == 1 ? 1.0 : -1.0) * steps[axis];
      if (axis < 3)
        offsets(axis, s) += step;
      else
        headings[s] = WrapAngle(headings[s] + step);
      ModelPoseToWorld(estimate_model_, offsets.col(s), headings[s], candidates_[s]);
    }
    ModelPoseToWorld(estimate_model_, offsets.col(0), headings[0], candidates_[0]);
    scorer.Score(std::span<const Pose>(candidates_.data(), kPlacementPolishCandidates),
                 std::span<double>(costs_.data(), kPlacementPolishCandidates));
    info_.scored += kPlacementPolishCandidates;
    int best = 0;
    costs_.head(kPlacementPolishCandidates).minCoeff(&best);
    if (best == 0) {
      steps *= 0.5;
    } else {
      estimate_offset_ = offsets.col(best);
      estimate_heading_ = headings[best];
    }
  }
}

void Tracker::Polish(PoseScorer& scorer) {
  PolishPlacement(scorer);
  if (options_.levels == TrackLevels::All)
    for (int node = 1; node < model_.NodeCount(); ++node) PolishPart(node, scorer);
}

void Tracker::RefinePlacement(PoseScorer& scorer) {
  const int count = options_.placement_samples + 1;
  auto& offsets = placement_offsets_;
  auto& headings = placement_headings_;
  const bool heading_moves = HeadingIsEstimated();
  for (int s = 0; s < count; ++s) {
    offsets.col(s) = estimate_offset_;
    headings[s] = estimate_heading_;
    if (s == 0) continue;  // the estimate itself
    offsets.col(s) += Eigen::Vector3d(options_.offset_sigma_mm * normal_(rng_), options_.offset_sigma_mm * normal_(rng_),
                                      options_.height_sigma_mm * normal_(rng_));
    if (heading_moves) headings[s] = WrapAngle(headings[s] + options_.heading_sigma_rad * normal_(rng_));
  }
  for (int s = 0; s < count; ++s) ModelPoseToWorld(estimate_model_, offsets.col(s), headings[s], candidates_[s]);
  scorer.Score(std::span<const Pose>(candidates_.data(), count), std::span<double>(costs_.data(), count));
  info_.scored += count;
  ComputeFitness(count);
  auto fitness = fitness_.head(count);
  estimate_offset_ = offsets.leftCols(count) * fitness;
  double sin_sum = 0, cos_sum = 0;
  for (int s = 0; s < count; ++s) {
    sin_sum += fitness[s] * std::sin(headings[s]);
    cos_sum += fitness[s] * std::cos(headings[s]);
  }
  estimate_heading_ = std::atan2(sin_sum, cos_sum);
}

void Tracker::StartAndWeigh(PoseScorer& scorer) {
  StartParticles();
  WeighParticles(scorer);
  for (int round = 0; round < options_.start_iterations; ++round) {
    EstimateFromParticles();
    PredictParticles();
    WeighParticles(scorer);
  }
  info_.started = true;
}

bool Tracker::TestFacing(PoseScorer& scorer, double cost_scale) {
  if (options_.facing_test_interval <= 0 || !HeadingIsEstimated()) return false;
  // The motion turned against the facing: the person turned around or walks backwards. Until
  // the test says which, no pull (it would turn the figure through a frontal view) and a test
  // every frame.
  const bool reversed = motion_heading_ && motion_heading_exact_ &&
                        std::abs(WrapAngle(FacingTarget() - estimate_heading_)) > kPi / 2;
  if (reversed && !facing_undecided_) facing_evidence_ = 0;
  facing_undecided_ = reversed;
  if (!facing_undecided_ && ++facing_frames_ < options_.facing_test_interval) return false;
  facing_frames_ = 0;
  // Every Gaussian's mean at the estimate's placement, facing as estimated and turned around.
  const GaussianMixture& mixture = model_.Root().Mixture();
  const double turned = WrapAngle(estimate_heading_ + kPi);
  for (int c = 0; c < k_; ++c) {
    model_.PoseFromRoot(mixture.Mean(c), scratch_pose_);
    ModelPoseToWorld(scratch_pose_, estimate_offset_, estimate_heading_, candidates_[c]);
    ModelPoseToWorld(scratch_pose_, estimate_offset_, turned, candidates_[k_ + c]);
  }
  scorer.Score(std::span<const Pose>(candidates_.data(), 2 * k_), std::span<double>(costs_.data(), 2 * k_));
  info_.scored += 2 * k_;
  const double kept_cost = costs_.head(k_).minCoeff(), turned_cost = costs_.segment(k_, k_).minCoeff();
  info_.facing_tested = true;
  if (!std::isfinite(kept_cost) || !std::isfinite(turned_cost)) return false;
  const double scale = cost_scale > 0 ? cost_scale : 1.0;
  // Evidence for the facing kept is capped at the threshold, so that a change shows within a few tests.
  facing_evidence_ = std::max(-options_.facing_flip_evidence,
                              options_.facing_evidence_decay * facing_evidence_ + (kept_cost - turned_cost) / scale);
  info_.facing_evidence = facing_evidence_;
  if (facing_undecided_ && facing_evidence_ <= -options_.facing_flip_evidence) {
    // Still facing the same way: it is the motion that turned (walking backwards, or forward again).
    facing_against_motion_ = !facing_against_motion_;
    facing_undecided_ = false;
    return false;
  }
  if (facing_evidence_ <= options_.facing_flip_evidence) return false;
  // Turn around: the particles restart facing the other way (when the motion had turned too,
  // the person turned with it: the facing relative to the motion stays).
  facing_evidence_ = 0;
  if (motion_heading_ && !facing_undecided_) facing_against_motion_ = !facing_against_motion_;
  facing_undecided_ = false;
  start_heading_ = turned;
  info_.facing_flipped = true;
  return true;
}

TrackerFrame Tracker::Step(const FrameObservation& observation, PoseScorer& scorer) {
  ++frame_;
  info_ = {};
  TrackerFrame out;
  if (!observation.person) {
    started_ = false;
    lost_run_ = 0;
    cue_history_.clear();
    motion_heading_.reset();
    facing_against_motion_ = facing_undecided_ = false;
    facing_evidence_ = 0;
    out.status = TrackStatus::NoPerson;
    out.stature_mm = StatureMm();
    return out;
  }
  UpdateStature(observation);
  out.stature_mm = StatureMm();
  scale_ = out.stature_mm / model_stature_mm_;
  if (shape_applied_) lengths_ = PersonBoneLengths();
  if (shape_applied_ && !widths_sent_ && scorer.ScoresShape()) {
    scorer.SetWidthScales(shape_.widths);
    if (&scorer.RootScorer() != &scorer) scorer.RootScorer().SetWidthScales(shape_.widths);
    widths_sent_ = true;
  }
  if (observation.origin_mm) cue_ = *observation.origin_mm;
  motion_heading_exact_ = observation.origin_has_depth;

  if (!started_) {
    StartAndWeigh(scorer);
    started_ = true;
  } else {
    if (motion_heading_ && !heading_checked_ && HeadingIsEstimated()) {
      // The first motion heading: re-seed the headings when the particles settled on another direction.
      heading_checked_ = true;
      const double target = FacingTarget();
      if (std::abs(WrapAngle(estimate_heading_ - target)) > options_.heading_reseed_rad) {
        for (int i = 0; i < n_; ++i)
          headings_[i] = WrapAngle(target + options_.start_heading_sigma_rad * normal_(rng_));
        estimate_heading_ = target;
      }
    }
    PredictParticles();
    WeighParticles(scorer);
  }
  EstimateFromParticles();
  if (!info_.started && TestFacing(scorer, observation.cost_scale)) {
    StartAndWeigh(scorer);  // turned around: the poses too, not only the headings
    EstimateFromParticles();
  }
  UpdateVelocity();
  ModelPoseToWorld(estimate_model_, estimate_offset_, estimate_heading_, out.root_only);
  if (options_.placement_samples > 0) RefinePlacement(scorer);
  if (options_.levels == TrackLevels::All)
    for (int pass = 0; pass < options_.refine_passes; ++pass)
      for (int node = 1; node < model_.NodeCount(); ++node) RefinePart(node, scorer, pass);
  if (options_.polish_iterations > 0) Polish(scorer);

  const double scale = observation.cost_scale > 0 ? observation.cost_scale : 1.0;
  Pose& world = candidates_[0];
  ModelPoseToWorld(estimate_model_, estimate_offset_, estimate_heading_, world);
  scorer.Score(std::span<const Pose>(candidates_.data(), 1), std::span<double>(costs_.data(), 1));
  info_.scored += 1;
  info_.estimate_cost = costs_[0];
  out.confidence = std::clamp(1.0 - info_.estimate_cost / scale, 0.0, 1.0);
  if (!std::isfinite(out.confidence)) out.confidence = 0;
  out.pose = world;
  out.normalised = normalised_scratch_;
  out.pelvis = world.col(J(Joint::Pelvis));
  out.heading = estimate_heading_;
  out.facing_against_motion = facing_against_motion_;
  if (out.confidence < options_.lost_confidence) {
    out.status = TrackStatus::Lost;
    if (++lost_run_ >= options_.lost_frames_to_restart) started_ = false;
  } else {
    out.status = TrackStatus::Ok;
    lost_run_ = 0;
  }
  if (out.status == TrackStatus::Ok) UpdateShape(world, scorer);
  out.info = info_;
  UpdateMotionHeading(out.pelvis.head<2>());
  return out;
}

void Tracker::SetShape(const PersonShape& shape) {
  shape_ = ClampShape(shape);
  shape_applied_ = shape_given_ = true;
  widths_sent_ = false;
  lengths_ = PersonBoneLengths();
}

BoneLengths Tracker::ReferenceBoneLengths() const {
  BoneLengths reference = model_lengths_;
  const double scale = StatureMm() / model_stature_mm_;
  for (double& length : reference) length *= scale;
  return reference;
}

BoneLengths Tracker::PersonBoneLengths() const {
  return shape_applied_ ? ShapeBoneLengths(ReferenceBoneLengths(), shape_) : ReferenceBoneLengths();
}

// Keeps the frame for the shape estimate; a full window estimates (or refines) the shape.
void Tracker::UpdateShape(const Pose& world, PoseScorer& scorer) {
  if (options_.shape_frames <= 0 || shape_given_ || model_.View() != ModelView::ThreeD || !scorer.ScoresShape())
    return;
  if (shape_windows_ > 0 && options_.shape_refine_iterations <= 0) return;
  scorer.KeepObservation(shape_fill_);
  shape_window_[shape_fill_] = world;
  if (++shape_fill_ < options_.shape_frames) return;
  EstimateShapeFromWindow(scorer);
}

bool Tracker::EstimateShapeNow(PoseScorer& scorer, int min_frames) {
  if (shape_given_ || shape_fill_ < std::max(1, min_frames) || !scorer.ScoresShape()) return false;
  EstimateShapeFromWindow(scorer);
  return true;
}

void Tracker::SetEstimatedShape(const PersonShape& shape, int windows, long frames_used) {
  shape_ = ClampShape(shape);
  shape_applied_ = true;
  shape_given_ = false;
  shape_windows_ = windows;
  shape_frames_used_ = frames_used;
  shape_fill_ = 0;
  widths_sent_ = false;
  lengths_ = PersonBoneLengths();
}

void Tracker::EstimateShapeFromWindow(PoseScorer& scorer) {
  const int count = shape_fill_;
  shape_fill_ = 0;
  ShapeEstimateOptions estimate;
  estimate.iterations = shape_windows_ == 0 ? options_.shape_iterations : options_.shape_refine_iterations;
  estimate.keep_feet = options_.ground_contact;
  if (shape_windows_ > 0) {  // around the current shape: smaller first steps
    estimate.length_step *= 0.5;
    estimate.width_step *= 0.5;
  }
  const ShapeEstimateResult result =
      EstimateShape(ReferenceBoneLengths(), std::span<const Pose>(shape_window_.data(), count),
                    std::span<const int>(shape_slots_.data(), count), shape_, scorer, estimate);
  LogVerbose("shape window " + std::to_string(shape_windows_ + 1) + ": " + std::to_string(result.frames_used) + " of " +
             std::to_string(count) + " frames, silhouette mismatch " + std::to_string(result.start_cost) + " -> " +
             std::to_string(result.cost) + " pixels");
  if (shape_windows_ == 0) {
    shape_ = result.shape;
  } else {
    const double weight = std::max(kMinShapeRefineWeight, 1.0 / (shape_windows_ + 1));
    for (int p = 0; p < kShapeParameters; ++p)
      ShapeParameter(shape_, p) += weight * (ShapeParameter(result.shape, p) - ShapeParameter(shape_, p));
    shape_ = ClampShape(shape_);
  }
  ++shape_windows_;
  shape_frames_used_ += result.frames_used;
  shape_applied_ = true;
  widths_sent_ = false;
  lengths_ = PersonBoneLengths();
  info_.shape_updated = true;
}

}  // namespace hdtrack
