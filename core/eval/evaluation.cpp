#include "core/eval/evaluation.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/learn/jacobian_tools.h"

namespace eq {
namespace {

ReachResult reach(Plant& plant, const PolicyFn& policy, const Eigen::Vector2d& target,
                  const SettleOptions& settle_options, bool from_rest, std::uint64_t seed) {
  ReachResult r;
  r.x_ref = target;
  const auto t0 = std::chrono::steady_clock::now();
  const PolicyResult p = policy(target);
  r.policy_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.u = p.u;
  r.predicted_x = p.predicted_x;
  r.policy_constraint_met = p.constraint_met;
  if (from_rest) plant.reset(seed);
  const Equilibrium e = settle(plant, r.u, settle_options);
  r.x = e.x;
  r.settled = e.usable();
  r.error_m = (e.x - target).norm();
  return r;
}

}  // namespace

ReachSummary summariseReaches(const std::vector<ReachResult>& reaches) {
  ReachSummary s;
  std::vector<double> errors_mm;
  double stim = 0.0;
  int stim_count = 0;
  for (const ReachResult& r : reaches) {
    ++s.count;
    if (!r.settled) {
      ++s.failed;
      continue;
    }
    errors_mm.push_back(1e3 * r.error_m);
    stim += r.u.sum();
    stim_count += static_cast<int>(r.u.size());
    if (r.u.minCoeff() < s.zero_threshold) ++s.zero_component_count;
  }
  if (errors_mm.empty()) return s;
  const double n = static_cast<double>(errors_mm.size());
  for (double e : errors_mm) s.mean_error_mm += e / n;
  for (double e : errors_mm) s.sd_error_mm += (e - s.mean_error_mm) * (e - s.mean_error_mm);
  s.sd_error_mm = errors_mm.size() > 1 ? std::sqrt(s.sd_error_mm / (n - 1)) : 0.0;
  s.max_error_mm = *std::max_element(errors_mm.begin(), errors_mm.end());
  std::sort(errors_mm.begin(), errors_mm.end());
  const size_t h = errors_mm.size() / 2;
  s.median_error_mm = errors_mm.size() % 2 ? errors_mm[h] : 0.5 * (errors_mm[h - 1] + errors_mm[h]);
  s.mean_stimulation = stim / stim_count;
  return s;
}

ReachSummary summariseAllReaches(const GridEvaluation& g) {
  std::vector<ReachResult> all = g.reaches;
  int unsettled = 0;
  for (ReachResult& r : all) {
    unsettled += r.settled ? 0 : 1;
    r.settled = true;
  }
  ReachSummary s = summariseReaches(all);
  s.failed = unsettled;
  return s;
}

GridEvaluation evaluateGrid(Plant& plant, const ForwardModel& model, const PolicyConfig& policy,
                            const TargetList& targets, const SettleOptions& settle, bool from_rest,
                            std::uint64_t seed) {
  const PolicyFn eq4 = [&](const Eigen::Vector2d& x_ref) {
    return solvePolicy(model, x_ref, policy);
  };
  return evaluateGrid(plant, eq4, targets, settle, from_rest, seed);
}

GridEvaluation evaluateGrid(Plant& plant, const PolicyFn& policy, const TargetList& targets,
                            const SettleOptions& settle, bool from_rest, std::uint64_t seed) {
  GridEvaluation g;
  std::vector<int> order(targets.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  Rng rng(seed);
  rng.shuffle(order);
  // the first reach starts from rest; later ones from the previous equilibrium unless from_rest
  plant.reset(seed);
  for (size_t k = 0; k < order.size(); ++k)
    g.reaches.push_back(
        reach(plant, policy, targets[order[k]], settle, from_rest && k > 0, seed + k));
  g.summary = summariseAllReaches(g);  // the one summary rule (evaluation.h)
  return g;
}

CircleEvaluation evaluateCircle(Plant& plant, const ForwardModel& model, const PolicyConfig& policy,
                                const Eigen::Vector2d& center, double radius, int count,
                                double duration_s, const SettleOptions& settle_options, double dt,
                                const CircleSampleFn& on_sample) {
  const PolicyFn eq4 = [&](const Eigen::Vector2d& x_ref) {
    return solvePolicy(model, x_ref, policy);
  };
  return evaluateCircle(plant, eq4, center, radius, count, duration_s, settle_options, dt,
                        on_sample);
}

CircleEvaluation evaluateCircle(Plant& plant, const PolicyFn& policy, const Eigen::Vector2d& center,
                                double radius, int count, double duration_s,
                                const SettleOptions& settle_options, double dt,
                                const CircleSampleFn& on_sample) {
  CircleEvaluation c;
  c.targets = circleTargets(center, radius, count);
  for (const Eigen::Vector2d& t : c.targets) c.stimulations.push_back(policy(t).u);
  // start at rest on the first target's equilibrium, then switch targets at equal intervals
  plant.reset(0);
  const Equilibrium start = settle(plant, c.stimulations.front(), settle_options);
  if (!start.step.ok()) {
    c.message = "circle: first target did not settle: " + start.step.message;
    return c;
  }
  const double interval = duration_s / count;
  double t = 0.0, path_sum = 0.0, target_sum = 0.0;
  int samples = 0;
  for (int k = 0; k < count; ++k) {
    for (double held = 0.0; held < interval - 1e-12; held += dt) {
      const StepResult r = plant.advance(c.stimulations[k], dt);
      if (!r.ok()) {
        c.message = "circle: simulation failed at target " + std::to_string(k) + ": " + r.message;
        return c;
      }
      t += dt;
      const Eigen::VectorXd x = plant.observe();
      const Eigen::Vector2d hand(x[0], x[1]);
      c.time_s.push_back(t);
      c.hand_m.push_back(hand);
      const double path_err = std::abs((hand - center).norm() - radius);
      path_sum += path_err;
      c.max_path_error_mm = std::max(c.max_path_error_mm, 1e3 * path_err);
      target_sum += (hand - c.targets[k]).norm();
      ++samples;
      if (on_sample) on_sample(t);
    }
  }
  c.mean_path_error_mm = 1e3 * path_sum / samples;
  c.mean_target_error_mm = 1e3 * target_sum / samples;
  // quasi-static reference: separates the policy's accuracy from the lag of the dynamics
  double static_path_sum = 0.0, static_target_sum = 0.0;
  for (int k = 0; k < count; ++k) {
    const Equilibrium e = settle(plant, c.stimulations[k], settle_options);
    if (!e.step.ok()) {
      c.message =
          "circle: static target " + std::to_string(k) + " did not settle: " + e.step.message;
      return c;
    }
    const Eigen::Vector2d hand = e.x.head<2>();
    c.static_hand_m.push_back(hand);
    static_path_sum += std::abs((hand - center).norm() - radius);
    static_target_sum += (hand - c.targets[k]).norm();
  }
  c.static_path_error_mm = 1e3 * static_path_sum / count;
  c.static_target_error_mm = 1e3 * static_target_sum / count;
  c.ok = true;
  return c;
}

NullspaceWalk::NullspaceWalk(Plant& plant, const DifferentiableMap& model,
                             const PolicyConfig& policy, const StiffnessModulationConfig& cfg,
                             const SettleOptions& settle, bool with_feedback)
    : plant_(plant),
      model_(model),
      policy_(policy),
      cfg_(cfg),
      settle_(settle),
      with_feedback_(with_feedback),
      step_(cfg.drift_control.enabled ? cfg.drift_control.initial_step_fraction * cfg.nullspace_step
                                      : cfg.nullspace_step) {}

bool NullspaceWalk::settleAt(const Eigen::VectorXd& u, int k) {
  SettleOptions options = settle_;
  if (cfg_.drift_control.enabled && k > 0) {
    // a hold that starts outside the guard (the hand stopped there while moving) trips only
    // when it moves further away; else each correction would stop at once and pile up
    const double start_m = (x_m_ - cfg_.x_ref_m).norm();
    options.guard_radius_m =
        std::max(cfg_.drift_control.guardRadius_m(), start_m + cfg_.drift_control.max_move_m);
    options.guard_center_m = cfg_.x_ref_m;
  }
  const Equilibrium e = settle(plant_, u, options);
  if (!e.step.ok()) {
    message_ =
        "stiffness: simulation failed at projection " + std::to_string(k) + ": " + e.step.message;
    return false;
  }
  u_ = u;
  x_m_ = e.x.head<2>();
  left_guard_ = e.left_guard;  // x_m_ is then where the moving hand crossed the guard
  if (k > 0) max_drift_m_ = std::max(max_drift_m_, (x_m_ - cfg_.x_ref_m).norm());
  return true;
}

bool NullspaceWalk::correct(int k) {
  // eq. 8 at the current point until the drift is back under the threshold
  const DriftControl& dc = cfg_.drift_control;
  const double gain = std::max(with_feedback_ ? cfg_.feedback_gain : 0.0, 0.5);
  for (int i = 0;
       i < dc.max_inner_steps && (left_guard_ || (x_m_ - cfg_.x_ref_m).norm() > dc.threshold_m);
       ++i) {
    Eigen::MatrixXd J;
    model_.evaluate(u_, &J);
    const Eigen::VectorXd u_fb = feedbackStep(J, u_, cfg_.x_ref_m, x_m_, gain, &bounds_);
    ++inner_steps_;
    if (!settleAt(u_fb, k)) return false;
  }
  if (left_guard_) {
    // the inner steps ran out while the hand was still leaving: the walk goes on from a settled
    // state (unguarded, so it may drift; counted in max drift)
    const Equilibrium e = settle(plant_, u_, settle_);
    if (!e.step.ok()) {
      message_ =
          "stiffness: simulation failed at projection " + std::to_string(k) + ": " + e.step.message;
      return false;
    }
    x_m_ = e.x.head<2>();
    left_guard_ = false;
    max_drift_m_ = std::max(max_drift_m_, (x_m_ - cfg_.x_ref_m).norm());
  }
  return true;
}

bool NullspaceWalk::start() {
  const int m = plant_.info().controlCount();
  if (cfg_.delta_a.size() != m) {
    message_ = "stiffness: delta_a must have one entry per muscle";
    return false;
  }
  bounds_ = {policyLowerBounds(policy_, m), policyUpperBounds(policy_, m)};
  const Eigen::VectorXd u = solvePolicy(model_, cfg_.x_ref_m, policy_).u;
  plant_.reset(0);
  if (!settleAt(u, 0)) return false;
  // drift control: the walk starts on the target, not where the model's error left the hand
  if (cfg_.drift_control.enabled && !correct(0)) return false;
  current_ = {};
  current_.u = u_;
  current_.x_m = x_m_;
  current_.drift_m = x_m_ - cfg_.x_ref_m;
  return true;
}

bool NullspaceWalk::project(int k) {
  const DriftControl& dc = cfg_.drift_control;
  const double gain = with_feedback_ ? cfg_.feedback_gain : 0.0;
  // eq. 14 from the current equilibrium; each projection is held until it settles again
  Eigen::MatrixXd J;
  model_.evaluate(u_, &J);
  const Eigen::Vector2d x_before = x_m_;
  const Eigen::VectorXd u_before = u_;
  Eigen::VectorXd delta_a = cfg_.delta_a;
  if (dc.enabled) {
    // a muscle at its upper bound cannot co-contract further: walk in the nullspace of the
    // others, so that clamping does not undo the projection and move the hand
    for (Eigen::Index i = 0; i < u_.size(); ++i)
      if (u_[i] >= bounds_.u_max[i] - 1e-9) J.col(i).setZero(), delta_a[i] = 0.0;
  }
  const Eigen::VectorXd u_next =
      combinedNullspaceUpdate(J, u_, cfg_.x_ref_m, x_before, gain, step_, delta_a, &bounds_);
  last_change_ = (u_next - u_before).norm();
  if (!settleAt(u_next, k)) return false;
  if (dc.enabled) {
    // the hand moved by more than wanted: the learned Jacobian is off here, so take smaller
    // projections; where it did not, grow back towards the nominal step
    const double moved_m = (x_m_ - x_before).norm();
    const double ratio = moved_m > 0.0 ? dc.max_move_m / moved_m : 2.0;
    step_ = std::clamp(step_ * std::min(ratio, 1.25), dc.min_step_fraction * cfg_.nullspace_step,
                       cfg_.nullspace_step);
    if (!correct(k)) return false;
  }
  current_ = {};
  current_.k = k;
  current_.u = u_;
  current_.x_m = x_m_;
  current_.drift_m = x_m_ - cfg_.x_ref_m;
  return true;
}

StiffnessRun evaluateStiffnessModulation(Plant& plant, const DifferentiableMap& model,
                                         const PolicyConfig& policy,
                                         const StiffnessModulationConfig& cfg,
                                         const SettleOptions& settle_options, bool with_feedback) {
  StiffnessRun run;
  run.with_feedback = with_feedback;
  NullspaceWalk walk(plant, model, policy, cfg, settle_options, with_feedback);
  auto record = [&](int k) {
    StiffnessIteration it = walk.current();
    const PlantSnapshot snap = plant.snapshot();
    it.force_N.resize(static_cast<int>(snap.muscles.size()));
    for (size_t i = 0; i < snap.muscles.size(); ++i) it.force_N[i] = snap.muscles[i].force_N;
    run.iterations.push_back(it);
    if (std::find(cfg.measure_at.begin(), cfg.measure_at.end(), k) != cfg.measure_at.end() &&
        plant.info().has_exact_state) {
      const Eigen::VectorXd saved = plant.saveState();
      run.ellipses.emplace_back(k, measureStiffness(plant, it.u, cfg.stiffness));
      plant.restoreState(saved);
    }
  };
  if (!walk.start()) {
    run.message = walk.message();
    return run;
  }
  record(0);
  double step_fraction_sum = 0.0;
  for (int k = 1; k <= cfg.projections; ++k) {
    if (!walk.project(k)) {
      run.message = walk.message();
      return run;
    }
    step_fraction_sum += walk.stepFraction();
    record(k);
  }
  for (size_t i = 1; i < run.iterations.size(); ++i)
    run.max_drift_mm = std::max(run.max_drift_mm, 1e3 * run.iterations[i].drift_m.norm());
  if (cfg.drift_control.enabled) {
    run.max_drift_mm = 1e3 * walk.maxDrift_m();  // also the states before the inner steps
    run.inner_steps = walk.innerSteps();
    if (cfg.projections > 0) run.mean_step_fraction = step_fraction_sum / cfg.projections;
  }
  run.final_drift_mm = 1e3 * run.iterations.back().drift_m;
  run.ok = true;
  return run;
}

}  // namespace eq
