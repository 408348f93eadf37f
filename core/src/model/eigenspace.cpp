#include "hdtrack/core/model/eigenspace.h"

#include <Eigen/Eigenvalues>
#include <stdexcept>
#include <string>

namespace hdtrack {

Eigenspace::Eigenspace(Eigen::VectorXd mean, Eigen::MatrixXd basis, Eigen::VectorXd all_eigenvalues, long count)
    : mean_(std::move(mean)), basis_(std::move(basis)), all_eigenvalues_(std::move(all_eigenvalues)), count_(count) {
  if (basis_.rows() != mean_.size() || all_eigenvalues_.size() != mean_.size() || basis_.cols() > mean_.size())
    throw std::invalid_argument("Eigenspace: mean " + std::to_string(mean_.size()) + ", basis " +
                                std::to_string(basis_.rows()) + "x" + std::to_string(basis_.cols()) +
                                ", eigenvalues " + std::to_string(all_eigenvalues_.size()) + " do not agree");
  projected_mean_ = basis_.transpose() * mean_;
}

Eigenspace Eigenspace::Fit(const Eigen::MatrixXd& samples, double energy_share) {
  if (samples.cols() < 2) throw std::invalid_argument("Eigenspace::Fit needs at least two samples");
  if (!(energy_share > 0 && energy_share <= 1)) throw std::invalid_argument("Eigenspace::Fit: energy share must be in (0, 1]");
  const long count = samples.cols();
  const Eigen::VectorXd mean = samples.rowwise().mean();
  const Eigen::MatrixXd centred = samples.colwise() - mean;
  // Sample covariance C = X̃ X̃ᵀ / (M − 1); D <= 54 here, so a dense symmetric
  // eigensolver on C is faster and simpler than an SVD of the D x M data.
  const Eigen::MatrixXd covariance = (centred * centred.transpose()) / static_cast<double>(count - 1);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(covariance);
  if (solver.info() != Eigen::Success) throw std::runtime_error("Eigenspace::Fit: eigen-decomposition failed");

  const int dims = static_cast<int>(mean.size());
  // Eigen returns ascending eigenvalues; the model wants them descending.
  Eigen::VectorXd eigenvalues = solver.eigenvalues().reverse().cwiseMax(0.0);
  Eigen::MatrixXd vectors = solver.eigenvectors().rowwise().reverse();
  for (int c = 0; c < dims; ++c) {
    Eigen::Index largest = 0;
    vectors.col(c).cwiseAbs().maxCoeff(&largest);
    if (vectors(largest, c) < 0) vectors.col(c) *= -1.0;
  }

  const double total = eigenvalues.sum();
  int kept = dims;
  if (total > 0) {
    double cumulative = 0;
    for (int c = 0; c < dims; ++c) {
      cumulative += eigenvalues[c];
      // The tiny tolerance keeps an exactly attained share (e.g. 1.0) from
      // asking for one more dimension through rounding.
      if (cumulative >= energy_share * total * (1 - 1e-12)) {
        kept = c + 1;
        break;
      }
    }
  }
  return Eigenspace(mean, vectors.leftCols(kept), eigenvalues, count);
}

double Eigenspace::EnergyKept() const {
  const double total = all_eigenvalues_.sum();
  return total > 0 ? Eigenvalues().sum() / total : 1.0;
}

void Eigenspace::Project(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> r) const {
  // Uᵀ(x − p̄) = Uᵀx − Uᵀp̄: no temporary for the difference.
  r.noalias() = basis_.transpose() * x;
  r -= projected_mean_;
}

void Eigenspace::Reconstruct(const Eigen::Ref<const Eigen::VectorXd>& r, Eigen::Ref<Eigen::VectorXd> x) const {
  x.noalias() = basis_ * r;
  x += mean_;
}

Eigen::VectorXd Eigenspace::Project(const Eigen::VectorXd& x) const {
  Eigen::VectorXd r(Dims());
  Project(Eigen::Ref<const Eigen::VectorXd>(x), Eigen::Ref<Eigen::VectorXd>(r));
  return r;
}

Eigen::VectorXd Eigenspace::Reconstruct(const Eigen::VectorXd& r) const {
  Eigen::VectorXd x(InputDims());
  Reconstruct(Eigen::Ref<const Eigen::VectorXd>(r), Eigen::Ref<Eigen::VectorXd>(x));
  return x;
}

}  // namespace hdtrack
