// `equilibria stiffen` (stiffness on command), `equilibria track` (the tracking circle of a
// trained project, against the paper's static mode) and the report of the evaluations beyond
// the paper that `run` writes (app/beyond_report.h).
#include <QJsonArray>
#include <cmath>
#include <cstdio>

#include "app/beyond_report.h"
#include "app/cli.h"
#include "app/run_files.h"
#include "core/project/json_reader.h"
#include "core/project/plant_factory.h"
#include "core/project/project.h"

namespace eq {

QJsonObject beyondJson(const BeyondThePaper& b, const EvaluationConfig& evaluation) {
  const TrackingConfig& t = evaluation.tracking;
  QJsonArray rows;
  for (const DurationErrors& d : b.durations)
    rows.append(QJsonObject{{"duration_s", d.duration_s},
                            {"ok", d.ok},
                            {"static_mean_path_error_mm", d.static_mm},
                            {"tracking_mean_path_error_mm", d.tracking_mm}});
  const TrackingResult& r = b.tracking;
  return {{"ran", b.tracking_ran},
          {"ok", r.ok},
          {"message", QString::fromStdString(r.message)},
          {"duration_s", evaluation.circle_duration_s},
          {"control_rate_hz", t.control_rate_hz},
          {"phase_lead", t.phase_lead},
          {"lead_s", QJsonArray{r.lead_s.x(), r.lead_s.y()}},
          {"feedback", t.feedback},
          {"feedback_gain", t.feedback_gain},
          {"cocontraction", t.cocontraction},
          {"cocontraction_level", t.cocontraction_level},
          {"mean_path_error_mm", r.mean_path_error_mm},
          {"max_path_error_mm", r.max_path_error_mm},
          {"mean_target_error_mm", r.mean_target_error_mm},
          {"mean_stimulation", r.mean_stimulation},
          {"error_vs_duration", rows}};
}

void printBeyondThePaper(const BeyondThePaper& b, const CircleEvaluation& paper_circle) {
  if (b.tracking_ran && b.tracking.ok) {
    std::printf("%-44s %18.2f %18s\n", "tracking circle: mean distance (mm)",
                b.tracking.mean_path_error_mm, "-");
    std::printf("  circle error vs duration (mm), static / tracking:");
    for (const DurationErrors& d : b.durations)
      std::printf("  %g s %.1f / %.1f", d.duration_s, d.static_mm, d.tracking_mm);
    std::printf("\n");
  } else if (b.tracking_ran) {
    std::printf("tracking circle failed: %s\n", b.tracking.message.c_str());
  }
  (void)paper_circle;
  if (b.drift_free_ran && b.drift_free.ok) {
    const StiffnessRun& r = b.drift_free;
    std::printf("%-44s %8.2f, %-8.2f %18s\n", "drift-free nullspace, final drift x, y (mm)",
                r.final_drift_mm.x(), r.final_drift_mm.y(), "-");
    std::printf(
        "  drift-free nullspace: max drift %.2f mm over every settled state, %d inner "
        "feedback steps, mean step %.2f of nominal\n",
        r.max_drift_mm, r.inner_steps, r.mean_step_fraction);
    for (const auto& [k, e] : r.ellipses)
      std::printf("  stiffness eigenvalues after %3d projections: %7.1f %7.1f N/m (drift-free)\n",
                  k, e.eigenvalues_N_per_m[1], e.eigenvalues_N_per_m[0]);
  } else if (b.drift_free_ran) {
    std::printf("drift-free nullspace failed: %s\n", b.drift_free.message.c_str());
  }
}

void writeBeyondFiles(const BeyondThePaper& b, const QString& dir) {
  if (b.tracking_ran) {
    QString tc = "t_s,x_m,y_m,x_ref_m,y_ref_m\n";
    const TrackingResult& r = b.tracking;
    for (size_t i = 0; i < r.hand_m.size(); ++i)
      tc += QString("%1,%2,%3,%4,%5\n")
                .arg(r.time_s[i])
                .arg(r.hand_m[i].x(), 0, 'g', 10)
                .arg(r.hand_m[i].y(), 0, 'g', 10)
                .arg(r.reference_m[i].x(), 0, 'g', 10)
                .arg(r.reference_m[i].y(), 0, 'g', 10);
    writeTextFile(dir + "tracking_circle.csv", tc);
    QString dc = "duration_s,static_mean_path_error_mm,tracking_mean_path_error_mm\n";
    for (const DurationErrors& d : b.durations)
      dc += QString("%1,%2,%3\n").arg(d.duration_s).arg(d.static_mm).arg(d.tracking_mm);
    writeTextFile(dir + "circle_error_vs_duration.csv", dc);
  }
  if (b.drift_free_ran) {
    QString sc = "projection,x_m,y_m,drift_x_mm,drift_y_mm\n";
    for (const StiffnessIteration& it : b.drift_free.iterations)
      sc += QString("%1,%2,%3,%4,%5\n")
                .arg(it.k)
                .arg(it.x_m.x(), 0, 'g', 10)
                .arg(it.x_m.y(), 0, 'g', 10)
                .arg(1e3 * it.drift_m.x())
                .arg(1e3 * it.drift_m.y());
    writeTextFile(dir + "stiffness_drift_free.csv", sc);
  }
}

namespace cli {

const CommandSpec kStiffenCommand{
    "stiffen",
    "TRAINED_PROJECT",
    1,
    1,
    "co-contract a trained project's arm until the measured hand stiffness meets the request "
    "(drift-free eq. 14)",
    stiffenCommand,
    false,
    {{"--target", "X,Y", "hand position to hold (default: the stiffness x_ref)"},
     {"--min-stiffness", "N_PER_M", "smallest eigenvalue to reach"},
     {"--scale", "S", "scale the stiffness by S"},
     {"--seed", "S", "the project's seed"},
     {"--set", "KEY=VALUE", "any dotted key of the project file", OptionSpec::kRepeatable},
     {"--robot", "HOST:PORT", "use this robot in place of the project's plant"}}};

const CommandSpec kTrackCommand{
    "track",
    "TRAINED_PROJECT",
    1,
    1,
    "circle error of the static and the tracking mode",
    trackCommand,
    false,
    {{"--durations", "S1,S2,...", "circle durations in seconds (default 1,2,5,10,20)"},
     {"--seed", "S", "the project's seed"},
     {"--set", "KEY=VALUE", "any dotted key of the project file", OptionSpec::kRepeatable},
     {"--robot", "HOST:PORT", "use this robot in place of the project's plant"}}};
namespace {

struct Trained {
  Project project;
  std::unique_ptr<Plant> plant;
  std::unique_ptr<ForwardModel> model;
};

Trained loadTrained(const std::vector<std::string>& args, const std::string& file) {
  Trained t;
  t.project = loadWithOverrides(args, file);
  if (!t.project.network)
    throw UsageError(file +
                     ": has no trained network (state.network); run 'equilibria run' "
                     "first and use its trained-project.json");
  t.plant = makePlantFromArgs(t.project, args);
  t.model = std::make_unique<ForwardModel>(makeForwardModel(
      t.plant->info().controlCount(), t.project.x0_m, t.project.babbling.model, t.project.seed));
  t.model->setWeights(*t.project.network);
  return t;
}

}  // namespace

int stiffenCommand(const std::vector<std::string>& args) {
  const std::string file =
      positional(args, {"--target", "--min-stiffness", "--scale", "--set", "--robot"});
  const std::string target_text = optionValue(args, "--target");
  const std::string min_text = optionValue(args, "--min-stiffness");
  const std::string scale_text = optionValue(args, "--scale");
  if (file.empty() || (min_text.empty() && scale_text.empty()))
    throw UsageError(
        "usage: equilibria stiffen TRAINED_PROJECT [--target x,y] "
        "(--min-stiffness N_PER_M | --scale S) [--set key=value ...]");
  Trained t = loadTrained(args, file);
  StiffnessModulationConfig walk = t.project.evaluation.stiffness;
  walk.drift_control.enabled = true;
  if (!target_text.empty()) {
    const std::vector<double> x = parseNumberList(target_text, "--target");
    if (x.size() != 2) throw UsageError("--target: expected x,y in metres");
    walk.x_ref_m = Eigen::Vector2d(x[0], x[1]);
  }
  StiffenRequest request = t.project.evaluation.stiffen;
  if (!min_text.empty()) {
    const std::vector<double> v = parseNumberList(min_text, "--min-stiffness");
    if (v.size() != 1 || !(v[0] > 0.0))
      throw UsageError("--min-stiffness: expected one stiffness in N/m, > 0");
    request.min_stiffness_N_per_m = v[0];
    request.scale = 0.0;
  } else {
    const std::vector<double> v = parseNumberList(scale_text, "--scale");
    if (v.size() != 1 || !(v[0] > 0.0)) throw UsageError("--scale: expected one factor, > 0");
    request.scale = v[0];
    request.min_stiffness_N_per_m = 0.0;
  }
  const StiffenResult r = stiffenToRequest(*t.plant, *t.model, t.project.babbling.policy, walk,
                                           request, t.project.babbling.settle);
  if (!r.ok) {
    std::fprintf(stderr, "equilibria stiffen: %s\n", r.message.c_str());
    return 1;
  }
  std::printf("target (%.4f, %.4f) m, minor stiffness asked %.1f N/m\n", walk.x_ref_m.x(),
              walk.x_ref_m.y(), r.requested_N_per_m);
  std::printf("%11s %10s %10s %9s %9s %s\n", "projections", "minor_N/m", "major_N/m", "drift_mm",
              "mean_u", "u");
  for (const StiffenStep& s : r.path)
    std::printf("%11d %10.1f %10.1f %9.2f %9.3f %s\n", s.projections,
                s.stiffness.eigenvalues_N_per_m[0], s.stiffness.eigenvalues_N_per_m[1], s.drift_mm,
                s.u.mean(), vecCsv(s.u).toStdString().c_str());
  const StiffenStep& last = r.path.back();
  std::printf(
      "%s: minor stiffness %.1f N/m after %d projections, hand %.2f mm from the target "
      "(max %.2f mm on the way)\n",
      r.stop_reason.c_str(), last.stiffness.eigenvalues_N_per_m[0], last.projections, last.drift_mm,
      r.max_drift_mm);
  return r.reached ? 0 : 1;
}

int trackCommand(const std::vector<std::string>& args) {
  const std::string file = positional(args, {"--durations", "--set", "--robot"});
  if (file.empty())
    throw UsageError(
        "usage: equilibria track TRAINED_PROJECT [--durations 1,2,5,10,20] "
        "[--set key=value ...]");
  Trained t = loadTrained(args, file);
  const EvaluationConfig& ev = t.project.evaluation;
  TrackingConfig cfg = ev.tracking;
  const std::string durations = optionValue(args, "--durations");
  if (!durations.empty()) cfg.durations_s = parseNumberList(durations, "--durations");
  std::printf("%10s %12s %12s %10s %s\n", "duration_s", "static_mm", "tracking_mm", "max_mm",
              "lead_s");
  for (double d : cfg.durations_s) {
    const CircleEvaluation c =
        evaluateCircle(*t.plant, *t.model, t.project.babbling.policy, t.project.x0_m,
                       ev.circle_radius_m, ev.circle_targets, d, t.project.babbling.settle);
    const TrackingResult r = evaluateTracking(*t.plant, *t.model, t.project.babbling.policy,
                                              circlePath(t.project.x0_m, ev.circle_radius_m, d),
                                              cfg, ev.stiffness.delta_a, t.project.babbling.settle);
    if (!r.ok) std::fprintf(stderr, "tracking %g s: %s\n", d, r.message.c_str());
    std::printf("%10g %12.2f %12.2f %10.2f %.3f,%.3f\n", d, c.mean_path_error_mm,
                r.mean_path_error_mm, r.max_path_error_mm, r.lead_s.x(), r.lead_s.y());
  }
  return 0;
}

}  // namespace cli
}  // namespace eq
