#include "core/learn/policy.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <nlopt.hpp>
#include <stdexcept>
#include <vector>

namespace eq {

namespace {

std::string sizeMessage(const char* field, Eigen::Index got, int want) {
  return std::string("PolicyConfig.") + field + ": size " + std::to_string(got) + ", expected " +
         std::to_string(want);
}

Eigen::VectorXd weightDiag(const PolicyConfig& cfg, int m) {
  return cfg.weight_diag.size() == 0 ? Eigen::VectorXd::Ones(m) : cfg.weight_diag;
}

// "feasible beats infeasible; among feasible, lower cost; among infeasible, lower violation"
bool isBetter(double cost_a, double violation_a, double cost_b, double violation_b,
              double tolerance) {
  const bool feasible_a = violation_a <= tolerance;
  const bool feasible_b = violation_b <= tolerance;
  if (feasible_a != feasible_b) return feasible_a;
  return feasible_a ? cost_a < cost_b : violation_a < violation_b;
}

std::string resultName(nlopt::result r) {
  switch (r) {
    case nlopt::SUCCESS:
      return "success";
    case nlopt::STOPVAL_REACHED:
      return "stopval_reached";
    case nlopt::FTOL_REACHED:
      return "ftol_reached";
    case nlopt::XTOL_REACHED:
      return "xtol_reached";
    case nlopt::MAXEVAL_REACHED:
      return "maxeval_reached";
    case nlopt::MAXTIME_REACHED:
      return "maxtime_reached";
    default:
      return "nlopt_result_" + std::to_string(static_cast<int>(r));
  }
}

// state shared by the NLopt callbacks of one solve
struct SolveContext {
  const DifferentiableMap* phi{nullptr};
  const PolicyConfig* cfg{nullptr};
  Eigen::VectorXd x_ref;
  int m{0}, d{0};
  int evaluations{0}, jacobian_evaluations{0};
  std::string failure;  // set when phi threw or returned non-finite values
  // the map's own state between calls: SLSQP asks for phi at a line-search point, then for phi
  // and J at the same point once it accepts it; the map then skips its forward pass
  std::unique_ptr<EvaluationScratch> scratch;
  // last phi evaluation (SLSQP may ask twice at one point)
  Eigen::VectorXd cached_u, cached_x;
  Eigen::MatrixXd cached_J;
  bool cache_valid{false}, cache_has_jacobian{false};
  // best point seen by the constraint callback
  Eigen::VectorXd best_u;
  double best_cost{std::numeric_limits<double>::infinity()};
  double best_violation{std::numeric_limits<double>::infinity()};

  // phi(u) (and J if wanted), reusing the last evaluation at the same u
  const Eigen::VectorXd& evaluate(const Eigen::VectorXd& u, bool want_jacobian) {
    const bool hit = cache_valid && cached_u.size() == u.size() && cached_u == u &&
                     (cache_has_jacobian || !want_jacobian);
    if (!hit) {
      cached_x = phi->evaluateReusing(u, want_jacobian ? &cached_J : nullptr, scratch.get());
      ++evaluations;
      if (want_jacobian) ++jacobian_evaluations;
      cached_u = u;
      cache_valid = true;
      cache_has_jacobian = want_jacobian;
      if (cached_x.size() != d) throw std::runtime_error("phi returned a vector of wrong size");
      if (!cached_x.allFinite()) throw std::runtime_error("phi returned a non-finite position");
      if (want_jacobian && (cached_J.rows() != d || cached_J.cols() != m || !cached_J.allFinite()))
        throw std::runtime_error("phi returned a malformed or non-finite Jacobian");
    }
    return cached_x;
  }
};

double objectiveCallback(unsigned n, const double* x, double* grad, void* data) {
  auto* ctx = static_cast<SolveContext*>(data);
  const Eigen::Map<const Eigen::VectorXd> u(x, n);
  Eigen::VectorXd g;
  const double f = policyCost(*ctx->cfg, u, grad ? &g : nullptr);
  if (grad) Eigen::Map<Eigen::VectorXd>(grad, n) = g;
  return f;
}

void constraintCallback(unsigned d, double* result, unsigned n, const double* x, double* grad,
                        void* data) {
  auto* ctx = static_cast<SolveContext*>(data);
  const Eigen::VectorXd u = Eigen::Map<const Eigen::VectorXd>(x, n);
  try {
    // c(u) = phi(u) - x_ref (eq. 4b); NLopt wants grad row-major: grad[i n + j] = dc_i/du_j
    const Eigen::VectorXd& phi_u = ctx->evaluate(u, grad != nullptr);
    const Eigen::VectorXd c = phi_u - ctx->x_ref;
    Eigen::Map<Eigen::VectorXd>(result, d) = c;
    if (grad) {
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
          grad, d, n) = ctx->cached_J;
    }
    // remember the best point seen, for stops that leave NLopt's x infeasible
    const double violation = c.lpNorm<Eigen::Infinity>();
    const double cost = policyCost(*ctx->cfg, u);
    if (ctx->best_u.size() == 0 || isBetter(cost, violation, ctx->best_cost, ctx->best_violation,
                                            ctx->cfg->constraint_tolerance_m)) {
      ctx->best_u = u;
      ctx->best_cost = cost;
      ctx->best_violation = violation;
    }
  } catch (const std::exception& e) {
    // keep the message; NLopt's wrapper would replace it by "nlopt failure"
    ctx->failure = e.what();
    throw nlopt::forced_stop();
  }
}

// Up to kPolishSteps steps u <- clamp(u + W_l^-1 Jf^T (Jf W_l^-1 Jf^T)^-1 (x_ref - phi(u))) on the
// components strictly inside the box (Jf: their columns of J), each kept only if it lowers
// the violation; stops at the tolerance. The step is the least ||du||_(W + lambda I) change
// that meets the linearised (4b), so the cost moves only to second order in the violation.
int polishConstraint(SolveContext& ctx, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi,
                     Eigen::VectorXd* u, Eigen::VectorXd* x_u, double* violation) {
  constexpr int kPolishSteps = 5;
  const PolicyConfig& cfg = *ctx.cfg;
  const Eigen::VectorXd w_lambda_inv =
      (weightDiag(cfg, ctx.m).array() + std::max(cfg.lambda, 1e-12)).inverse().matrix();
  int accepted = 0;
  for (int k = 0; k<kPolishSteps&& * violation> cfg.constraint_tolerance_m; ++k) {
    // Jacobian at u; free components
    ctx.evaluate(*u, true);
    const Eigen::MatrixXd& J = ctx.cached_J;
    Eigen::VectorXd mask = Eigen::VectorXd::Zero(ctx.m);
    for (int i = 0; i < ctx.m; ++i)
      if ((*u)(i) > lo(i) && (*u)(i) < hi(i)) mask(i) = w_lambda_inv(i);
    const Eigen::MatrixXd winv_jt = mask.asDiagonal() * J.transpose();
    const Eigen::MatrixXd s = J * winv_jt;
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(s);
    const double scale = s.diagonal().cwiseAbs().maxCoeff();
    if (ldlt.info() != Eigen::Success || !(scale > 0.0) ||
        ldlt.vectorD().cwiseAbs().minCoeff() <= 1e-12 * scale)
      break;
    // the step, clamped; accepted only if the violation drops
    const Eigen::VectorXd trial =
        (*u + winv_jt * ldlt.solve(ctx.x_ref - *x_u)).cwiseMax(lo).cwiseMin(hi);
    const Eigen::VectorXd x_trial = ctx.evaluate(trial, false);
    const double v_trial = (x_trial - ctx.x_ref).lpNorm<Eigen::Infinity>();
    if (!(v_trial < *violation)) break;
    *u = trial;
    *x_u = x_trial;
    *violation = v_trial;
    ++accepted;
  }
  return accepted;
}

}  // namespace

const std::vector<Field<PolicyConfig>>& policyFields() {
  using P = PolicyConfig;
  static const std::vector<Field<P>> table{
      field("lambda", &P::lambda, 0, 1e6, "",
            "Weight of ||u - u0||^2 in the policy objective (eq. 4a); 0 turns the regulariser "
            "off."),
      field("weights", &P::weight_diag, 0, 1e6, "",
            "Per-muscle weight of ||u||_W^2 in eq. 4a, one entry per muscle.")
          .perControl(),
      field("u0", &P::u0, 0, 1, "",
            "Regulariser centre and start of the policy solve; its equilibrium x0 centres the "
            "training targets (takes effect for the targets at the next reset).")
          .perControl(),
      field("u_min", &P::u_min, 0, 1, "", "Lower stimulation bound per muscle (eq. 4c).")
          .perControl(),
      field("u_max", &P::u_max, 0, 1, "", "Upper stimulation bound per muscle (eq. 4c).")
          .perControl(),
      field("constraint_tolerance_m", &P::constraint_tolerance_m, 1e-12, 1.0, "m",
            "|phi(u) - x_ref|_inf below which the reach constraint (eq. 4b) counts as met."),
      field("max_iterations", &P::max_iterations, 1, 100000, "",
            "Cap on the objective evaluations of one SLSQP solve."),
      field("xtol_rel", &P::xtol_rel, 0.0, 1.0, "", "SLSQP relative step tolerance."),
  };
  return table;
}

void validatePolicyConfig(const PolicyConfig& cfg, int m) {
  if (m < 1) throw std::invalid_argument("PolicyConfig: map has no inputs (m < 1)");
  if (cfg.u0.size() != m) throw std::invalid_argument(sizeMessage("u0", cfg.u0.size(), m));
  if (cfg.weight_diag.size() != 0 && cfg.weight_diag.size() != m)
    throw std::invalid_argument(sizeMessage("weight_diag", cfg.weight_diag.size(), m));
  if (cfg.u_min.size() != 0 && cfg.u_min.size() != m)
    throw std::invalid_argument(sizeMessage("u_min", cfg.u_min.size(), m));
  if (cfg.u_max.size() != 0 && cfg.u_max.size() != m)
    throw std::invalid_argument(sizeMessage("u_max", cfg.u_max.size(), m));
  // ranges (u0, weights, lambda, tolerances) are the table's
  checkFields(policyFields(), cfg, "PolicyConfig");
  const Eigen::VectorXd lo = policyLowerBounds(cfg, m), hi = policyUpperBounds(cfg, m);
  if ((lo.array() > hi.array()).any() || lo.hasNaN() || hi.hasNaN())
    throw std::invalid_argument("PolicyConfig.u_min/u_max: need u_min <= u_max componentwise");
}

Eigen::VectorXd policyLowerBounds(const PolicyConfig& cfg, int m) {
  return cfg.u_min.size() == 0 ? Eigen::VectorXd::Zero(m) : cfg.u_min;
}

Eigen::VectorXd policyUpperBounds(const PolicyConfig& cfg, int m) {
  return cfg.u_max.size() == 0 ? Eigen::VectorXd::Ones(m) : cfg.u_max;
}

double policyCost(const PolicyConfig& cfg, const Eigen::VectorXd& u, Eigen::VectorXd* gradient) {
  // eq. 4a: u^T W u + lambda (u - u0)^T (u - u0), W diagonal
  const Eigen::VectorXd diff = u - cfg.u0;
  double cost = cfg.lambda * diff.squaredNorm();
  if (cfg.weight_diag.size() == 0) {
    cost += u.squaredNorm();
  } else {
    cost += (cfg.weight_diag.array() * u.array().square()).sum();
  }
  if (gradient) {
    const Eigen::VectorXd wu =
        cfg.weight_diag.size() == 0 ? u : Eigen::VectorXd(cfg.weight_diag.cwiseProduct(u));
    *gradient = 2.0 * wu + 2.0 * cfg.lambda * diff;
  }
  return cost;
}

PolicyResult solvePolicy(const DifferentiableMap& phi, const Eigen::VectorXd& x_ref,
                         const PolicyConfig& cfg, const Eigen::VectorXd* start) {
  const auto t0 = std::chrono::steady_clock::now();
  const int m = phi.inputDim(), d = phi.outputDim();
  validatePolicyConfig(cfg, m);
  if (d < 1) throw std::invalid_argument("solvePolicy: map has no outputs (d < 1)");
  if (d > m) throw std::invalid_argument("solvePolicy: more constraints than inputs (d > m)");
  if (x_ref.size() != d || !x_ref.allFinite())
    throw std::invalid_argument("solvePolicy: x_ref must be finite with size " + std::to_string(d));
  if (start && (start->size() != m || !start->allFinite()))
    throw std::invalid_argument("solvePolicy: start must be finite with size " + std::to_string(m));

  // the box (eq. 4c) and a start inside it
  const Eigen::VectorXd lo = policyLowerBounds(cfg, m), hi = policyUpperBounds(cfg, m);
  const Eigen::VectorXd u_start = (start ? *start : cfg.u0).cwiseMax(lo).cwiseMin(hi);

  SolveContext ctx;
  ctx.phi = &phi;
  ctx.scratch = phi.makeScratch();
  ctx.cfg = &cfg;
  ctx.x_ref = x_ref;
  ctx.m = m;
  ctx.d = d;

  // SLSQP (Kraft 1988) with analytic gradients; (4b) as one d-dimensional equality
  nlopt::opt opt(nlopt::LD_SLSQP, static_cast<unsigned>(m));
  opt.set_lower_bounds(std::vector<double>(lo.data(), lo.data() + m));
  opt.set_upper_bounds(std::vector<double>(hi.data(), hi.data() + m));
  opt.set_min_objective(objectiveCallback, &ctx);
  opt.add_equality_mconstraint(constraintCallback, &ctx,
                               std::vector<double>(d, cfg.constraint_tolerance_m));
  opt.set_xtol_rel(cfg.xtol_rel);
  // NLopt's SLSQP tests convergence only after a line search, by xtol/ftol (Kraft's own test is
  // off). On a ReLU net the optimum often sits on a kink: SLSQP then crawls along it, each
  // iteration a rejected full step and 4-6 backtracks moving u by ~1e-9 and the cost by < 1e-10,
  // until xtol_rel (1e-8 of u, 1e-10 for a small u) is met: 15 of the 70 evaluations of a solve
  // (bench_policy --net trained). A cost change below kCostChangeTolerance between two accepted
  // feasible iterates ends it; the solutions move by a median 8e-10 in u (max 1.2e-3, one of
  // 300 targets), every constraint still met to 1e-6 m.
  constexpr double kCostChangeTolerance = 1e-10;
  opt.set_ftol_abs(kCostChangeTolerance);
  opt.set_maxeval(cfg.max_iterations);

  // solve; NLopt stops become a status, x keeps NLopt's last/best point
  std::vector<double> x(u_start.data(), u_start.data() + m);
  double f_opt = 0.0;
  PolicyResult result;
  try {
    result.status = resultName(opt.optimize(x, f_opt));
  } catch (const nlopt::roundoff_limited&) {
    result.status = "roundoff_limited";
  } catch (const nlopt::forced_stop&) {
    result.status = ctx.failure.empty() ? "forced_stop" : "failure: " + ctx.failure;
  } catch (const std::runtime_error& e) {
    result.status = std::string("failure: ") + (ctx.failure.empty() ? e.what() : ctx.failure);
  }
  result.iterations = opt.get_numevals();

  // pick NLopt's point unless the tracked best is strictly better while NLopt's is infeasible
  Eigen::VectorXd u = Eigen::Map<const Eigen::VectorXd>(x.data(), m).cwiseMax(lo).cwiseMin(hi);
  if (!u.allFinite()) u = u_start;
  Eigen::VectorXd x_u;
  double violation = std::numeric_limits<double>::infinity();
  try {
    x_u = ctx.evaluate(u, false);
    violation = (x_u - x_ref).lpNorm<Eigen::Infinity>();
  } catch (const std::exception& e) {
    if (result.status.rfind("failure", 0) != 0) result.status = std::string("failure: ") + e.what();
  }
  if (violation > cfg.constraint_tolerance_m && ctx.best_u.size() == m &&
      isBetter(ctx.best_cost, ctx.best_violation, policyCost(cfg, u), violation,
               cfg.constraint_tolerance_m)) {
    u = ctx.best_u;
    x_u = ctx.evaluate(u, false);  // was finite when tracked
    violation = (x_u - x_ref).lpNorm<Eigen::Infinity>();
  }

  // polish: minimum-norm corrections of (4b) when SLSQP stopped just short of the tolerance
  if (violation > cfg.constraint_tolerance_m && std::isfinite(violation) &&
      result.status.rfind("failure", 0) != 0) {
    try {
      result.polish_steps = polishConstraint(ctx, lo, hi, &u, &x_u, &violation);
    } catch (const std::exception&) {
      // keep the last accepted point; a map that throws now has already produced it once
    }
  }

  // report
  result.u = u;
  result.predicted_x = x_u.size() == d ? x_u : Eigen::VectorXd::Constant(d, std::nan(""));
  result.constraint_violation_m = violation;
  result.constraint_met = violation <= cfg.constraint_tolerance_m;
  result.cost = policyCost(cfg, u);
  result.evaluations = ctx.evaluations;
  result.jacobian_evaluations = ctx.jacobian_evaluations;
  result.solve_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

Eigen::VectorXd linearisedPolicyStep(const Eigen::MatrixXd& J, const Eigen::VectorXd& x_tilde,
                                     const Eigen::VectorXd& u_tilde, const Eigen::VectorXd& x_ref,
                                     const PolicyConfig& cfg) {
  const Eigen::Index d = J.rows(), m = J.cols();
  if (u_tilde.size() != m || cfg.u0.size() != m)
    throw std::invalid_argument("linearisedPolicyStep: u_tilde and u0 need size J.cols()");
  if (x_tilde.size() != d || x_ref.size() != d)
    throw std::invalid_argument("linearisedPolicyStep: x_tilde and x_ref need size J.rows()");
  if (cfg.weight_diag.size() != 0 && cfg.weight_diag.size() != m)
    throw std::invalid_argument(
        sizeMessage("weight_diag", cfg.weight_diag.size(), static_cast<int>(m)));

  // W_lambda = W + lambda I, diagonal and positive definite
  const Eigen::VectorXd w_lambda = weightDiag(cfg, static_cast<int>(m)).array() + cfg.lambda;
  if (!(w_lambda.array() > 0.0).all())
    throw std::invalid_argument("linearisedPolicyStep: W + lambda I is not positive definite");
  const Eigen::VectorXd w_lambda_inv = w_lambda.cwiseInverse();

  // P = W_l^-1 J^T (J W_l^-1 J^T)^-1  (below eq. 7)
  const Eigen::MatrixXd winv_jt = w_lambda_inv.asDiagonal() * J.transpose();  // m x d
  const Eigen::MatrixXd s = J * winv_jt;                                      // d x d
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(s);
  const double scale = s.diagonal().cwiseAbs().maxCoeff();
  if (ldlt.info() != Eigen::Success || !(scale > 0.0) ||
      ldlt.vectorD().cwiseAbs().minCoeff() <= 1e-14 * scale)
    throw std::runtime_error("linearisedPolicyStep: J W_lambda^-1 J^T is singular");
  const Eigen::MatrixXd P = winv_jt * ldlt.solve(Eigen::MatrixXd::Identity(d, d));

  // eq. 7: u* = u~ + P (x_ref - phi(u~)) + (I - P J)(W_l^-1 lambda u0 - u~)
  const Eigen::VectorXd u_free = w_lambda_inv.cwiseProduct(cfg.lambda * cfg.u0);
  const Eigen::VectorXd to_free = u_free - u_tilde;
  return u_tilde + P * (x_ref - x_tilde) + to_free - P * (J * to_free);
}

Eigen::VectorXd closedFormLinearisedPolicy(const DifferentiableMap& phi,
                                           const Eigen::VectorXd& x_ref, const PolicyConfig& cfg,
                                           const Eigen::VectorXd& u_tilde) {
  const int m = phi.inputDim();
  validatePolicyConfig(cfg, m);
  if (u_tilde.size() != m)
    throw std::invalid_argument("closedFormLinearisedPolicy: u_tilde size must be inputDim()");
  Eigen::MatrixXd J;
  const Eigen::VectorXd x_tilde = phi.evaluate(u_tilde, &J);
  return linearisedPolicyStep(J, x_tilde, u_tilde, x_ref, cfg);
}

}  // namespace eq
