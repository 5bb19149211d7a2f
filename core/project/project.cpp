#include "core/project/project.h"

#include <QFile>
#include <functional>
#include <QJsonDocument>
#include <QSaveFile>
#include <QStringList>
#include <cmath>

#include "core/project/human_arm_json.h"
#include "core/project/pneumatic_arm_json.h"

namespace eq {
namespace {

constexpr double kBig = 1e12;

PolicyConfig policyFromJson(JsonReader r, int m) {
  PolicyConfig p;
  p.lambda = r.number("lambda", 1.0, 0.0, 1e6);
  p.weight_diag = r.vector("weights", Eigen::VectorXd::Ones(m), m, 0.0, 1e6);
  p.u0 = r.vector("u0", Eigen::VectorXd::Constant(m, 0.1), m, 0.0, 1.0);
  p.u_min = r.vector("u_min", Eigen::VectorXd::Zero(m), m, 0.0, 1.0);
  p.u_max = r.vector("u_max", Eigen::VectorXd::Ones(m), m, 0.0, 1.0);
  p.constraint_tolerance_m = r.number("constraint_tolerance_m", 1e-6, 1e-12, 1.0);
  p.max_iterations = r.integer("max_iterations", 200, 1, 100000);
  p.xtol_rel = r.number("xtol_rel", 1e-8, 0.0, 1.0);
  r.finish();
  for (int i = 0; i < m; ++i)
    if (p.u_min[i] > p.u_max[i]) r.fail("u_min", "entry " + std::to_string(i) + " exceeds u_max");
  return p;
}

QJsonObject policyToJson(const PolicyConfig& p) {
  return {{"lambda", p.lambda},
          {"weights", toJsonArray(p.weight_diag)},
          {"u0", toJsonArray(p.u0)},
          {"u_min", toJsonArray(p.u_min)},
          {"u_max", toJsonArray(p.u_max)},
          {"constraint_tolerance_m", p.constraint_tolerance_m},
          {"max_iterations", p.max_iterations},
          {"xtol_rel", p.xtol_rel}};
}

const std::vector<std::string> kOptimizers{"sgd", "momentum", "adam"};

ModelSettings modelFromJson(JsonReader r) {
  ModelSettings s;
  s.mlp.hidden_sizes = r.intVector("hidden_sizes", s.mlp.hidden_sizes, 1, 100000);
  if (s.mlp.hidden_sizes.empty()) r.fail("hidden_sizes", "needs at least one hidden layer");
  s.output_scale_m = r.number("output_scale_m", s.output_scale_m, 1e-6, 100.0);
  JsonReader t = r.object("training");
  TrainConfig& c = s.training;
  c.epochs = t.integer("epochs", c.epochs, 0, 100000);
  c.batch_size = t.integer("batch_size", c.batch_size, 1, 1000000);
  const std::string opt = t.string("optimizer", "sgd", kOptimizers);
  c.optimizer = opt == "adam" ? OptimizerKind::Adam
                              : opt == "momentum" ? OptimizerKind::Momentum : OptimizerKind::Sgd;
  c.learning_rate = t.number("learning_rate", c.learning_rate, 1e-9, 10.0);
  c.momentum = t.number("momentum", c.momentum, 0.0, 0.9999);
  c.adam_beta1 = t.number("adam_beta1", c.adam_beta1, 0.0, 0.9999);
  c.adam_beta2 = t.number("adam_beta2", c.adam_beta2, 0.0, 0.999999);
  c.adam_epsilon = t.number("adam_epsilon", c.adam_epsilon, 1e-12, 1.0);
  c.weight_decay = t.number("weight_decay", c.weight_decay, 0.0, 1.0);
  c.final_learning_rate = t.number("final_learning_rate", c.final_learning_rate, 0.0, 10.0);
  c.decay_from_samples = t.integer("decay_from_samples", c.decay_from_samples, 0, 10000000);
  c.decay_until_samples = t.integer("decay_until_samples", c.decay_until_samples, 0, 10000000);
  if (c.final_learning_rate > 0.0 && c.decay_until_samples <= c.decay_from_samples)
    t.fail("decay_until_samples", "must be greater than decay_from_samples (" +
                                      std::to_string(c.decay_from_samples) + ") when final_learning_rate is set");
  t.finish();
  r.finish();
  return s;
}

QJsonObject modelToJson(const ModelSettings& s) {
  const TrainConfig& c = s.training;
  const char* opt = c.optimizer == OptimizerKind::Adam ? "adam"
                    : c.optimizer == OptimizerKind::Momentum ? "momentum" : "sgd";
  return {{"hidden_sizes", toJsonArray(s.mlp.hidden_sizes)},
          {"output_scale_m", s.output_scale_m},
          {"training", QJsonObject{{"epochs", c.epochs}, {"batch_size", c.batch_size},
                                   {"optimizer", opt}, {"learning_rate", c.learning_rate},
                                   {"momentum", c.momentum}, {"adam_beta1", c.adam_beta1},
                                   {"adam_beta2", c.adam_beta2}, {"adam_epsilon", c.adam_epsilon},
                                   {"weight_decay", c.weight_decay},
                                   {"final_learning_rate", c.final_learning_rate},
                                   {"decay_from_samples", c.decay_from_samples},
                                   {"decay_until_samples", c.decay_until_samples}}}};
}

void babblingFromJson(JsonReader r, BabblingConfig& b) {
  b.samples = r.integer("samples", b.samples, 1, 1000000);
  b.reach_from_rest = r.boolean("reach_from_rest", b.reach_from_rest);
  b.retrain_every = r.integer("retrain_every", b.retrain_every, 1, 1000000);
  JsonReader n = r.object("noise");
  NoiseConfig& c = b.noise;
  c.sigma1 = n.number("sigma1", c.sigma1, 0.0, 1.0);
  c.sigma2 = n.number("sigma2", c.sigma2, 0.0, 1.0);
  c.unpaired_sigma = n.number("unpaired_sigma", c.unpaired_sigma, -1.0, 1.0);
  c.schedule_full_until = n.integer("schedule_full_until", c.schedule_full_until, 0, 10000000);
  c.schedule_zero_at = n.integer("schedule_zero_at", c.schedule_zero_at, 0, 10000000);
  c.schedule_enabled = n.boolean("schedule_enabled", c.schedule_enabled);
  c.noisy_samples_limit = n.integer("noisy_samples_limit", c.noisy_samples_limit, -1, 10000000);
  n.finish();
  if (c.schedule_full_until > c.schedule_zero_at)
    n.fail("schedule_full_until", "must not exceed schedule_zero_at");
  JsonReader t = r.object("targets");
  TargetPathConfig& p = b.targets;
  p.shape = t.string("shape", p.shape, targetPathShapes());
  p.targets_per_pass = t.integer("targets_per_pass", p.targets_per_pass, 2, 1000000);
  p.step_m = t.number("step_m", p.step_m, 1e-5, 1.0);
  p.rays = t.integer("rays", p.rays, 1, 10000);
  p.ray_steps = t.intVector("ray_steps", p.ray_steps, 1, 100000);
  p.start_angle_rad = t.number("start_angle_deg", p.start_angle_rad * 180 / M_PI, -360, 360) * M_PI / 180;
  p.spiral_pitch_m = t.number("spiral_pitch_m", p.spiral_pitch_m, 1e-5, 10.0);
  p.max_radius_m = t.number("max_radius_m", p.max_radius_m, 0.0, 10.0);
  p.workspace_min_m = t.vector("workspace_min_m", p.workspace_min_m, 2, -10, 10);
  p.workspace_max_m = t.vector("workspace_max_m", p.workspace_max_m, 2, -10, 10);
  t.finish();
  r.finish();
}

QJsonObject babblingToJson(const BabblingConfig& b) {
  const NoiseConfig& c = b.noise;
  const TargetPathConfig& p = b.targets;
  QJsonObject targets{{"shape", QString::fromStdString(p.shape)},
                      {"targets_per_pass", p.targets_per_pass},
                      {"step_m", p.step_m},
                      {"rays", p.rays},
                      {"ray_steps", toJsonArray(p.ray_steps)},
                      {"start_angle_deg", p.start_angle_rad * 180 / M_PI},
                      {"spiral_pitch_m", p.spiral_pitch_m},
                      {"max_radius_m", p.max_radius_m}};
  if (p.workspace_min_m.size() == 2) targets.insert("workspace_min_m", toJsonArray(p.workspace_min_m));
  if (p.workspace_max_m.size() == 2) targets.insert("workspace_max_m", toJsonArray(p.workspace_max_m));
  return {{"samples", b.samples},
          {"reach_from_rest", b.reach_from_rest},
          {"retrain_every", b.retrain_every},
          {"noise", QJsonObject{{"sigma1", c.sigma1}, {"sigma2", c.sigma2},
                                {"unpaired_sigma", c.unpaired_sigma},
                                {"schedule_full_until", c.schedule_full_until},
                                {"schedule_zero_at", c.schedule_zero_at},
                                {"schedule_enabled", c.schedule_enabled},
                                {"noisy_samples_limit", c.noisy_samples_limit}}},
          {"targets", targets}};
}

EvaluationConfig evaluationFromJson(JsonReader r, int m) {
  EvaluationConfig e;
  e.grid_center_offset_m = r.vector("grid_center_offset_m", Eigen::Vector2d::Zero(), 2, -10, 10);
  e.grid_half_width_x_m = r.number("grid_half_width_x_m", e.grid_half_width_x_m, 0.0, 10.0);
  e.grid_half_width_y_m = r.number("grid_half_width_y_m", e.grid_half_width_y_m, 0.0, 10.0);
  e.grid_nx = r.integer("grid_nx", e.grid_nx, 1, 1000);
  e.grid_ny = r.integer("grid_ny", e.grid_ny, 1, 1000);
  e.grid_from_rest = r.boolean("grid_from_rest", e.grid_from_rest);
  e.evaluate_every = r.integer("evaluate_every", e.evaluate_every, 0, 1000000);
  e.circle_enabled = r.boolean("circle_enabled", e.circle_enabled);
  e.circle_radius_m = r.number("circle_radius_m", e.circle_radius_m, 0.0, 10.0);
  e.circle_targets = r.integer("circle_targets", e.circle_targets, 1, 100000);
  e.circle_duration_s = r.number("circle_duration_s", e.circle_duration_s, 1e-3, 1e4);
  e.stiffness_enabled = r.boolean("stiffness_enabled", e.stiffness_enabled);
  JsonReader s = r.object("stiffness");
  StiffnessModulationConfig& c = e.stiffness;
  c.x_ref_m = s.vector("x_ref_m", c.x_ref_m, 2, -10, 10);
  Eigen::VectorXd da = Eigen::VectorXd::Zero(m);
  for (int i = 0; i < m; i += 2) da[i] = 0.1;  // paper: (0.1, 0, 0.1, 0, 0.1, 0)
  c.delta_a = s.vector("delta_a", da, m, -1.0, 1.0);
  c.feedback_gain = s.number("feedback_gain", c.feedback_gain, 0.0, 1.0);
  c.nullspace_step = s.number("nullspace_step", c.nullspace_step, 0.0, 1.0);
  c.projections = s.integer("projections", c.projections, 0, 100000);
  c.measure_at = s.intVector("measure_at", c.measure_at, 0, 100000);
  c.stiffness.probe_force_N = s.number("probe_force_N", c.stiffness.probe_force_N, 1e-6, 100.0);
  c.stiffness.directions = s.integer("probe_directions", c.stiffness.directions, 3, 360);
  c.stiffness.hold_s = s.number("probe_hold_s", c.stiffness.hold_s, 0.01, 1000.0);
  JsonReader d = s.object("drift_free");
  DriftControl& dc = c.drift_control;
  e.drift_free_enabled = d.boolean("enabled", e.drift_free_enabled);
  dc.threshold_m = d.number("threshold_m", dc.threshold_m, 1e-6, 0.1);
  dc.max_inner_steps = d.integer("max_inner_steps", dc.max_inner_steps, 0, 1000);
  dc.max_move_m = d.number("max_move_m", dc.max_move_m, 1e-6, 0.1);
  dc.min_step_fraction = d.number("min_step_fraction", dc.min_step_fraction, 1e-4, 1.0);
  dc.initial_step_fraction =
      d.number("initial_step_fraction", dc.initial_step_fraction, 1e-4, 1.0);
  d.finish();
  s.finish();
  JsonReader t = r.object("tracking");
  TrackingConfig& tc = e.tracking;
  tc.enabled = t.boolean("enabled", tc.enabled);
  tc.control_rate_hz = t.number("control_rate_hz", tc.control_rate_hz, 1.0, 1000.0);
  tc.phase_lead = t.boolean("phase_lead", tc.phase_lead);
  tc.lead_s = t.number("lead_s", tc.lead_s, -1.0, 10.0);
  tc.feedback = t.boolean("feedback", tc.feedback);
  tc.feedback_gain = t.number("feedback_gain", tc.feedback_gain, 1e-6, 1.0);
  tc.cocontraction = t.boolean("cocontraction", tc.cocontraction);
  tc.cocontraction_level = t.number("cocontraction_level", tc.cocontraction_level, 0.0, 1.0);
  const Eigen::VectorXd durations = t.vector(
      "durations_s", Eigen::Map<const Eigen::VectorXd>(tc.durations_s.data(),
                                                       static_cast<int>(tc.durations_s.size())),
      -1, 0.01, 1e4);
  tc.durations_s.assign(durations.data(), durations.data() + durations.size());
  t.finish();
  JsonReader st = r.object("stiffen");
  StiffenRequest& sr = e.stiffen;
  sr.min_stiffness_N_per_m = st.number("min_stiffness_N_per_m", sr.min_stiffness_N_per_m, 0.0,
                                       1e6);
  sr.scale = st.number("scale", sr.scale, 0.0, 1000.0);
  sr.measure_every = st.integer("measure_every", sr.measure_every, 1, 100000);
  sr.max_projections = st.integer("max_projections", sr.max_projections, 0, 1000000);
  st.finish();
  r.finish();
  return e;
}

QJsonObject driftFreeToJson(const EvaluationConfig& e) {
  const DriftControl& dc = e.stiffness.drift_control;
  return {{"enabled", e.drift_free_enabled}, {"threshold_m", dc.threshold_m},
          {"max_inner_steps", dc.max_inner_steps}, {"max_move_m", dc.max_move_m},
          {"min_step_fraction", dc.min_step_fraction},
          {"initial_step_fraction", dc.initial_step_fraction}};
}

QJsonObject trackingToJson(const TrackingConfig& t) {
  QJsonArray durations;
  for (double d : t.durations_s) durations.append(d);
  return {{"enabled", t.enabled}, {"control_rate_hz", t.control_rate_hz},
          {"phase_lead", t.phase_lead}, {"lead_s", t.lead_s}, {"feedback", t.feedback},
          {"feedback_gain", t.feedback_gain}, {"cocontraction", t.cocontraction},
          {"cocontraction_level", t.cocontraction_level}, {"durations_s", durations}};
}

QJsonObject evaluationToJson(const EvaluationConfig& e) {
  const StiffnessModulationConfig& c = e.stiffness;
  return {{"grid_center_offset_m", toJsonArray(Eigen::VectorXd(e.grid_center_offset_m))},
          {"grid_half_width_x_m", e.grid_half_width_x_m},
          {"grid_half_width_y_m", e.grid_half_width_y_m},
          {"grid_nx", e.grid_nx},
          {"grid_ny", e.grid_ny},
          {"grid_from_rest", e.grid_from_rest},
          {"evaluate_every", e.evaluate_every},
          {"circle_enabled", e.circle_enabled},
          {"circle_radius_m", e.circle_radius_m},
          {"circle_targets", e.circle_targets},
          {"circle_duration_s", e.circle_duration_s},
          {"stiffness_enabled", e.stiffness_enabled},
          {"stiffness", QJsonObject{{"x_ref_m", toJsonArray(Eigen::VectorXd(c.x_ref_m))},
                                    {"delta_a", toJsonArray(c.delta_a)},
                                    {"feedback_gain", c.feedback_gain},
                                    {"nullspace_step", c.nullspace_step},
                                    {"projections", c.projections},
                                    {"measure_at", toJsonArray(c.measure_at)},
                                    {"probe_force_N", c.stiffness.probe_force_N},
                                    {"probe_directions", c.stiffness.directions},
                                    {"probe_hold_s", c.stiffness.hold_s},
                                    {"drift_free", driftFreeToJson(e)}}},
          {"tracking", trackingToJson(e.tracking)},
          {"stiffen", QJsonObject{{"min_stiffness_N_per_m", e.stiffen.min_stiffness_N_per_m},
                                  {"scale", e.stiffen.scale},
                                  {"measure_every", e.stiffen.measure_every},
                                  {"max_projections", e.stiffen.max_projections}}}};
}

// kind "remote": the controls the robot must announce, in order (at least one, distinct)
std::vector<std::string> remoteControlsFromJson(JsonReader& plant) {
  if (!plant.has("controls"))
    plant.fail("controls", "is missing (the robot's control names in order, e.g. [\"SR\", ...])");
  const QJsonArray a = plant.array("controls");
  if (a.isEmpty()) plant.fail("controls", "must list at least one control name");
  std::vector<std::string> names;
  for (int i = 0; i < a.size(); ++i) {
    const std::string name = a[i].toString().toStdString();
    if (!a[i].isString() || name.empty())
      plant.fail("controls[" + std::to_string(i) + "]", "must be a non-empty string");
    for (const std::string& n : names)
      if (n == name) plant.fail("controls[" + std::to_string(i) + "]", "'" + name + "' repeats");
    names.push_back(name);
  }
  return names;
}

QJsonObject plantToJson(const Project& p) {
  QJsonObject o;
  if (p.plant_kind == "pneumatic_arm") {
    o = pneumaticArmToJson(p.pneumatic_arm, p.babbling.settle);
  } else if (p.plant_kind == "remote") {
    QJsonArray names;
    for (const std::string& n : p.robot.expected_controls) names.append(QString::fromStdString(n));
    o = QJsonObject{{"kind", "remote"}, {"controls", names},
                    {"settle", settleToJson(p.babbling.settle)}};
  } else {
    o = humanArmToJson(p.human_arm);
  }
  RobotConnection plain = p.robot;
  plain.expected_controls.clear();
  if (p.plant_kind == "remote" || plain != RobotConnection{})
    o.insert("connection", robotConnectionToJson(p.robot));
  return o;
}

QJsonArray matrixToJson(const Eigen::MatrixXf& W) {
  QJsonArray rows;
  for (int i = 0; i < W.rows(); ++i) {
    QJsonArray row;
    for (int j = 0; j < W.cols(); ++j) row.append(static_cast<double>(W(i, j)));
    rows.append(row);
  }
  return rows;
}

}  // namespace

TargetList projectEvaluationGrid(const EvaluationConfig& e, const Eigen::Vector2d& x0,
                                 const TargetList& path) {
  const Eigen::Vector2d center = x0 + e.grid_center_offset_m;
  const TargetList grid =
      evaluationGrid(center, e.grid_half_width_x_m, e.grid_half_width_y_m, e.grid_nx, e.grid_ny);
  return evaluationGrid(center, e.grid_half_width_x_m, e.grid_half_width_y_m, e.grid_nx, e.grid_ny,
                        clearanceOffset(grid, path));
}

Project projectFromJson(const QJsonObject& root, const std::string& file) {
  JsonReader r(root, file, "");
  const std::string format = r.string("format", "");
  if (format != kProjectFormat) r.fail("format", "must be \"" + std::string(kProjectFormat) + "\"");
  const int version = r.integer("schema_version", 0, 0, 1000000);
  if (version > kProjectSchemaVersion)
    r.fail("schema_version", std::to_string(version) + " is newer than this Equilibria reads (" +
                                 std::to_string(kProjectSchemaVersion) + "); update Equilibria");
  if (version < 1) r.fail("schema_version", "is missing or below 1");
  Project p;
  p.name = r.string("name", "untitled");
  p.description = r.string("description", "");
  p.seed = r.seed("seed", 1);
  JsonReader plant = r.object("plant");
  p.plant_kind = plant.string("kind", "human_arm", {"human_arm", "pneumatic_arm", "remote"});
  int m = 0;
  if (p.plant_kind == "pneumatic_arm") {
    p.pneumatic_arm = pneumaticArmFromJson(plant, &p.babbling.settle);
    m = static_cast<int>(p.pneumatic_arm.msus.size());
  } else if (p.plant_kind == "remote") {
    p.robot.expected_controls = remoteControlsFromJson(plant);
    JsonReader st = plant.object("settle");
    p.babbling.settle = settleFromJson(st, defaultPneumaticSettle(PneumaticArmParams{}));
    m = static_cast<int>(p.robot.expected_controls.size());
  } else {
    p.human_arm = humanArmFromJson(plant);
    p.babbling.settle = p.human_arm.settle;
    m = static_cast<int>(p.human_arm.muscles.size());
  }
  // the robot bridge settings (kind "remote", or `--robot host:port` with any kind)
  const std::vector<std::string> expected = p.robot.expected_controls;
  p.robot = robotConnectionFromJson(plant.object("connection"));
  p.robot.expected_controls = expected;
  plant.finish();
  p.babbling.seed = p.seed;
  p.babbling.policy = policyFromJson(r.object("policy"), m);
  p.babbling.model = modelFromJson(r.object("model"));
  babblingFromJson(r.object("babbling"), p.babbling);
  p.evaluation = evaluationFromJson(r.object("evaluation"), m);

  // learned state
  JsonReader state = r.object("state");
  p.x0_m = state.vector("x0_m", Eigen::Vector2d::Zero(), 2, -100, 100);
  const QJsonArray data = state.array("dataset");
  for (int i = 0; i < data.size(); ++i) {
    JsonReader s = state.element(data, i, "dataset");
    Sample smp;
    smp.u = s.vector("u", Eigen::VectorXd(), m, 0.0, 1.0);
    smp.u_policy = s.vector("u_policy", smp.u, m, 0.0, 1.0);
    smp.x = s.vector("x", Eigen::VectorXd(), 2, -100, 100);
    smp.x_ref = s.vector("x_ref", smp.x, 2, -100, 100);
    if (smp.u.size() != m || smp.x.size() != 2) s.fail("u", "u and x are required");
    smp.usable = s.boolean("usable", true);
    smp.noisy = s.boolean("noisy", false);
    smp.settle_time_s = s.number("settle_time_s", 0.0, 0.0, 1e6);
    smp.failure = s.string("failure", "");
    s.finish();
    p.dataset.samples.push_back(smp);
  }
  if (state.has("network")) {
    JsonReader net = state.object("network");
    const QJsonArray layers = net.array("layers");
    MlpWeights w;
    for (int l = 0; l < layers.size(); ++l) {
      JsonReader layer = net.element(layers, l, "layers");
      const QJsonArray rows = layer.array("W");
      const Eigen::VectorXd b = layer.vector("b", Eigen::VectorXd(), -1, -1e30, 1e30);
      Eigen::MatrixXf W(rows.size(), rows.isEmpty() ? 0 : rows[0].toArray().size());
      for (int i = 0; i < rows.size(); ++i) {
        const QJsonArray row = rows[i].toArray();
        if (row.size() != W.cols()) layer.fail("W", "rows have different lengths");
        for (int j = 0; j < row.size(); ++j) {
          if (!row[j].isDouble()) layer.fail("W", "entries must be numbers");
          W(i, j) = static_cast<float>(row[j].toDouble());
        }
      }
      if (b.size() != W.rows()) layer.fail("b", "size must equal the rows of W");
      w.W.push_back(W);
      w.b.push_back(b.cast<float>());
      layer.finish();
    }
    net.finish();
    p.network = w;
  }
  state.finish();
  const QJsonArray history = r.array("history");
  for (int i = 0; i < history.size(); ++i) {
    JsonReader h = r.element(history, i, "history");
    HistoryEntry e;
    e.samples = h.integer("samples", 0, 0, 100000000);
    e.event = h.string("event", "");
    e.grid_mean_error_mm = h.number("grid_mean_error_mm", 0.0, 0.0, kBig);
    e.grid_sd_error_mm = h.number("grid_sd_error_mm", 0.0, 0.0, kBig);
    e.grid_mean_stimulation = h.number("grid_mean_stimulation", 0.0, 0.0, 1.0);
    e.note = h.string("note", "");
    h.finish();
    p.history.push_back(e);
  }
  r.finish();
  return p;
}

QJsonObject projectToJson(const Project& p) {
  QJsonObject root{{"format", kProjectFormat},
                   {"schema_version", kProjectSchemaVersion},
                   {"name", QString::fromStdString(p.name)},
                   {"description", QString::fromStdString(p.description)},
                   {"seed", static_cast<double>(p.seed)},
                   {"plant", plantToJson(p)},
                   {"policy", policyToJson(p.babbling.policy)},
                   {"model", modelToJson(p.babbling.model)},
                   {"babbling", babblingToJson(p.babbling)},
                   {"evaluation", evaluationToJson(p.evaluation)}};
  QJsonObject state;
  if (!p.dataset.samples.empty() || p.network) state.insert("x0_m", toJsonArray(Eigen::VectorXd(p.x0_m)));
  QJsonArray data;
  for (const Sample& s : p.dataset.samples) {
    QJsonObject o{{"u", toJsonArray(s.u)}, {"u_policy", toJsonArray(s.u_policy)},
                  {"x", toJsonArray(s.x)}, {"x_ref", toJsonArray(s.x_ref)},
                  {"usable", s.usable},    {"noisy", s.noisy},
                  {"settle_time_s", s.settle_time_s}};
    if (!s.failure.empty()) o.insert("failure", QString::fromStdString(s.failure));
    data.append(o);
  }
  if (!data.isEmpty()) state.insert("dataset", data);
  if (p.network) {
    QJsonArray layers;
    for (size_t l = 0; l < p.network->W.size(); ++l)
      layers.append(QJsonObject{{"W", matrixToJson(p.network->W[l])},
                                {"b", toJsonArray(Eigen::VectorXd(p.network->b[l].cast<double>()))}});
    state.insert("network", QJsonObject{{"layers", layers}});
  }
  if (!state.isEmpty()) root.insert("state", state);
  QJsonArray history;
  for (const HistoryEntry& e : p.history)
    history.append(QJsonObject{{"samples", e.samples},
                               {"event", QString::fromStdString(e.event)},
                               {"grid_mean_error_mm", e.grid_mean_error_mm},
                               {"grid_sd_error_mm", e.grid_sd_error_mm},
                               {"grid_mean_stimulation", e.grid_mean_stimulation},
                               {"note", QString::fromStdString(e.note)}});
  if (!history.isEmpty()) root.insert("history", history);
  return root;
}

Project loadProject(const std::string& path) {
  QFile f(QString::fromStdString(path));
  if (!f.exists()) throw ProjectError(path + ": file not found");
  if (!f.open(QIODevice::ReadOnly)) throw ProjectError(path + ": cannot be read (" + f.errorString().toStdString() + ")");
  QJsonParseError err;
  const QJsonDocument doc = QJsonDocument::fromJson(f.readAll(), &err);
  if (err.error != QJsonParseError::NoError)
    throw ProjectError(path + ": malformed JSON at byte " + std::to_string(err.offset) + ": " +
                       err.errorString().toStdString());
  if (!doc.isObject()) throw ProjectError(path + ": the top level must be a JSON object");
  return projectFromJson(doc.object(), path);
}

void saveProject(const Project& p, const std::string& path) {
  QSaveFile f(QString::fromStdString(path));
  if (!f.open(QIODevice::WriteOnly))
    throw ProjectError(path + ": cannot be written (" + f.errorString().toStdString() + ")");
  f.write(QJsonDocument(projectToJson(p)).toJson(QJsonDocument::Indented));
  if (!f.commit()) throw ProjectError(path + ": save failed (" + f.errorString().toStdString() + "); the previous file is unchanged");
}

Project applyOverride(const Project& p, const std::string& assignment, const std::string& file) {
  const size_t eqpos = assignment.find('=');
  if (eqpos == std::string::npos || eqpos == 0)
    throw ProjectError("--set " + assignment + ": expected key=value (e.g. policy.lambda=0)");
  const QStringList keys = QString::fromStdString(assignment.substr(0, eqpos)).split('.');
  const QString text = QString::fromStdString(assignment.substr(eqpos + 1));
  // a value is a number, true/false, a comma list of numbers, or a string
  QJsonValue value;
  bool ok = false;
  const double d = text.toDouble(&ok);
  if (ok) value = d;
  else if (text == "true" || text == "false") value = text == "true";
  else if (text.contains(',')) {
    QJsonArray a;
    for (const QString& part : text.split(',')) {
      const double v = part.toDouble(&ok);
      if (!ok) throw ProjectError("--set " + assignment + ": '" + part.toStdString() + "' is not a number");
      a.append(v);
    }
    value = a;
  } else value = text;
  // walk down and rebuild the path
  std::function<QJsonObject(QJsonObject, int)> set = [&](QJsonObject o, int depth) {
    if (depth == keys.size() - 1) {
      o.insert(keys[depth], value);
      return o;
    }
    o.insert(keys[depth], set(o.value(keys[depth]).toObject(), depth + 1));
    return o;
  };
  return projectFromJson(set(projectToJson(p), 0), file + " (with --set " + assignment + ")");
}

}  // namespace eq
