#pragma once
// Gaussian mixture model in an eigenspace (paper section 2.1, step 3), fitted
// by Expectation Maximisation.
//
// Fitting: k-means++ seeding (seeded RNG) and a few Lloyd iterations give the
// starting means, covariances and weights; EM then alternates responsibilities
// (log domain, log-sum-exp) and re-estimation with full covariances. The
// covariance floor is a weak inverse-Wishart prior relative to the data scale:
//   Σ_k = (S_k + a·F) / (N_k + a),  F = floor · diag(per-dimension data variance),
// with S_k the responsibility-weighted scatter, N_k the component's support and
// a = prior_samples pseudo-samples. EM maximises the log-likelihood plus that
// prior ("objective"), which therefore never decreases; the plain
// log-likelihood is reported too (it rises the same way unless the floor
// dominates). A component whose support N_k falls below min_support samples is
// dropped (never re-seeded), so the fitted mixture may have fewer components
// than asked; the report says how many and when.
#include <Eigen/Core>
#include <cstdint>
#include <random>
#include <vector>

#include "hdtrack/core/model/eigenspace.h"

namespace hdtrack {

struct MixtureFitOptions {
  int components = 50;
  int max_iterations = 200;
  // Stop when the objective improves by less than this many nats per sample.
  double tolerance = 1e-5;
  double covariance_floor = 1e-3;  // share of each dimension's data variance (F above)
  double prior_samples = 1.0;      // a above: how many pseudo-samples the floor weighs
  double min_support = -1;         // drop threshold in samples; < 0: dims + 1
  int kmeans_iterations = 10;
  std::uint64_t seed = 1;
};

struct MixtureFitReport {
  std::vector<double> log_likelihood;  // per EM iteration, of the parameters entering it
  std::vector<double> objective;       // log-likelihood + covariance prior, never decreasing
  int iterations = 0;
  bool converged = false;
  int requested_components = 0;
  std::vector<int> drop_iterations;    // EM iteration at which each dropped component went
  double final_log_likelihood = 0;     // of the returned mixture over the training samples
};

class GaussianMixture {
 public:
  GaussianMixture() = default;
  // Weights (K, summing to 1), means (d x K), covariances (K of d x d, positive
  // definite). Throws std::invalid_argument on inconsistent shapes or a
  // covariance that is not positive definite.
  GaussianMixture(Eigen::VectorXd weights, Eigen::MatrixXd means, std::vector<Eigen::MatrixXd> covariances);

  // Fits to the columns of `samples` (d x n). d <= kMaxModelDims.
  static GaussianMixture Fit(const Eigen::MatrixXd& samples, const MixtureFitOptions& options,
                             MixtureFitReport* report = nullptr);

  int Components() const { return static_cast<int>(weights_.size()); }
  int Dims() const { return static_cast<int>(means_.rows()); }
  double Weight(int k) const { return weights_[k]; }
  const Eigen::VectorXd& Weights() const { return weights_; }
  auto Mean(int k) const { return means_.col(k); }
  const Eigen::MatrixXd& Means() const { return means_; }
  const Eigen::MatrixXd& Covariance(int k) const { return covariances_[k]; }
  // Lower-triangular L with Σ_k = L Lᵀ: sampling is μ_k + L z, and a diffusion
  // shaped like the cluster is x + s·L z, with z standard normal.
  const Eigen::MatrixXd& CholeskyFactor(int k) const { return cholesky_[k]; }

  // log N(x; μ_k, Σ_k). Allocation-free.
  double ComponentLogDensity(int k, const Eigen::Ref<const Eigen::VectorXd>& x) const;
  // log N(x; μ_k, Σ_k) for every k into `out` (size K). Allocation-free.
  void ComponentLogDensities(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> out) const;
  // log Σ_k w_k N(x; μ_k, Σ_k). Allocation-free.
  double LogDensity(const Eigen::Ref<const Eigen::VectorXd>& x) const;
  // Posterior membership p(k | x) = w_k N_k(x) / Σ_j w_j N_j(x) into `out`
  // (size K, sums to 1); returns log p(x). Allocation-free: the tracker calls it per particle.
  double Membership(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> out) const;

  // out = μ_k + L_k z for a caller-drawn standard normal z (size d). Allocation-free.
  void Transform(int k, const Eigen::Ref<const Eigen::VectorXd>& z, Eigen::Ref<Eigen::VectorXd> out) const;
  // A draw from component k into `out` (size d). Allocation-free.
  void Sample(int k, std::mt19937_64& rng, Eigen::Ref<Eigen::VectorXd> out) const;

  // Mean log-likelihood per sample over the columns of `samples`.
  double MeanLogLikelihood(const Eigen::MatrixXd& samples) const;

 private:
  void Prepare();  // Cholesky factors and log normalisers from the covariances

  Eigen::VectorXd weights_;
  Eigen::VectorXd log_weights_;
  Eigen::MatrixXd means_;
  std::vector<Eigen::MatrixXd> covariances_;
  std::vector<Eigen::MatrixXd> cholesky_;
  Eigen::VectorXd log_normalisers_;  // −½(d log 2π + log|Σ_k|)
};

// log Σ exp(v) without overflow.
double LogSumExp(const Eigen::Ref<const Eigen::VectorXd>& v);

}  // namespace hdtrack
