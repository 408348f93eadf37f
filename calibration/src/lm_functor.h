#pragma once
// The functor shape Eigen's MINPACK port (unsupported/Eigen/NonLinearOptimization)
// expects: residuals(x) via operator(), and df(x) for an analytic Jacobian or
// Eigen::NumericalDiff for MINPACK lmdif's forward differences.
#include <Eigen/Core>

namespace hdtrack::calib::detail {

struct LmFunctor {
  using Scalar = double;
  enum { InputsAtCompileTime = Eigen::Dynamic, ValuesAtCompileTime = Eigen::Dynamic };
  using InputType = Eigen::VectorXd;
  using ValueType = Eigen::VectorXd;
  using JacobianType = Eigen::MatrixXd;

  LmFunctor(int inputs, int values) : inputs_(inputs), values_(values) {}
  int inputs() const { return inputs_; }
  int values() const { return values_; }

 private:
  int inputs_, values_;
};

}  // namespace hdtrack::calib::detail
