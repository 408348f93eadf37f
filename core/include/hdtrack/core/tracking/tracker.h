#pragma once
// The tracker of paper section 3: condensation in the root eigenspace guided by
// the root HMM, then refinement of each body part in its own node's eigenspace.
//
// Particle state: root eigen coordinates r (the pose), plus what the paper takes
// from the blob and we refine (beyond the paper): the pelvis offset from the
// frame's origin cue (x, y on the ground, z above ground contact) and the
// heading (yaw). A particle's world pose is
//   normalised = scale * Reconstruct(r)            (pelvis at 0, facing +x)
//   pelvis     = cue + offset, pelvis z = offset z - min_feet(normalised z)
//                (feet on the ground; without ground contact: cue z + offset z)
//   world      = PlacePose(normalised, pelvis, heading)
// with scale = stature / model stature.
//
// One frame (Step):
//  1. Start (first frame, after no_person, or after being lost): n/k samples
//     from each of the k root Gaussians (the remainder to the heaviest),
//     offsets around the cue, headings around the motion heading when known,
//     else spread over the full circle.
//     Then: n - k samples drawn by fitness (systematic resampling); each picks
//     a current cluster k' ~ p(k'|r_i) (GMM membership) and a next cluster
//     j ~ a_k'j (HMM transitions), so the samples are allocated to the
//     Gaussians in proportion to sum_i f_i sum_k p(k|r_i) a_kj, the likelihood
//     of the next pose belonging to each Gaussian; a sample moving from k' to j
//     drifts by mu_j - mu_k', and every sample diffuses by diffusion * L_j z
//     (Sigma_j = L_j L_j^T, z standard normal). Plus one recovery sample drawn
//     from each Gaussian (when n < 2k, from the min(k, n/4) Gaussians most
//     likely next).
//  2. Weights w_i from the PoseScorer; fitness f_i = exp(-w_i / C), normalised.
//     How C is chosen (FitnessScale), per frame from the spread of the weights
//     so that the fitness contrast is the same whatever the image size or the
//     weight's units:
//       TargetEss (default): the C whose effective sample size 1 / sum f_i^2
//         is c_target_ess * n (bisection on log C; 5 % of the samples carry
//         the estimate: measured best on landmark tracking, 0.05-0.2 similar);
//       Spread: C = c_spread * (median(w) - min(w));
//       Fixed: C = c_fixed, the paper's constant.
//     Fitness is computed as exp(-(w_i - w_min) / C): the same after
//     normalisation, and never underflows to all zeros.
//  3. Estimate: fitness-weighted mean of r, offsets and (circular) heading.
//  4. Placement refinement (beyond the paper, placement_samples > 0): offsets
//     and headings drawn around the estimate with the per-frame diffusion
//     spreads, weighed with the estimated pose, fitness-weighted mean.
//  5. Refinement (levels All): for each part node in order, the estimate's
//     part joints projected into the node's eigenspace, membership per cluster,
//     part_samples samples drawn from the clusters in proportion to it (plus
//     the unrefined estimate itself), each composed into the whole-body
//     estimate and weighed as a whole body, fitness-weighted mean; the refined
//     part is composed back before the next part.
//  6. Status: the refined estimate is scored; confidence = 1 - w / cost_scale
//     (clamped to [0, 1]; cost_scale = the observation's "cost of explaining
//     nothing"). Below lost_confidence the frame is `lost`; lost_frames_to_restart
//     lost frames in a row restart the particles. A frame the observation marks
//     as without a person is `no_person` and the next one with a person starts afresh.
//
// Heading (beyond the paper): the direction in which the person moves (the
// estimated pelvis, placed around the origin cue; least-squares line over the
// last heading_window frames, once it has moved more than heading_motion_min_mm) centres the headings of starting and recovery
// samples, and re-seeds the particles' headings once when it disagrees with the
// estimate by more than heading_reseed_rad; the particles refine it frame by frame,
// each frame pulled heading_motion_pull of the way toward the motion heading
// (a person walks where they face) — unless the silhouette says otherwise:
// Facing (beyond the paper): every facing_test_interval frames the root mixture's k
// means (every phase of the gait) are weighed at the estimate's placement, once at
// its heading and once turned by pi. The best cost of each, over the observation's
// cost scale, says which way the person faces whatever the gait phase; the
// difference (turned better: > 0) adds to an evidence decaying by
// facing_evidence_decay per test. Above facing_flip_evidence the particles restart
// turned around, and the facing relative to the motion flips: facing against it
// (walking backwards) the motion pull goes toward the motion heading + pi and the
// root HMM's transitions run backwards (the time-reversed chain: the walk played
// backward). When the motion heading turns more than 90 degrees from the estimate
// (turned around, or walking backwards?) the pull stops and the test runs every
// frame with a fresh evidence until it decides: below -facing_flip_evidence the
// person still faces the same way and the facing relative to the motion flips;
// above it the particles turn around. The evidence for the facing kept is capped at
// -facing_flip_evidence so that a change shows within a few tests.
// Stature (beyond the paper): given, or the median of the observations'
// per-frame stature measurements over the first stature_frames frames.
// Shape (beyond the paper, core/body/person_shape.h): with a scorer that ScoresShape, the
// first shape_frames frames tracked ok are kept with their observations and the person's
// proportions and widths estimated from them (core/tracking/shape_estimate.h); from then on
// every candidate is retargeted to the person's bone lengths before it is placed (so the
// output poses have them) and drawn with their widths. Each further window of shape_frames
// frames refines the estimate (shape_refine_iterations, 0 = no refinement), damped: the
// k-th window moves the shape 1 / (k + 1) of the way to its estimate, at least
// kMinShapeRefineWeight. A shape given with SetShape is applied from the first frame and not
// estimated.
//
// No allocation per particle: every buffer is sized in the constructor.
#include <Eigen/Core>
#include <cstdint>
#include <deque>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "hdtrack/core/body/person_shape.h"
#include "hdtrack/core/model/hierarchical_model.h"
#include "hdtrack/core/tracking/observation.h"
#include "hdtrack/core/tracking/pose_scorer.h"
#include "hdtrack/core/io/track_csv.h"

namespace hdtrack {

enum class TrackLevels { All, Root };
enum class FitnessScale { Spread, TargetEss, Fixed };
enum class PartSampling { Cluster, AroundEstimate };

struct TrackerOptions {
  int particles = 250;                 // n (paper: about 250)
  TrackLevels levels = TrackLevels::All;
  std::uint64_t seed = 1;
  int part_samples = 30;               // samples per part node in the refinement
  PartSampling part_sampling = PartSampling::Cluster;  // paper: from the clusters
  double part_local_scale = 0.3;       // AroundEstimate: estimate + scale * L_c z
  int refine_passes = 1;               // passes over the parts (paper: 1); later passes sample around
                                       // the estimate, the spread halving with each pass
  FitnessScale fitness_scale = FitnessScale::TargetEss;
  double c_spread = 0.25;              // Spread: C = c_spread * (median w - min w)
  double c_target_ess = 0.05;          // TargetEss: ESS = c_target_ess * n
  double c_fixed = 1000;               // Fixed: C
  double diffusion = 0.35;             // resampled: r += diffusion * L_j z
  bool hmm_drift = true;               // move by mu_j - mu_k on a transition k -> j
  // Beyond the paper: resampled samples also move by momentum x the root
  // estimate's smoothed velocity in the eigenspace (0 = off).
  double momentum = 0;
  // Estimate from the best sample's mode only (beyond the paper): fitness x a
  // Gaussian kernel (one cluster-sigma) around the best sample. false: the
  // paper's weighted mean of all samples.
  bool mode_estimate = false;
  double mode_kernel_sigmas = 1;       // the kernel's width in cluster sigmas
  // Recovery samples' fitness is multiplied by how likely the HMM makes their
  // Gaussian next relative to uniform, k L(j), clamped to [floor, 1] (beyond the
  // paper: a proper importance weight for samples not drawn from the dynamics,
  // so a pose that fits as well but is half a gait cycle away — the other leg in
  // front, seen from the side — does not take over). 1 = the paper (no prior).
  double recovery_prior_floor = 0.05;
  int start_iterations = 3;            // extra resample-and-weigh rounds on a starting frame
  // Position and heading (beyond the paper).
  double start_offset_sigma_mm = 120;  // spread of starting offsets from the cue, x and y
  double offset_sigma_mm = 10;         // per-frame diffusion of the offset, x and y
  double height_sigma_mm = 8;          // per-frame diffusion of the vertical offset
  double heading_sigma_rad = 0.03;     // per-frame diffusion of the heading
  double start_heading_sigma_rad = 0.2;  // around the motion heading when it is known
  bool ground_contact = true;          // pelvis height from the feet on z = 0
  bool estimate_heading = true;        // false: heading fixed at fixed_heading_rad
  double fixed_heading_rad = 0;
  double heading_motion_min_mm = 250;  // the cue must move this far to give a heading
  int heading_window = 15;             // frames of cue history for the motion heading
  double heading_reseed_rad = 0.5;     // re-seed headings when the first motion heading is this far off
  double heading_motion_pull = 0.1;    // per frame, headings move this share toward the motion heading
  int facing_test_interval = 5;        // frames between facing tests (0 = off: facing = motion)
  double facing_evidence_decay = 0.7;  // per test, the facing evidence keeps this share
  double facing_flip_evidence = 0.05;  // turn around when the evidence exceeds this (cost-scale units)
  // Placement refinement (beyond the paper): before the parts, samples of the
  // offset and heading around the estimate, weighed, fitness-weighted mean.
  int placement_samples = 15;          // 0 disables
  // Polish (beyond the paper): after the refinement, pattern-search iterations on
  // the placement and then on each part in its eigenspace (0 disables); the first
  // step is polish_step x the eigenspace's spread along each axis.
  int polish_iterations = 2;
  double polish_step = 0.5;
  // Stature (beyond the paper).
  double stature_mm = 0;               // 0: estimated from the observations
  int stature_frames = 10;
  double default_stature_mm = 1700;    // until a measurement arrives
  // Shape (beyond the paper): frames per estimation window (0 = no estimation: the model's
  // proportions and the renderer's default widths), iterations of the first estimate and of
  // each refinement (0 = estimated once).
  int shape_frames = 60;
  int shape_iterations = 12;
  int shape_refine_iterations = 3;
  // Lost / restart.
  double lost_confidence = 0.2;
  int lost_frames_to_restart = 3;

  // False with `why` naming the field and the rule it breaks (why may be null);
  // tracker_options.cpp. Every field can also be set by name (tracker_option_table.h).
  bool IsValid(std::string* why) const;
  void Check() const;  // throws Error with IsValid's reason (the Tracker's constructor calls it)
};

struct TrackerStepInfo {  // diagnostics
  double min_cost = 0, estimate_cost = 0, fitness_c = 0, effective_samples = 0;
  int scored = 0;     // PoseScorer candidates this frame
  bool started = false;  // particles (re)started this frame
  bool facing_tested = false;   // the facing test ran this frame
  double facing_evidence = 0;   // after it (> 0: turned around fits better)
  bool facing_flipped = false;  // and turned the particles around
  bool shape_updated = false;   // the person's shape was estimated or refined this frame
};

struct TrackerFrame {
  TrackStatus status = TrackStatus::NoPerson;
  std::optional<Pose> pose;     // world mm (empty for no_person)
  double confidence = 0;        // [0, 1], the CSV's fitness column
  Pose normalised = Pose::Zero();  // refined estimate in the body frame, mm (scaled)
  Pose root_only = Pose::Zero();   // the root estimate before refinement, world mm
  Eigen::Vector3d pelvis = Eigen::Vector3d::Zero();
  double heading = 0;
  bool facing_against_motion = false;  // the person faces away from where they move (walks backwards)
  double stature_mm = 0;
  TrackerStepInfo info;
};

// Direction (yaw) of a ground track: the least-squares line through the
// positions, oriented along the travel from the first to the last; empty when
// the travel is shorter than min_travel_mm.
std::optional<double> HeadingFromTrack(const std::deque<Eigen::Vector2d>& positions, double min_travel_mm);

// The smallest share of the way a refinement moves the shape toward its window's estimate.
inline constexpr double kMinShapeRefineWeight = 0.2;

class Tracker {
 public:
  Tracker(const HierarchicalModel& model, const TrackerOptions& options);

  TrackerFrame Step(const FrameObservation& observation, PoseScorer& scorer);
  void Restart() { started_ = false; }  // next frame starts afresh

  const TrackerOptions& Options() const { return options_; }
  double ModelStatureMm() const { return model_stature_mm_; }
  // Vertical extent of the landmarks (head centre to the lowest foot landmark)
  // as a share of stature, over the model's component means: turns a landmark
  // figure's height into a stature.
  double LandmarkHeightPerStature() const { return landmark_height_per_stature_; }
  double StatureMm() const;  // current (given or estimated)
  // The heading from the person's motion, when they have moved far enough.
  std::optional<double> MotionHeading() const { return motion_heading_; }
  // A walking direction known before tracking starts (e.g. from the origin cues
  // of the first frames, read ahead): starting samples are headed along it.
  // exact = false: only its sense along a parallel view is known.
  void SetMotionHeadingHint(double heading, bool exact = true);
  // The person faces against the motion heading (the facing test turned them around).
  bool FacingAgainstMotion() const { return facing_against_motion_; }

  // The person's shape: given (applied from the next frame, no estimation) or estimated.
  void SetShape(const PersonShape& shape);
  // A shape estimated before (e.g. by a first pass over the same frames): applied from the
  // next frame and refined as if it came from `windows` windows of this tracker.
  void SetEstimatedShape(const PersonShape& shape, int windows, long frames_used);
  // Estimates the shape now from the frames of the current window, when it holds at least
  // min_frames (and the shape is not given); true when it did.
  bool EstimateShapeNow(PoseScorer& scorer, int min_frames);
  const PersonShape& Shape() const { return shape_; }
  bool ShapeApplied() const { return shape_applied_; }
  bool ShapeGiven() const { return shape_given_; }
  int ShapeWindows() const { return shape_windows_; }     // estimation windows so far
  long ShapeFramesUsed() const { return shape_frames_used_; }  // frames the estimate weighed
  // The model's median bone lengths at the current stature, and the person's (the model's
  // when no shape is applied).
  BoneLengths ReferenceBoneLengths() const;
  BoneLengths PersonBoneLengths() const;

 private:
  void ModelPoseToNormalised(const Pose& model_pose, Pose& normalised) const;
  void ModelPoseToWorld(const Pose& model_pose, const Eigen::Vector3d& offset, double heading, Pose& world);
  void UpdateStature(const FrameObservation& observation);
  void UpdateMotionHeading(const Eigen::Vector2d& position);
  bool HeadingIsEstimated() const;
  double StartHeading(int index);
  // Where the headings are pulled: the motion heading, turned by pi when facing against it.
  double FacingTarget() const;
  // Start (or restart) the particles and weigh them, with the start iterations.
  void StartAndWeigh(PoseScorer& scorer);
  // The facing test (see the top of this file); true when it turned the particles around.
  bool TestFacing(PoseScorer& scorer, double cost_scale);
  void StartParticles();
  void PredictParticles();
  void DrawRecoverySample(int component, int slot);
  int SampleCategorical(const Eigen::Ref<const Eigen::VectorXd>& probabilities);
  void WeighParticles(PoseScorer& scorer);
  // Fitness of the first `count` entries of costs_ into fitness_; returns C.
  double ComputeFitness(int count);
  void EstimateFromParticles();
  void UpdateVelocity();
  void RefinePart(int node_index, PoseScorer& scorer, int pass);
  void RefinePlacement(PoseScorer& scorer);
  void WeighPartSamples(const ModelNode& node, const Eigen::MatrixXd& samples, int count, PoseScorer& scorer);
  void PolishPart(int node_index, PoseScorer& scorer);
  void PolishPlacement(PoseScorer& scorer);
  void Polish(PoseScorer& scorer);
  void UpdateShape(const Pose& world, PoseScorer& scorer);
  void EstimateShapeFromWindow(PoseScorer& scorer);
  static constexpr int kPlacementPolishCandidates = 9;  // centre and +- along x, y, z, heading

  const HierarchicalModel& model_;
  TrackerOptions options_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};

  int n_ = 0, k_ = 0, dims_ = 0, recovery_ = 0;
  double model_stature_mm_ = 0;
  double landmark_height_per_stature_ = 0.9;
  double scale_ = 1;
  bool started_ = false;
  int lost_run_ = 0;
  long frame_ = 0;
  double heading_phase_ = 0;

  // Observation state.
  Eigen::Vector3d cue_ = Eigen::Vector3d::Zero();
  std::deque<Eigen::Vector2d> cue_history_;  // estimated pelvis positions (x, y)
  std::optional<double> motion_heading_;
  bool motion_heading_exact_ = true;  // false: only its sense along the view is known
  bool heading_checked_ = false;
  bool facing_against_motion_ = false;
  bool facing_undecided_ = false;             // the motion turned against the facing: which changed?
  double facing_evidence_ = 0;
  int facing_frames_ = 0;                     // since the last facing test
  std::optional<double> start_heading_;       // a restart's heading (turned around), once
  std::vector<double> stature_samples_;
  double estimated_stature_mm_ = 0;

  // Particles (columns), double-buffered for resampling.
  Eigen::MatrixXd coords_, next_coords_;     // dims x n
  Eigen::Matrix3Xd offsets_, next_offsets_;  // 3 x n
  Eigen::VectorXd headings_, next_headings_;
  Eigen::VectorXd prior_, next_prior_;       // 1, or a recovery sample's HMM prior
  Eigen::Matrix3Xd placement_offsets_;
  Eigen::VectorXd placement_headings_;
  // Scoring batch (root particles, or one part's samples).
  Eigen::VectorXd costs_, fitness_, cumulative_, sorted_costs_, estimate_weights_;
  std::vector<Pose> candidates_;
  // HMM guidance.
  Eigen::MatrixXd transition_t_;             // A^T: column k = p(next | k)
  Eigen::MatrixXd reverse_transition_t_;     // the time-reversed chain's, for walking backwards
  Eigen::MatrixXd memberships_;              // k x n, p(cluster | sample)
  Eigen::VectorXd weighted_membership_, next_state_, membership_, component_cumulative_;
  std::vector<int> component_order_;
  ModelVector z_, sample_;
  ModelVector velocity_, previous_root_;  // root estimate's eigenspace velocity (momentum)
  bool have_velocity_ = false, have_previous_root_ = false;

  // Current estimate (model coordinates, unscaled) and its placement.
  Pose estimate_model_ = Pose::Zero();
  Eigen::Vector3d estimate_offset_ = Eigen::Vector3d::Zero();
  double estimate_heading_ = 0;
  Pose scratch_pose_ = Pose::Zero(), normalised_scratch_ = Pose::Zero();
  TrackerStepInfo info_;

  // Shape: the model's bone lengths (model scale), the person's shape and lengths (current
  // stature), the estimation window (poses; the scorer keeps the observations).
  BoneLengths model_lengths_{};
  PersonShape shape_;
  BoneLengths lengths_{};
  bool shape_applied_ = false, shape_given_ = false, widths_sent_ = false;
  int shape_windows_ = 0, shape_fill_ = 0;
  long shape_frames_used_ = 0;
  std::vector<Pose> shape_window_;
  std::vector<int> shape_slots_;

  // Refinement: per part node, its samples' eigen coordinates (dims x at least (part_samples + 1)).
  std::vector<Eigen::MatrixXd> part_coords_;
};

}  // namespace hdtrack
