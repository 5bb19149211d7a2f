#include "core/plant/settle.h"

#include <Eigen/Dense>
#include <cmath>

namespace eq {

Equilibrium settle(Plant& plant, const Eigen::VectorXd& u, const SettleOptions& o) {
  Equilibrium eq;
  double below_s = 0.0, held_s = 0.0;
  // sample the hand speed on a fixed grid; the criterion fires at the end of the hold window
  while (held_s < o.timeout_s - 1e-12) {
    const double dt = std::min(o.sample_interval_s, o.timeout_s - held_s);
    eq.step = plant.advance(u, dt);
    if (!eq.step.ok()) break;
    held_s += dt;
    if (o.record_trajectory) {
      const Eigen::VectorXd x = plant.observe();
      eq.trajectory_m.emplace_back(x[0], x.size() > 1 ? x[1] : 0.0);
      eq.trajectory_time_s.push_back(plant.time_s());
    }
    if (o.guard_radius_m > 0.0 &&
        (plant.observe().head<2>() - o.guard_center_m).norm() > o.guard_radius_m) {
      eq.left_guard = true;
      break;
    }
    below_s = plant.handSpeed_m_per_s() < o.speed_threshold_m_per_s && plant.settleReady()
                  ? below_s + dt
                  : 0.0;
    if (below_s >= o.hold_time_s - 1e-12) {
      eq.settled = true;
      break;
    }
  }
  if (eq.settled && o.polish_static) plant.polishEquilibrium(u);
  eq.time_s = held_s;
  eq.x = plant.observe();
  // a remote plant may lose its connection while observing: the sample is then unusable
  const StepResult fault = plant.fault();
  if (!fault.ok()) {
    eq.step = fault;
    eq.settled = false;
  }
  return eq;
}

StiffnessResult measureStiffness(Plant& plant, const Eigen::VectorXd& u,
                                 const StiffnessOptions& o) {
  StiffnessResult result;
  if (!plant.info().has_exact_state) {
    result.message = plant.info().kind + ": stiffness needs exact state save/restore";
    return result;
  }
  // reach the equilibrium for u without external force, then probe from that same state
  plant.setExternalHandForce(Eigen::Vector2d::Zero());
  auto hold = [&](double seconds) {
    for (double t = 0.0; t < seconds - 1e-12; t += o.sample_interval_s) {
      const StepResult r = plant.advance(u, o.sample_interval_s);
      if (!r.ok()) return r;
    }
    return StepResult{};
  };
  StepResult r = hold(o.hold_s);
  if (!r.ok()) {
    result.message = "stiffness: settling failed: " + r.message;
    return result;
  }
  const Eigen::VectorXd start = plant.saveState();
  // the unloaded reference is held just as long, so residual creep cancels in the differences
  r = hold(o.hold_s);
  const Eigen::VectorXd x_ref = plant.observe();
  Eigen::MatrixXd F(2, o.directions), D(2, o.directions);
  for (int k = 0; k < o.directions; ++k) {
    const double angle = 2.0 * M_PI * k / o.directions;
    const Eigen::Vector2d f = o.probe_force_N * Eigen::Vector2d(std::cos(angle), std::sin(angle));
    plant.restoreState(start);
    plant.setExternalHandForce(f);
    r = hold(o.hold_s);
    if (!r.ok()) {
      result.message = "stiffness: probe " + std::to_string(k) + " failed: " + r.message;
      plant.restoreState(start);
      plant.setExternalHandForce(Eigen::Vector2d::Zero());
      return result;
    }
    F.col(k) = f;
    D.col(k) = plant.observe().head<2>() - x_ref.head<2>();
  }
  plant.restoreState(start);
  plant.setExternalHandForce(Eigen::Vector2d::Zero());
  // least squares compliance D = C F, then K = C^-1
  const Eigen::Matrix2d C = D * F.transpose() * (F * F.transpose()).inverse();
  result.raw_stiffness_N_per_m = C.inverse();
  result.stiffness_N_per_m =
      0.5 * (result.raw_stiffness_N_per_m + result.raw_stiffness_N_per_m.transpose());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(result.stiffness_N_per_m);
  result.eigenvalues_N_per_m = es.eigenvalues();
  const Eigen::Vector2d major = es.eigenvectors().col(1);
  double angle = std::atan2(major.y(), major.x());
  if (angle > M_PI / 2) angle -= M_PI;  // an axis, not a direction: report in (-90, 90] deg
  if (angle <= -M_PI / 2) angle += M_PI;
  result.major_axis_angle_rad = angle;
  result.hand_m = x_ref.head<2>();
  result.ok = true;
  return result;
}

const std::vector<Field<SettleOptions>>& settleFields() {
  using S = SettleOptions;
  static const std::vector<Field<S>> table{
      field("speed_threshold_m_per_s", &S::speed_threshold_m_per_s, 1e-7, 1.0, "m/s",
            "A reach has settled when the hand is slower than this for the hold time."),
      field("hold_time_s", &S::hold_time_s, 1e-3, 100.0, "s",
            "How long the hand must stay below the settle tolerance."),
      field("timeout_s", &S::timeout_s, 1e-2, 1000.0, "s",
            "A reach that has not settled by then is flagged unsettled."),
      field("sample_interval_s", &S::sample_interval_s, 1e-5, 1.0, "s",
            "Interval of the hand measurements of the criterion."),
      flag("polish_static", &S::polish_static,
           "After the criterion holds, move onto the exact static equilibrium where the plant "
           "has one."),
  };
  return table;
}

const std::vector<Field<StiffnessOptions>>& stiffnessProbeFields() {
  using S = StiffnessOptions;
  static const std::vector<Field<S>> table{
      field("probe_force_N", &S::probe_force_N, 1e-6, 100.0, "N",
            "Force of each stiffness probe at the hand."),
      field("probe_directions", &S::directions, 3, 360, "", "Probe directions around the hand."),
      field("probe_hold_s", &S::hold_s, 0.01, 1000.0, "s", "How long each probe is held."),
  };
  return table;
}

}  // namespace eq
