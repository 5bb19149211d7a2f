#include "core/learn/inverse_model.h"
#include "core/base/rng.h"

#include <algorithm>
#include <chrono>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

namespace eq {
namespace {

using MatF = Eigen::MatrixXf;

Eigen::MatrixXd gatherRows(const Eigen::MatrixXd& A, const int* idx, int count) {
  Eigen::MatrixXd out(count, A.cols());
  for (int j = 0; j < count; ++j) out.row(j) = A.row(idx[j]);
  return out;
}

/// Batched phi and J^T diag(w) r through a ForwardModel's float32 weights (samples as columns).
Eigen::MatrixXd forwardModelResidualGradients(const ForwardModel& phi, const Eigen::MatrixXd& U,
                                              const Eigen::MatrixXd& X, const Eigen::VectorXd& w,
                                              Eigen::MatrixXd* R_out) {
  const MlpWeights& net = phi.weights();
  const Normalisation& norm = phi.normalisation();
  const bool sigmoid = phi.config().output_activation == OutputActivation::Sigmoid;
  const int L = static_cast<int>(net.W.size());
  // forward, keeping every activation
  std::vector<MatF> a(L + 1);
  a[0] = ((U.rowwise() - norm.input_offset.transpose()).array().rowwise() /
          norm.input_scale.transpose().array())
             .matrix()
             .transpose()
             .cast<float>();
  for (int l = 0; l < L; ++l) {
    a[l + 1].noalias() = net.W[l] * a[l];
    a[l + 1].colwise() += net.b[l];
    if (l + 1 < L)
      a[l + 1] = a[l + 1].cwiseMax(0.0f);
    else if (sigmoid)
      a[l + 1] = (1.0f + (-a[l + 1].array()).exp()).inverse().matrix();
  }
  const Eigen::MatrixXd y = a[L].cast<double>();  // d x n, normalised
  Eigen::MatrixXd R =
      ((y.array().colwise() * norm.output_scale.array()).colwise() + norm.output_offset.array())
          .matrix()
          .transpose() -
      X;
  // backward: delta at the output in network units, then through the layers to the input
  Eigen::MatrixXd dy = (R.array().rowwise() * w.transpose().array()).matrix().transpose();
  dy = (dy.array().colwise() * norm.output_scale.array()).matrix();
  if (sigmoid) dy = (dy.array() * (y.array() * (1.0 - y.array()))).matrix();
  MatF delta = dy.cast<float>(), next;
  for (int l = L - 1; l >= 0; --l) {
    next.noalias() = net.W[l].transpose() * delta;
    if (l > 0) next = next.cwiseProduct((a[l].array() > 0.0f).cast<float>().matrix());
    delta.swap(next);
  }
  if (R_out) *R_out = R;
  return (delta.cast<double>().array().colwise() / norm.input_scale.array()).matrix().transpose();
}

}  // namespace

Eigen::VectorXd lowStimulationWeights(const Eigen::MatrixXd& U) {
  return (-U.rowwise().squaredNorm().array()).exp().matrix();
}

Eigen::MatrixXd residualGradients(const DifferentiableMap& phi, const Eigen::MatrixXd& U,
                                  const Eigen::MatrixXd& X, const Eigen::VectorXd& w,
                                  Eigen::MatrixXd* residuals) {
  const int m = phi.inputDim(), d = phi.outputDim();
  if (U.cols() != m || X.cols() != d || X.rows() != U.rows() || w.size() != d)
    throw std::invalid_argument("residualGradients: U must be n x " + std::to_string(m) +
                                ", X n x " + std::to_string(d) + ", weights of size " +
                                std::to_string(d));
  if (const auto* fm = dynamic_cast<const ForwardModel*>(&phi))
    return forwardModelResidualGradients(*fm, U, X, w, residuals);
  // any other map: one evaluation with its Jacobian per row
  Eigen::MatrixXd G(U.rows(), m), R(U.rows(), d), J;
  for (Eigen::Index i = 0; i < U.rows(); ++i) {
    R.row(i) = (phi.evaluate(U.row(i).transpose(), &J) - X.row(i).transpose()).transpose();
    G.row(i) = (J.transpose() * w.cwiseProduct(R.row(i).transpose())).transpose();
  }
  if (residuals) *residuals = R;
  return G;
}

InverseModel::InverseModel(const Eigen::VectorXd& x_center, double input_scale_m,
                           const Eigen::VectorXd& u_min, const Eigen::VectorXd& u_max,
                           std::vector<int> hidden_sizes, std::uint64_t seed)
    : net_(1, 1, MlpConfig{}, Normalisation{}, seed) {
  if (x_center.size() < 1 || u_min.size() < 1 || u_min.size() != u_max.size())
    throw std::invalid_argument(
        "InverseModel: need a centre of size d >= 1 and u_min, u_max of one size m >= 1");
  if (!((u_max - u_min).array() > 0.0).all())
    throw std::invalid_argument("InverseModel: every u_max must exceed its u_min");
  if (!(input_scale_m > 0.0))
    throw std::invalid_argument("InverseModel: input_scale_m must be > 0");
  const int d = static_cast<int>(x_center.size()), m = static_cast<int>(u_min.size());
  Normalisation norm;
  norm.input_offset = x_center;
  norm.input_scale = Eigen::VectorXd::Constant(d, input_scale_m);
  norm.output_offset = u_min;
  norm.output_scale = u_max - u_min;
  u_scale_ = norm.output_scale;
  MlpConfig cfg;
  cfg.hidden_sizes = std::move(hidden_sizes);
  cfg.output_activation = OutputActivation::Sigmoid;
  net_ = ForwardModel(d, m, cfg, norm, seed);
}

TrainStats InverseModel::trainWeighted(const Eigen::MatrixXd& X, const Eigen::MatrixXd& U,
                                       const TrainConfig& cfg, std::mt19937_64& rng,
                                       const Eigen::VectorXd* weights) {
  if (U.rows() != X.rows() || U.cols() != outputDim())
    throw std::invalid_argument("InverseModel::trainWeighted: U must be n x m with n = X.rows()");
  const Eigen::VectorXd w = weights ? *weights : lowStimulationWeights(U);
  return net_.train(X, U, cfg, rng, &w);
}

TrainStats InverseModel::trainDistal(const DifferentiableMap& phi, const Eigen::MatrixXd& X,
                                     const TrainConfig& cfg, std::mt19937_64& rng,
                                     Eigen::VectorXd x_scale) {
  const auto t0 = std::chrono::steady_clock::now();
  const int d = inputDim(), m = outputDim();
  if (phi.inputDim() != m || phi.outputDim() != d || X.cols() != d)
    throw std::invalid_argument("InverseModel::trainDistal: phi must map R^" + std::to_string(m) +
                                " to R^" + std::to_string(d) + " and X have " + std::to_string(d) +
                                " columns");
  if (x_scale.size() == 0) {
    const auto* fm = dynamic_cast<const ForwardModel*>(&phi);
    x_scale = fm ? fm->normalisation().output_scale : Eigen::VectorXd::Ones(d);
  }
  if (x_scale.size() != d || !(x_scale.array() > 0.0).all())
    throw std::invalid_argument("InverseModel::trainDistal: x_scale must have size d, all > 0");
  if (cfg.epochs < 0 || cfg.batch_size < 1)
    throw std::invalid_argument("InverseModel::trainDistal: need epochs >= 0, batch_size >= 1");
  const Eigen::VectorXd w = x_scale.array().square().inverse().matrix();
  // a ForwardModel phi: the fused step on the training kernels (same bits with every set)
  if (const auto* fm = dynamic_cast<const ForwardModel*>(&phi))
    return net_.trainThrough(*fm, X, X, w, cfg, rng);
  TrainStats stats;
  const int n = static_cast<int>(X.rows());
  if (n == 0 || cfg.epochs == 0) return stats;

  // any other map, one minibatch at a time through train():
  // the distal loss (1 / (n d)) sum ((phi(pi(x)) - x) / s)^2 has the u-gradient (2 / (n d)) g
  // with g = J^T diag(s^-2) r; train's loss (1 / (n m)) sum ((pi - t) / s_u)^2 has (2 / (n m))
  // (pi - t) / s_u^2, so the target t = pi - (m / d) s_u^2 g matches it exactly
  const Eigen::RowVectorXd step =
      (static_cast<double>(m) / d) * u_scale_.array().square().matrix().transpose();
  const int B = std::min(cfg.batch_size, n);
  TrainConfig one = cfg;
  one.epochs = 1;
  one.batch_size = B;
  std::vector<int> perm(n);
  for (int e = 0; e < cfg.epochs; ++e) {
    std::iota(perm.begin(), perm.end(), 0);
    shuffleWithEngine(perm, rng);
    double sse = 0.0;
    for (int start = 0; start < n; start += B) {
      const int b = std::min(B, n - start);
      const Eigen::MatrixXd Xb = gatherRows(X, perm.data() + start, b);
      const Eigen::MatrixXd Ub = net_.predictBatch(Xb);
      Eigen::MatrixXd Rb;
      const Eigen::MatrixXd G = residualGradients(phi, Ub, Xb, w, &Rb);
      sse += (Rb.array().square().rowwise() * w.transpose().array()).sum();
      const Eigen::MatrixXd Tb = Ub - (G.array().rowwise() * step.array()).matrix();
      net_.train(Xb, Tb, one, rng);
      ++stats.minibatch_steps;
    }
    const double loss = sse / (static_cast<double>(n) * d);
    if (e == 0) stats.initial_loss = loss;
    stats.final_loss = loss;
  }
  stats.sample_epochs = static_cast<long long>(n) * cfg.epochs;
  stats.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return stats;
}

}  // namespace eq
