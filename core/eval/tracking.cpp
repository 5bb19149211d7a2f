#include "core/eval/tracking.h"

#include <algorithm>
#include <cmath>

#include "core/learn/jacobian_tools.h"

namespace eq {
namespace {

// Safety limits of the tracking mode. The inverse of a lag asks for commands far outside the
// path on fast paths (a 1 s circle: 4 radii ahead), which the arm cannot follow; and an
// integral that keeps accumulating while the arm cannot follow winds up and throws it off.
constexpr double kMaxLeadOffset_m = 0.05;        // |T x_ref'| at most
constexpr double kFeedbackFreezeError_m = 0.03;  // no integration while further off

// segment index and fraction of the path at time t (constant speed along the polyline)
struct PathPoint {
  size_t segment{0};
  double fraction{0.0};
};

size_t segmentCount(const TimedPath& p) { return p.closed ? p.points.size() : p.points.size() - 1; }

const Eigen::Vector2d& vertex(const TimedPath& p, size_t i) {
  return p.points[i % p.points.size()];
}

double pathLength(const TimedPath& p) {
  double length = 0.0;
  for (size_t i = 0; i < segmentCount(p); ++i) length += (vertex(p, i + 1) - vertex(p, i)).norm();
  return length;
}

PathPoint locate(const TimedPath& p, double t_s, double* speed_m_per_s = nullptr) {
  const double length = pathLength(p);
  if (speed_m_per_s) *speed_m_per_s = length / p.duration_s;
  double s = length * std::clamp(t_s / p.duration_s, 0.0, 1.0);
  const size_t n = segmentCount(p);
  for (size_t i = 0; i < n; ++i) {
    const double l = (vertex(p, i + 1) - vertex(p, i)).norm();
    if (s <= l || i + 1 == n) return {i, l > 0.0 ? std::min(s / l, 1.0) : 0.0};
    s -= l;
  }
  return {};
}

}  // namespace

Eigen::Vector2d TimedPath::at(double t_s) const {
  if (points.size() < 2) return points.empty() ? Eigen::Vector2d::Zero() : points.front();
  const PathPoint q = locate(*this, t_s);
  return vertex(*this, q.segment) +
         q.fraction * (vertex(*this, q.segment + 1) - vertex(*this, q.segment));
}

Eigen::Vector2d TimedPath::velocity(double t_s) const {
  if (points.size() < 2) return Eigen::Vector2d::Zero();
  double speed = 0.0;
  const PathPoint q = locate(*this, t_s, &speed);
  const Eigen::Vector2d d = vertex(*this, q.segment + 1) - vertex(*this, q.segment);
  return d.norm() > 0.0 ? Eigen::Vector2d(speed * d.normalized()) : Eigen::Vector2d::Zero();
}

double TimedPath::distance(const Eigen::Vector2d& p) const {
  if (points.empty()) return 0.0;
  if (points.size() == 1) return (p - points.front()).norm();
  double best = INFINITY;
  for (size_t i = 0; i < segmentCount(*this); ++i) {
    const Eigen::Vector2d a = vertex(*this, i), d = vertex(*this, i + 1) - a;
    const double l2 = d.squaredNorm();
    const double f = l2 > 0.0 ? std::clamp((p - a).dot(d) / l2, 0.0, 1.0) : 0.0;
    best = std::min(best, (p - (a + f * d)).norm());
  }
  return best;
}

TimedPath circlePath(const Eigen::Vector2d& center_m, double radius_m, double duration_s,
                     int points) {
  TimedPath p;
  p.points = circleTargets(center_m, radius_m, points);
  p.duration_s = duration_s;
  p.closed = true;
  return p;
}

StepResponse measureStepResponse(Plant& plant, const DifferentiableMap& model,
                                 const PolicyConfig& policy, const Eigen::Vector2d& x_m,
                                 const SettleOptions& settle_options, double step_m,
                                 double sample_interval_s) {
  StepResponse out;
  SettleOptions recorded = settle_options;
  recorded.record_trajectory = true;
  recorded.sample_interval_s = sample_interval_s;
  const Eigen::VectorXd u_home = solvePolicy(model, x_m, policy).u;
  plant.reset(0);
  for (int axis = 0; axis < 2; ++axis) {
    const Equilibrium home = settle(plant, u_home, settle_options);
    if (!home.step.ok()) {
      out.message = "step response: the start did not settle: " + home.step.message;
      return out;
    }
    const Eigen::Vector2d x_start = home.x.head<2>();
    const double t_start_s = plant.time_s();
    const Eigen::Vector2d goal = x_m + step_m * Eigen::Vector2d::Unit(axis);
    const Equilibrium e = settle(plant, solvePolicy(model, goal, policy).u, recorded);
    const Eigen::Vector2d moved = e.x.head<2>() - x_start;
    if (!e.step.ok() || moved.norm() < 1e-6) {
      out.message = "step response: the step along " + std::string(axis ? "y" : "x") +
                    " did not move the hand";
      return out;
    }
    // first time the hand is 1 - 1/e of its way along its own move
    double tau = e.time_s;
    for (size_t i = 0; i < e.trajectory_m.size(); ++i)
      if ((e.trajectory_m[i] - x_start).dot(moved) >=
          (1.0 - std::exp(-1.0)) * moved.squaredNorm()) {
        tau = e.trajectory_time_s[i] - t_start_s;
        break;
      }
    out.tau_s[axis] = tau;
  }
  const Equilibrium back = settle(plant, u_home, settle_options);
  out.ok = back.step.ok();
  if (!out.ok) out.message = "step response: the return did not settle: " + back.step.message;
  return out;
}

TrackingResult evaluateTracking(Plant& plant, const DifferentiableMap& model,
                                const PolicyConfig& policy, const TimedPath& path,
                                const TrackingConfig& cfg, const Eigen::VectorXd& delta_a,
                                const SettleOptions& settle_options, double dt) {
  TrackingResult r;
  const int m = model.inputDim();
  if (path.points.size() < 2 || !(path.duration_s > 0.0)) {
    r.message = "tracking: the path needs two points and a positive duration";
    return r;
  }
  if (!(cfg.control_rate_hz > 0.0) || !(dt > 0.0)) {
    r.message = "tracking: control rate and sample interval must be positive";
    return r;
  }
  if (cfg.cocontraction && delta_a.size() != m) {
    r.message = "tracking: delta_a must have one entry per muscle";
    return r;
  }
  const StimulationBounds bounds{policyLowerBounds(policy, m), policyUpperBounds(policy, m)};
  if (cfg.phase_lead) {
    if (cfg.lead_s >= 0.0) {
      r.lead_s.setConstant(cfg.lead_s);
    } else {
      const StepResponse step =
          measureStepResponse(plant, model, policy, path.at(0.0), settle_options);
      if (!step.ok) {
        r.message = "tracking: " + step.message;
        return r;
      }
      r.lead_s = step.tau_s;
    }
  }
  // from rest on the equilibrium of the path's start, as the paper's circle
  plant.reset(0);
  const Equilibrium start =
      settle(plant, solvePolicy(model, path.at(0.0), policy).u, settle_options);
  if (!start.step.ok()) {
    r.message = "tracking: the start did not settle: " + start.step.message;
    return r;
  }
  const double control_dt = 1.0 / cfg.control_rate_hz;
  const int steps = std::max(1, static_cast<int>(std::lround(path.duration_s / control_dt)));
  const Eigen::VectorXd co = cfg.cocontraction && delta_a.norm() > 0.0
                                 ? Eigen::VectorXd(cfg.cocontraction_level * delta_a.normalized())
                                 : Eigen::VectorXd::Zero(m);
  Eigen::VectorXd du = Eigen::VectorXd::Zero(m);  // accumulated eq. 8 corrections
  Eigen::MatrixXd J;
  double t = 0.0, path_sum = 0.0, target_sum = 0.0, stim_sum = 0.0;
  int samples = 0;
  for (int k = 0; k < steps; ++k) {
    const double t_cmd = k * control_dt;
    const Eigen::Vector2d x_ref = path.at(t_cmd);
    if (cfg.feedback && k > 0) {
      const Eigen::Vector2d error = x_ref - plant.observe().head<2>();
      if (error.norm() < kFeedbackFreezeError_m)
        du += cfg.feedback_gain * (pseudoInverse(J) * error);
    }
    // the command for the middle of this interval, led by the arm's lag
    const double t_mid = t_cmd + 0.5 * control_dt;
    // The lag inverse x + T x' is trusted only while omega T <= 1 (omega: the path's local
    // angular rate): beyond it the command outruns the path by more than sqrt(2) of its own
    // excursion and leaves the region the model was trained on (the 1 s and 2 s circles diverged
    // to 99 mm with the full lead). Straight paths (omega = 0) keep the full lead.
    const Eigen::Vector2d v = path.velocity(t_mid);
    const double turn_rate_per_s =
        v.norm() > 0.0
            ? (path.velocity(t_mid + control_dt) - path.velocity(t_mid - control_dt)).norm() /
                  (2.0 * control_dt * v.norm())
            : 0.0;
    Eigen::Vector2d lead_s = r.lead_s;
    if (turn_rate_per_s > 0.0) lead_s = lead_s.cwiseMin(1.0 / turn_rate_per_s);
    Eigen::Vector2d lead = lead_s.cwiseProduct(v);
    if (lead.norm() > kMaxLeadOffset_m) lead *= kMaxLeadOffset_m / lead.norm();
    const Eigen::Vector2d x_cmd = path.at(t_mid) + lead;
    const Eigen::VectorXd u_ff = solvePolicy(model, x_cmd, policy).u;
    model.evaluate(u_ff, &J);
    Eigen::VectorXd u = u_ff + du;
    if (cfg.cocontraction) u += nullspaceProjector(J) * co;
    u = clampToBounds(u, bounds);
    r.stimulations.push_back(u);
    stim_sum += u.mean();
    for (double held = 0.0; held < control_dt - 1e-12; held += dt) {
      const StepResult s = plant.advance(u, dt);
      if (!s.ok()) {
        r.message = "tracking: simulation failed at step " + std::to_string(k) + ": " + s.message;
        return r;
      }
      t += dt;
      const Eigen::Vector2d hand = plant.observe().head<2>();
      const Eigen::Vector2d reference = path.at(t);
      r.time_s.push_back(t);
      r.hand_m.push_back(hand);
      r.reference_m.push_back(reference);
      const double path_err = path.distance(hand);
      path_sum += path_err;
      r.max_path_error_mm = std::max(r.max_path_error_mm, 1e3 * path_err);
      target_sum += (hand - reference).norm();
      ++samples;
    }
  }
  r.mean_path_error_mm = 1e3 * path_sum / samples;
  r.mean_target_error_mm = 1e3 * target_sum / samples;
  r.mean_stimulation = stim_sum / steps;
  r.ok = true;
  return r;
}

std::vector<DurationErrors> circleErrorVsDuration(Plant& plant, const ForwardModel& model,
                                                  const PolicyConfig& policy,
                                                  const Eigen::Vector2d& center_m, double radius_m,
                                                  int count, const TrackingConfig& cfg,
                                                  const Eigen::VectorXd& delta_a,
                                                  const SettleOptions& settle) {
  std::vector<DurationErrors> rows;
  for (double d : cfg.durations_s) {
    DurationErrors row;
    row.duration_s = d;
    const CircleEvaluation c =
        evaluateCircle(plant, model, policy, center_m, radius_m, count, d, settle);
    const TrackingResult t = evaluateTracking(
        plant, model, policy, circlePath(center_m, radius_m, d), cfg, delta_a, settle);
    row.static_mm = c.mean_path_error_mm;
    row.tracking_mm = t.mean_path_error_mm;
    row.ok = c.ok && t.ok;
    rows.push_back(row);
  }
  return rows;
}

StiffenResult stiffenToRequest(Plant& plant, const DifferentiableMap& model,
                               const PolicyConfig& policy,
                               const StiffnessModulationConfig& walk_cfg,
                               const StiffenRequest& request, const SettleOptions& settle) {
  StiffenResult out;
  if (!plant.info().has_exact_state) {
    out.message = "stiffen: " + plant.info().kind + " cannot measure stiffness (no exact state)";
    return out;
  }
  if (!(request.min_stiffness_N_per_m > 0.0) && !(request.scale > 0.0)) {
    out.message = "stiffen: ask for a minimum stiffness (N/m) or a scale, > 0";
    return out;
  }
  if (request.measure_every < 1 || request.max_projections < 0) {
    out.message = "stiffen: measure_every must be >= 1 and max_projections >= 0";
    return out;
  }
  NullspaceWalk walk(plant, model, policy, walk_cfg, settle, true);
  const Eigen::VectorXd u_max = policyUpperBounds(policy, model.inputDim());
  auto measure = [&](int k) {
    StiffenStep step;
    step.projections = k;
    step.u = walk.current().u;
    step.drift_mm = 1e3 * walk.current().drift_m.norm();
    const Eigen::VectorXd saved = plant.saveState();
    step.stiffness = measureStiffness(plant, step.u, walk_cfg.stiffness);
    plant.restoreState(saved);
    out.path.push_back(step);
    return step.stiffness.ok;
  };
  if (!walk.start() || !measure(0)) {
    out.message = walk.message().empty() ? out.path.back().stiffness.message : walk.message();
    return out;
  }
  out.requested_N_per_m = request.min_stiffness_N_per_m > 0.0
                              ? request.min_stiffness_N_per_m
                              : request.scale * out.path[0].stiffness.eigenvalues_N_per_m[0];
  auto minor = [&] { return out.path.back().stiffness.eigenvalues_N_per_m[0]; };
  double change_since_measure = 0.0;
  for (int k = 1; minor() < out.requested_N_per_m; ++k) {
    if (k > request.max_projections) {
      out.stop_reason = "max projections";
      break;
    }
    if (!walk.project(k)) {
      out.message = walk.message();
      return out;
    }
    change_since_measure += walk.lastChange();
    if (k % request.measure_every != 0) continue;
    if (!measure(k)) {
      out.message = out.path.back().stiffness.message;
      return out;
    }
    // the box leaves the nullspace no room: u stops changing, or a muscle is at its upper
    // bound and the stiffness no longer grows
    const size_t n = out.path.size();
    const bool at_bound = (walk.current().u.array() >= u_max.array() - 1e-9).any();
    const bool growing = minor() > 1.001 * out.path[n - 2].stiffness.eigenvalues_N_per_m[0];
    if (change_since_measure < 1e-9 || (at_bound && !growing)) {
      out.stop_reason = "stimulation bound";
      break;
    }
    change_since_measure = 0.0;
  }
  out.reached = minor() >= out.requested_N_per_m;
  if (out.reached) out.stop_reason = "reached";
  out.max_drift_mm = 1e3 * walk.maxDrift_m();
  out.ok = true;
  return out;
}

BeyondThePaper evaluateBeyondThePaper(Plant& plant, const ForwardModel& model,
                                      const PolicyConfig& policy, const SettleOptions& settle,
                                      const CircleSpec& circle, bool circle_enabled,
                                      const StiffnessModulationConfig& stiffness,
                                      bool drift_free_enabled, const TrackingConfig& tracking) {
  BeyondThePaper b;
  if (drift_free_enabled && plant.info().has_exact_state) {
    StiffnessModulationConfig cfg = stiffness;
    cfg.drift_control.enabled = true;
    b.drift_free = evaluateStiffnessModulation(plant, model, policy, cfg, settle, true);
    b.drift_free_ran = true;
  }
  if (circle_enabled && tracking.enabled) {
    b.tracking = evaluateTracking(plant, model, policy,
                                  circlePath(circle.center_m, circle.radius_m, circle.duration_s),
                                  tracking, stiffness.delta_a, settle);
    b.tracking_ran = true;
    b.durations = circleErrorVsDuration(plant, model, policy, circle.center_m, circle.radius_m,
                                        circle.targets, tracking, stiffness.delta_a, settle);
  }
  return b;
}

}  // namespace eq
