#include "core/learn/exploration_noise.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <cmath>
#include <stdexcept>
#include <string>

namespace eq {

namespace {

bool isNonNegativeFinite(double v) { return std::isfinite(v) && v >= 0.0; }

}  // namespace

const std::vector<Field<NoiseConfig>>& noiseFields() {
  using N = NoiseConfig;
  static const std::vector<Field<N>> table{
      field("sigma1", &N::sigma1, 0.0, 1.0, "",
            "Noise std along (-1, 1) of an antagonist pair (eq. 12)."),
      field("sigma2", &N::sigma2, 0.0, 1.0, "",
            "Noise std along (1, 1) of an antagonist pair: co-contraction (eq. 12)."),
      field("unpaired_sigma", &N::unpaired_sigma, -1.0, 1.0, "",
            "Noise std of a muscle in no pair; negative: the marginal std of a paired muscle."),
      field("schedule_full_until", &N::schedule_full_until, 0, 10000000, "",
            "beta(n) = 1 for samples n < n1 (eq. 11)."),
      field("schedule_zero_at", &N::schedule_zero_at, 0, 10000000, "",
            "beta(n) decays exponentially to 0 at n2; no noise from n2 on. Must be >= n1."),
      flag("schedule_enabled", &N::schedule_enabled,
           "false: beta = 1 throughout (subject to noisy_samples_limit)."),
      field("noisy_samples_limit", &N::noisy_samples_limit, -1, 10000000, "",
            ">= 0: samples from this index on get no noise; -1: no limit."),
  };
  return table;
}

void validateNoiseConfig(const NoiseConfig& cfg) {
  checkFields(noiseFields(), cfg, "NoiseConfig");
  if (cfg.schedule_zero_at < cfg.schedule_full_until)
    throw std::invalid_argument("NoiseConfig.schedule_zero_at: must be >= schedule_full_until");
}

double effectiveUnpairedSigma(const NoiseConfig& cfg) {
  if (cfg.unpaired_sigma >= 0.0) return cfg.unpaired_sigma;
  return std::sqrt(0.5 * (cfg.sigma1 * cfg.sigma1 + cfg.sigma2 * cfg.sigma2));
}

Eigen::Matrix2d antagonistCovariance(double sigma1, double sigma2) {
  if (!isNonNegativeFinite(sigma1) || !isNonNegativeFinite(sigma2))
    throw std::invalid_argument("antagonistCovariance: sigmas must be finite and >= 0");
  // eq. 12: C = V diag(s1^2, s2^2) V^-1, V = [[-1, 1], [1, 1]]
  Eigen::Matrix2d V;
  V << -1.0, 1.0, 1.0, 1.0;
  const Eigen::Vector2d variances(sigma1 * sigma1, sigma2 * sigma2);
  // V is symmetric with V^-1 = V / 2 (det -2, exact in binary), so C comes out exactly symmetric
  return V * variances.asDiagonal() * V.inverse();
}

Eigen::MatrixXd noiseCovariance(int m, const std::vector<std::pair<int, int>>& antagonist_pairs,
                                const NoiseConfig& cfg) {
  validateNoiseConfig(cfg);
  if (m < 1) throw std::invalid_argument("noiseCovariance: m must be >= 1");
  // antagonist blocks (eq. 12), each index used at most once
  Eigen::MatrixXd sigma = Eigen::MatrixXd::Zero(m, m);
  std::vector<bool> paired(static_cast<std::size_t>(m), false);
  const Eigen::Matrix2d C = antagonistCovariance(cfg.sigma1, cfg.sigma2);
  for (const auto& [i, j] : antagonist_pairs) {
    if (i < 0 || i >= m || j < 0 || j >= m)
      throw std::invalid_argument("noiseCovariance: antagonist pair (" + std::to_string(i) + ", " +
                                  std::to_string(j) + ") outside [0, " + std::to_string(m) + ")");
    if (i == j || paired[static_cast<std::size_t>(i)] || paired[static_cast<std::size_t>(j)])
      throw std::invalid_argument("noiseCovariance: muscle index used twice in antagonist pairs");
    paired[static_cast<std::size_t>(i)] = paired[static_cast<std::size_t>(j)] = true;
    sigma(i, i) = C(0, 0);
    sigma(i, j) = C(0, 1);
    sigma(j, i) = C(1, 0);
    sigma(j, j) = C(1, 1);
  }
  // lone muscles
  const double s = effectiveUnpairedSigma(cfg);
  for (int k = 0; k < m; ++k)
    if (!paired[static_cast<std::size_t>(k)]) sigma(k, k) = s * s;
  return sigma;
}

Eigen::MatrixXd covarianceFactor(const Eigen::MatrixXd& sigma) {
  if (sigma.rows() != sigma.cols() || sigma.rows() == 0)
    throw std::invalid_argument("covarianceFactor: sigma must be square and non-empty");
  if (!sigma.allFinite()) throw std::invalid_argument("covarianceFactor: sigma is not finite");
  const double scale = sigma.cwiseAbs().maxCoeff();
  if ((sigma - sigma.transpose()).cwiseAbs().maxCoeff() > 1e-12 * scale)
    throw std::invalid_argument("covarianceFactor: sigma is not symmetric");
  // Cholesky when positive definite
  const Eigen::LLT<Eigen::MatrixXd> llt(sigma);
  if (llt.info() == Eigen::Success) return llt.matrixL();
  // semidefinite: symmetric square root U sqrt(Lambda)
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(sigma);
  if (eig.info() != Eigen::Success || eig.eigenvalues().minCoeff() < -1e-12 * scale)
    throw std::invalid_argument("covarianceFactor: sigma is not positive semidefinite");
  return eig.eigenvectors() * eig.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
}

double noiseScale(int n, const NoiseConfig& cfg) {
  validateNoiseConfig(cfg);
  if (n < 0) throw std::invalid_argument("noiseScale: n must be >= 0");
  // robot style: only the first noisy_samples_limit samples are noisy
  if (cfg.noisy_samples_limit >= 0 && n >= cfg.noisy_samples_limit) return 0.0;
  if (!cfg.schedule_enabled) return 1.0;
  // beta(n): 1, then exponential decay from 1 towards kNoiseScheduleFloor, then 0
  const int n1 = cfg.schedule_full_until, n2 = cfg.schedule_zero_at;
  if (n < n1) return 1.0;
  if (n >= n2) return 0.0;
  const double progress = static_cast<double>(n - n1) / static_cast<double>(n2 - n1);
  return std::exp(std::log(kNoiseScheduleFloor) * progress);
}

Eigen::VectorXd sampleNoise(const Eigen::MatrixXd& cholesky_of_sigma, Rng& rng) {
  if (cholesky_of_sigma.rows() != cholesky_of_sigma.cols())
    throw std::invalid_argument("sampleNoise: factor must be square");
  // z ~ N(0, I) in index order, then L z ~ N(0, L L^T)
  Eigen::VectorXd z(cholesky_of_sigma.cols());
  for (Eigen::Index i = 0; i < z.size(); ++i) z(i) = rng.normal();
  return cholesky_of_sigma * z;
}

Eigen::VectorXd explorationNoise(const Eigen::MatrixXd& cholesky_of_sigma, int n,
                                 const NoiseConfig& cfg, Rng& rng) {
  // draw first so the stream advances the same way whatever beta(n) is
  const Eigen::VectorXd sample = sampleNoise(cholesky_of_sigma, rng);
  return noiseScale(n, cfg) * sample;  // eq. 11
}

}  // namespace eq
