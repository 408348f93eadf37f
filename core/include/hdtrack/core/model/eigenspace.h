#pragma once
// PCA eigenmodel (paper section 2.1): the mean p̄, the D x s matrix U of the
// leading eigenvectors of the sample covariance, their eigenvalues Λ and the
// sample count, with s the fewest dimensions keeping a requested share of the
// eigen-energy (sum of eigenvalues). Projection r = Uᵀ(x − p̄), reconstruction
// x̂ = p̄ + U r.
#include <Eigen/Core>

namespace hdtrack {

// Largest vector any model node handles: 18 landmarks x 3 coordinates. Vectors
// with this maximum size live on the stack, so per-particle code never allocates.
inline constexpr int kMaxModelDims = 54;
using ModelVector = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxModelDims, 1>;

class Eigenspace {
 public:
  Eigenspace() = default;
  // mean (D), basis U (D x s, orthonormal columns), all D eigenvalues in
  // descending order (the first s belong to U), sample count.
  Eigenspace(Eigen::VectorXd mean, Eigen::MatrixXd basis, Eigen::VectorXd all_eigenvalues, long count);

  // Fits to the columns of `samples` (D x M, M >= 2) keeping the fewest leading
  // dimensions whose eigenvalues sum to at least energy_share (0, 1] of the total.
  // Eigenvector signs are fixed (largest-magnitude entry positive) so the same
  // data always gives the same basis.
  static Eigenspace Fit(const Eigen::MatrixXd& samples, double energy_share);

  int InputDims() const { return static_cast<int>(mean_.size()); }  // D
  int Dims() const { return static_cast<int>(basis_.cols()); }       // s
  long Count() const { return count_; }
  const Eigen::VectorXd& Mean() const { return mean_; }
  const Eigen::MatrixXd& Basis() const { return basis_; }
  // The s kept eigenvalues (variance along each basis vector).
  Eigen::VectorBlock<const Eigen::VectorXd> Eigenvalues() const { return all_eigenvalues_.head(Dims()); }
  const Eigen::VectorXd& AllEigenvalues() const { return all_eigenvalues_; }
  // Share of the total eigen-energy the kept dimensions hold, in [0, 1].
  double EnergyKept() const;

  // r = Uᵀ(x − p̄); x has D entries, r gets s. Allocation-free: r must already
  // have size s (e.g. a ModelVector resized by the caller once).
  void Project(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> r) const;
  // x = p̄ + U r; r has s entries, x gets D. Allocation-free as Project.
  void Reconstruct(const Eigen::Ref<const Eigen::VectorXd>& r, Eigen::Ref<Eigen::VectorXd> x) const;
  // Allocating conveniences for tools and tests.
  Eigen::VectorXd Project(const Eigen::VectorXd& x) const;
  Eigen::VectorXd Reconstruct(const Eigen::VectorXd& r) const;

 private:
  Eigen::VectorXd mean_;
  Eigen::MatrixXd basis_;
  Eigen::VectorXd all_eigenvalues_;
  Eigen::VectorXd projected_mean_;  // Uᵀ p̄, so Project is one matrix-vector product
  long count_ = 0;
};

}  // namespace hdtrack
