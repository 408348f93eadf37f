#include "hdtrack/core/model/hierarchical_model.h"

#include <stdexcept>
#include <string>

#include "hdtrack/core/util/error.h"

namespace hdtrack {
namespace {

// SplitMix64 (Steele et al.): well-spread per-node seeds from one user seed.
std::uint64_t DeriveSeed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

void CheckOptions(const ModelOptions& o) {
  auto share_ok = [](double s) { return s > 0 && s <= 1; };
  if (!share_ok(o.root_energy)) throw Error("root energy " + std::to_string(o.root_energy) + " is not in (0, 1]");
  if (!share_ok(o.part_energy)) throw Error("part energy " + std::to_string(o.part_energy) + " is not in (0, 1]");
  if (o.clusters < 1) throw Error("clusters must be at least 1, got " + std::to_string(o.clusters));
  if (o.em_iterations < 0 || o.hmm_iterations < 0) throw Error("iteration counts must not be negative");
  if (o.dims != 2 && o.dims != 3) throw Error("dims must be 2 or 3, got " + std::to_string(o.dims));
  if (o.dims == 2 && o.view == ModelView::ThreeD) throw Error("a 2D model needs a view: side or front");
}

// The node vector [c_j0 ... c_j1 ...] of the given joints' first `coords` coordinates.
void GatherJoints(std::span<const int> joints, int coords, const Pose& pose, Eigen::Ref<Eigen::VectorXd> v) {
  for (std::size_t i = 0; i < joints.size(); ++i)
    v.segment(static_cast<Eigen::Index>(i) * coords, coords) = pose.col(joints[i]).head(coords);
}

}  // namespace

std::string_view ModelViewName(ModelView view) {
  switch (view) {
    case ModelView::ThreeD: return "3d";
    case ModelView::Side: return "side";
    case ModelView::Front: return "front";
  }
  return "?";
}

ModelView ParseModelView(std::string_view name) {
  if (name == "3d") return ModelView::ThreeD;
  if (name == "side") return ModelView::Side;
  if (name == "front") return ModelView::Front;
  throw Error("unknown view \"" + std::string(name) + "\" (expected side, front or 3d)");
}

Pose ProjectToView(const Pose& normalised, ModelView view) {
  Pose out = Pose::Zero();
  switch (view) {
    case ModelView::ThreeD: return normalised;
    case ModelView::Side:  // u = x (forward), v = z (up)
      out.row(0) = normalised.row(0);
      out.row(1) = normalised.row(2);
      return out;
    case ModelView::Front:  // u = y (the person's left), v = z (up)
      out.row(0) = normalised.row(1);
      out.row(1) = normalised.row(2);
      return out;
  }
  return out;
}

// ---------------------------------------------------------------- ModelNode

ModelNode::ModelNode(Part part, int coords_per_joint, Eigenspace space, GaussianMixture mixture)
    : part_(part), coords_per_joint_(coords_per_joint), space_(std::move(space)), mixture_(std::move(mixture)) {
  if (coords_per_joint_ != 2 && coords_per_joint_ != 3)
    throw std::invalid_argument("ModelNode: coordinates per joint must be 2 or 3");
  if (space_.InputDims() != VectorSize())
    throw std::invalid_argument("ModelNode " + std::string(Name()) + ": eigenspace input " +
                                std::to_string(space_.InputDims()) + " is not " + std::to_string(VectorSize()));
  if (mixture_.Dims() != space_.Dims())
    throw std::invalid_argument("ModelNode " + std::string(Name()) + ": mixture dimension " +
                                std::to_string(mixture_.Dims()) + " is not the eigenspace's " +
                                std::to_string(space_.Dims()));
}

void ModelNode::VectorFromPose(const Pose& pose, Eigen::Ref<Eigen::VectorXd> v) const {
  GatherJoints(Joints(), coords_per_joint_, pose, v);
}

void ModelNode::WriteVectorToPose(const Eigen::Ref<const Eigen::VectorXd>& v, Pose& pose) const {
  const std::span<const int> joints = Joints();
  for (std::size_t i = 0; i < joints.size(); ++i) {
    pose.col(joints[i]).head(coords_per_joint_) =
        v.segment(static_cast<Eigen::Index>(i) * coords_per_joint_, coords_per_joint_);
    if (coords_per_joint_ == 2) pose(2, joints[i]) = 0.0;
  }
}

void ModelNode::ProjectPose(const Pose& pose, Eigen::Ref<Eigen::VectorXd> coords) const {
  ModelVector v(VectorSize());
  VectorFromPose(pose, v);
  space_.Project(v, coords);
}

void ModelNode::ReconstructIntoPose(const Eigen::Ref<const Eigen::VectorXd>& coords, Pose& pose) const {
  ModelVector v(VectorSize());
  space_.Reconstruct(coords, v);
  WriteVectorToPose(v, pose);
}

// ---------------------------------------------------------- HierarchicalModel

HierarchicalModel::HierarchicalModel(std::vector<ModelNode> nodes, Hmm root_hmm, ModelView view,
                                     ModelProvenance provenance)
    : nodes_(std::move(nodes)), hmm_(std::move(root_hmm)), view_(view), provenance_(std::move(provenance)) {
  if (nodes_.size() != static_cast<std::size_t>(kNodeCount))
    throw std::invalid_argument("HierarchicalModel: " + std::to_string(nodes_.size()) + " nodes, expected " +
                                std::to_string(kNodeCount));
  for (int i = 0; i < kNodeCount; ++i) {
    if (nodes_[i].NodePart() != static_cast<Part>(i))
      throw std::invalid_argument("HierarchicalModel: node " + std::to_string(i) + " is " +
                                  std::string(nodes_[i].Name()) + ", expected " +
                                  std::string(PartName(static_cast<Part>(i))));
    if (nodes_[i].CoordsPerJoint() != CoordsPerJoint())
      throw std::invalid_argument("HierarchicalModel: node " + std::string(nodes_[i].Name()) +
                                  " has the wrong coordinates per joint for the view");
  }
  if (hmm_.States() != Root().Mixture().Components())
    throw std::invalid_argument("HierarchicalModel: HMM has " + std::to_string(hmm_.States()) +
                                " states, root mixture " + std::to_string(Root().Mixture().Components()) +
                                " components");
}

Pose HierarchicalModel::MeanPose() const {
  Pose pose = Pose::Zero();
  Root().WriteVectorToPose(Root().Space().Mean(), pose);
  return pose;
}

void HierarchicalModel::PoseFromRoot(const Eigen::Ref<const Eigen::VectorXd>& root_coords, Pose& pose) const {
  Root().ReconstructIntoPose(root_coords, pose);
}

Pose HierarchicalModel::ReconstructRootOnly(const Pose& pose) const {
  ModelVector coords(Root().Dims());
  Root().ProjectPose(pose, coords);
  Pose out = Pose::Zero();
  Root().ReconstructIntoPose(coords, out);
  return out;
}

Pose HierarchicalModel::ReconstructByParts(const Pose& pose) const {
  Pose out = Pose::Zero();
  for (int i = 1; i < NodeCount(); ++i) {
    const ModelNode& node = nodes_[i];
    ModelVector coords(node.Dims());
    node.ProjectPose(pose, coords);
    node.ReconstructIntoPose(coords, out);
  }
  return out;
}

HierarchicalModel HierarchicalModel::Train(const std::vector<TrainingClip>& clips, const ModelOptions& options,
                                           ModelTrainReport* report) {
  CheckOptions(options);
  const ModelView view = options.dims == 3 ? ModelView::ThreeD : options.view;
  const int coords = options.dims;

  ModelProvenance provenance;
  provenance.options = options;
  provenance.options.view = view;
  std::vector<Pose> poses;
  std::vector<long> root_frames;  // the poses of the clips that train the root and its HMM
  for (const TrainingClip& clip : clips) {
    provenance.sources.push_back({clip.source, static_cast<long>(clip.poses.size())});
    for (const Pose& p : clip.poses) {
      if (clip.trains_root) root_frames.push_back(static_cast<long>(poses.size()));
      poses.push_back(ProjectToView(p, view));
    }
  }
  const long frames = static_cast<long>(poses.size());
  if (frames < 2 || root_frames.size() < 2)
    throw Error("training needs at least 2 poses, got " + std::to_string(root_frames.size()) +
                (frames > static_cast<long>(root_frames.size()) ? " that train the root" : ""));

  ModelTrainReport local_report;
  ModelTrainReport& rep = report ? *report : local_report;
  rep = ModelTrainReport{};
  rep.frames = frames;

  std::vector<ModelNode> nodes;
  std::vector<Eigen::MatrixXd> root_coords_per_clip;
  for (int index = 0; index < kNodeCount; ++index) {
    const Part part = static_cast<Part>(index);
    const int joint_count = static_cast<int>(PartJoints(part).size());
    // The node's training matrix: one D-vector per pose.
    const bool root = part == Part::Root;
    const long count = root ? static_cast<long>(root_frames.size()) : frames;
    Eigen::MatrixXd samples(joint_count * coords, count);
    for (long k = 0; k < count; ++k)
      GatherJoints(PartJoints(part), coords, poses[root ? root_frames[k] : k], samples.col(k));
    Eigenspace space = Eigenspace::Fit(samples, root ? options.root_energy : options.part_energy);
    Eigen::MatrixXd projected(space.Dims(), count);
    for (long k = 0; k < count; ++k) space.Project(samples.col(k), projected.col(k));

    MixtureFitOptions fit;
    fit.components = options.clusters;
    fit.max_iterations = options.em_iterations;
    fit.tolerance = options.em_tolerance;
    fit.covariance_floor = options.covariance_floor;
    fit.seed = DeriveSeed(options.seed, static_cast<std::uint64_t>(index));
    NodeTrainReport node_report;
    GaussianMixture mixture = GaussianMixture::Fit(projected, fit, &node_report.mixture);

    node_report.name = std::string(PartName(part));
    node_report.input_dims = space.InputDims();
    node_report.dims = space.Dims();
    node_report.energy_kept = space.EnergyKept();
    node_report.components = mixture.Components();
    node_report.log_likelihood_per_sample = node_report.mixture.final_log_likelihood / static_cast<double>(count);
    rep.nodes.push_back(node_report);

    if (root) {
      long start = 0;
      for (const TrainingClip& clip : clips) {
        if (!clip.trains_root) continue;
        const long length = static_cast<long>(clip.poses.size());
        root_coords_per_clip.push_back(projected.middleCols(start, length));
        start += length;
      }
    }
    nodes.emplace_back(part, coords, std::move(space), std::move(mixture));
  }

  // Root HMM: states = root components, b_j fixed, log b_j(o_t) computed once.
  const GaussianMixture& root_mixture = nodes.front().Mixture();
  std::vector<Eigen::MatrixXd> log_b;
  for (const Eigen::MatrixXd& sequence : root_coords_per_clip)
    if (sequence.cols() > 0) log_b.push_back(LogObservations(root_mixture, sequence));
  Hmm hmm(root_mixture.Components());
  HmmTrainOptions hmm_options;
  hmm_options.max_iterations = options.hmm_iterations;
  hmm_options.tolerance = options.hmm_tolerance;
  rep.hmm = hmm.BaumWelch(log_b, hmm_options);

  return HierarchicalModel(std::move(nodes), std::move(hmm), view, std::move(provenance));
}

}  // namespace hdtrack
