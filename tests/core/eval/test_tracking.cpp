// Tracking mode, drift-free co-contraction and stiffness on command (core/eval/tracking) against
// closed-form truth: a first-order lag's time constant, its exact inverse (the phase lead), the
// eq. 8 feedback removing a model error, a nullspace walk on a model whose Jacobian is wrong,
// and on the real arm (fast project) the stiffness asked for, measured again from rest.
#include <QtTest>
#include <Eigen/Dense>
#include <cmath>

#include "core/eval/tracking.h"
#include "core/learn/babbler.h"
#include "core/plant/human_arm_plant.h"
#include "core/project/project.h"
#include "tests/support/lag_plant.h"
#include "tests/support/linear_plant.h"

using namespace eq;
using eq_test::LagPlant;
using eq_test::LinearPlant;

namespace {

Eigen::MatrixXd diagonal2(double a) {
  Eigen::MatrixXd A(2, 2);
  A << a, 0.0, 0.0, a;
  return A;
}

PolicyConfig policyFor(int m) {
  PolicyConfig p;
  p.u0 = Eigen::VectorXd::Constant(m, 0.5);
  p.lambda = 1e-3;
  return p;
}

SettleOptions fineSettle() {
  SettleOptions s;
  s.speed_threshold_m_per_s = 1e-6;
  s.hold_time_s = 0.01;
  s.timeout_s = 30.0;
  s.polish_static = false;
  return s;
}

TrackingConfig only(bool lead, bool feedback) {
  TrackingConfig c;
  c.phase_lead = lead;
  c.feedback = feedback;
  c.cocontraction = false;
  return c;
}

}  // namespace

class TestTracking : public QObject {
  Q_OBJECT

 private slots:
  void theCirclePathRunsAtConstantSpeed() {
    const Eigen::Vector2d c(0.5, 0.0);
    const TimedPath p = circlePath(c, 0.05, 4.0);
    QVERIFY((p.at(0.0) - Eigen::Vector2d(0.55, 0.0)).norm() < 1e-12);
    QVERIFY((p.at(1.0) - Eigen::Vector2d(0.5, 0.05)).norm() < 1e-6);  // a quarter turn
    QVERIFY((p.at(4.0) - p.at(0.0)).norm() < 1e-9);                   // closed
    const double speed = 2.0 * M_PI * 0.05 / 4.0;
    QVERIFY(std::abs(p.velocity(0.3).norm() - speed) < 1e-5 * speed);
    QVERIFY(std::abs(p.distance(Eigen::Vector2d(0.5, 0.053)) - 0.003) < 1e-6);
    QVERIFY(std::abs(p.distance(c) - 0.05) < 1e-5);
  }

  void theStepResponseOfALagIsItsTimeConstant() {
    const double tau_s = 0.3;
    LagPlant plant(diagonal2(0.2), Eigen::Vector2d(0.4, -0.1), tau_s);
    const LinearMap exact(diagonal2(0.2), Eigen::Vector2d(0.4, -0.1));
    const StepResponse s =
        measureStepResponse(plant, exact, policyFor(2), {0.5, 0.0}, fineSettle());
    QVERIFY2(s.ok, s.message.c_str());
    qInfo("measured tau %.4f / %.4f s, true %.4f s", s.tau_s.x(), s.tau_s.y(), tau_s);
    QVERIFY(std::abs(s.tau_s.x() - tau_s) <= 0.006);
    QVERIFY(std::abs(s.tau_s.y() - tau_s) <= 0.006);
  }

  void thePhaseLeadCancelsAFirstOrderLag() {
    // x_cmd = x_ref + tau x_ref' is the exact inverse of the lag: from rest on the path's start
    // the hand stays on the circle, while the static mode shrinks it by r (1 - |H(iw)|)
    const double tau_s = 0.5;
    LagPlant plant(diagonal2(0.2), Eigen::Vector2d(0.4, -0.1), tau_s);
    const LinearMap exact(diagonal2(0.2), Eigen::Vector2d(0.4, -0.1));
    const Eigen::Vector2d c(0.5, 0.0);
    const TimedPath path = circlePath(c, 0.05, 5.0);
    const TrackingResult none =
        evaluateTracking(plant, exact, policyFor(2), path, only(false, false), {}, fineSettle());
    const TrackingResult lead =
        evaluateTracking(plant, exact, policyFor(2), path, only(true, false), {}, fineSettle());
    QVERIFY2(none.ok && lead.ok, (none.message + lead.message).c_str());
    const double w = 2.0 * M_PI / 5.0;
    const double shrink_mm = 50.0 * (1.0 - 1.0 / std::sqrt(1.0 + w * w * tau_s * tau_s));
    qInfo("no lead %.3f mm (steady shrink %.3f mm), lead %.3f mm (tau %.3f s)",
          none.mean_path_error_mm, shrink_mm, lead.mean_path_error_mm, lead.lead_s.x());
    QVERIFY(none.mean_path_error_mm > 0.5 * shrink_mm);
    QVERIFY(lead.mean_path_error_mm < 0.05 * none.mean_path_error_mm);
    QVERIFY(lead.mean_path_error_mm < 0.1);
  }

  void feedbackRemovesAModelError() {
    // the model's gain is 15 % off and its offset 3 mm: the static policy misses the circle by
    // about that much; the accumulated eq. 8 steps on the measured hand take it out
    LagPlant plant(diagonal2(0.2), Eigen::Vector2d(0.4, -0.1), 0.05);
    const LinearMap wrong(diagonal2(0.23), Eigen::Vector2d(0.403, -0.1));
    const TimedPath path = circlePath({0.5, 0.0}, 0.05, 10.0);
    const TrackingResult open =
        evaluateTracking(plant, wrong, policyFor(2), path, only(false, false), {}, fineSettle());
    TrackingConfig with_feedback = only(false, true);
    with_feedback.feedback_gain = 0.2;  // this plant's lag is short: a faster integral is stable
    const TrackingResult closed =
        evaluateTracking(plant, wrong, policyFor(2), path, with_feedback, {}, fineSettle());
    QVERIFY(open.ok && closed.ok);
    qInfo("model error: open loop %.2f mm, with feedback %.2f mm from x_ref(t)",
          open.mean_target_error_mm, closed.mean_target_error_mm);
    QVERIFY(open.mean_target_error_mm > 3.0);
    QVERIFY(closed.mean_target_error_mm < 0.3 * open.mean_target_error_mm);
  }

  void driftControlKeepsTheHandNearTheTargetWhereTheJacobianIsWrong() {
    // two antagonist pairs; the model believes co-contraction of pair 1 moves nothing, the
    // plant's pair 1 is 50 % stronger in flexion: every projection pushes the hand away
    Eigen::MatrixXd A_plant(2, 4), A_model(2, 4);
    A_plant << 0.30, -0.20, 0.02, -0.02, 0.03, -0.03, 0.15, -0.15;
    A_model << 0.20, -0.20, 0.02, -0.02, 0.03, -0.03, 0.15, -0.15;
    const Eigen::Vector2d b(0.5, 0.0);
    LinearPlant plant(A_plant, b);
    const LinearMap model(A_model, b);
    PolicyConfig policy;
    policy.u0 = Eigen::Vector4d(0.3, 0.3, 0.3, 0.3);
    StiffnessModulationConfig cfg;
    cfg.x_ref_m = Eigen::Vector2d(0.51, 0.0);
    cfg.delta_a = Eigen::Vector4d(0.1, 0.1, 0.0, 0.0);
    cfg.nullspace_step = 0.2;
    cfg.projections = 25;  // u stays inside the box (at a bound the walk cannot hold the hand)
    cfg.measure_at.clear();
    SettleOptions settle = fineSettle();
    const StiffnessRun paper = evaluateStiffnessModulation(plant, model, policy, cfg, settle, true);
    cfg.drift_control.enabled = true;
    const StiffnessRun free = evaluateStiffnessModulation(plant, model, policy, cfg, settle, true);
    QVERIFY2(paper.ok && free.ok, (paper.message + free.message).c_str());
    qInfo("max drift: paper walk %.2f mm, drift control %.2f mm (%d inner steps, step %.2f)",
          paper.max_drift_mm, free.max_drift_mm, free.inner_steps, free.mean_step_fraction);
    QVERIFY(paper.max_drift_mm > 2.0);
    const DriftControl& dc = cfg.drift_control;
    QVERIFY(free.max_drift_mm <= 1e3 * (dc.threshold_m + 1.3 * dc.max_move_m));
    QVERIFY(free.final_drift_mm.norm() <= 1e3 * dc.threshold_m);
    // it still co-contracts: the pair's sum grows
    const Eigen::VectorXd u0 = free.iterations.front().u, u1 = free.iterations.back().u;
    QVERIFY(u1[0] + u1[1] > u0[0] + u0[1] + 0.1);
  }

  void stiffnessOnCommandIsReachedAndMeasuredAgainFromRest() {
    Project p = loadProject(EQ_PROJECTS_DIR "/human-arm-fast.json");
    HumanArmPlant arm(p.human_arm);
    Babbler babbler(arm, p.babbling);
    QVERIFY(babbler.initialise());
    babbler.run(p.babbling.samples);
    StiffnessModulationConfig walk = p.evaluation.stiffness;
    walk.drift_control.enabled = true;
    StiffenRequest request;
    request.scale = 1.6;
    request.measure_every = 10;
    request.max_projections = 400;
    const StiffenResult r =
        stiffenToRequest(arm, babbler.model(), p.babbling.policy, walk, request, p.babbling.settle);
    QVERIFY2(r.ok, r.message.c_str());
    const StiffenStep& last = r.path.back();
    qInfo(
        "minor stiffness %.1f -> %.1f N/m (asked %.1f) after %d projections, drift %.2f mm, "
        "max %.2f mm: %s",
        r.path.front().stiffness.eigenvalues_N_per_m[0], last.stiffness.eigenvalues_N_per_m[0],
        r.requested_N_per_m, last.projections, last.drift_mm, r.max_drift_mm,
        r.stop_reason.c_str());
    QVERIFY(r.reached);
    QCOMPARE(QString::fromStdString(r.stop_reason), QString("reached"));
    QVERIFY(last.drift_mm < 1.0);
    // the arm from rest at the final stimulation: the stiffness is the plant's, not the walk's
    HumanArmPlant fresh(p.human_arm);
    fresh.reset(0);
    const Equilibrium e = settle(fresh, last.u, p.babbling.settle);
    QVERIFY(e.usable());
    QVERIFY((e.x.head<2>() - walk.x_ref_m).norm() < 1.5e-3);
    const StiffnessResult again = measureStiffness(fresh, last.u, walk.stiffness);
    QVERIFY2(again.ok, again.message.c_str());
    qInfo("measured again from rest: %.1f N/m", again.eigenvalues_N_per_m[0]);
    QVERIFY(again.eigenvalues_N_per_m[0] >= 0.97 * r.requested_N_per_m);
  }
};

QTEST_APPLESS_MAIN(TestTracking)
#include "test_tracking.moc"
