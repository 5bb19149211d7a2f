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
  const PolicyFn eq4 = [&](const Eigen::Vector2d& x_ref) { return solvePolicy(model, x_ref, policy); };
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
    g.reaches.push_back(reach(plant, policy, targets[order[k]], settle, from_rest && k > 0,
                              seed + k));
  g.summary = summariseAllReaches(g);  // the one summary rule (evaluation.h)
  return g;
}

CircleEvaluation evaluateCircle(Plant& plant, const ForwardModel& model,
                                const PolicyConfig& policy, const Eigen::Vector2d& center,
                                double radius, int count, double duration_s,
                                const SettleOptions& settle_options, double dt) {
  const PolicyFn eq4 = [&](const Eigen::Vector2d& x_ref) { return solvePolicy(model, x_ref, policy); };
  return evaluateCircle(plant, eq4, center, radius, count, duration_s, settle_options, dt);
}

CircleEvaluation evaluateCircle(Plant& plant, const PolicyFn& policy, const Eigen::Vector2d& center,
                                double radius, int count, double duration_s,
                                const SettleOptions& settle_options, double dt) {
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
    }
  }
  c.mean_path_error_mm = 1e3 * path_sum / samples;
  c.mean_target_error_mm = 1e3 * target_sum / samples;
  // quasi-static reference: separates the policy's accuracy from the lag of the dynamics
  double static_path_sum = 0.0, static_target_sum = 0.0;
  for (int k = 0; k < count; ++k) {
    const Equilibrium e = settle(plant, c.stimulations[k], settle_options);
    if (!e.step.ok()) {
      c.message = "circle: static target " + std::to_string(k) + " did not settle: " + e.step.message;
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

StiffnessRun evaluateStiffnessModulation(Plant& plant, const ForwardModel& model,
                                         const PolicyConfig& policy,
                                         const StiffnessModulationConfig& cfg,
                                         const SettleOptions& settle_options, bool with_feedback) {
  StiffnessRun run;
  run.with_feedback = with_feedback;
  const int m = plant.info().controlCount();
  if (cfg.delta_a.size() != m) {
    run.message = "stiffness: delta_a must have one entry per muscle";
    return run;
  }
  StimulationBounds bounds{policyLowerBounds(policy, m), policyUpperBounds(policy, m)};
  Eigen::VectorXd u = solvePolicy(model, cfg.x_ref_m, policy).u;
  plant.reset(0);
  auto record = [&](int k) -> bool {
    const Equilibrium e = settle(plant, u, settle_options);
    if (!e.step.ok()) {
      run.message = "stiffness: simulation failed at projection " + std::to_string(k) + ": " + e.step.message;
      return false;
    }
    StiffnessIteration it;
    it.k = k;
    it.u = u;
    it.x_m = e.x.head<2>();
    it.drift_m = it.x_m - cfg.x_ref_m;
    const PlantSnapshot snap = plant.snapshot();
    it.force_N.resize(static_cast<int>(snap.muscles.size()));
    for (size_t i = 0; i < snap.muscles.size(); ++i) it.force_N[i] = snap.muscles[i].force_N;
    run.iterations.push_back(it);
    if (std::find(cfg.measure_at.begin(), cfg.measure_at.end(), k) != cfg.measure_at.end() &&
        plant.info().has_exact_state) {
      const Eigen::VectorXd saved = plant.saveState();
      run.ellipses.emplace_back(k, measureStiffness(plant, u, cfg.stiffness));
      plant.restoreState(saved);
    }
    return true;
  };
  if (!record(0)) return run;
  // eq. 14 from the current equilibrium; each projection is held until it settles again
  for (int k = 1; k <= cfg.projections; ++k) {
    Eigen::MatrixXd J;
    model.evaluate(u, &J);
    const Eigen::Vector2d x = run.iterations.back().x_m;
    u = combinedNullspaceUpdate(J, u, cfg.x_ref_m, x, with_feedback ? cfg.feedback_gain : 0.0,
                                cfg.nullspace_step, cfg.delta_a, &bounds);
    if (!record(k)) return run;
  }
  for (size_t i = 1; i < run.iterations.size(); ++i)
    run.max_drift_mm = std::max(run.max_drift_mm, 1e3 * run.iterations[i].drift_m.norm());
  run.final_drift_mm = 1e3 * run.iterations.back().drift_m;
  run.ok = true;
  return run;
}

}  // namespace eq
