#include "hdtrack/core/model/hmm.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace hdtrack {
namespace {

// One sequence's scaled forward-backward quantities.
struct ForwardBackward {
  Eigen::MatrixXd alpha;  // N x T, α̂_t = p(state | o_1..o_t), columns sum to 1
  Eigen::MatrixXd beta;   // N x T, scaled so Σ_i α̂_t(i) β̂_t(i) = 1
  Eigen::VectorXd log_scale;  // log c_t: log p(o_t | o_1..o_{t-1})
};

// Forward pass: u = Aᵀ α̂_{t−1} (π at t = 1), α̂_t ∝ u ∘ b_t, c_t = Σ_j u_j b_j(o_t),
// each step in logs shifted by its maximum so no density underflows.
void Forward(const Eigen::MatrixXd& a, const Eigen::VectorXd& pi, const Eigen::MatrixXd& log_b, ForwardBackward& fb) {
  const Eigen::Index n = log_b.rows(), t_count = log_b.cols();
  fb.alpha.resize(n, t_count);
  fb.log_scale.resize(t_count);
  Eigen::VectorXd u(n), v(n);
  for (Eigen::Index t = 0; t < t_count; ++t) {
    if (t == 0) u = pi;
    else u.noalias() = a.transpose() * fb.alpha.col(t - 1);
    double top = -std::numeric_limits<double>::infinity();
    for (Eigen::Index j = 0; j < n; ++j) {
      v[j] = u[j] > 0 ? std::log(u[j]) + log_b(j, t) : -std::numeric_limits<double>::infinity();
      top = std::max(top, v[j]);
    }
    if (!std::isfinite(top))
      throw std::runtime_error("Hmm: frame " + std::to_string(t) + " is impossible under the model");
    auto column = fb.alpha.col(t);
    column = (v.array() - top).exp();
    const double sum = column.sum();
    column /= sum;
    fb.log_scale[t] = top + std::log(sum);
  }
}

// Backward pass with the forward scales: β̂_T = 1, β̂_t = A (b_{t+1} ∘ β̂_{t+1}) / c_{t+1}.
// Returns W (N x T−1), W_t = b_{t+1} ∘ β̂_{t+1} / c_{t+1}, for the transition counts.
Eigen::MatrixXd Backward(const Eigen::MatrixXd& a, const Eigen::MatrixXd& log_b, ForwardBackward& fb) {
  const Eigen::Index n = log_b.rows(), t_count = log_b.cols();
  fb.beta.resize(n, t_count);
  fb.beta.col(t_count - 1).setOnes();
  Eigen::MatrixXd w(n, std::max<Eigen::Index>(t_count - 1, 0));
  for (Eigen::Index t = t_count - 2; t >= 0; --t) {
    // b_j / c can only be huge for a state the forward pass gives ~no mass; the
    // clamp keeps that product from overflowing without changing any posterior.
    w.col(t) = (log_b.col(t + 1).array() - fb.log_scale[t + 1]).min(700.0).exp() * fb.beta.col(t + 1).array();
    fb.beta.col(t).noalias() = a * w.col(t);
  }
  return w;
}

}  // namespace

Hmm::Hmm(int states)
    : Hmm(Eigen::MatrixXd::Constant(states, states, 1.0 / states), Eigen::VectorXd::Constant(states, 1.0 / states)) {}

Hmm::Hmm(Eigen::MatrixXd transition, Eigen::VectorXd initial)
    : transition_(std::move(transition)), initial_(std::move(initial)) {
  if (transition_.rows() != initial_.size() || transition_.cols() != initial_.size())
    throw std::invalid_argument("Hmm: transition matrix " + std::to_string(transition_.rows()) + "x" +
                                std::to_string(transition_.cols()) + " does not match " +
                                std::to_string(initial_.size()) + " states");
}

void Hmm::PredictNext(const Eigen::Ref<const Eigen::VectorXd>& current, Eigen::Ref<Eigen::VectorXd> next) const {
  next.noalias() = transition_.transpose() * current;
}

double Hmm::LogLikelihood(const Eigen::MatrixXd& log_b) const {
  if (log_b.cols() == 0) return 0.0;
  ForwardBackward fb;
  Forward(transition_, initial_, log_b, fb);
  return fb.log_scale.sum();
}

HmmTrainReport Hmm::BaumWelch(const std::vector<Eigen::MatrixXd>& sequences, const HmmTrainOptions& options) {
  const int n = States();
  HmmTrainReport report;
  for (const Eigen::MatrixXd& s : sequences) {
    if (s.rows() != n)
      throw std::invalid_argument("Hmm::BaumWelch: a sequence has " + std::to_string(s.rows()) +
                                  " state densities, the model " + std::to_string(n) + " states");
    report.frames += s.cols();
  }
  ForwardBackward fb;
  for (int iteration = 0;; ++iteration) {
    // E-step over every sequence: expected transition counts ξ and first-frame occupancy γ_1.
    Eigen::MatrixXd forward_backward_outer = Eigen::MatrixXd::Zero(n, n);  // Σ_t α̂_t W_tᵀ
    Eigen::VectorXd first_occupancy = Eigen::VectorXd::Zero(n);
    double log_likelihood = 0;
    int used = 0;
    for (const Eigen::MatrixXd& log_b : sequences) {
      if (log_b.cols() == 0) continue;
      Forward(transition_, initial_, log_b, fb);
      log_likelihood += fb.log_scale.sum();
      const Eigen::MatrixXd w = Backward(transition_, log_b, fb);
      if (w.cols() > 0) forward_backward_outer.noalias() += fb.alpha.leftCols(w.cols()) * w.transpose();
      first_occupancy += fb.alpha.col(0).cwiseProduct(fb.beta.col(0));
      ++used;
    }
    report.log_likelihood.push_back(log_likelihood);
    report.iterations = iteration;
    const std::size_t count = report.log_likelihood.size();
    if (count >= 2 && report.log_likelihood[count - 1] - report.log_likelihood[count - 2] <
                          options.tolerance * static_cast<double>(std::max<long>(report.frames, 1))) {
      report.converged = true;
      break;
    }
    if (iteration >= options.max_iterations) break;

    // M-step: ξ_ij = a_ij Σ_t α̂_t(i) W_t(j); a_ij ← ξ_ij / Σ_j ξ_ij.
    const Eigen::MatrixXd expected = transition_.cwiseProduct(forward_backward_outer);
    for (int i = 0; i < n; ++i) {
      const double row_total = expected.row(i).sum();
      if (row_total > 0) transition_.row(i) = expected.row(i) / row_total;
    }
    if (options.estimate_initial && used > 0) initial_ = first_occupancy / first_occupancy.sum();
  }
  return report;
}

Eigen::MatrixXd LogObservations(const GaussianMixture& mixture, const Eigen::MatrixXd& observations) {
  Eigen::MatrixXd log_b(mixture.Components(), observations.cols());
  for (Eigen::Index t = 0; t < observations.cols(); ++t) mixture.ComponentLogDensities(observations.col(t), log_b.col(t));
  return log_b;
}

}  // namespace hdtrack
