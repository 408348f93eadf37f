// core/model: eigenspace (PCA), Gaussian mixture (EM), HMM (Baum-Welch), the
// hierarchical model and its file format.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <Eigen/QR>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <cstring>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <unistd.h>

#include "hdtrack/core/model/eigenspace.h"
#include "hdtrack/core/util/error.h"
#include "hdtrack/core/model/hierarchical_model.h"
#include "hdtrack/core/model/hmm.h"
#include "hdtrack/core/model/mixture.h"
#include "model_test_data.h"
#include "test_support.h"

// Counts heap allocations while armed, so per-particle calls can be shown to
// make none. glibc's malloc is reached through __libc_malloc; sanitizer builds
// replace malloc themselves, so the check is skipped there.
#if defined(__SANITIZE_ADDRESS__)
#define HDTRACK_COUNT_MALLOC 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define HDTRACK_COUNT_MALLOC 0
#endif
#endif
#ifndef HDTRACK_COUNT_MALLOC
#define HDTRACK_COUNT_MALLOC 1
#endif

#if HDTRACK_COUNT_MALLOC
extern "C" void* __libc_malloc(std::size_t size);
namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
}  // namespace
extern "C" void* malloc(std::size_t size) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(size);
}
#endif

namespace hdtrack {
namespace {

using test::SyntheticWalks;

// Samples N(mean, Q diag(variances) Qᵀ) with a random rotation Q.
Eigen::MatrixXd GaussianSamples(const Eigen::VectorXd& variances, long n, std::mt19937_64& rng, Eigen::MatrixXd* rotation) {
  const Eigen::Index d = variances.size();
  std::normal_distribution<double> normal;
  Eigen::MatrixXd random(d, d);
  for (Eigen::Index i = 0; i < random.size(); ++i) random.data()[i] = normal(rng);
  const Eigen::MatrixXd q = Eigen::HouseholderQR<Eigen::MatrixXd>(random).householderQ();
  if (rotation) *rotation = q;
  Eigen::MatrixXd z(d, n);
  for (Eigen::Index i = 0; i < z.size(); ++i) z.data()[i] = normal(rng);
  Eigen::VectorXd mean = Eigen::VectorXd::LinSpaced(d, 100, 800);
  return (q * variances.cwiseSqrt().asDiagonal() * z).colwise() + mean;
}

// ------------------------------------------------------------------ PCA

TEST(Eigenspace, KeepsTheRequestedShareOfEnergy) {
  std::mt19937_64 rng(7);
  Eigen::VectorXd variances(8);
  variances << 100, 50, 25, 1, 1, 1, 1, 1;  // total 180: 55.6 %, 83.3 %, 97.2 %, ...
  const Eigen::MatrixXd x = GaussianSamples(variances, 20000, rng, nullptr);

  EXPECT_EQ(Eigenspace::Fit(x, 0.50).Dims(), 1);
  EXPECT_EQ(Eigenspace::Fit(x, 0.80).Dims(), 2);
  const Eigenspace e90 = Eigenspace::Fit(x, 0.90);
  EXPECT_EQ(e90.Dims(), 3);
  EXPECT_EQ(Eigenspace::Fit(x, 0.95).Dims(), 3);
  EXPECT_EQ(Eigenspace::Fit(x, 1.00).Dims(), 8);
  EXPECT_GE(e90.EnergyKept(), 0.90);
  EXPECT_NEAR(e90.EnergyKept(), 175.0 / 180.0, 0.01);
  EXPECT_EQ(e90.InputDims(), 8);
  EXPECT_EQ(e90.Count(), 20000);
  // Sample eigenvalues within a few per cent of the true spectrum.
  EXPECT_NEAR(e90.Eigenvalues()[0], 100, 4);
  EXPECT_NEAR(e90.Eigenvalues()[1], 50, 2);
  EXPECT_NEAR(e90.Eigenvalues()[2], 25, 1);
  // Orthonormal basis.
  EXPECT_LT((e90.Basis().transpose() * e90.Basis() - Eigen::MatrixXd::Identity(3, 3)).norm(), 1e-12);
}

TEST(Eigenspace, ReconstructsInSpanDataExactly) {
  std::mt19937_64 rng(11);
  Eigen::VectorXd variances(6);
  variances << 40, 9, 4, 0, 0, 0;  // data of rank 3 in 6 dimensions
  Eigen::MatrixXd q;
  const Eigen::MatrixXd x = GaussianSamples(variances, 500, rng, &q);
  const Eigenspace space = Eigenspace::Fit(x, 1.0);
  ASSERT_EQ(space.Dims(), 3);
  double worst = 0;
  for (Eigen::Index i = 0; i < x.cols(); ++i)
    worst = std::max(worst, (space.Reconstruct(space.Project(Eigen::VectorXd(x.col(i)))) - x.col(i)).norm());
  EXPECT_LT(worst, 1e-9);
  // Any point of the span p̄ + U c comes back with the same coordinates c.
  const Eigen::VectorXd c = (Eigen::VectorXd(3) << 3.5, -2.0, 0.25).finished();
  const Eigen::VectorXd point = space.Mean() + space.Basis() * c;
  EXPECT_LT((space.Project(point) - c).norm(), 1e-9);
  // And a point off the span loses exactly its orthogonal component.
  const Eigen::VectorXd off = point + q.col(4) * 7.0;
  EXPECT_NEAR((space.Reconstruct(space.Project(off)) - off).norm(), 7.0, 1e-9);
}

// ------------------------------------------------------------------ EM

struct KnownMixture {
  Eigen::MatrixXd means{2, 3};
  std::vector<Eigen::Matrix2d> covariances;
  Eigen::Vector3d weights{0.5, 0.3, 0.2};
  Eigen::MatrixXd samples;
  std::vector<int> labels;
};

KnownMixture ThreeComponentData(long n, std::uint64_t seed) {
  KnownMixture m;
  m.means << 0, 10, 4, 0, 1, 9;  // overlapping clusters, so EM has work to do after k-means
  m.covariances = {(Eigen::Matrix2d() << 4, 1.5, 1.5, 3).finished(), (Eigen::Matrix2d() << 2, -1, -1, 5).finished(),
                   (Eigen::Matrix2d() << 6, 0, 0, 1).finished()};
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  std::discrete_distribution<int> pick({0.5, 0.3, 0.2});
  m.samples.resize(2, n);
  for (long i = 0; i < n; ++i) {
    const int k = pick(rng);
    m.labels.push_back(k);
    const Eigen::Matrix2d l = m.covariances[k].llt().matrixL();
    m.samples.col(i) = m.means.col(k) + l * Eigen::Vector2d(normal(rng), normal(rng));
  }
  return m;
}

void ExpectNonDecreasing(const std::vector<double>& values, double relative_slack, const char* what) {
  for (std::size_t i = 1; i < values.size(); ++i)
    EXPECT_GE(values[i], values[i - 1] - relative_slack * std::abs(values[i - 1]))
        << what << " decreased at iteration " << i << ": " << values[i - 1] << " -> " << values[i];
}

TEST(GaussianMixture, EmRecoversKnownMeansAndWeights) {
  const KnownMixture truth = ThreeComponentData(6000, 3);
  MixtureFitOptions options;
  options.components = 3;
  options.max_iterations = 300;
  options.tolerance = 1e-9;
  MixtureFitReport report;
  const GaussianMixture fitted = GaussianMixture::Fit(truth.samples, options, &report);
  ASSERT_EQ(fitted.Components(), 3);

  // Spread of the true means: RMS distance from their centroid.
  const Eigen::Vector2d centroid = truth.means.rowwise().mean();
  const double spread = std::sqrt((truth.means.colwise() - centroid).colwise().squaredNorm().mean());
  for (int k = 0; k < 3; ++k) {
    double nearest = 1e300;
    int match = -1;
    for (int j = 0; j < 3; ++j) {
      const double d = (fitted.Mean(j) - truth.means.col(k)).norm();
      if (d < nearest) nearest = d, match = j;
    }
    EXPECT_LT(nearest, 0.05 * spread) << "true component " << k;
    EXPECT_NEAR(fitted.Weight(match), truth.weights[k], 0.03) << "true component " << k;
    EXPECT_LT((fitted.Covariance(match) - truth.covariances[k]).norm(), 0.25 * truth.covariances[k].norm());
  }
  ASSERT_GE(report.log_likelihood.size(), 3u);
  EXPECT_TRUE(report.converged);
  ExpectNonDecreasing(report.objective, 1e-12, "EM objective");
  ExpectNonDecreasing(report.log_likelihood, 1e-12, "EM log-likelihood");
  EXPECT_GT(report.log_likelihood.back(), report.log_likelihood.front());
  EXPECT_NEAR(report.final_log_likelihood / 6000, fitted.MeanLogLikelihood(truth.samples), 1e-9);
}

TEST(GaussianMixture, ManyComponentsKeepLikelihoodRising) {
  const KnownMixture truth = ThreeComponentData(2000, 5);
  MixtureFitOptions options;
  options.components = 25;
  options.max_iterations = 150;
  options.tolerance = 0;
  MixtureFitReport report;
  const GaussianMixture fitted = GaussianMixture::Fit(truth.samples, options, &report);
  EXPECT_LE(fitted.Components(), 25);
  EXPECT_GE(fitted.Components(), 10);
  // Monotone between drops (a drop changes the mixture being scored).
  std::vector<double> since_last_drop;
  for (std::size_t i = 0; i < report.objective.size(); ++i) {
    bool dropped = false;
    for (int d : report.drop_iterations) dropped |= (d + 1 == static_cast<int>(i));
    if (dropped) since_last_drop.clear();
    since_last_drop.push_back(report.objective[i]);
    if (since_last_drop.size() >= 2) {
      EXPECT_GE(since_last_drop.back(), since_last_drop[since_last_drop.size() - 2] - 1e-9) << "iteration " << i;
    }
  }
  EXPECT_NEAR(fitted.Weights().sum(), 1.0, 1e-12);
}

TEST(GaussianMixture, FewSamplesLimitTheComponentCount) {
  const KnownMixture truth = ThreeComponentData(30, 9);
  MixtureFitOptions options;
  options.components = 20;  // 30 samples support at most 30 / (d + 1) = 10
  const GaussianMixture fitted = GaussianMixture::Fit(truth.samples, options);
  EXPECT_LE(fitted.Components(), 10);
  EXPECT_GE(fitted.Components(), 1);
}

TEST(GaussianMixture, MembershipDensityAndSampling) {
  const KnownMixture truth = ThreeComponentData(3000, 13);
  MixtureFitOptions options;
  options.components = 3;
  const GaussianMixture m = GaussianMixture::Fit(truth.samples, options);

  // p(k | x) sums to one and matches w_k N_k(x) / p(x) computed directly.
  Eigen::VectorXd membership(3);
  const Eigen::Vector2d x(5, 4);
  const double log_p = m.Membership(x, membership);
  EXPECT_NEAR(membership.sum(), 1.0, 1e-12);
  EXPECT_NEAR(log_p, m.LogDensity(x), 1e-12);
  double direct = 0;
  for (int k = 0; k < 3; ++k) direct += m.Weight(k) * std::exp(m.ComponentLogDensity(k, x));
  EXPECT_NEAR(std::exp(log_p), direct, 1e-12 * direct);
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(membership[k], m.Weight(k) * std::exp(m.ComponentLogDensity(k, x)) / direct, 1e-9);
  // Closed form of a 2D Gaussian density at its mean: 1 / (2π sqrt|Σ|).
  EXPECT_NEAR(m.ComponentLogDensity(0, m.Mean(0)), -std::log(2 * M_PI * std::sqrt(m.Covariance(0).determinant())),
              1e-12);
  // Far away from everything: no underflow to NaN, membership still sums to one.
  m.Membership(Eigen::Vector2d(1e5, -1e5), membership);
  EXPECT_NEAR(membership.sum(), 1.0, 1e-12);

  // Samples of a component have its mean and covariance.
  std::mt19937_64 rng(21);
  const int k = 1;
  Eigen::MatrixXd draws(2, 20000);
  Eigen::VectorXd one(2);
  for (Eigen::Index i = 0; i < draws.cols(); ++i) {
    m.Sample(k, rng, one);
    draws.col(i) = one;
  }
  const Eigen::Vector2d mean = draws.rowwise().mean();
  const Eigen::MatrixXd centred = draws.colwise() - mean;
  const Eigen::Matrix2d covariance = centred * centred.transpose() / (draws.cols() - 1.0);
  EXPECT_LT((mean - m.Mean(k)).norm(), 0.05);
  EXPECT_LT((covariance - m.Covariance(k)).norm(), 0.05 * m.Covariance(k).norm());
  EXPECT_LT((m.CholeskyFactor(k) * m.CholeskyFactor(k).transpose() - m.Covariance(k)).norm(), 1e-12);
}

TEST(GaussianMixture, SameSeedSameFit) {
  const KnownMixture truth = ThreeComponentData(1000, 17);
  MixtureFitOptions options;
  options.components = 6;
  const GaussianMixture a = GaussianMixture::Fit(truth.samples, options);
  const GaussianMixture b = GaussianMixture::Fit(truth.samples, options);
  EXPECT_EQ(a.Means(), b.Means());
  options.seed = 2;
  const GaussianMixture c = GaussianMixture::Fit(truth.samples, options);
  EXPECT_NE(a.Means(), c.Means());
}

// ------------------------------------------------------------------ HMM

TEST(Hmm, BaumWelchRecoversAKnownTransitionMatrix) {
  Eigen::Matrix3d truth;
  truth << 0.80, 0.15, 0.05,  //
      0.10, 0.70, 0.20,       //
      0.25, 0.05, 0.70;
  // Observation densities: overlapping 1D Gaussians (means 0, 2.5, 5; sd 1).
  std::vector<Eigen::MatrixXd> covariances(3, Eigen::MatrixXd::Identity(1, 1));
  const GaussianMixture densities(Eigen::Vector3d::Constant(1.0 / 3), (Eigen::MatrixXd(1, 3) << 0, 2.5, 5).finished(),
                                  covariances);
  std::mt19937_64 rng(99);
  std::normal_distribution<double> normal;
  std::vector<Eigen::MatrixXd> log_b;
  for (int s = 0; s < 50; ++s) {
    Eigen::MatrixXd observations(1, 200);
    int state = std::uniform_int_distribution<int>(0, 2)(rng);
    for (int t = 0; t < 200; ++t) {
      if (t > 0) state = std::discrete_distribution<int>({truth(state, 0), truth(state, 1), truth(state, 2)})(rng);
      observations(0, t) = densities.Mean(state)[0] + normal(rng);
    }
    log_b.push_back(LogObservations(densities, observations));
  }
  Hmm hmm(3);
  EXPECT_DOUBLE_EQ(hmm.Transition()(1, 2), 1.0 / 3);  // uniform start, as in the paper
  HmmTrainOptions options;
  options.max_iterations = 300;
  options.tolerance = 1e-10;
  const HmmTrainReport report = hmm.BaumWelch(log_b, options);
  EXPECT_LT((hmm.Transition() - truth).cwiseAbs().maxCoeff(), 0.05) << "estimated\n" << hmm.Transition();
  EXPECT_LT((hmm.Transition().rowwise().sum().array() - 1).abs().maxCoeff(), 1e-12);
  ASSERT_GE(report.log_likelihood.size(), 5u);
  ExpectNonDecreasing(report.log_likelihood, 1e-12, "Baum-Welch log-likelihood");
  EXPECT_GT(report.log_likelihood.back(), report.log_likelihood.front() + 100);
  EXPECT_EQ(report.frames, 50 * 200);
  // The reported value is the model's likelihood: recompute for the final A.
  double total = 0;
  for (const Eigen::MatrixXd& s : log_b) total += hmm.LogLikelihood(s);
  EXPECT_NEAR(total, report.log_likelihood.back(), 1e-6 * std::abs(total));

  // Prediction is Aᵀ p.
  Eigen::VectorXd next(3);
  hmm.PredictNext(Eigen::Vector3d(0, 1, 0), next);
  EXPECT_LT((next - hmm.Transition().row(1).transpose()).norm(), 1e-15);
}

TEST(Hmm, ForwardLikelihoodMatchesBruteForce) {
  // Two states, three frames: sum over all 8 state paths.
  Eigen::Matrix2d a;
  a << 0.9, 0.1, 0.3, 0.7;
  const Hmm hmm(a, Eigen::Vector2d(0.6, 0.4));
  Eigen::MatrixXd log_b(2, 3);
  log_b << -1.0, -800.0, -2.0,  // a frame far from state 0: scaling must cope
      -3.0, -1.5, -0.5;
  double total = 0;
  for (int path = 0; path < 8; ++path) {
    const int s[3] = {path & 1, (path >> 1) & 1, (path >> 2) & 1};
    double p = hmm.Initial()[s[0]] * std::exp(log_b(s[0], 0));
    for (int t = 1; t < 3; ++t) p *= a(s[t - 1], s[t]) * std::exp(log_b(s[t], t));
    total += p;
  }
  EXPECT_NEAR(hmm.LogLikelihood(log_b), std::log(total), 1e-12);
}

// ------------------------------------------------- hierarchical model

ModelOptions SmallOptions() {
  ModelOptions o;
  o.clusters = 8;
  o.em_iterations = 60;
  o.hmm_iterations = 10;
  return o;
}

TEST(HierarchicalModel, NodesCoverTheirPartsAndReconstructionsCompose) {
  const std::vector<TrainingClip> clips = SyntheticWalks(6, 90, 1);
  ModelTrainReport report;
  const HierarchicalModel model = HierarchicalModel::Train(clips, SmallOptions(), &report);
  ASSERT_EQ(model.NodeCount(), 6);
  EXPECT_EQ(report.frames, 6 * 90);
  ASSERT_EQ(report.nodes.size(), 6u);
  for (int i = 0; i < model.NodeCount(); ++i) {
    const ModelNode& node = model.Node(i);
    EXPECT_EQ(node.NodePart(), static_cast<Part>(i));
    EXPECT_EQ(node.VectorSize(), 3 * static_cast<int>(PartJoints(static_cast<Part>(i)).size()));
    EXPECT_GE(node.Space().EnergyKept(), i == 0 ? 0.90 : 0.95);
    EXPECT_EQ(report.nodes[i].dims, node.Dims());
    EXPECT_EQ(report.nodes[i].components, node.Mixture().Components());
    EXPECT_LE(node.Mixture().Components(), 8);
    ExpectNonDecreasing(report.nodes[i].mixture.objective, 1e-12, "node EM objective");
  }
  EXPECT_EQ(model.RootHmm().States(), model.Root().Mixture().Components());
  ExpectNonDecreasing(report.hmm.log_likelihood, 1e-12, "HMM log-likelihood");

  // The root vector of a 3D model is the column-major pose.
  const Pose& pose = clips[0].poses[10];
  Eigen::VectorXd v(54);
  model.Root().VectorFromPose(pose, v);
  EXPECT_EQ(v, Eigen::Map<const Eigen::VectorXd>(pose.data(), 54));
  // A part's vector written back changes only that part's joints.
  Pose target = Pose::Zero();
  const ModelNode& arm = model.Node(Part::LeftArm);
  Eigen::VectorXd arm_vector(arm.VectorSize());
  arm.VectorFromPose(pose, arm_vector);
  arm.WriteVectorToPose(arm_vector, target);
  for (int j = 0; j < kNumJoints; ++j) {
    const bool in_arm = j == J(Joint::LShoulder) || j == J(Joint::LElbow) || j == J(Joint::LWrist);
    EXPECT_EQ(target.col(j), in_arm ? Eigen::Vector3d(pose.col(j)) : Eigen::Vector3d::Zero()) << JointName(j);
  }
  // The mean pose is the mean of the training poses.
  Pose mean = Pose::Zero();
  for (const TrainingClip& c : clips)
    for (const Pose& p : c.poses) mean += p;
  mean /= 6 * 90.0;
  EXPECT_LT((model.MeanPose() - mean).cwiseAbs().maxCoeff(), 1e-9);
}

// Clips with trains_root = false (augment.h's varied copies) train the part nodes only:
// the root node and its HMM are those of the other clips alone.
TEST(HierarchicalModel, ClipsThatDoNotTrainTheRootTrainOnlyThePartNodes) {
  const std::vector<TrainingClip> clips = SyntheticWalks(4, 60, 3);
  std::vector<TrainingClip> with_extra = clips;
  for (TrainingClip extra : SyntheticWalks(2, 60, 9)) {
    for (Pose& pose : extra.poses) pose.row(1).array() *= 1.5;  // wider people
    extra.trains_root = false;
    with_extra.push_back(std::move(extra));
  }
  ModelTrainReport report;
  const HierarchicalModel plain = HierarchicalModel::Train(clips, SmallOptions());
  const HierarchicalModel model = HierarchicalModel::Train(with_extra, SmallOptions(), &report);
  EXPECT_EQ(report.frames, 6 * 60);
  EXPECT_EQ(model.Root().Space().Mean(), plain.Root().Space().Mean());
  EXPECT_EQ(model.Root().Space().Eigenvalues(), plain.Root().Space().Eigenvalues());
  EXPECT_EQ(model.Root().Mixture().Mean(0), plain.Root().Mixture().Mean(0));
  EXPECT_EQ(model.RootHmm().Transition(), plain.RootHmm().Transition());
  EXPECT_GT((model.Node(Part::LeftArm).Space().Mean() - plain.Node(Part::LeftArm).Space().Mean()).norm(), 1.0);

  for (TrainingClip& clip : with_extra) clip.trains_root = false;
  EXPECT_THROW(HierarchicalModel::Train(with_extra, SmallOptions()), Error);
}

TEST(HierarchicalModel, PartsReconstructHeldOutPosesBetterThanTheRoot) {
  const HierarchicalModel model = HierarchicalModel::Train(SyntheticWalks(6, 90, 1), SmallOptions());
  const std::vector<TrainingClip> held_out = SyntheticWalks(3, 90, 2);
  double root_error = 0, parts_error = 0;
  long count = 0;
  for (const TrainingClip& clip : held_out)
    for (const Pose& p : clip.poses) {
      root_error += (model.ReconstructRootOnly(p) - p).colwise().norm().sum();
      parts_error += (model.ReconstructByParts(p) - p).colwise().norm().sum();
      count += kNumJoints;
    }
  root_error /= count;
  parts_error /= count;
  EXPECT_LT(parts_error, root_error);
  EXPECT_GT(root_error, 1.0);    // the root really drops detail ...
  EXPECT_LT(parts_error, 30.0);  // ... and the parts keep the pose close
}

TEST(HierarchicalModel, TwoDimensionalSideAndFrontModels) {
  const std::vector<TrainingClip> clips = SyntheticWalks(4, 60, 3);
  const Pose& p = clips[0].poses[5];
  const Pose side = ProjectToView(p, ModelView::Side);
  EXPECT_EQ(side.row(0), p.row(0));  // u = x forward
  EXPECT_EQ(side.row(1), p.row(2));  // v = z up
  EXPECT_TRUE(side.row(2).isZero());
  const Pose front = ProjectToView(p, ModelView::Front);
  EXPECT_EQ(front.row(0), p.row(1));  // u = y, the person's left
  EXPECT_EQ(front.row(1), p.row(2));

  ModelOptions options = SmallOptions();
  options.dims = 2;
  options.view = ModelView::Front;
  const HierarchicalModel model = HierarchicalModel::Train(clips, options);
  EXPECT_EQ(model.View(), ModelView::Front);
  EXPECT_EQ(model.CoordsPerJoint(), 2);
  EXPECT_EQ(model.Root().VectorSize(), 36);
  EXPECT_EQ(model.Node(Part::TorsoHead).VectorSize(), 8);
  const Pose reconstructed = model.ReconstructByParts(model.ToModelCoordinates(p));
  EXPECT_TRUE(reconstructed.row(2).isZero());
  EXPECT_LT((reconstructed - front).colwise().norm().maxCoeff(), 60.0);

  options.view = ModelView::ThreeD;
  EXPECT_THROW(HierarchicalModel::Train(clips, options), Error);
}

#if HDTRACK_COUNT_MALLOC
TEST(HierarchicalModel, PerParticleCallsDoNotAllocate) {
  const HierarchicalModel model = HierarchicalModel::Train(SyntheticWalks(4, 60, 4), SmallOptions());
  const ModelNode& root = model.Root();
  const ModelNode& leg = model.Node(Part::RightLeg);
  std::mt19937_64 rng(5);
  ModelVector coords(root.Dims()), sample(root.Dims()), leg_coords(leg.Dims());
  ModelVector membership(root.Mixture().Components()), next(root.Mixture().Components());
  Pose pose = model.MeanPose();
  double sink = 0;
  g_allocations = 0;
  g_counting = true;
  for (int i = 0; i < 100; ++i) {
    root.ProjectPose(pose, coords);
    sink += root.Mixture().Membership(coords, membership);
    model.RootHmm().PredictNext(membership, next);
    root.Mixture().Sample(i % root.Mixture().Components(), rng, sample);
    sink += root.Mixture().LogDensity(sample);
    model.PoseFromRoot(sample, pose);
    leg.ProjectPose(pose, leg_coords);
    leg.Mixture().Transform(0, leg_coords, leg_coords);
    leg.ReconstructIntoPose(leg_coords, pose);
  }
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_TRUE(std::isfinite(sink));
}
#endif

// ------------------------------------------------------------ model file

void WriteAll(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

std::string LoadError(const std::string& path) {
  try {
    LoadModel(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "(loaded without error)";
}

class ModelFile : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    ModelOptions options = SmallOptions();
    options.seed = 42;
    model_ = new HierarchicalModel(HierarchicalModel::Train(SyntheticWalks(5, 80, 6), options));
    model_->SetImportSettings({{"fps", "30"}, {"units", "cm (10 mm)"}});
  }
  static void TearDownTestSuite() { delete model_; }
  static HierarchicalModel* model_;
  test::TempDir dir_;
};
HierarchicalModel* ModelFile::model_ = nullptr;

TEST_F(ModelFile, RoundTripIsBitwiseIdentical) {
  const std::string path = dir_ / "model.hdm";
  SaveModel(*model_, path);
  EXPECT_FALSE(std::filesystem::exists(path + ".partial-" + std::to_string(::getpid())));
  const HierarchicalModel loaded = LoadModel(path);

  ASSERT_EQ(loaded.NodeCount(), model_->NodeCount());
  EXPECT_EQ(loaded.View(), model_->View());
  EXPECT_EQ(loaded.RootHmm().Transition(), model_->RootHmm().Transition());
  EXPECT_EQ(loaded.RootHmm().Initial(), model_->RootHmm().Initial());
  EXPECT_EQ(loaded.Provenance().sources.size(), 5u);
  EXPECT_EQ(loaded.Provenance().sources[2].file, "synthetic-walk-2");
  EXPECT_EQ(loaded.Provenance().options.seed, 42u);
  EXPECT_EQ(loaded.Provenance().import_settings, model_->Provenance().import_settings);
  const std::vector<TrainingClip> probe = SyntheticWalks(1, 20, 7);
  for (int i = 0; i < model_->NodeCount(); ++i) {
    const ModelNode& a = model_->Node(i);
    const ModelNode& b = loaded.Node(i);
    ASSERT_EQ(a.Dims(), b.Dims());
    ASSERT_EQ(a.Mixture().Components(), b.Mixture().Components());
    EXPECT_EQ(a.Space().Count(), b.Space().Count());
    EXPECT_EQ(a.Mixture().CholeskyFactor(0), b.Mixture().CholeskyFactor(0));
    ModelVector ra(a.Dims()), rb(b.Dims()), ma(a.Mixture().Components()), mb(b.Mixture().Components());
    for (const Pose& p : probe[0].poses) {
      a.ProjectPose(p, ra);
      b.ProjectPose(p, rb);
      EXPECT_EQ(ra, rb);  // bitwise
      EXPECT_EQ(a.Mixture().Membership(ra, ma), b.Mixture().Membership(rb, mb));
      EXPECT_EQ(ma, mb);
    }
  }
  EXPECT_EQ(loaded.ReconstructByParts(probe[0].poses[3]), model_->ReconstructByParts(probe[0].poses[3]));
  // Saving the loaded model gives the same bytes.
  SaveModel(loaded, dir_ / "again.hdm");
  EXPECT_EQ(test::ReadFile(path), test::ReadFile(dir_ / "again.hdm"));
}

TEST_F(ModelFile, TruncatedFileIsRejected) {
  const std::string path = dir_ / "model.hdm";
  SaveModel(*model_, path);
  const std::string bytes = test::ReadFile(path);
  WriteAll(path, bytes.substr(0, bytes.size() - 100));
  const std::string message = LoadError(path);
  EXPECT_NE(message.find(path), std::string::npos) << message;
  EXPECT_NE(message.find("truncated"), std::string::npos) << message;
  EXPECT_NE(message.find("expected " + std::to_string(bytes.size()) + " bytes"), std::string::npos) << message;

  WriteAll(path, bytes.substr(0, 300));  // inside the header
  EXPECT_NE(LoadError(path).find("truncated"), std::string::npos) << LoadError(path);
  WriteAll(path, bytes.substr(0, 5));
  EXPECT_NE(LoadError(path).find("truncated"), std::string::npos) << LoadError(path);
}

TEST_F(ModelFile, WrongVersionIsRejected) {
  const std::string path = dir_ / "model.hdm";
  SaveModel(*model_, path);
  std::string bytes = test::ReadFile(path);
  bytes[8] = 99;  // version field, little-endian uint32 at offset 8
  WriteAll(path, bytes);
  const std::string message = LoadError(path);
  EXPECT_NE(message.find("version 99 is not supported"), std::string::npos) << message;
  EXPECT_NE(message.find("reads version 1"), std::string::npos) << message;
}

TEST_F(ModelFile, WrongMagicIsRejected) {
  const std::string path = dir_ / "model.hdm";
  SaveModel(*model_, path);
  std::string bytes = test::ReadFile(path);
  bytes.replace(0, 8, "BVHFILE!");
  WriteAll(path, bytes);
  const std::string message = LoadError(path);
  EXPECT_NE(message.find("not an hdtrack model file"), std::string::npos) << message;
  EXPECT_NE(message.find("found \"BVHFILE!\""), std::string::npos) << message;
  EXPECT_NE(LoadError(dir_ / "absent.hdm").find("no such model file"), std::string::npos);
}

// Rewrites the JSON header of a saved model through `edit`.
void EditHeader(const std::string& path, const std::function<void(nlohmann::json&)>& edit) {
  const std::string bytes = test::ReadFile(path);
  std::uint64_t length = 0;
  std::memcpy(&length, bytes.data() + 12, 8);
  nlohmann::json header = nlohmann::json::parse(bytes.substr(20, length));
  edit(header);
  const std::string text = header.dump();
  std::string out = bytes.substr(0, 12);
  const std::uint64_t new_length = text.size();
  out.append(reinterpret_cast<const char*>(&new_length), 8);
  out += text;
  out += bytes.substr(20 + length);
  WriteAll(path, out);
}

TEST_F(ModelFile, WrongShapesAndLandmarksAreRejected) {
  const std::string path = dir_ / "model.hdm";
  SaveModel(*model_, path);
  const std::string pristine = test::ReadFile(path);
  const int root_dims = model_->Root().Dims();

  EditHeader(path, [](nlohmann::json& h) { h["nodes"][0]["dims"] = h["nodes"][0]["dims"].get<int>() + 1; });
  std::string message = LoadError(path);
  EXPECT_NE(message.find("root.basis: expected 54x" + std::to_string(root_dims + 1) + " from the node shapes, found 54x" +
                         std::to_string(root_dims)),
            std::string::npos)
      << message;

  WriteAll(path, pristine);
  EditHeader(path, [](nlohmann::json& h) { h["landmarks"][3] = "LeftFoot"; });
  message = LoadError(path);
  EXPECT_NE(message.find("landmark 3 is \"LeftFoot\", expected \"l_ankle\""), std::string::npos) << message;

  WriteAll(path, pristine);
  EditHeader(path, [](nlohmann::json& h) { h["nodes"][1]["input_dims"] = 13; });
  message = LoadError(path);
  EXPECT_NE(message.find("node left_leg: input_dims 13, expected 12"), std::string::npos) << message;

  WriteAll(path, pristine);
  EditHeader(path, [](nlohmann::json& h) { h["hmm"]["states"] = 3; });
  EXPECT_NE(LoadError(path).find("hmm: 3 states"), std::string::npos) << LoadError(path);

  std::string corrupt = pristine;
  corrupt[corrupt.size() - 20] ^= 0x40;
  WriteAll(path, corrupt);
  EXPECT_NE(LoadError(path).find("checksum"), std::string::npos) << LoadError(path);
}

}  // namespace
}  // namespace hdtrack
