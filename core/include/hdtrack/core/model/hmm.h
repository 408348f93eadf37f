#pragma once
// Continuous-observation hidden Markov model over the root node's mixture
// components (paper section 2.2): state j is Gaussian component j, its
// observation density b_j(o) = N(o; μ_j, Σ_j) is fixed, and only the
// transitions A (and optionally the start probabilities π) are re-estimated by
// Baum-Welch. Training starts from A uniform and π uniform, as in the paper.
//
// Because the densities never change, training takes the per-frame
// log b_j(o_t) precomputed once (one states x T matrix per sequence, see
// LogObservations). The forward-backward recursions are scaled per frame
// (Rabiner 1989), with each frame's densities first shifted by their maximum so
// nothing underflows however far a frame is from every component.
#include <Eigen/Core>
#include <vector>

#include "hdtrack/core/model/mixture.h"

namespace hdtrack {

struct HmmTrainOptions {
  int max_iterations = 20;
  // Stop when the log-likelihood improves by less than this many nats per frame.
  double tolerance = 1e-6;
  bool estimate_initial = false;  // re-estimate π too (the paper keeps it uniform)
};

struct HmmTrainReport {
  // Total log-likelihood over all sequences, of the parameters entering each
  // iteration (entry 0: the uniform start); never decreases.
  std::vector<double> log_likelihood;
  int iterations = 0;  // re-estimations performed
  bool converged = false;
  long frames = 0;
};

class Hmm {
 public:
  Hmm() = default;
  explicit Hmm(int states);  // uniform A and π
  // A (rows sum to 1: a_ij = p(state j at t+1 | state i at t)), π (sums to 1).
  Hmm(Eigen::MatrixXd transition, Eigen::VectorXd initial);

  int States() const { return static_cast<int>(initial_.size()); }
  const Eigen::MatrixXd& Transition() const { return transition_; }
  const Eigen::VectorXd& Initial() const { return initial_; }

  // Distribution over next states given the current one: next_j = Σ_i current_i a_ij
  // (next = Aᵀ current). Allocation-free; `next` has size States().
  void PredictNext(const Eigen::Ref<const Eigen::VectorXd>& current, Eigen::Ref<Eigen::VectorXd> next) const;

  // log p(o_1..o_T) by the scaled forward recursion; log_b is States() x T.
  double LogLikelihood(const Eigen::MatrixXd& log_b) const;

  // Baum-Welch over several sequences (one per training clip), each given as
  // its States() x T_s matrix of log b_j(o_t). Updates A (and π when asked).
  // A state never visited keeps its previous row.
  HmmTrainReport BaumWelch(const std::vector<Eigen::MatrixXd>& log_b_sequences, const HmmTrainOptions& options);

 private:
  Eigen::MatrixXd transition_;
  Eigen::VectorXd initial_;
};

// log b_j(o_t) for every component j and every column o_t of `observations`
// (the sequence's coordinates in the mixture's eigenspace, d x T).
Eigen::MatrixXd LogObservations(const GaussianMixture& mixture, const Eigen::MatrixXd& observations);

}  // namespace hdtrack
