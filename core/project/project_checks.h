// Whole-project checks at load, for every subcommand alike (issue 16.4): the settings that are
// valid field by field but not together, and what a project would cost to run.
#pragma once

#include <string>

namespace eq {

struct Project;

/// Throws ProjectError "file: field.path: problem" for settings that the run would refuse
/// later (u0 outside [u_min, u_max], antagonist pairs that reuse a muscle, a training path its
/// settings cannot make, a network whose shape does not match model.hidden_sizes) and for a
/// project whose memory estimate exceeds this machine's memory (the estimate in the message).
void validateProject(const Project& p, const std::string& file);

/// What one `run` of the project is expected to take, from its settings alone (one core, this
/// kind of machine: about 100 GFLOP/s of training, a few ms per settle; a robot is slower).
struct ResourceEstimate {
  double memory_bytes{0};  ///< peak: network with gradients and optimiser state, its save
  double network_weights{0};
  double training_s{0};    ///< forward-model training over the whole babbling run
  double simulation_s{0};  ///< babbling reaches and evaluation reaches
  double circle_s{0};      ///< the circle evaluation
  double total_s() const { return training_s + simulation_s + circle_s; }
  const char* dominant_field{""};  ///< the setting that costs most, e.g. "babbling.samples"
};
ResourceEstimate estimateResources(const Project& p);

/// Physical memory of this machine in bytes (0 if unknown).
double machineMemoryBytes();

/// "" or a warning for a run estimated to take more than `threshold_s` (default one hour),
/// naming the file, the estimate and the setting that costs most.
std::string slowRunWarning(const Project& p, const std::string& file, double threshold_s = 3600);

}  // namespace eq
