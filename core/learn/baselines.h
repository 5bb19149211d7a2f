// The methods Driess et al. 2018 compare in Sec. IV-E and V-A (Fig. 6): goal-directed babbling
// with the eq. 4 policy ("ours"), learning with a distal teacher, weighted inverse regression
// (eq. 13), uniform random babbling, and the ablations lambda = 0 and no exploration noise. Every
// method runs inside the same Babbler loop (same targets, noise, settling, dataset, network size
// and training schedule); only the choice of the next u and the learned policy differ.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "core/learn/babbler.h"
#include "core/learn/inverse_model.h"
#include "core/learn/policy.h"
#include "core/base/rng.h"

namespace eq {

enum class Method {
  Ours,
  DistalTeacher,
  DistalReachedOnly,
  WeightedInverse,
  UniformBabbling,
  Lambda0,
  NoNoise
};

/// Name (command line), label (tables, legends) and what the method does.
struct MethodDescription {
  Method method;
  std::string name;     ///< "ours", "distal", "weighted", "uniform", "lambda0", "nonoise"
  std::string label;    ///< e.g. "distal teacher"
  std::string summary;  ///< one line
};

/// All methods in the paper's order (ours first).
const std::vector<MethodDescription>& allMethods();
const MethodDescription& describeMethod(Method m);
/// Throws std::invalid_argument listing the known names.
Method parseMethod(const std::string& name);

/// The babbling settings a method runs with: lambda0 sets policy.lambda = 0 (babbling and
/// evaluation), nonoise sets both sigmas (and the unpaired sigma) to 0; the others are unchanged.
BabblingConfig methodConfig(const BabblingConfig& base, Method m);

/// Shared part of the two inverse-model baselines: proposes u = pi(x_ref); the inverse network
/// (same hidden sizes and training schedule as the forward model, input normalised like the
/// forward model's output, sigmoid output onto the policy box) is built at the first learn().
class InverseModelStrategy : public BabblingStrategy {
 public:
  explicit InverseModelStrategy(std::uint64_t seed) : seed_(seed), rng_(seed) {}
  StimulationProposal propose(const Babbler& babbler, const Eigen::VectorXd& x_ref, int n) override;
  /// The inverse network, or nullptr before the first learn().
  const InverseModel* inverse() const { return inverse_.get(); }

 protected:
  InverseModel& ensureInverse(const Babbler& babbler);
  std::uint64_t seed_;
  Rng rng_;
  std::unique_ptr<InverseModel> inverse_;
};

/// Distal teacher (Sec. IV-E.1, Jordan & Rumelhart 1992): the forward model phi is trained as in
/// ours; then pi is trained so that phi(pi(x)) = x with phi frozen (InverseModel::trainDistal,
/// same epochs and batch size), on the dataset's reached positions x_i and, unless
/// `reached_only`, also on its goals x_ref,i. The distal loss needs no u label, so the goals can
/// be used; without them pi only learns where its own bad early stimulations went and stays
/// hundreds of mm off the workspace on the human arm (method "distal_reached").
class DistalTeacherStrategy final : public InverseModelStrategy {
 public:
  DistalTeacherStrategy(std::uint64_t seed, bool reached_only)
      : InverseModelStrategy(seed), reached_only_(reached_only) {}
  double learn(const Babbler& babbler) override;

 private:
  bool reached_only_;
};

/// Direct inverse regression weighted by exp(-||u_i||^2) (Sec. IV-E.2, eq. 13) on the dataset's
/// (x_i, u_i). No forward model is trained.
class WeightedInverseStrategy final : public InverseModelStrategy {
 public:
  using InverseModelStrategy::InverseModelStrategy;
  double learn(const Babbler& babbler) override;
  bool trainsForwardModel() const override { return false; }
};

/// Uniform random babbling (Sec. V-A.1): u uniform on the policy box, no exploration noise; the
/// forward model is trained as in ours and the policy is eq. 4 on it.
class UniformBabblingStrategy final : public BabblingStrategy {
 public:
  explicit UniformBabblingStrategy(std::uint64_t seed) : rng_(seed) {}
  StimulationProposal propose(const Babbler& babbler, const Eigen::VectorXd& x_ref, int n) override;

 private:
  Rng rng_;
};

/// One method's learner: a Babbler with the method's settings and strategy, and the policy the
/// method has learned. Not thread-safe; one per worker (each with its own plant).
class MethodLearner {
 public:
  /// Throws std::invalid_argument like Babbler for settings that do not fit the plant.
  MethodLearner(Plant& plant, const BabblingConfig& base, Method method);
  Method method() const { return method_; }
  const BabblingConfig& config() const { return babbler_->config(); }
  Babbler& babbler() { return *babbler_; }
  const Babbler& babbler() const { return *babbler_; }
  /// Babbler::initialise (the strategy learns from the u0 sample too).
  bool initialise(std::string* failure = nullptr) { return babbler_->initialise(failure); }
  /// The learned policy pi(x_ref): eq. 4 on the forward model (ours, ablations, uniform), or the
  /// inverse network (distal, weighted: constraint_met false, predicted_x = phi(u) for distal,
  /// NaN for weighted, which has no forward model; status "inverse_model").
  PolicyResult policy(const Eigen::VectorXd& x_ref) const;
  /// The inverse network of distal / weighted (nullptr otherwise or before initialise).
  const InverseModel* inverseModel() const;

 private:
  Method method_;
  std::unique_ptr<Babbler> babbler_;
  std::shared_ptr<InverseModelStrategy> inverse_strategy_;
};

}  // namespace eq
