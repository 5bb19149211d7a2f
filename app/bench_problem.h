// The SQP benchmark problem shared by `equilibria bench` and tests/bench/bench_policy.cpp (and
// mirrored in Python by tests/bench/peer_sqp.py): a 6-300-300-2 ReLU network fitted with Adam to
// a smooth arm-like map R^6 -> R^2 (metres), and reachable targets phi(clip(u0 + U(-s, s)^6)).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "core/learn/forward_model.h"
#include "core/learn/rng.h"

namespace eq::bench {

/// The smooth arm-like map of the peer pipeline (antagonist pairs set two joint angles).
inline Eigen::Vector2d armMap(const Eigen::VectorXd& u) {
  const double l1 = 0.31, l2 = 0.34;
  const double ds = u[0] - u[1], de = u[2] - u[3], db = u[4] - u[5], cc = u.sum() / 6.0;
  const double q1 = 0.35 + 1.1 * std::tanh(1.5 * ds + 0.6 * db) + 0.2 * cc;
  const double q2 = 1.30 + 1.0 * std::tanh(1.5 * de + 0.6 * db) - 0.3 * cc * cc;
  return {l1 * std::cos(q1) + l2 * std::cos(q1 + q2), l1 * std::sin(q1) + l2 * std::sin(q1 + q2)};
}

/// 1200 samples u ~ U[0, 1]^6 of armMap, drawn from `rng`.
inline void armMapData(Rng& rng, Eigen::MatrixXd* U, Eigen::MatrixXd* X) {
  U->resize(1200, 6);
  X->resize(1200, 2);
  for (int i = 0; i < 1200; ++i) {
    for (int k = 0; k < 6; ++k) (*U)(i, k) = rng.uniform01();
    X->row(i) = armMap(U->row(i).transpose()).transpose();
  }
}

/// The untrained 6-300-300-2 network of the benchmark (inputs [0, 1], outputs +-0.65 m).
inline ForwardModel benchNetwork(std::uint64_t seed) {
  const Normalisation norm =
      normalisationFromBounds(Eigen::VectorXd::Zero(6), Eigen::VectorXd::Ones(6),
                              Eigen::Vector2d(-0.65, -0.65), Eigen::Vector2d(0.65, 0.65));
  return ForwardModel(6, 2, MlpConfig{}, norm, Rng::deriveSeed(seed, 1));
}

/// Adam at 1e-3, batch 32, `epochs` epochs over (U, X), drawing the shuffles from `rng`.
inline TrainStats fitBenchNetwork(ForwardModel& model, const Eigen::MatrixXd& U,
                                  const Eigen::MatrixXd& X, int epochs, Rng& rng) {
  TrainConfig tc;
  tc.epochs = epochs;
  tc.optimizer = OptimizerKind::Adam;
  tc.learning_rate = 1e-3;
  return model.train(U, X, tc, rng.engine());
}

/// Reachable targets phi(clip(u0 + U(-spread, spread)^6, 0, 1)).
inline std::vector<Eigen::VectorXd> benchTargets(const ForwardModel& model,
                                                 const Eigen::VectorXd& u0, double spread,
                                                 int count, Rng& rng) {
  std::vector<Eigen::VectorXd> x_refs;
  for (int t = 0; t < count; ++t) {
    Eigen::VectorXd u(6);
    for (int k = 0; k < 6; ++k) u(k) = u0(k) + spread * (2.0 * rng.uniform01() - 1.0);
    x_refs.push_back(model.evaluate(u.cwiseMax(0.0).cwiseMin(1.0)));
  }
  return x_refs;
}

}  // namespace eq::bench
