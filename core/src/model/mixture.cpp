#include "hdtrack/core/model/mixture.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace hdtrack {
namespace {

constexpr double kLogTwoPi = 1.8378770664093453;  // log 2π

// Uniform in [0, 1) from the raw 64-bit stream: identical on every standard library.
double Uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

// Index drawn with probability proportional to `weights` (non-negative, some > 0).
Eigen::Index DrawProportional(const Eigen::VectorXd& weights, double total, std::mt19937_64& rng) {
  const double target = Uniform01(rng) * total;
  double cumulative = 0;
  for (Eigen::Index i = 0; i < weights.size(); ++i) {
    cumulative += weights[i];
    if (cumulative > target && weights[i] > 0) return i;
  }
  for (Eigen::Index i = weights.size() - 1; i >= 0; --i)
    if (weights[i] > 0) return i;
  return 0;
}

// k-means++ seeding (Arthur & Vassilvitskii 2007): each next centre is a sample
// drawn with probability proportional to its squared distance to the nearest centre.
Eigen::MatrixXd KMeansPlusPlusSeeds(const Eigen::MatrixXd& x, int k, std::mt19937_64& rng) {
  const Eigen::Index n = x.cols();
  Eigen::MatrixXd centres(x.rows(), k);
  centres.col(0) = x.col(static_cast<Eigen::Index>(Uniform01(rng) * n));
  Eigen::VectorXd nearest = (x.colwise() - centres.col(0)).colwise().squaredNorm().transpose();
  for (int c = 1; c < k; ++c) {
    const double total = nearest.sum();
    const Eigen::Index pick = total > 0 ? DrawProportional(nearest, total, rng)
                                        : static_cast<Eigen::Index>(Uniform01(rng) * n);
    centres.col(c) = x.col(pick);
    nearest = nearest.cwiseMin((x.colwise() - centres.col(c)).colwise().squaredNorm().transpose());
  }
  return centres;
}

// Lloyd iterations from the seeds; an emptied cluster takes the sample farthest
// from its centre. Returns the hard assignment of every sample.
std::vector<int> LloydAssign(const Eigen::MatrixXd& x, Eigen::MatrixXd& centres, int iterations) {
  const Eigen::Index n = x.cols();
  const int k = static_cast<int>(centres.cols());
  std::vector<int> label(n, 0);
  Eigen::VectorXd distance(n);
  for (int it = 0; it <= iterations; ++it) {
    // ‖x − c‖² = ‖x‖² − 2 xᵀc + ‖c‖², all samples against all centres at once.
    const Eigen::MatrixXd cross = centres.transpose() * x;  // k x n
    const Eigen::VectorXd centre_norms = centres.colwise().squaredNorm().transpose();
    const Eigen::RowVectorXd sample_norms = x.colwise().squaredNorm();
    bool changed = false;
    for (Eigen::Index i = 0; i < n; ++i) {
      Eigen::Index best = 0;
      (centre_norms - 2.0 * cross.col(i)).minCoeff(&best);
      distance[i] = std::max(0.0, centre_norms[best] - 2.0 * cross(best, i) + sample_norms[i]);
      if (label[i] != best) changed = true;
      label[i] = static_cast<int>(best);
    }
    if (it == iterations || (!changed && it > 0)) break;
    Eigen::MatrixXd sums = Eigen::MatrixXd::Zero(x.rows(), k);
    Eigen::VectorXi counts = Eigen::VectorXi::Zero(k);
    for (Eigen::Index i = 0; i < n; ++i) {
      sums.col(label[i]) += x.col(i);
      ++counts[label[i]];
    }
    for (int c = 0; c < k; ++c) {
      if (counts[c] > 0) {
        centres.col(c) = sums.col(c) / counts[c];
      } else {
        Eigen::Index farthest = 0;
        distance.maxCoeff(&farthest);
        centres.col(c) = x.col(farthest);
        distance[farthest] = 0;
      }
    }
  }
  return label;
}

// Σ = (S + a F) / (N + a): the MAP covariance under the inverse-Wishart floor prior.
Eigen::MatrixXd FlooredCovariance(const Eigen::MatrixXd& scatter, double support, const Eigen::VectorXd& floor_diag,
                                  double prior_samples) {
  Eigen::MatrixXd cov = scatter;
  cov.diagonal() += prior_samples * floor_diag;
  cov /= support + prior_samples;
  return 0.5 * (cov + cov.transpose());
}

// log p(Σ) = −(a/2) log|Σ| − (a/2) tr(F Σ⁻¹), up to a constant.
double LogCovariancePrior(const Eigen::MatrixXd& cholesky, const Eigen::VectorXd& floor_diag, double prior_samples) {
  const double log_det = 2.0 * cholesky.diagonal().array().log().sum();
  const Eigen::MatrixXd inverse_l =
      cholesky.triangularView<Eigen::Lower>().solve(Eigen::MatrixXd::Identity(cholesky.rows(), cholesky.cols()));
  // (Σ⁻¹)_jj = ‖L⁻¹ e_j‖² = squared norm of column j of L⁻¹.
  const double trace = (inverse_l.colwise().squaredNorm().transpose().array() * floor_diag.array()).sum();
  return -0.5 * prior_samples * (log_det + trace);
}

}  // namespace

double LogSumExp(const Eigen::Ref<const Eigen::VectorXd>& v) {
  const double top = v.maxCoeff();
  if (!std::isfinite(top)) return top;
  return top + std::log((v.array() - top).exp().sum());
}

GaussianMixture::GaussianMixture(Eigen::VectorXd weights, Eigen::MatrixXd means, std::vector<Eigen::MatrixXd> covariances)
    : weights_(std::move(weights)), means_(std::move(means)), covariances_(std::move(covariances)) {
  if (means_.cols() != weights_.size() || static_cast<Eigen::Index>(covariances_.size()) != weights_.size())
    throw std::invalid_argument("GaussianMixture: weights, means and covariances disagree on the component count");
  if (means_.rows() > kMaxModelDims)
    throw std::invalid_argument("GaussianMixture: at most " + std::to_string(kMaxModelDims) + " dimensions");
  for (const Eigen::MatrixXd& c : covariances_)
    if (c.rows() != means_.rows() || c.cols() != means_.rows())
      throw std::invalid_argument("GaussianMixture: a covariance is not d x d");
  Prepare();
}

void GaussianMixture::Prepare() {
  const int k_count = Components();
  const int d = Dims();
  log_weights_ = weights_.array().log();
  cholesky_.assign(k_count, Eigen::MatrixXd());
  log_normalisers_.resize(k_count);
  for (int k = 0; k < k_count; ++k) {
    const Eigen::LLT<Eigen::MatrixXd> llt(covariances_[k]);
    if (llt.info() != Eigen::Success)
      throw std::invalid_argument("GaussianMixture: covariance of component " + std::to_string(k) +
                                  " is not positive definite");
    cholesky_[k] = llt.matrixL();
    log_normalisers_[k] = -0.5 * d * kLogTwoPi - cholesky_[k].diagonal().array().log().sum();
  }
}

double GaussianMixture::ComponentLogDensity(int k, const Eigen::Ref<const Eigen::VectorXd>& x) const {
  // log N = −½(d log 2π + log|Σ|) − ½‖L⁻¹(x − μ)‖².
  ModelVector z = x - means_.col(k);
  cholesky_[k].triangularView<Eigen::Lower>().solveInPlace(z);
  return log_normalisers_[k] - 0.5 * z.squaredNorm();
}

void GaussianMixture::ComponentLogDensities(const Eigen::Ref<const Eigen::VectorXd>& x,
                                            Eigen::Ref<Eigen::VectorXd> out) const {
  for (int k = 0; k < Components(); ++k) out[k] = ComponentLogDensity(k, x);
}

double GaussianMixture::LogDensity(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  // Streaming log-sum-exp: no buffer, any component count.
  double top = -std::numeric_limits<double>::infinity();
  double sum = 0;
  for (int k = 0; k < Components(); ++k) {
    const double term = log_weights_[k] + ComponentLogDensity(k, x);
    if (term > top) {
      sum = sum * std::exp(top - term) + 1.0;
      top = term;
    } else {
      sum += std::exp(term - top);
    }
  }
  return std::isfinite(top) ? top + std::log(sum) : top;
}

double GaussianMixture::Membership(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> out) const {
  ComponentLogDensities(x, out);
  out += log_weights_;
  const double log_p = LogSumExp(out);
  out = (out.array() - log_p).exp();
  return log_p;
}

void GaussianMixture::Transform(int k, const Eigen::Ref<const Eigen::VectorXd>& z, Eigen::Ref<Eigen::VectorXd> out) const {
  out.noalias() = cholesky_[k].triangularView<Eigen::Lower>() * z;
  out += means_.col(k);
}

void GaussianMixture::Sample(int k, std::mt19937_64& rng, Eigen::Ref<Eigen::VectorXd> out) const {
  std::normal_distribution<double> normal;
  ModelVector z(Dims());
  for (int i = 0; i < Dims(); ++i) z[i] = normal(rng);
  Transform(k, z, out);
}

double GaussianMixture::MeanLogLikelihood(const Eigen::MatrixXd& samples) const {
  double sum = 0;
  for (Eigen::Index i = 0; i < samples.cols(); ++i) sum += LogDensity(samples.col(i));
  return samples.cols() > 0 ? sum / static_cast<double>(samples.cols()) : 0.0;
}

GaussianMixture GaussianMixture::Fit(const Eigen::MatrixXd& x, const MixtureFitOptions& options,
                                     MixtureFitReport* report) {
  const int d = static_cast<int>(x.rows());
  const Eigen::Index n = x.cols();
  if (d < 1 || d > kMaxModelDims)
    throw std::invalid_argument("GaussianMixture::Fit: dimension " + std::to_string(d) + " outside 1.." +
                                std::to_string(kMaxModelDims));
  if (n < 2) throw std::invalid_argument("GaussianMixture::Fit needs at least two samples");
  if (options.components < 1) throw std::invalid_argument("GaussianMixture::Fit needs at least one component");
  const double min_support = options.min_support >= 0 ? options.min_support : d + 1.0;
  // No point starting more components than the data can support.
  const Eigen::Index affordable = std::max<Eigen::Index>(1, static_cast<Eigen::Index>(n / std::max(1.0, min_support)));
  int k_count = static_cast<int>(std::min<Eigen::Index>(options.components, affordable));

  MixtureFitReport local_report;
  MixtureFitReport& rep = report ? *report : local_report;
  rep = MixtureFitReport{};
  rep.requested_components = options.components;

  // The floor F: a share of each dimension's variance (never exactly zero).
  const Eigen::VectorXd data_mean = x.rowwise().mean();
  Eigen::VectorXd variance = (x.colwise() - data_mean).rowwise().squaredNorm() / static_cast<double>(n);
  const double largest = std::max(variance.maxCoeff(), std::numeric_limits<double>::min());
  variance = variance.cwiseMax(1e-12 * largest);
  const Eigen::VectorXd floor_diag = options.covariance_floor * variance;
  const double a = options.prior_samples;

  // Start: k-means++ seeds refined by Lloyd, then moments of the hard clusters.
  std::mt19937_64 rng(options.seed);
  Eigen::MatrixXd centres = KMeansPlusPlusSeeds(x, k_count, rng);
  const std::vector<int> label = LloydAssign(x, centres, options.kmeans_iterations);
  // Responsibilities r_ik, n x K: one contiguous column per component, as the
  // E-step writes and the M-step reads them.
  Eigen::MatrixXd resp = Eigen::MatrixXd::Zero(n, k_count);
  for (Eigen::Index i = 0; i < n; ++i) resp(i, label[i]) = 1.0;

  Eigen::VectorXd weights;
  Eigen::MatrixXd means;
  std::vector<Eigen::MatrixXd> covariances;
  Eigen::MatrixXd log_joint;  // log w_k + log N(x_i | k), n x K
  Eigen::MatrixXd whitened(d, n), centred(d, n), weighted(d, n);  // reused buffers

  // M-step from `resp`: drops starved components, re-estimates the rest.
  auto maximise = [&](int iteration) {
    const Eigen::VectorXd support_all = resp.colwise().sum().transpose();
    std::vector<int> keep;
    for (int k = 0; k < resp.cols(); ++k)
      if (support_all[k] >= min_support) keep.push_back(k);
      else if (iteration >= 0) rep.drop_iterations.push_back(iteration);
    if (keep.empty()) {  // cannot happen with min_support <= n, but never leave an empty mixture
      Eigen::Index best = 0;
      support_all.maxCoeff(&best);
      keep.push_back(static_cast<int>(best));
    }
    const int kept = static_cast<int>(keep.size());
    weights.resize(kept);
    means.resize(d, kept);
    covariances.assign(kept, Eigen::MatrixXd());
    double total_support = 0;
    for (int k : keep) total_support += support_all[k];
    for (int j = 0; j < kept; ++j) {
      const auto r = resp.col(keep[j]).transpose();
      const double support = support_all[keep[j]];
      weights[j] = support / total_support;
      means.col(j) = (x * r.transpose()) / support;
      centred = x.colwise() - means.col(j);
      weighted = centred.array().rowwise() * r.array();
      const Eigen::MatrixXd scatter = weighted * centred.transpose();
      covariances[j] = FlooredCovariance(scatter, support, floor_diag, a);
    }
  };
  maximise(-1);  // initial drops (tiny k-means clusters) are not EM drops

  GaussianMixture mixture(weights, means, covariances);
  double previous_objective = -std::numeric_limits<double>::infinity();
  for (int iteration = 0;; ++iteration) {
    // E-step: log w_k + log N(x_i | k) with Z = L⁻¹(X − μ_k) for all samples at once.
    const int kk = mixture.Components();
    log_joint.resize(n, kk);
    double log_prior = 0;
    for (int k = 0; k < kk; ++k) {
      whitened = x.colwise() - mixture.means_.col(k);
      mixture.cholesky_[k].triangularView<Eigen::Lower>().solveInPlace(whitened);
      log_joint.col(k) = (mixture.log_weights_[k] + mixture.log_normalisers_[k]) -
                         0.5 * whitened.colwise().squaredNorm().transpose().array();
      log_prior += LogCovariancePrior(mixture.cholesky_[k], floor_diag, a);
    }
    // r_ik = exp(log_joint_ik − log p(x_i)), log p(x_i) by log-sum-exp over k;
    // whole-column array operations, one (vectorised) exp per entry.
    const Eigen::VectorXd top = log_joint.rowwise().maxCoeff();
    resp = (log_joint.colwise() - top).array().exp();
    const Eigen::VectorXd sums = resp.rowwise().sum();
    resp.array().colwise() /= sums.array();
    const double log_likelihood = top.sum() + sums.array().log().sum();
    const double objective = log_likelihood + log_prior;
    rep.log_likelihood.push_back(log_likelihood);
    rep.objective.push_back(objective);
    rep.final_log_likelihood = log_likelihood;
    rep.iterations = iteration;
    // After a drop the objective is that of a smaller mixture: not a convergence signal.
    const bool dropped_last = !rep.drop_iterations.empty() && rep.drop_iterations.back() == iteration - 1;
    if (iteration > 0 && !dropped_last &&
        (objective - previous_objective) < options.tolerance * static_cast<double>(n)) {
      rep.converged = true;
      break;
    }
    if (iteration >= options.max_iterations) break;
    previous_objective = objective;
    maximise(iteration);
    mixture = GaussianMixture(weights, means, covariances);
  }
  return mixture;
}

}  // namespace hdtrack
