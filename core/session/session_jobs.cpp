// SessionWorker jobs on the current session: reaching a clicked target (policy, transient,
// feedback steps of eq. 8), co-contraction through the nullspace (eq. 14) and the evaluations.
#include <QElapsedTimer>
#include <algorithm>
#include <cmath>

#include "core/eval/tracking.h"
#include "core/learn/jacobian_tools.h"
#include "core/session/session_state.h"
#include "core/session/session_worker.h"

namespace eq {
namespace {

QString mm(double metres) { return QString::number(1e3 * metres, 'f', 2) + " mm"; }

}  // namespace

StiffnessResult SessionWorker::measureLiveStiffness(const Eigen::VectorXd& u) {
  GuardedPlant& plant = *session_->plant;
  if (!plant.info().has_exact_state) return {};
  const Eigen::VectorXd saved = plant.saveState();
  // the project's full probe: the simulation is fast enough (~10-30 ms) for live views
  StiffnessResult r = measureStiffness(plant, u, session_->project.evaluation.stiffness.stiffness);
  plant.restoreState(saved);
  return r;
}

void SessionWorker::reach(const ReachRequest& rq) {
  if (!session_ || shutdown_.load()) return;
  Session& s = *session_;
  GuardedPlant& plant = *s.plant;
  const PolicyConfig& pc = s.project.babbling.policy;
  const int m = plant.info().controlCount();
  const int phases = 1 + std::max(0, rq.feedback_steps);
  setStatus(
      RunStatus::Activity::Reaching,
      QString("reaching (%1, %2) m").arg(rq.x_ref_m.x(), 0, 'f', 3).arg(rq.x_ref_m.y(), 0, 'f', 3),
      0, phases);
  beginJob();
  PolicyResult policy;
  try {
    policy = solvePolicy(s.babbler->model(), rq.x_ref_m, pc);
  } catch (const std::exception& e) {
    endJob();
    emit failed(QString("policy failed: %1").arg(e.what()));
    idle();
    return;
  }
  const StimulationBounds bounds{policyLowerBounds(pc, m), policyUpperBounds(pc, m)};
  Eigen::VectorXd u = policy.u;
  Eigen::Vector2d x = plant.observe().head<2>();
  // a plant whose equilibrium depends on its history (the robot) learnt phi(u) from rest and is
  // evaluated from rest (evaluation.grid_from_rest): so is every phase of a reach, else each
  // starts where the last left the arm and lands millimetres off the map eq. 8 corrects with
  const bool from_rest = s.project.evaluation.grid_from_rest;
  const PlantInfo info = plant.info();
  const bool noisy_simulation = !info.is_deterministic && info.has_exact_state;
  for (int k = 0; k < phases && !aborting(); ++k) {
    // phase 0 applies the policy; phase k > 0 corrects by eq. 8 from the measured hand
    if (k > 0) {
      Eigen::MatrixXd J;
      s.babbler->model().evaluate(u, &J);
      u = feedbackStep(J, u, rq.x_ref_m, x, rq.feedback_gain, &bounds);
    }
    // a new noise stream for every reset (a reset reseeds the sensor noise)
    if (from_rest) plant.reset(s.project.seed + 1000003 * ++reach_resets_);
    plant.startRecording(rq.frame_interval_s);
    const Equilibrium e = settle(plant, u, s.project.babbling.settle);
    ReachPhase p;
    p.frames = plant.takeFrames();
    p.index = k;
    p.total_phases = phases;
    p.x_ref_m = rq.x_ref_m;
    p.u = u;
    x = e.x.head<2>();
    p.x_m = x;
    p.error_m = (x - rq.x_ref_m).norm();
    p.reachable = policy.constraint_met;
    p.model_gap_m = (policy.predicted_x.head<2>() - rq.x_ref_m).norm();
    p.settled = e.usable();
    p.from_rest = from_rest;
    if (noisy_simulation && !p.frames.empty())
      p.true_error_m = (p.frames.back().hand_m - rq.x_ref_m).norm();
    p.frame_interval_s = rq.frame_interval_s;
    // stop correcting once the error is below 0.1 mm (nothing left to see)
    p.last = k == phases - 1 || p.error_m < 1e-4 || !e.step.ok() || aborting();
    emit reachPhase(p);
    setStatus(RunStatus::Activity::Reaching,
              QString("reach: %1 %2, error %3")
                  .arg(k == 0 ? "policy" : "feedback step")
                  .arg(k == 0 ? QString() : QString::number(k))
                  .arg(mm(p.error_m)),
              k + 1, phases);
    if (p.last) break;
  }
  // the reached stimulation is the base of co-contraction at this target
  s.has_target = true;
  s.target = rq.x_ref_m;
  s.base_u = u;
  s.nullspace_valid = true;
  s.nullspace_k = 0;
  s.nullspace_u = u;
  s.nullspace_x = x;
  s.nullspace_delta.resize(0);
  NullspaceState ns;
  ns.x_ref_m = rq.x_ref_m;
  ns.x_m = x;
  ns.u = u;
  ns.drift_mm = 1e3 * (x - rq.x_ref_m).norm();
  ns.plant = plant.snapshot();
  if (!aborting()) ns.stiffness = std::make_shared<const StiffnessResult>(measureLiveStiffness(u));
  ns.done = true;
  endJob();
  emit nullspaceChanged(ns);
  idle();
}

void SessionWorker::stiffenOnCommand(const NullspaceRequest& rq, const Eigen::Vector2d& x_ref) {
  Session& s = *session_;
  StiffnessModulationConfig walk = s.project.evaluation.stiffness;
  walk.x_ref_m = x_ref;
  walk.delta_a = rq.delta_a;
  walk.feedback_gain = rq.feedback_gain;
  walk.nullspace_step = rq.nullspace_step;
  walk.drift_control.enabled = true;
  StiffenRequest request = s.project.evaluation.stiffen;
  request.min_stiffness_N_per_m = rq.min_stiffness_N_per_m;
  request.scale = rq.min_stiffness_N_per_m > 0.0 ? 0.0 : rq.stiffen_scale;
  const StiffenResult r = stiffenToRequest(*s.plant, s.babbler->model(), s.project.babbling.policy,
                                           walk, request, s.project.babbling.settle);
  s.nullspace_valid = false;  // the walk took its own path from pi(x_ref)
  NullspaceState ns;
  ns.x_ref_m = x_ref;
  ns.requested = request.max_projections;
  ns.stiffen_requested_N_per_m = r.requested_N_per_m;
  ns.plant = s.plant->snapshot();
  if (r.ok) {
    const StiffenStep& last = r.path.back();
    ns.projections = last.projections;
    ns.u = last.u;
    ns.x_m = ns.plant.hand_m;
    ns.drift_mm = last.drift_mm;
    ns.stiffness = std::make_shared<const StiffnessResult>(last.stiffness);
    ns.stiffen_outcome = r.stop_reason;
  } else {
    ns.stiffen_outcome = r.message;
    ns.stiffen_failed = true;
  }
  ns.done = true;
  endJob();
  emit nullspaceChanged(ns);
  idle();
}

void SessionWorker::postNullspace(const NullspaceRequest& request) {
  {
    std::lock_guard<std::mutex> lock(nullspace_mutex_);
    nullspace_latest_ = request;
  }
  nullspace_generation_.fetch_add(1);
  QMetaObject::invokeMethod(this, &SessionWorker::processNullspace, Qt::QueuedConnection);
}

void SessionWorker::processNullspace() {
  const int generation = nullspace_generation_.load();
  if (!session_ || shutdown_.load() || generation == nullspace_handled_) return;
  nullspace_handled_ = generation;
  NullspaceRequest rq;
  {
    std::lock_guard<std::mutex> lock(nullspace_mutex_);
    rq = nullspace_latest_;
  }
  Session& s = *session_;
  GuardedPlant& plant = *s.plant;
  const PolicyConfig& pc = s.project.babbling.policy;
  const int m = plant.info().controlCount();
  if (rq.delta_a.size() != m) {
    emit failed("co-contraction: delta_a needs one entry per muscle");
    return;
  }
  auto superseded = [&] { return nullspace_generation_.load() != generation || aborting(); };
  beginJob();
  setStatus(RunStatus::Activity::Nullspace, "co-contraction", 0, rq.projections);
  const Eigen::Vector2d x_ref = s.has_target ? s.target : s.project.evaluation.stiffness.x_ref_m;
  if (!s.has_target) {
    s.has_target = true;
    s.target = x_ref;
    s.base_u = solvePolicy(s.babbler->model(), x_ref, pc).u;
    s.nullspace_valid = false;
  }
  if (rq.stiffen()) {
    stiffenOnCommand(rq, x_ref);
    return;
  }
  // continue from the last state when only more projections of the same kind are asked for
  const bool same = s.nullspace_valid && s.nullspace_delta.size() == m &&
                    s.nullspace_delta == rq.delta_a && s.nullspace_feedback == rq.feedback &&
                    s.nullspace_gain == rq.feedback_gain && s.nullspace_step == rq.nullspace_step &&
                    rq.projections >= s.nullspace_k;
  if (!same) {
    s.nullspace_u = s.base_u;
    s.nullspace_k = 0;
    const Equilibrium e = settle(plant, s.nullspace_u, s.project.babbling.settle);
    s.nullspace_x = e.x.head<2>();
    s.nullspace_valid = !superseded();
  }
  s.nullspace_delta = rq.delta_a;
  s.nullspace_feedback = rq.feedback;
  s.nullspace_gain = rq.feedback_gain;
  s.nullspace_step = rq.nullspace_step;
  const StimulationBounds bounds{policyLowerBounds(pc, m), policyUpperBounds(pc, m)};
  auto state = [&](bool done) {
    NullspaceState ns;
    ns.projections = s.nullspace_k;
    ns.requested = rq.projections;
    ns.x_ref_m = x_ref;
    ns.x_m = s.nullspace_x;
    ns.u = s.nullspace_u;
    ns.drift_mm = 1e3 * (s.nullspace_x - x_ref).norm();
    ns.plant = plant.snapshot();
    ns.done = done;
    return ns;
  };
  QElapsedTimer since_emit;
  since_emit.start();
  while (s.nullspace_k < rq.projections && !superseded()) {
    // eq. 14 from the current equilibrium, held until it settles again
    Eigen::MatrixXd J;
    s.babbler->model().evaluate(s.nullspace_u, &J);
    s.nullspace_u = combinedNullspaceUpdate(J, s.nullspace_u, x_ref, s.nullspace_x,
                                            rq.feedback ? rq.feedback_gain : 0.0, rq.nullspace_step,
                                            rq.delta_a, &bounds);
    const Equilibrium e = settle(plant, s.nullspace_u, s.project.babbling.settle);
    if (superseded()) break;
    s.nullspace_x = e.x.head<2>();
    ++s.nullspace_k;
    if (since_emit.elapsed() > 50) {
      emit nullspaceChanged(state(false));
      setStatus(RunStatus::Activity::Nullspace, "co-contraction", s.nullspace_k, rq.projections);
      since_emit.restart();
    }
  }
  if (superseded()) {
    // a newer request (or cancel) takes over; what was done stays valid unless a settle broke
    s.nullspace_valid = s.nullspace_valid && !shutdown_.load();
    endJob();
    if (!shutdown_.load()) emit nullspaceChanged(state(false));
    idle();
    return;
  }
  NullspaceState done = state(true);
  if (rq.measure_stiffness) {
    const StiffnessResult k = measureLiveStiffness(s.nullspace_u);
    if (!superseded()) done.stiffness = std::make_shared<const StiffnessResult>(k);
  }
  endJob();
  emit nullspaceChanged(done);
  idle();
}

// ---------------------------------------------------------------- evaluations

GridEvaluation SessionWorker::runGrid() {
  ensureJournal();  // the grid point goes to the journal (a recovery shows it in the curve)
  return session_->engine->evaluateGridNow(false);
}

void SessionWorker::evaluateGrid() {
  if (!session_ || shutdown_.load()) return;
  setStatus(RunStatus::Activity::Evaluating,
            QString("grid evaluation (%1 targets)").arg(session_->engine->grid().size()));
  beginJob();
  EvaluationSnapshot ev;
  ev.kind = EvaluationSnapshot::Kind::Grid;
  ev.samples = static_cast<int>(session_->babbler->dataset().samples.size());
  ev.grid = runGrid();
  ev.ok = !aborting();
  endJob();
  session_->nullspace_valid = false;
  if (ev.ok) {
    const ReachSummary& g = ev.grid.summary;
    appendHistory({ev.samples, "evaluation", g.mean_error_mm, g.sd_error_mm, g.mean_stimulation,
                   "grid from the GUI"});
    emit evaluationDone(ev);
  }
  emit plantChanged(session_->plant->snapshot());
  idle();
}

void SessionWorker::evaluateCircle() {
  if (!session_ || shutdown_.load()) return;
  Session& s = *session_;
  const EvaluationConfig& e = s.project.evaluation;
  if (!e.circle_enabled) {
    emit failed("circle evaluation is off in this project (evaluation.circle_enabled)");
    return;
  }
  setStatus(RunStatus::Activity::Evaluating,
            QString("circle: %1 targets in %2 s").arg(e.circle_targets).arg(e.circle_duration_s));
  beginJob();
  EvaluationSnapshot ev;
  ev.kind = EvaluationSnapshot::Kind::Circle;
  ev.samples = static_cast<int>(s.babbler->dataset().samples.size());
  // the arm's posture along the circle, so that the replay moves the arm with the hand
  constexpr double kFrameInterval_s = 1.0 / 30;
  double next_frame_s = 0.0;
  const auto record = [&](double t_s) {
    if (t_s + 1e-12 < next_frame_s) return;
    ev.circle_frames.push_back(s.plant->snapshot());
    ev.circle_frame_times_s.push_back(t_s);
    next_frame_s = t_s + kFrameInterval_s;
  };
  ev.circle = eq::evaluateCircle(*s.plant, s.babbler->model(), s.project.babbling.policy,
                                 s.babbler->x0(), e.circle_radius_m, e.circle_targets,
                                 e.circle_duration_s, s.project.babbling.settle, 0.005, record);
  ev.ok = ev.circle.ok && !aborting();
  ev.message = QString::fromStdString(ev.circle.message);
  endJob();
  s.nullspace_valid = false;
  if (ev.ok) {
    appendHistory({ev.samples, "circle", 0, 0, 0,
                   QString("mean distance from the circle %1 mm (held to equilibrium %2 mm)")
                       .arg(ev.circle.mean_path_error_mm, 0, 'f', 2)
                       .arg(ev.circle.static_path_error_mm, 0, 'f', 2)
                       .toStdString()});
    emit evaluationDone(ev);
  } else if (!shutdown_.load()) {
    emit failed("circle evaluation: " + (ev.message.isEmpty() ? "cancelled" : ev.message));
  }
  emit plantChanged(s.plant->snapshot());
  idle();
}

void SessionWorker::evaluateStiffness() {
  if (!session_ || shutdown_.load()) return;
  Session& s = *session_;
  const StiffnessModulationConfig& c = s.project.evaluation.stiffness;
  if (!s.project.evaluation.stiffness_enabled) {
    emit failed("stiffness evaluation is off in this project (evaluation.stiffness_enabled)");
    return;
  }
  setStatus(
      RunStatus::Activity::Evaluating,
      QString("stiffness modulation: %1 projections with and without feedback").arg(c.projections),
      0, 2);
  beginJob();
  EvaluationSnapshot ev;
  ev.kind = EvaluationSnapshot::Kind::Stiffness;
  ev.samples = static_cast<int>(s.babbler->dataset().samples.size());
  ev.with_feedback = evaluateStiffnessModulation(
      *s.plant, s.babbler->model(), s.project.babbling.policy, c, s.project.babbling.settle, true);
  setStatus(RunStatus::Activity::Evaluating, "stiffness modulation without feedback", 1, 2);
  if (!aborting())
    ev.without_feedback =
        evaluateStiffnessModulation(*s.plant, s.babbler->model(), s.project.babbling.policy, c,
                                    s.project.babbling.settle, false);
  ev.ok = ev.with_feedback.ok && ev.without_feedback.ok && !aborting();
  ev.message = QString::fromStdString(ev.with_feedback.message + ev.without_feedback.message);
  endJob();
  s.nullspace_valid = false;
  if (ev.ok) {
    QString note = QString("hand drift %1 mm with feedback, %2 mm without")
                       .arg(ev.with_feedback.max_drift_mm, 0, 'f', 2)
                       .arg(ev.without_feedback.max_drift_mm, 0, 'f', 2);
    const auto& ellipses = ev.with_feedback.ellipses;
    if (ellipses.size() >= 2 && ellipses.front().second.ok && ellipses.back().second.ok)
      note += QString("; stiffness %1 / %2 N/m at %3 projections, %4 / %5 at %6")
                  .arg(ellipses.front().second.eigenvalues_N_per_m[0], 0, 'f', 0)
                  .arg(ellipses.front().second.eigenvalues_N_per_m[1], 0, 'f', 0)
                  .arg(ellipses.front().first)
                  .arg(ellipses.back().second.eigenvalues_N_per_m[0], 0, 'f', 0)
                  .arg(ellipses.back().second.eigenvalues_N_per_m[1], 0, 'f', 0)
                  .arg(ellipses.back().first);
    appendHistory({ev.samples, "stiffness", 0, 0, 0, note.toStdString()});
    emit evaluationDone(ev);
  } else if (!shutdown_.load()) {
    emit failed("stiffness evaluation: " + (ev.message.isEmpty() ? "cancelled" : ev.message));
  }
  emit plantChanged(s.plant->snapshot());
  idle();
}

}  // namespace eq
