// bench_tracking: the evaluations beyond the paper on trained projects, without the rest of a
// run. Trains a project once per seed (or loads a trained-project.json) and prints the circle
// error of the static and the tracking mode, the drift-free nullspace run and stiffness on
// command; the figures go to a JSON file.
//
//   bench_tracking PROJECT_OR_TRAINED.json [--seeds 1,2,3] [--cache DIR] [--set key=value ...]
//                  [--only tracking,drift,stiffen] [--durations 5] [--min-stiffness 80]
//                  [--json bench_tracking.json]
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QDir>
#include <QFile>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "core/eval/tracking.h"
#include "core/learn/babbler.h"
#include "core/project/plant_factory.h"
#include "core/project/project.h"

using namespace eq;

namespace {

std::vector<double> numbers(const std::string& text) {
  std::vector<double> out;
  size_t start = 0;
  while (start <= text.size()) {
    const size_t end = text.find(',', start);
    out.push_back(std::stod(text.substr(start, end - start)));
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return out;
}

bool has(const std::string& list, const std::string& what) {
  return list.empty() || list.find(what) != std::string::npos;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr,
                 "usage: bench_tracking PROJECT.json [--seeds 1,2,3] [--cache DIR] "
                 "[--set k=v] [--only tracking,drift,stiffen] [--durations 5]\n");
    return 2;
  }
  const std::string file = argv[1];
  std::vector<double> seeds{1};
  std::vector<std::string> sets;
  std::string cache = "bench_tracking_cache", only, json = "bench_tracking.json";
  std::vector<double> durations;
  double min_stiffness = 80.0;
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    if (k == "--seeds")
      seeds = numbers(v);
    else if (k == "--cache")
      cache = v;
    else if (k == "--set")
      sets.push_back(v);
    else if (k == "--only")
      only = v;
    else if (k == "--durations")
      durations = numbers(v);
    else if (k == "--min-stiffness")
      min_stiffness = std::stod(v);
    else if (k == "--json")
      json = v;
  }
  QDir().mkpath(QString::fromStdString(cache));
  QJsonArray results;
  for (double seed_value : seeds) {
    const auto seed = static_cast<std::uint64_t>(seed_value);
    Project p = loadProject(file);
    p = applyOverride(p, "seed=" + std::to_string(seed), file);
    const std::string trained = cache + "/trained-seed" + std::to_string(seed) + ".json";
    std::unique_ptr<Plant> plant = makePlant(p);
    if (!p.network && QFile::exists(QString::fromStdString(trained))) {
      const Project t = loadProject(trained);
      p.network = t.network, p.x0_m = t.x0_m;
    }
    if (!p.network) {
      const auto t0 = std::chrono::steady_clock::now();
      Babbler b(*plant, p.babbling);
      if (!b.initialise()) return 1;
      b.run(p.babbling.samples);
      p.x0_m = b.x0();
      p.network = b.model().weights();
      p.dataset = b.dataset();
      saveProject(p, trained);
      std::fprintf(stderr, "seed %llu trained in %.0f s\n", static_cast<unsigned long long>(seed),
                   std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    for (const std::string& s : sets) p = applyOverride(p, s, file);
    ForwardModel model =
        makeForwardModel(plant->info().controlCount(), p.x0_m, p.babbling.model, p.seed);
    model.setWeights(*p.network);
    const EvaluationConfig& ev = p.evaluation;
    QJsonObject row{{"seed", static_cast<double>(seed)}};
    if (has(only, "tracking")) {
      TrackingConfig cfg = ev.tracking;
      if (!durations.empty()) cfg.durations_s = durations;
      QJsonArray rows;
      for (double d : cfg.durations_s) {
        const CircleEvaluation c =
            evaluateCircle(*plant, model, p.babbling.policy, p.x0_m, ev.circle_radius_m,
                           ev.circle_targets, d, p.babbling.settle);
        const TrackingResult r = evaluateTracking(*plant, model, p.babbling.policy,
                                                  circlePath(p.x0_m, ev.circle_radius_m, d), cfg,
                                                  ev.stiffness.delta_a, p.babbling.settle);
        std::printf(
            "seed %llu circle %5.1f s: static %6.2f mm, tracking %6.2f mm (max %.2f, "
            "lead %.3f/%.3f s, mean u %.3f)%s\n",
            static_cast<unsigned long long>(seed), d, c.mean_path_error_mm, r.mean_path_error_mm,
            r.max_path_error_mm, r.lead_s.x(), r.lead_s.y(), r.mean_stimulation,
            r.ok ? "" : (" " + r.message).c_str());
        rows.append(QJsonObject{{"duration_s", d},
                                {"static_mm", c.mean_path_error_mm},
                                {"tracking_mm", r.mean_path_error_mm}});
      }
      row.insert("circle", rows);
    }
    if (has(only, "drift") && plant->info().has_exact_state) {
      StiffnessModulationConfig cfg = ev.stiffness;
      cfg.drift_control.enabled = true;
      const StiffnessRun r = evaluateStiffnessModulation(*plant, model, p.babbling.policy, cfg,
                                                         p.babbling.settle, true);
      std::printf(
          "seed %llu drift-free nullspace: max %.2f mm, final %.2f mm, %d inner steps, "
          "step %.2f, minor stiffness %.1f -> %.1f N/m%s\n",
          static_cast<unsigned long long>(seed), r.max_drift_mm, r.final_drift_mm.norm(),
          r.inner_steps, r.mean_step_fraction,
          r.ellipses.empty() ? 0.0 : r.ellipses.front().second.eigenvalues_N_per_m[0],
          r.ellipses.empty() ? 0.0 : r.ellipses.back().second.eigenvalues_N_per_m[0],
          r.ok ? "" : (" " + r.message).c_str());
      row.insert("drift_free_max_mm", r.max_drift_mm);
      row.insert("drift_free_final_mm", r.final_drift_mm.norm());
    }
    if (has(only, "stiffen") && plant->info().has_exact_state) {
      StiffnessModulationConfig walk = ev.stiffness;
      walk.drift_control.enabled = true;
      StiffenRequest request = ev.stiffen;
      request.min_stiffness_N_per_m = min_stiffness;
      request.scale = 0.0;
      const StiffenResult r =
          stiffenToRequest(*plant, model, p.babbling.policy, walk, request, p.babbling.settle);
      const StiffenStep& last = r.path.back();
      std::printf(
          "seed %llu stiffen to %.0f N/m: %s, %.1f -> %.1f N/m after %d projections, "
          "drift %.2f mm (max %.2f), mean u %.3f%s\n",
          static_cast<unsigned long long>(seed), min_stiffness, r.stop_reason.c_str(),
          r.path.front().stiffness.eigenvalues_N_per_m[0], last.stiffness.eigenvalues_N_per_m[0],
          last.projections, last.drift_mm, r.max_drift_mm, last.u.mean(),
          r.ok ? "" : (" " + r.message).c_str());
      row.insert("stiffen_minor_N_per_m", last.stiffness.eigenvalues_N_per_m[0]);
      row.insert("stiffen_drift_mm", last.drift_mm);
    }
    std::fflush(stdout);
    results.append(row);
  }
  QFile out(QString::fromStdString(json));
  if (out.open(QIODevice::WriteOnly)) out.write(QJsonDocument(results).toJson());
  return 0;
}
