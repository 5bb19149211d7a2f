#include "core/learn/baselines.h"

#include <chrono>
#include <cmath>
#include <stdexcept>

namespace eq {

const std::vector<MethodDescription>& allMethods() {
  static const std::vector<MethodDescription> kMethods{
      {Method::Ours, "ours", "ours (lambda = 1)",
       "goal-directed babbling, forward model + eq. 4 policy (SLSQP)"},
      {Method::DistalTeacher, "distal", "distal teacher",
       "inverse network trained through the frozen forward model, phi(pi(x)) = x on reached "
       "positions and goals (Sec. IV-E.1)"},
      {Method::DistalReachedOnly, "distal_reached", "distal teacher, reached x only",
       "the distal teacher trained on the reached positions alone"},
      {Method::WeightedInverse, "weighted", "weighted regression",
       "inverse network regressed on (x, u) weighted by exp(-|u|^2) (eq. 13)"},
      {Method::UniformBabbling, "uniform", "uniform babbling",
       "u uniform on [0, 1]^m, forward model + eq. 4 policy (Sec. V-A.1)"},
      {Method::Lambda0, "lambda0", "ours, lambda = 0",
       "ours without the u0 regulariser (Sec. V-A.2)"},
      {Method::NoNoise, "nonoise", "ours, no noise", "ours without exploration noise (eq. 11 off)"},
  };
  return kMethods;
}

const MethodDescription& describeMethod(Method m) {
  for (const MethodDescription& d : allMethods())
    if (d.method == m) return d;
  throw std::logic_error("describeMethod: unknown method");
}

Method parseMethod(const std::string& name) {
  std::string known;
  for (const MethodDescription& d : allMethods()) {
    if (d.name == name) return d.method;
    known += (known.empty() ? "" : ", ") + d.name;
  }
  throw std::invalid_argument("unknown method '" + name + "' (known: " + known + ")");
}

BabblingConfig methodConfig(const BabblingConfig& base, Method m) {
  BabblingConfig c = base;
  if (m == Method::Lambda0) c.policy.lambda = 0.0;
  if (m == Method::NoNoise) c.noise.sigma1 = c.noise.sigma2 = c.noise.unpaired_sigma = 0.0;
  return c;
}

InverseModel& InverseModelStrategy::ensureInverse(const Babbler& b) {
  if (!inverse_) {
    const BabblingConfig& c = b.config();
    const int m = static_cast<int>(c.policy.u0.size());
    inverse_ = std::make_unique<InverseModel>(
        Eigen::VectorXd(b.x0()), c.model.output_scale_m, policyLowerBounds(c.policy, m),
        policyUpperBounds(c.policy, m), c.model.mlp.hidden_sizes,
        Rng::deriveSeed(seed_, RandomStream::kInverseModel));
  }
  return *inverse_;
}

StimulationProposal InverseModelStrategy::propose(const Babbler& b, const Eigen::VectorXd& x_ref,
                                                  int) {
  StimulationProposal p;
  p.u = ensureInverse(b).evaluate(x_ref);
  return p;
}

double DistalTeacherStrategy::learn(const Babbler& b) {
  Eigen::MatrixXd U, X;
  b.dataset().usableMatrices(&U, &X);
  if (!reached_only_) {  // the goals too (the u0 sample has none)
    std::vector<const Eigen::VectorXd*> goals;
    for (const Sample& s : b.dataset().samples)
      if (s.usable && s.x_ref.size() == X.cols() && s.x_ref.allFinite()) goals.push_back(&s.x_ref);
    Eigen::MatrixXd both(X.rows() + static_cast<Eigen::Index>(goals.size()), X.cols());
    both.topRows(X.rows()) = X;
    for (size_t i = 0; i < goals.size(); ++i)
      both.row(X.rows() + static_cast<Eigen::Index>(i)) = goals[i]->transpose();
    X.swap(both);
  }
  return ensureInverse(b)
      .trainDistal(b.model(), X, b.config().model.training, rng_.engine())
      .final_loss;
}

double WeightedInverseStrategy::learn(const Babbler& b) {
  Eigen::MatrixXd U, X;
  b.dataset().usableMatrices(&U, &X);
  return ensureInverse(b).trainWeighted(X, U, b.config().model.training, rng_.engine()).final_loss;
}

StimulationProposal UniformBabblingStrategy::propose(const Babbler& b, const Eigen::VectorXd&,
                                                     int) {
  const BabblingConfig& c = b.config();
  const int m = static_cast<int>(c.policy.u0.size());
  const Eigen::VectorXd lo = policyLowerBounds(c.policy, m), hi = policyUpperBounds(c.policy, m);
  StimulationProposal p;
  p.u.resize(m);
  for (int i = 0; i < m; ++i) p.u[i] = lo[i] + (hi[i] - lo[i]) * rng_.uniform01();
  p.add_noise = false;
  return p;
}

MethodLearner::MethodLearner(Plant& plant, const BabblingConfig& base, Method method)
    : method_(method), babbler_(std::make_unique<Babbler>(plant, methodConfig(base, method))) {
  switch (method) {
    case Method::DistalTeacher:
    case Method::DistalReachedOnly:
      inverse_strategy_ =
          std::make_shared<DistalTeacherStrategy>(base.seed, method == Method::DistalReachedOnly);
      babbler_->setStrategy(inverse_strategy_);
      break;
    case Method::WeightedInverse:
      inverse_strategy_ = std::make_shared<WeightedInverseStrategy>(base.seed);
      babbler_->setStrategy(inverse_strategy_);
      break;
    case Method::UniformBabbling:
      babbler_->setStrategy(std::make_shared<UniformBabblingStrategy>(
          Rng::deriveSeed(base.seed, RandomStream::kUniformBabbling)));
      break;
    case Method::Ours:
    case Method::Lambda0:
    case Method::NoNoise:
      break;
  }
}

const InverseModel* MethodLearner::inverseModel() const {
  return inverse_strategy_ ? inverse_strategy_->inverse() : nullptr;
}

PolicyResult MethodLearner::policy(const Eigen::VectorXd& x_ref) const {
  const InverseModel* pi = inverseModel();
  if (!pi) return solvePolicy(babbler_->model(), x_ref, babbler_->config().policy);
  const auto t0 = std::chrono::steady_clock::now();
  PolicyResult r;
  r.u = pi->evaluate(x_ref);
  r.predicted_x = method_ == Method::DistalTeacher || method_ == Method::DistalReachedOnly
                      ? babbler_->model().evaluate(r.u)
                      : Eigen::VectorXd::Constant(x_ref.size(), std::nan(""));
  r.constraint_violation_m =
      r.predicted_x.allFinite() ? (r.predicted_x - x_ref).cwiseAbs().maxCoeff() : std::nan("");
  r.cost = policyCost(babbler_->config().policy, r.u);
  r.status = "inverse_model";
  r.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace eq
