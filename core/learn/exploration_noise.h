// Exploration noise of goal-directed babbling, Driess et al. 2018 Sec. IV-D, eqs. 11-12:
// u_noise = beta(n) N(0, Sigma), Sigma block-diagonal over antagonist pairs.
#pragma once

#include <Eigen/Core>
#include <utility>
#include <vector>

#include "core/base/field_table.h"
#include "core/base/rng.h"

namespace eq {

/// Value the exponential decay of beta(n) would reach at n = schedule_zero_at (beta is 0 there).
constexpr double kNoiseScheduleFloor = 1e-3;

/// Noise amplitudes (stimulation units, u in [0, 1]) and the schedule beta(n).
struct NoiseConfig {
  double sigma1{1.0 / 15};  ///< std along (-1, 1) of a pair: one up, its antagonist down (eq. 12)
  double sigma2{1.0 / 30};  ///< std along (1, 1) of a pair: co-contraction (eq. 12)
  /// std of a muscle in no pair; negative => sqrt((sigma1^2 + sigma2^2) / 2), the marginal std of
  /// a paired muscle (0.0527 for the paper's sigmas).
  double unpaired_sigma{-1.0};
  int schedule_full_until{100};  ///< n1: beta = 1 for n < n1 (paper: 100)
  int schedule_zero_at{300};     ///< n2: beta = 0 for n >= n2 (paper: 300)
  bool schedule_enabled{true};   ///< false: beta = 1 (subject to noisy_samples_limit)
  /// >= 0: samples n >= limit get no noise (robot: first 200 noisy, schedule off); -1: no limit.
  int noisy_samples_limit{-1};
};

/// The settings table of NoiseConfig (project section "babbling.noise").
const std::vector<Field<NoiseConfig>>& noiseFields();

/// Throws std::invalid_argument naming the field: every value in the range of noiseFields()
/// (unpaired_sigma may be negative = derived), schedule_full_until <= schedule_zero_at.
void validateNoiseConfig(const NoiseConfig& cfg);

/// unpaired_sigma with the negative default resolved.
double effectiveUnpairedSigma(const NoiseConfig& cfg);

/// Eq. 12: C = V diag(sigma1^2, sigma2^2) V^-1 with V = [[-1, 1], [1, 1]] (columns are the
/// eigenvectors (-1, 1) and (1, 1)); equals [[a, b], [b, a]], a = (s1^2 + s2^2)/2,
/// b = (s2^2 - s1^2)/2. Throws std::invalid_argument if a sigma is negative or not finite.
Eigen::Matrix2d antagonistCovariance(double sigma1, double sigma2);

/// Sigma (m x m) of eq. 11: block C (eq. 12) on each antagonist pair (i, j) in that order
/// (entries (i,i), (i,j), (j,i), (j,j)); every muscle in no pair gets variance unpaired_sigma^2.
/// Throws std::invalid_argument if m < 1, an index is outside [0, m), a pair repeats an index,
/// or the config is invalid.
Eigen::MatrixXd noiseCovariance(int m, const std::vector<std::pair<int, int>>& antagonist_pairs,
                                const NoiseConfig& cfg);

/// A factor L with L L^T = sigma: the Cholesky factor if sigma is positive definite, otherwise
/// (e.g. a zero sigma) U sqrt(max(Lambda, 0)) from the symmetric eigendecomposition.
/// Throws std::invalid_argument if sigma is not square, symmetric (1e-12 relative) and positive
/// semidefinite (eigenvalues >= -1e-12 max|sigma|).
Eigen::MatrixXd covarianceFactor(const Eigen::MatrixXd& sigma);

/// beta(n) of eq. 11 for sample index n >= 0: 1 for n < n1; exp(ln(kNoiseScheduleFloor)
/// (n - n1) / (n2 - n1)) for n1 <= n < n2, an exponential decay from 1 towards the floor 1e-3
/// (so beta(200) = 0.0316 for the paper's 100 / 300); 0 for n >= n2. Thus exactly n2 samples
/// (0 .. n2-1) carry noise. With schedule_enabled false beta = 1. noisy_samples_limit >= 0 sets
/// beta = 0 for n >= limit in either case. Throws std::invalid_argument if n < 0 or cfg invalid.
double noiseScale(int n, const NoiseConfig& cfg);

/// One draw of N(0, L L^T): L z with z of rows(L) standard normals drawn in index order.
/// Throws std::invalid_argument if L is not square.
Eigen::VectorXd sampleNoise(const Eigen::MatrixXd& cholesky_of_sigma, Rng& rng);

/// Eq. 11: beta(n) * sampleNoise(L, rng). Always draws, so the stream position does not depend
/// on the schedule. Clamping u + noise into [0, 1] is the caller's job. Same throws.
Eigen::VectorXd explorationNoise(const Eigen::MatrixXd& cholesky_of_sigma, int n,
                                 const NoiseConfig& cfg, Rng& rng);

}  // namespace eq
