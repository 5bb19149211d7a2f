// A map u -> x with its exact Jacobian: what the policy, feedback and nullspace tools need.
#pragma once

#include <Eigen/Core>
#include <memory>

namespace eq {

/// What a map may keep between evaluations for one caller (one thread at a time), e.g. the
/// hidden activations of the last point. Made by DifferentiableMap::makeScratch().
class EvaluationScratch {
 public:
  virtual ~EvaluationScratch() = default;
};

/// phi: R^m -> R^d with J = dphi/du (d x m). Implemented by ForwardModel and by LinearMap (tests).
class DifferentiableMap {
 public:
  virtual ~DifferentiableMap() = default;
  virtual int inputDim() const = 0;
  virtual int outputDim() const = 0;
  /// x = phi(u); if `jacobian` is non-null it receives dphi/du (resized to d x m).
  virtual Eigen::VectorXd evaluate(const Eigen::VectorXd& u,
                                   Eigen::MatrixXd* jacobian = nullptr) const = 0;
  /// A scratch for evaluateReusing, or nullptr if the map has nothing worth keeping.
  virtual std::unique_ptr<EvaluationScratch> makeScratch() const { return nullptr; }
  /// evaluate() that may reuse `scratch` (from this map's makeScratch(), or nullptr): asking for
  /// the Jacobian at the point of the previous call then skips the forward pass. Same values,
  /// bit for bit, as evaluate(). (SLSQP asks for phi at a line-search point, then phi and J.)
  virtual Eigen::VectorXd evaluateReusing(const Eigen::VectorXd& u, Eigen::MatrixXd* jacobian,
                                          EvaluationScratch* scratch) const {
    (void)scratch;
    return evaluate(u, jacobian);
  }
};

/// phi(u) = A u + b: a stand-in with closed-form answers for tests.
class LinearMap final : public DifferentiableMap {
 public:
  LinearMap(Eigen::MatrixXd A, Eigen::VectorXd b) : A_(std::move(A)), b_(std::move(b)) {}
  int inputDim() const override { return static_cast<int>(A_.cols()); }
  int outputDim() const override { return static_cast<int>(A_.rows()); }
  Eigen::VectorXd evaluate(const Eigen::VectorXd& u, Eigen::MatrixXd* jacobian) const override {
    if (jacobian) *jacobian = A_;
    return A_ * u + b_;
  }

 private:
  Eigen::MatrixXd A_;
  Eigen::VectorXd b_;
};

}  // namespace eq
