// ForwardModel: an MLP trained in float32 by minibatch SGD / momentum / Adam, evaluated in
// float64 with the exact input Jacobian (paper eq. 5). This file: construction, weights and
// float64 inference; training is in mlp_train_step.cpp, its kernels in mlp_kernels*.cpp.
#include "core/learn/forward_model.h"
#include "core/learn/forward_model_impl.h"
#include "core/learn/mlp_evaluation.h"
#include "core/base/rng.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace eq {
namespace {

using MatF = Eigen::MatrixXf;
using VecF = Eigen::VectorXf;
using Eigen::Index;

/// Fills `m` with N(0, stddev^2) draws by Box-Muller (both values of each pair used).
void fillNormal(MatF& m, double stddev, Rng& rng) {
  float* v = m.data();
  for (Index i = 0; i < m.size(); i += 2) {
    const auto [first, second] = rng.boxMullerPair(stddev, BoxMullerUniform::kOpen01);
    v[i] = static_cast<float>(first);
    if (i + 1 < m.size()) v[i + 1] = static_cast<float>(second);
  }
}

/// Checks one normalisation pair; an empty pair becomes identity.
void checkAffine(Eigen::VectorXd& offset, Eigen::VectorXd& scale, int n, const char* what) {
  if (offset.size() == 0) offset = Eigen::VectorXd::Zero(n);
  if (scale.size() == 0) scale = Eigen::VectorXd::Ones(n);
  if (offset.size() != n || scale.size() != n)
    throw std::invalid_argument(std::string("ForwardModel: ") + what + " normalisation has size " +
                                std::to_string(offset.size()) + "/" + std::to_string(scale.size()) +
                                ", expected " + std::to_string(n));
  if (!offset.allFinite() || !scale.allFinite() || (scale.array() == 0.0).any())
    throw std::invalid_argument(std::string("ForwardModel: ") + what +
                                " normalisation must be finite with non-zero scales");
}

}  // namespace

Normalisation normalisationFromBounds(const Eigen::VectorXd& in_min, const Eigen::VectorXd& in_max,
                                      const Eigen::VectorXd& out_min,
                                      const Eigen::VectorXd& out_max) {
  auto box = [](const Eigen::VectorXd& lo, const Eigen::VectorXd& hi, const char* what,
                Eigen::VectorXd& offset, Eigen::VectorXd& scale) {
    if (lo.size() != hi.size() || !((hi - lo).array() > 0.0).all() || !lo.allFinite() ||
        !hi.allFinite())
      throw std::invalid_argument(std::string("normalisationFromBounds: bad ") + what + " box");
    offset = 0.5 * (lo + hi);
    scale = 0.5 * (hi - lo);
  };
  Normalisation n;
  box(in_min, in_max, "input", n.input_offset, n.input_scale);
  box(out_min, out_max, "output", n.output_offset, n.output_scale);
  return n;
}

void ForwardModel::Impl::refreshMirror() {
  for (int l = 0; l < layers(); ++l) {
    Wd[l] = w.W[l].cast<double>();
    bd[l] = w.b[l].cast<double>();
  }
  evaluator.setWeights(w.W, w.b, config.output_activation == OutputActivation::Sigmoid);
  evaluator.setNormalisation(norm.input_offset, norm.input_scale, norm.output_offset,
                             norm.output_scale);
}

void ForwardModel::Impl::initialise(std::uint64_t seed) {
  Rng g(seed);
  w.W.resize(layers());
  w.b.resize(layers());
  Wd.resize(layers());
  bd.resize(layers());
  for (int l = 0; l < layers(); ++l) {
    w.W[l].resize(sizes[l + 1], sizes[l]);
    fillNormal(w.W[l], std::sqrt(2.0 / sizes[l]), g);  // He: the inputs are ReLU outputs
    w.b[l] = VecF::Zero(sizes[l + 1]);
  }
  refreshMirror();
  has_state = false;
}

Eigen::MatrixXd ForwardModel::Impl::forwardColumns(const Eigen::MatrixXd& z) const {
  Eigen::MatrixXd a = z, next;
  for (int l = 0; l < layers(); ++l) {
    next.noalias() = Wd[l] * a;
    next.colwise() += bd[l];
    if (l + 1 < layers())
      next = next.cwiseMax(0.0);
    else if (config.output_activation == OutputActivation::Sigmoid)
      next = (1.0 + (-next.array()).exp()).inverse().matrix();
    a.swap(next);
  }
  return a;
}

ForwardModel::ForwardModel(int input_dim, int output_dim, MlpConfig config, Normalisation norm,
                           std::uint64_t seed)
    : impl_(std::make_unique<Impl>()) {
  if (input_dim < 1 || output_dim < 1)
    throw std::invalid_argument("ForwardModel: input and output dimensions must be >= 1");
  for (std::size_t i = 0; i < config.hidden_sizes.size(); ++i)
    if (config.hidden_sizes[i] < 1)
      throw std::invalid_argument("ForwardModel: hidden layer " + std::to_string(i + 1) +
                                  " has size " + std::to_string(config.hidden_sizes[i]));
  checkAffine(norm.input_offset, norm.input_scale, input_dim, "input");
  checkAffine(norm.output_offset, norm.output_scale, output_dim, "output");
  impl_->sizes.push_back(input_dim);
  for (int h : config.hidden_sizes) impl_->sizes.push_back(h);
  impl_->sizes.push_back(output_dim);
  impl_->config = std::move(config);
  impl_->norm = std::move(norm);
  impl_->initialise(seed);
}

ForwardModel::ForwardModel(const ForwardModel& other)
    : impl_(std::make_unique<Impl>(*other.impl_)) {}
ForwardModel& ForwardModel::operator=(const ForwardModel& other) {
  if (this != &other) impl_ = std::make_unique<Impl>(*other.impl_);
  return *this;
}
ForwardModel::ForwardModel(ForwardModel&&) noexcept = default;
ForwardModel& ForwardModel::operator=(ForwardModel&&) noexcept = default;
ForwardModel::~ForwardModel() = default;

int ForwardModel::inputDim() const { return impl_->inDim(); }
int ForwardModel::outputDim() const { return impl_->outDim(); }
const MlpConfig& ForwardModel::config() const { return impl_->config; }
const Normalisation& ForwardModel::normalisation() const { return impl_->norm; }
const MlpWeights& ForwardModel::weights() const { return impl_->w; }
void ForwardModel::reinitialise(std::uint64_t seed) { impl_->initialise(seed); }

long long ForwardModel::forwardMacsPerSample() const {
  long long macs = 0;
  for (int l = 0; l < impl_->layers(); ++l)
    macs += static_cast<long long>(impl_->sizes[l]) * impl_->sizes[l + 1];
  return macs;
}

const char* ForwardModel::trainingKernels() { return mlp::selectedKernels().name; }

std::vector<std::string> ForwardModel::availableTrainingKernels() {
  return mlp::availableKernels();
}

void ForwardModel::setWeights(const MlpWeights& w) {
  const Impl& s = *impl_;
  const int L = s.layers();
  if (static_cast<int>(w.W.size()) != L || static_cast<int>(w.b.size()) != L)
    throw std::invalid_argument("ForwardModel::setWeights: " + std::to_string(w.W.size()) +
                                " weight matrices and " + std::to_string(w.b.size()) +
                                " bias vectors, expected " + std::to_string(L));
  for (int l = 0; l < L; ++l) {
    const std::string layer = "ForwardModel::setWeights: layer " + std::to_string(l + 1) + " ";
    if (w.W[l].rows() != s.sizes[l + 1] || w.W[l].cols() != s.sizes[l])
      throw std::invalid_argument(layer + "weight matrix is " + std::to_string(w.W[l].rows()) +
                                  "x" + std::to_string(w.W[l].cols()) + ", expected " +
                                  std::to_string(s.sizes[l + 1]) + "x" +
                                  std::to_string(s.sizes[l]));
    if (w.b[l].size() != s.sizes[l + 1])
      throw std::invalid_argument(layer + "bias has size " + std::to_string(w.b[l].size()) +
                                  ", expected " + std::to_string(s.sizes[l + 1]));
    if (!w.W[l].allFinite() || !w.b[l].allFinite())
      throw std::invalid_argument(layer + "has non-finite values");
  }
  impl_->w = w;
  impl_->refreshMirror();
  impl_->has_state = false;
}

ForwardModel::TrainingState ForwardModel::trainingState() const {
  const Impl& s = *impl_;
  TrainingState t;
  t.weights = s.w;
  t.has_optimizer_state = s.has_state;
  t.optimizer = s.state_kind;
  t.adam_steps = s.adam_t;
  if (s.has_state) {
    t.first_moment.W = s.mW;
    t.first_moment.b = s.mb;
    t.second_moment.W = s.vW;
    t.second_moment.b = s.vb;
  }
  return t;
}

void ForwardModel::setTrainingState(const TrainingState& t) {
  const int L = impl_->layers();
  const std::vector<int>& sizes = impl_->sizes;
  // a moment is either unused (every layer empty) or shaped like the weights
  auto check = [&](const MlpWeights& m, const char* what, bool used) {
    const std::string name = std::string("ForwardModel::setTrainingState: ") + what;
    if (static_cast<int>(m.W.size()) != L || static_cast<int>(m.b.size()) != L)
      throw std::invalid_argument(name + ": " + std::to_string(m.W.size()) + " layers, expected " +
                                  std::to_string(L));
    for (int l = 0; l < L; ++l) {
      const bool empty = m.W[l].size() == 0 && m.b[l].size() == 0;
      const bool shaped = m.W[l].rows() == sizes[l + 1] && m.W[l].cols() == sizes[l] &&
                          m.b[l].size() == sizes[l + 1];
      if (used ? !shaped : !empty)
        throw std::invalid_argument(
            name + ": layer " + std::to_string(l + 1) + " is " + std::to_string(m.W[l].rows()) +
            "x" + std::to_string(m.W[l].cols()) + ", expected " +
            (used ? std::to_string(sizes[l + 1]) + "x" + std::to_string(sizes[l])
                  : std::string("empty")));
    }
  };
  if (t.has_optimizer_state) {
    const bool momentum = t.optimizer != OptimizerKind::Sgd;
    check(t.first_moment, "first moment", momentum);
    check(t.second_moment, "second moment", t.optimizer == OptimizerKind::Adam);
  }
  setWeights(t.weights);  // checks the weights, drops the state
  Impl& s = *impl_;
  s.has_state = t.has_optimizer_state;
  s.state_kind = t.optimizer;
  s.adam_t = t.adam_steps;
  if (t.has_optimizer_state) {
    s.mW = t.first_moment.W;
    s.mb = t.first_moment.b;
    s.vW = t.second_moment.W;
    s.vb = t.second_moment.b;
  }
}

namespace {
struct ForwardScratch final : EvaluationScratch {
  Eigen::VectorXd u;  // the point of `pass`
  MlpPass pass;
};
}  // namespace

Eigen::VectorXd ForwardModel::evaluate(const Eigen::VectorXd& u, Eigen::MatrixXd* jacobian) const {
  return evaluateReusing(u, jacobian, nullptr);
}

std::unique_ptr<EvaluationScratch> ForwardModel::makeScratch() const {
  return std::make_unique<ForwardScratch>();
}

Eigen::VectorXd ForwardModel::evaluateReusing(const Eigen::VectorXd& u, Eigen::MatrixXd* jacobian,
                                              EvaluationScratch* scratch) const {
  const Impl& s = *impl_;
  if (u.size() != s.inDim())
    throw std::invalid_argument("ForwardModel::evaluate: input has size " +
                                std::to_string(u.size()) + ", expected " +
                                std::to_string(s.inDim()));
  ForwardScratch local;
  auto* kept = dynamic_cast<ForwardScratch*>(scratch);
  ForwardScratch& fs = kept ? *kept : local;
  if (!(fs.pass.valid && fs.u.size() == u.size() && fs.u == u)) {
    fs.pass.valid = false;
    s.evaluator.forward(u, &fs.pass);
    fs.u = u;
  }
  // reverse mode: diag(out_scale) [diag(y(1-y))] W_L D_{L-1} ... D_1 W_1 diag(1/in_scale)
  if (jacobian) *jacobian = s.evaluator.jacobian(fs.pass);
  return s.evaluator.output(fs.pass);
}

Eigen::MatrixXd ForwardModel::predictBatch(const Eigen::MatrixXd& inputs) const {
  const Impl& s = *impl_;
  if (inputs.cols() != s.inDim())
    throw std::invalid_argument("ForwardModel::predictBatch: inputs have " +
                                std::to_string(inputs.cols()) + " columns, expected " +
                                std::to_string(s.inDim()));
  Eigen::MatrixXd out(inputs.rows(), s.outDim());
  const Index chunk = 256;  // keeps the hidden activations in cache
  for (Index r0 = 0; r0 < inputs.rows(); r0 += chunk) {
    const Index n = std::min(chunk, inputs.rows() - r0);
    const Eigen::MatrixXd z =
        ((inputs.middleRows(r0, n).rowwise() - s.norm.input_offset.transpose()).array().rowwise() /
         s.norm.input_scale.transpose().array())
            .matrix()
            .transpose();
    const Eigen::MatrixXd y = s.forwardColumns(z);
    out.middleRows(r0, n) = ((y.array().colwise() * s.norm.output_scale.array()).colwise() +
                             s.norm.output_offset.array())
                                .matrix()
                                .transpose();
  }
  return out;
}

double ForwardModel::meanSquaredError(const Eigen::MatrixXd& inputs,
                                      const Eigen::MatrixXd& targets) const {
  if (targets.rows() != inputs.rows() || targets.cols() != outputDim())
    throw std::invalid_argument("ForwardModel::meanSquaredError: targets must be " +
                                std::to_string(inputs.rows()) + "x" + std::to_string(outputDim()));
  if (inputs.rows() == 0) return 0.0;
  return (predictBatch(inputs) - targets).squaredNorm() / static_cast<double>(inputs.rows());
}

const std::vector<Field<MlpConfig>>& mlpFields() {
  static const std::vector<Field<MlpConfig>> table{
      field("hidden_sizes", &MlpConfig::hidden_sizes, 1, 100000, "",
            "ReLU hidden layer widths; a change rebuilds the network and retrains it on the "
            "dataset."),
  };
  return table;
}

const std::vector<Field<TrainConfig>>& trainFields() {
  using T = TrainConfig;
  static const std::vector<Field<T>> table{
      field("epochs", &T::epochs, 0, 100000, "",
            "Training epochs over the whole dataset at each retrain (warm start). The paper: 20; "
            "fewer is faster but changes the method."),
      field("batch_size", &T::batch_size, 1, 1000000, "", "Minibatch size."),
      field("learning_rate", &T::learning_rate, 1e-9, 10.0, "",
            "Step size of the optimiser (up to the decay start)."),
      field("momentum", &T::momentum, 0.0, 0.9999, "", "Momentum coefficient (momentum only)."),
      field("adam_beta1", &T::adam_beta1, 0.0, 0.9999, "", "Adam's first-moment decay."),
      field("adam_beta2", &T::adam_beta2, 0.0, 0.999999, "", "Adam's second-moment decay."),
      field("adam_epsilon", &T::adam_epsilon, 1e-12, 1.0, "", "Adam's denominator guard."),
      field("weight_decay", &T::weight_decay, 0.0, 1.0, "", "L2 weight decay per step."),
      field("final_learning_rate", &T::final_learning_rate, 0.0, 10.0, "",
            "Step size reached at the decay end (geometric decay over the dataset size); 0: no "
            "decay."),
      field("decay_from_samples", &T::decay_from_samples, 0, 10000000, "",
            "Dataset size at which the learning rate starts to decay."),
      field("decay_until_samples", &T::decay_until_samples, 0, 10000000, "",
            "Dataset size at which the final learning rate is reached."),
  };
  return table;
}

}  // namespace eq
