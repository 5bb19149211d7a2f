#include "core/eval/training_metrics.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace eq {

std::vector<BatchPrecision> precisionPerBatch(const Dataset& dataset, int batch_size) {
  if (batch_size < 1) throw std::invalid_argument("precisionPerBatch: batch_size must be >= 1");
  std::vector<BatchPrecision> out;
  const int n = static_cast<int>(dataset.samples.size());
  for (int first = 0; first < n; first += batch_size) {
    // the batch's noise-free, usable training reaches (sample 0 is u0 itself)
    BatchPrecision b;
    b.first = first;
    b.last = std::min(first + batch_size, n);
    std::vector<double> errors_mm;
    for (int i = std::max(first, 1); i < b.last; ++i) {
      const Sample& s = dataset.samples[static_cast<std::size_t>(i)];
      if (!s.usable || s.noisy || s.x.size() != s.x_ref.size()) continue;
      errors_mm.push_back(1e3 * (s.x - s.x_ref).norm());
    }
    if (errors_mm.empty()) continue;
    b.count = static_cast<int>(errors_mm.size());
    for (double e : errors_mm) b.mean_error_mm += e / b.count;
    for (double e : errors_mm) b.sd_error_mm += (e - b.mean_error_mm) * (e - b.mean_error_mm);
    b.sd_error_mm = b.count > 1 ? std::sqrt(b.sd_error_mm / (b.count - 1)) : 0.0;
    std::sort(errors_mm.begin(), errors_mm.end());
    const std::size_t h = errors_mm.size() / 2;
    b.median_error_mm =
        errors_mm.size() % 2 ? errors_mm[h] : 0.5 * (errors_mm[h - 1] + errors_mm[h]);
    out.push_back(b);
  }
  return out;
}

Eigen::VectorXd meanStimulationPerMuscle(const std::vector<ReachResult>& reaches) {
  Eigen::VectorXd sum;
  int count = 0;
  for (const ReachResult& r : reaches) {
    if (!r.settled) continue;
    if (sum.size() == 0) sum = Eigen::VectorXd::Zero(r.u.size());
    sum += r.u;
    ++count;
  }
  return count > 0 ? Eigen::VectorXd(sum / count) : Eigen::VectorXd();
}

Eigen::VectorXd meanStimulationPerMuscle(const Dataset& dataset, bool noise_free_only) {
  Eigen::VectorXd sum;
  int count = 0;
  for (const Sample& s : dataset.samples) {
    if (!s.usable || (noise_free_only && s.noisy)) continue;
    if (sum.size() == 0) sum = Eigen::VectorXd::Zero(s.u.size());
    sum += s.u;
    ++count;
  }
  return count > 0 ? Eigen::VectorXd(sum / count) : Eigen::VectorXd();
}

}  // namespace eq
