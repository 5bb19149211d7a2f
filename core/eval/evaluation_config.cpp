#include "core/eval/evaluation_config.h"

namespace eq {

const std::vector<Field<EvaluationConfig>>& evaluationFields() {
  using E = EvaluationConfig;
  static const std::vector<Field<E>> table{
      field("grid_center_offset_m", &E::grid_center_offset_m, -10, 10, "m",
            "Centre of the evaluation grid relative to x0."),
      field("grid_half_width_x_m", &E::grid_half_width_x_m, 0.0, 10.0, "m",
            "Half width of the evaluation grid in x."),
      field("grid_half_width_y_m", &E::grid_half_width_y_m, 0.0, 10.0, "m",
            "Half width of the evaluation grid in y."),
      field("grid_nx", &E::grid_nx, 1, 1000, "", "Grid targets along x."),
      field("grid_ny", &E::grid_ny, 1, 1000, "", "Grid targets along y."),
      flag("grid_from_rest", &E::grid_from_rest,
           "Every evaluation reach starts from rest (robot)."),
      field("evaluate_every", &E::evaluate_every, 0, 1000000, "",
            "Grid evaluation every K samples while babbling (error curve); 0 turns it off."),
      flag("circle_enabled", &E::circle_enabled, "Run the circle evaluation."),
      field("circle_radius_m", &E::circle_radius_m, 0.0, 10.0, "m", "Radius of the circle."),
      field("circle_targets", &E::circle_targets, 1, 100000, "", "Targets on the circle."),
      field("circle_duration_s", &E::circle_duration_s, 1e-3, 1e4, "s",
            "Time for one round of the circle."),
      flag("stiffness_enabled", &E::stiffness_enabled,
           "Run the stiffness modulation evaluation (eq. 14)."),
  };
  return table;
}

const std::vector<Field<StiffnessModulationConfig>>& stiffnessModulationFields() {
  using S = StiffnessModulationConfig;
  static const std::vector<Field<S>> table{
      field("x_ref_m", &S::x_ref_m, -10, 10, "m", "Hand target of the stiffness modulation."),
      field("delta_a", &S::delta_a, -1.0, 1.0, "",
            "Stimulation direction projected into the nullspace (eq. 10), one entry per "
            "muscle; paper: (0.1, 0, 0.1, 0, 0.1, 0).")
          .perControl(),
      field("feedback_gain", &S::feedback_gain, 0.0, 1.0, "",
            "Eq. 8 feedback gain alpha of every projection."),
      field("nullspace_step", &S::nullspace_step, 0.0, 1.0, "", "Nullspace step per projection."),
      field("projections", &S::projections, 0, 100000, "", "Number of nullspace projections."),
      field("measure_at", &S::measure_at, 0, 100000, "",
            "Projections after which the stiffness is measured."),
  };
  return table;
}

const std::vector<Field<EvaluationConfig>>& driftFreeSwitchFields() {
  static const std::vector<Field<EvaluationConfig>> table{
      flag("enabled", &EvaluationConfig::drift_free_enabled,
           "Run the drift-free nullspace walk beside the paper's two."),
  };
  return table;
}

const std::vector<Field<DriftControl>>& driftControlFields() {
  using D = DriftControl;
  static const std::vector<Field<D>> table{
      field("threshold_m", &D::threshold_m, 1e-6, 0.1, "m",
            "Inner feedback until |x - x_ref| is below this."),
      field("max_inner_steps", &D::max_inner_steps, 0, 1000, "",
            "Inner feedback steps per projection at most."),
      field("max_move_m", &D::max_move_m, 1e-6, 0.1, "m",
            "Wanted hand move of one projection (sets the step)."),
      field("min_step_fraction", &D::min_step_fraction, 1e-4, 1.0, "",
            "The step never falls below this fraction of the nominal step."),
      field("initial_step_fraction", &D::initial_step_fraction, 1e-4, 1.0, "",
            "Fraction of the nominal step the walk starts with."),
  };
  return table;
}

const std::vector<Field<TrackingConfig>>& trackingFields() {
  using T = TrackingConfig;
  static const std::vector<Field<T>> table{
      flag("enabled", &T::enabled, "Run the tracking circle beside the paper's static circle."),
      field("control_rate_hz", &T::control_rate_hz, 1.0, 1000.0, "Hz",
            "Policy updates and hand measurements per second."),
      flag("phase_lead", &T::phase_lead, "Command x_ref(t) + T x_ref'(t) (first-order lead)."),
      field("lead_s", &T::lead_s, -1.0, 10.0, "s",
            "Lead time constant; < 0: measured from the arm's step response."),
      flag("feedback", &T::feedback, "Eq. 8 feedback on the measured hand every control step."),
      field("feedback_gain", &T::feedback_gain, 1e-6, 1.0, "", "Feedback gain per control step."),
      flag("cocontraction", &T::cocontraction,
           "Extra co-contraction along N(J) delta_a on every command."),
      field("cocontraction_level", &T::cocontraction_level, 0.0, 1.0, "",
            "Stimulation along N(J) delta_a / |delta_a|."),
      field("durations_s", &T::durations_s, 0.01, 1e4, "s",
            "Circle durations of the error-vs-duration figure."),
  };
  return table;
}

const std::vector<Field<StiffenRequest>>& stiffenFields() {
  using R = StiffenRequest;
  static const std::vector<Field<R>> table{
      field("min_stiffness_N_per_m", &R::min_stiffness_N_per_m, 0.0, 1e6, "N/m",
            "> 0: minor stiffness eigenvalue wanted."),
      field("scale", &R::scale, 0.0, 1000.0, "",
            "> 0 (if min_stiffness_N_per_m is 0): times today's minor eigenvalue."),
      field("measure_every", &R::measure_every, 1, 100000, "",
            "Projections between stiffness measurements."),
      field("max_projections", &R::max_projections, 0, 1000000, "", "Projections at most."),
  };
  return table;
}

Eigen::VectorXd defaultStiffnessDirection(int m) {
  Eigen::VectorXd da = Eigen::VectorXd::Zero(m);
  for (int i = 0; i < m; i += 2) da[i] = 0.1;  // paper: (0.1, 0, 0.1, 0, 0.1, 0)
  return da;
}

TargetList projectEvaluationGrid(const EvaluationConfig& e, const Eigen::Vector2d& x0,
                                 const TargetList& path) {
  const Eigen::Vector2d center = x0 + e.grid_center_offset_m;
  const TargetList grid =
      evaluationGrid(center, e.grid_half_width_x_m, e.grid_half_width_y_m, e.grid_nx, e.grid_ny);
  return evaluationGrid(center, e.grid_half_width_x_m, e.grid_half_width_y_m, e.grid_nx, e.grid_ny,
                        clearanceOffset(grid, path));
}

}  // namespace eq
