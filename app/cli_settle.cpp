// `equilibria settle` and `equilibria bench`: the plant on its own.
#include <QDir>
#include <QFile>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "app/cli.h"
#include "core/base/rng.h"
#include "core/plant/settle.h"
#include "core/plant/human_arm_plant.h"
#include "core/project/atomic_file.h"
#include "core/project/plant_factory.h"
#include "core/project/project.h"

namespace eq::cli {

const CommandSpec kSettleCommand{
    "settle",
    "PROJECT",
    1,
    1,
    "settle the plant from rest at u; print the equilibrium",
    settleCommand,
    false,
    {{"--u", "U1,...,UM", "stimulation per muscle in [0, 1] (default: the project's u0)"},
     {"--robot", "HOST:PORT", "use this robot in place of the project's plant"}}};

int settleCommand(const std::vector<std::string>& args) {
  const std::string file = positional(args, {"--u", "--robot"});
  if (file.empty())
    throw UsageError("usage: equilibria settle PROJECT --u u1,...,um [--robot host:port]");
  const Project project = loadProject(file);
  const std::unique_ptr<Plant> plant_ptr = makePlantFromArgs(project, args);
  Plant& plant = *plant_ptr;
  const int m = plant.info().controlCount();
  const std::string u_text = optionValue(args, "--u");
  Eigen::VectorXd u = project.babbling.policy.u0;
  if (!u_text.empty()) {
    const std::vector<double> v = parseNumberList(u_text, "--u");
    if (static_cast<int>(v.size()) != m)
      throw UsageError("--u: expected " + std::to_string(m) +
                       " stimulations (one per muscle), got " + std::to_string(v.size()));
    for (int i = 0; i < m; ++i) {
      if (!(v[i] >= 0.0 && v[i] <= 1.0))
        throw UsageError("--u: entry " + std::to_string(i + 1) + " (" +
                         plant.info().control_names[i] + ") = " + std::to_string(v[i]) +
                         " is out of range [0, 1]");
      u[i] = v[i];
    }
  }
  plant.reset(project.seed);
  const auto t0 = std::chrono::steady_clock::now();
  const Equilibrium e = settle(plant, u, project.babbling.settle);
  const double wall_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  const PlantSnapshot s = plant.snapshot();
  std::printf("%s: %s from rest in %.3f s simulated (%.2f ms wall)\n", project.name.c_str(),
              e.usable() ? "settled" : "did NOT settle", e.time_s, wall_ms);
  if (!e.step.ok()) std::printf("failure: %s\n", e.step.message.c_str());
  std::printf("hand position: x = %.5f m, y = %.5f m\n", e.x[0], e.x[1]);
  std::printf("joint angles:  shoulder = %.3f deg, elbow = %.3f deg\n",
              s.joint_angles_rad[0] * 180 / M_PI, s.joint_angles_rad[1] * 180 / M_PI);
  std::printf("\n%-6s %8s %10s %12s %12s\n", "muscle", "u", "activity", "force [N]", "l_CE [m]");
  for (const MusclePathSnapshot& mu : s.muscles)
    std::printf("%-6s %8.4f %10.4f %12.2f %12.5f\n", mu.name.c_str(), mu.stimulation, mu.activation,
                mu.force_N, mu.fiber_length_m);
  return e.usable() ? 0 : 1;
}

QJsonObject settleBenchmark(const Project& project, int n) {
  const std::unique_ptr<Plant> plant_ptr = makePlant(project);
  Plant& plant = *plant_ptr;
  const int m = plant.info().controlCount();
  Rng rng(Rng::deriveSeed(project.seed, RandomStream::kSettleBenchmark));
  std::vector<double> wall_ms, sim_s, rhs, jac;
  int settled = 0;
  for (int k = 0; k < n; ++k) {
    Eigen::VectorXd u(m);
    for (int i = 0; i < u.size(); ++i) u[i] = 0.5 * rng.uniform01();  // arm-model.md §15.3 range
    plant.reset(0);
    // solver counters exist for the CVODE-integrated arm only
    const auto* arm = dynamic_cast<const HumanArmPlant*>(&plant);
    const CvodeStats before = arm ? arm->integratorStats() : CvodeStats{};
    const auto t0 = std::chrono::steady_clock::now();
    const Equilibrium e = settle(plant, u, project.babbling.settle);
    wall_ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    const CvodeStats after = arm ? arm->integratorStats() : CvodeStats{};
    sim_s.push_back(e.time_s);
    rhs.push_back(double(after.rhs_evaluations - before.rhs_evaluations));
    jac.push_back(double(after.jacobian_evaluations - before.jacobian_evaluations));
    settled += e.usable() ? 1 : 0;
  }
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  };
  double total_wall = 0, total_sim = 0;
  for (size_t i = 0; i < wall_ms.size(); ++i) total_wall += wall_ms[i] / 1e3, total_sim += sim_s[i];
  const double med = median(wall_ms), mx = *std::max_element(wall_ms.begin(), wall_ms.end());
  std::printf("settle benchmark: %d settles from rest, u ~ U[0, 0.5]^%d, one core\n", n, m);
  std::printf("  settled:                   %d / %d\n", settled, n);
  std::printf("  wall time per settle:      median %.3f ms, max %.3f ms\n", med, mx);
  std::printf("  simulated time per settle: median %.3f s\n", median(sim_s));
  std::printf("  simulated s per wall s:    %.0f\n", total_sim / total_wall);
  if (dynamic_cast<const HumanArmPlant*>(&plant)) {  // CVODE counters exist for the human arm only
    std::printf("  RHS evaluations / settle:  median %.0f (incl. finite-difference Jacobians)\n",
                median(rhs));
    std::printf("  Jacobian evaluations:      median %.0f\n", median(jac));
  }
  QJsonObject o{{"benchmark", "settle_from_rest"},
                {"settles", n},
                {"settled", settled},
                {"median_wall_ms", med},
                {"max_wall_ms", mx},
                {"median_sim_s", median(sim_s)},
                {"sim_s_per_wall_s", total_sim / total_wall},
                {"median_rhs_evaluations", median(rhs)},
                {"median_jacobian_evaluations", median(jac)}};
  return o;
}

}  // namespace eq::cli
