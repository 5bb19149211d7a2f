#include "core/project/project_checks.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include "core/learn/exploration_noise.h"
#include "core/learn/target_paths.h"
#include "core/project/project.h"

namespace eq {
namespace {

[[noreturn]] void fail(const std::string& file, const std::string& field,
                       const std::string& problem) {
  throw ProjectError(file + ": " + field + ": " + problem);
}

std::string number(double v, const char* format = "%.3g") {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

std::string bytesText(double b) {
  return b >= 1e9 ? number(b / 1e9, "%.1f") + " GB" : number(b / 1e6, "%.0f") + " MB";
}

std::string durationText(double s) {
  return s >= 3600 ? number(s / 3600, "%.1f") + " h" : number(s / 60, "%.0f") + " min";
}

int controlCount(const Project& p) {
  if (p.plant_kind == "pneumatic_arm") return static_cast<int>(p.pneumatic_arm.msus.size());
  if (p.plant_kind == "remote") return static_cast<int>(p.robot.expected_controls.size());
  return static_cast<int>(p.human_arm.muscles.size());
}

// "TargetPathConfig.ray_steps: ..." from the path code -> the project's field path
std::string projectFieldMessage(const std::string& message, const std::string& prefix,
                                const std::string& section) {
  if (message.rfind(prefix, 0) == 0) return section + "." + message.substr(prefix.size());
  return section + ": " + message;
}

}  // namespace

double machineMemoryBytes() {
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
  return pages > 0 && page > 0 ? double(pages) * double(page) : 0.0;
}

ResourceEstimate estimateResources(const Project& p) {
  ResourceEstimate e;
  const int m = controlCount(p);
  const BabblingConfig& b = p.babbling;
  const EvaluationConfig& ev = p.evaluation;
  // the network: weights, gradients, Adam's two moments and a copy (6 float copies), plus the
  // saved project, where each weight becomes JSON text and a QJsonValue (~64 bytes)
  double weights = 0, macs = 0, widest = 0;
  int previous = m;
  for (int h : b.model.mlp.hidden_sizes) {
    weights += double(previous) * h + h;
    macs += double(previous) * h;
    widest = std::max(widest, double(h));
    previous = h;
  }
  weights += double(previous) * 2 + 2;
  macs += double(previous) * 2;
  e.network_weights = weights;
  const double activations =
      4.0 * 4.0 * b.model.training.batch_size * widest * (b.model.mlp.hidden_sizes.size() + 1);
  const double dataset = double(b.samples) * (4.0 * m + 8.0) * 8.0 * 4.0;  // samples, JSON
  e.memory_bytes = weights * (6 * 4 + 64) + activations + dataset;
  // training: every retrain goes over the dataset so far, `epochs` times (about n^2 / 2k
  // sample-epochs), 6 flop per MAC forward + backward, ~100 GFLOP/s on one core
  const double n = b.samples, k = std::max(1, b.retrain_every);
  const double sample_epochs = double(b.model.training.epochs) * n * (n + k) / (2.0 * k);
  e.training_s = 6.0 * macs * sample_epochs / 1e11;
  // a reach (SQP + settle) takes a few ms of wall time on the simulated arm
  const double grids = ev.evaluate_every > 0 ? n / ev.evaluate_every + 1 : 1;
  const double reaches = n + grids * double(ev.grid_nx) * ev.grid_ny +
                         (ev.stiffness_enabled ? 2.0 * ev.stiffness.projections : 0.0);
  e.simulation_s = 3e-3 * reaches;
  e.circle_s = ev.circle_enabled ? 1.2e-3 * ev.circle_targets : 0.0;
  const double biggest = std::max({e.training_s, e.simulation_s, e.circle_s});
  e.dominant_field = biggest == e.circle_s     ? "evaluation.circle_targets"
                     : biggest == e.training_s ? "model.hidden_sizes / babbling.samples / "
                                                 "model.training.epochs"
                                               : "babbling.samples / evaluation.grid_nx, grid_ny";
  return e;
}

std::string slowRunWarning(const Project& p, const std::string& file, double threshold_s) {
  const ResourceEstimate e = estimateResources(p);
  if (e.total_s() <= threshold_s) return "";
  return file + ": warning: a run of this project is estimated to take about " +
         durationText(e.total_s()) + " on one core (training " + durationText(e.training_s) +
         ", reaches " + durationText(e.simulation_s) + ", circle " + durationText(e.circle_s) +
         "); most of it from " + e.dominant_field;
}

void validateProject(const Project& p, const std::string& file) {
  const int m = controlCount(p);
  const PolicyConfig& policy = p.babbling.policy;
  for (int i = 0; i < m && i < policy.u0.size(); ++i) {
    const std::string at = "[" + std::to_string(i) + "]";
    if (policy.u0[i] > policy.u_max[i])
      fail(file, "policy.u0" + at,
           number(policy.u0[i], "%g") + " is above policy.u_max" + at + " = " +
               number(policy.u_max[i], "%g") + " (u0 must lie in [u_min, u_max])");
    if (policy.u0[i] < policy.u_min[i])
      fail(file, "policy.u0" + at,
           number(policy.u0[i], "%g") + " is below policy.u_min" + at + " = " +
               number(policy.u_min[i], "%g") + " (u0 must lie in [u_min, u_max])");
  }
  // the exploration noise the babbler will build (eq. 11/12)
  if (p.plant_kind == "human_arm") {
    try {
      covarianceFactor(noiseCovariance(m, p.human_arm.antagonist_pairs, p.babbling.noise));
    } catch (const std::invalid_argument& e) {
      fail(file, "plant.antagonist_pairs / babbling.noise", e.what());
    }
  }
  // the training path the babbler will walk (its shape does not depend on x0)
  try {
    trainingPath(Eigen::Vector2d::Zero(), p.babbling.targets);
  } catch (const std::invalid_argument& e) {
    throw ProjectError(file + ": " +
                       projectFieldMessage(e.what(), "TargetPathConfig.", "babbling.targets"));
  }
  // a trained network must fit the model it is loaded into
  if (p.network) {
    const std::vector<int>& hidden = p.babbling.model.mlp.hidden_sizes;
    const size_t layers = hidden.size() + 1;
    if (p.network->W.size() != layers)
      fail(file, "state.network.layers",
           "has " + std::to_string(p.network->W.size()) + " layers, model.hidden_sizes needs " +
               std::to_string(layers));
    for (size_t l = 0; l < layers; ++l) {
      const long rows = l + 1 < layers ? hidden[l] : 2, cols = l == 0 ? m : hidden[l - 1];
      if (p.network->W[l].rows() != rows || p.network->W[l].cols() != cols)
        fail(file, "state.network.layers[" + std::to_string(l) + "].W",
             "is " + std::to_string(p.network->W[l].rows()) + "x" +
                 std::to_string(p.network->W[l].cols()) + ", expected " + std::to_string(rows) +
                 "x" + std::to_string(cols) + " (from model.hidden_sizes and the plant's " +
                 std::to_string(m) + " controls)");
    }
  }
  // refuse what cannot fit, before anything is allocated
  const ResourceEstimate e = estimateResources(p);
  const double memory = machineMemoryBytes();
  if (memory > 0 && e.memory_bytes > memory)
    fail(file, "model.hidden_sizes",
         "a run needs about " + bytesText(e.memory_bytes) + " of memory (" +
             number(e.network_weights, "%.3g") +
             " network weights with gradients, optimiser "
             "state and the saved project), more than this machine's " +
             bytesText(memory));
}

}  // namespace eq
