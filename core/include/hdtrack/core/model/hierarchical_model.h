#pragma once
// The hierarchical model of valid poses and dynamics (paper section 2): a root
// node over the whole body and five part nodes (left leg, right leg, left arm,
// right arm, torso-and-head; skeleton.h PartJoints), each with its own PCA
// eigenspace and Gaussian mixture over its landmarks' coordinates, and at the
// root an HMM whose states are the root mixture's components.
//
// Poses given to the model are body-centred and heading-normalised (pelvis at
// the origin, facing +x, z up; see mocap.h). A node's vector stacks its joints'
// coordinates joint by joint: [x_j0 y_j0 z_j0 x_j1 ...] for a 3D model, so the
// root vector of a 3D model is the column-major flattening of the Pose.
//
// 2D models (paper section 4) are trained on parallel projections of the
// normalised poses onto a view plane; their poses hold (u, v, 0) per joint, in
// millimetres of the plane:
//   side view:  u = x (forward, the walking direction), v = z (up): the person
//               seen from their right-hand side (camera on −y looking along +y);
//   front view: u = y (the person's left), v = z (up): the person seen from in
//               front (camera on +x looking along −x), their left on the image right.
// A 2D node's vector is then [u_j0 v_j0 u_j1 v_j1 ...].
//
// Every per-particle call below is allocation-free and const (safe to call from
// several threads): vectors are caller buffers, ModelVector (stack storage,
// up to kMaxModelDims entries) is the intended type for them.
#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "hdtrack/core/model/eigenspace.h"
#include "hdtrack/core/model/hmm.h"
#include "hdtrack/core/model/mixture.h"
#include "hdtrack/core/body/skeleton.h"

namespace hdtrack {

// What a model's coordinates are: 3D, or a parallel projection (dims 2).
enum class ModelView { ThreeD, Side, Front };
std::string_view ModelViewName(ModelView view);  // "3d", "side", "front"
// Parses "side" / "front" / "3d"; throws hdtrack::Error naming the bad value.
ModelView ParseModelView(std::string_view name);

// The normalised 3D pose in a model's coordinates: unchanged for ThreeD, the
// view-plane projection (u, v, 0) per joint for Side and Front.
Pose ProjectToView(const Pose& normalised, ModelView view);

struct ModelOptions {
  double root_energy = 0.95;  // eigen-energy share kept at the root (paper: 90 %; 95 % and 80
                              // components track unseen walks better: docs/BENCHMARKS.md)
  double part_energy = 0.995;  // ... and in the part nodes (paper: 95 %; 99 % halves the held-out
                               // reconstruction error, 99.5 % lets the tracker reach unseen styles:
                               // docs/BENCHMARKS.md)
  int clusters = 80;          // mixture components per node (paper: 50)
  int em_iterations = 100;
  double em_tolerance = 1e-4;    // nats per sample
  double covariance_floor = 1e-3;  // share of each eigen-dimension's variance (mixture.h)
  int hmm_iterations = 20;
  double hmm_tolerance = 1e-5;  // nats per frame
  std::uint64_t seed = 1;
  int dims = 3;               // 3, or 2 for a model of a parallel projection
  ModelView view = ModelView::ThreeD;  // Side or Front when dims == 2
};

// One training clip: a walk's normalised poses in frame order. The HMM sees
// each clip as one observation sequence.
struct TrainingClip {
  std::string source;  // file it came from, recorded in the model
  PoseSequence poses;
  bool trains_root = true;  // false: only the part nodes learn from it (augment.h)
  int body = -1;            // which person's build it is (body_build.h AssignBodies); -1: not known
};

// Where a model came from, saved with it.
struct ModelProvenance {
  ModelOptions options;
  struct Source {
    std::string file;
    long frames = 0;
  };
  std::vector<Source> sources;
  // Import settings worth keeping (fps, mocap scale, mapping, ...), as text.
  std::map<std::string, std::string> import_settings;
};

// One node of the hierarchy: the joints it covers, its eigenspace and mixture.
class ModelNode {
 public:
  ModelNode() = default;
  ModelNode(Part part, int coords_per_joint, Eigenspace space, GaussianMixture mixture);

  Part NodePart() const { return part_; }
  std::string_view Name() const { return PartName(part_); }
  std::span<const int> Joints() const { return PartJoints(part_); }  // ascending Joint order
  int CoordsPerJoint() const { return coords_per_joint_; }           // 3, or 2 for a 2D model
  int VectorSize() const { return static_cast<int>(Joints().size()) * coords_per_joint_; }  // D
  int Dims() const { return space_.Dims(); }  // s, eigenspace dimensions kept
  const Eigenspace& Space() const { return space_; }
  const GaussianMixture& Mixture() const { return mixture_; }

  // The node's D-vector from a pose in model coordinates (v must have size D).
  void VectorFromPose(const Pose& pose, Eigen::Ref<Eigen::VectorXd> v) const;
  // Writes a D-vector back into this node's joints of `pose`, leaving the other
  // joints alone (for a 2D model row 2 of those joints is set to 0).
  void WriteVectorToPose(const Eigen::Ref<const Eigen::VectorXd>& v, Pose& pose) const;
  // Eigen coordinates r = Uᵀ(v − v̄) of the pose's joints (r has size Dims()).
  void ProjectPose(const Pose& pose, Eigen::Ref<Eigen::VectorXd> coords) const;
  // v = v̄ + U r written into this node's joints of `pose` (a part's
  // reconstruction composed into a whole-body pose).
  void ReconstructIntoPose(const Eigen::Ref<const Eigen::VectorXd>& coords, Pose& pose) const;

 private:
  Part part_ = Part::Root;
  int coords_per_joint_ = 3;
  Eigenspace space_;
  GaussianMixture mixture_;
};

struct NodeTrainReport {
  std::string name;
  int input_dims = 0;
  int dims = 0;
  double energy_kept = 0;
  MixtureFitReport mixture;
  int components = 0;           // fitted (requested minus dropped)
  double log_likelihood_per_sample = 0;  // of the fitted mixture on the node's training samples
};

struct ModelTrainReport {
  long frames = 0;
  std::vector<NodeTrainReport> nodes;  // in node order
  HmmTrainReport hmm;
};

class HierarchicalModel {
 public:
  static constexpr int kNodeCount = kNumParts;  // root + five parts

  HierarchicalModel() = default;
  // Assembles a model (the loader uses it); throws std::invalid_argument when
  // the nodes are not the six parts in Part order with consistent shapes, or
  // the HMM's states are not the root mixture's components.
  HierarchicalModel(std::vector<ModelNode> nodes, Hmm root_hmm, ModelView view, ModelProvenance provenance);

  // Trains every node and the root HMM from normalised 3D poses (projected to
  // options.view first when options.dims == 2). Throws hdtrack::Error when there
  // are too few poses or the options are out of range.
  static HierarchicalModel Train(const std::vector<TrainingClip>& clips, const ModelOptions& options,
                                 ModelTrainReport* report = nullptr);

  int NodeCount() const { return static_cast<int>(nodes_.size()); }
  // Node i is Part(i): 0 root, 1 left leg, 2 right leg, 3 left arm, 4 right arm, 5 torso-head.
  const ModelNode& Node(int index) const { return nodes_.at(index); }
  const ModelNode& Node(Part part) const { return nodes_.at(static_cast<int>(part)); }
  const ModelNode& Root() const { return nodes_.front(); }
  // HMM over the root mixture's components (state j = Root().Mixture() component j).
  const Hmm& RootHmm() const { return hmm_; }

  int CoordsPerJoint() const { return view_ == ModelView::ThreeD ? 3 : 2; }
  ModelView View() const { return view_; }
  const ModelProvenance& Provenance() const { return provenance_; }
  // Records how the training poses were imported (saved with the model).
  void SetImportSettings(std::map<std::string, std::string> settings) {
    provenance_.import_settings = std::move(settings);
  }

  // The mean training pose in model coordinates (the root eigenspace's mean).
  Pose MeanPose() const;
  // A normalised 3D pose in this model's coordinates (ProjectToView with View()).
  Pose ToModelCoordinates(const Pose& normalised) const { return ProjectToView(normalised, view_); }
  // Whole-body pose from root eigen coordinates (size Root().Dims()).
  void PoseFromRoot(const Eigen::Ref<const Eigen::VectorXd>& root_coords, Pose& pose) const;

  // Held-out reconstruction (paper section 2.1), `pose` in model coordinates:
  // through the root eigenspace and back ...
  Pose ReconstructRootOnly(const Pose& pose) const;
  // ... against each part's joints projected into its own node's eigenspace and
  // back, composed into one pose (the five parts cover all 18 joints).
  Pose ReconstructByParts(const Pose& pose) const;

 private:
  std::vector<ModelNode> nodes_;
  Hmm hmm_;
  ModelView view_ = ModelView::ThreeD;
  ModelProvenance provenance_;
};

// Model file (.hdm), see core/src/io/model_file.cpp for the layout. Saving writes a
// temporary file beside `path` and renames it. Loading checks the magic, the
// format version, the landmark set, every shape and the payload's length and
// checksum; it throws hdtrack::Error naming the file, what was expected and
// what was found.
inline constexpr int kModelFormatVersion = 1;
void SaveModel(const HierarchicalModel& model, const std::string& path);
HierarchicalModel LoadModel(const std::string& path);

}  // namespace hdtrack
