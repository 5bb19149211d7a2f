// Summaries of a babbling run's own data, for every plant: the paper's "precision per batch of
// 100 data points (excluding the samples generated with noise)" (Sec. V-B, Fig. 8b) and the
// mean stimulation per muscle (Fig. 8c).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/eval/evaluation.h"
#include "core/learn/babbler.h"

namespace eq {

/// Reach precision |x - x_ref| of the training samples in one batch of sample indices.
struct BatchPrecision {
  int first{0};  ///< first sample index of the batch (inclusive)
  int last{0};   ///< last sample index of the batch (exclusive)
  int count{0};  ///< samples that entered: usable, without noise, not the u0 sample
  double mean_error_mm{0.0};
  double sd_error_mm{0.0};  ///< sample standard deviation (0 for one sample)
  double median_error_mm{0.0};
};

/// Batches [0, b), [b, 2b), ... over the dataset; each averages |x - x_ref| over its samples
/// that are usable and noise-free, leaving out sample 0 (u0 itself, whose target is its own
/// result). Batches with no such sample are left out. Throws std::invalid_argument if
/// batch_size < 1.
std::vector<BatchPrecision> precisionPerBatch(const Dataset& dataset, int batch_size = 100);

/// Mean of u per muscle over the settled reaches (empty if there are none).
Eigen::VectorXd meanStimulationPerMuscle(const std::vector<ReachResult>& reaches);

/// Mean of u per muscle over usable dataset samples; `noise_free_only` leaves out the noisy ones
/// (empty if none qualify).
Eigen::VectorXd meanStimulationPerMuscle(const Dataset& dataset, bool noise_free_only);

}  // namespace eq
