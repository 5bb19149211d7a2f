// Project section "model" (MlpConfig, ModelSettings and "model.training": TrainConfig).
#include "core/project/field_json.h"
#include "core/project/project_sections.h"

namespace eq {
namespace {
const std::vector<std::string> kOptimizers{"sgd", "momentum", "adam"};
}  // namespace

ModelSettings modelFromJson(JsonReader r) {
  ModelSettings s;
  readFields(r, mlpFields(), s.mlp);
  if (s.mlp.hidden_sizes.empty()) r.fail("hidden_sizes", "needs at least one hidden layer");
  readFields(r, modelFields(), s);
  JsonReader t = r.object("training");
  TrainConfig& c = s.training;
  readFields(t, trainFields(), c);
  const std::string opt = t.string("optimizer", "sgd", kOptimizers);
  c.optimizer = opt == "adam"       ? OptimizerKind::Adam
                : opt == "momentum" ? OptimizerKind::Momentum
                                    : OptimizerKind::Sgd;
  if (c.final_learning_rate > 0.0 && c.decay_until_samples <= c.decay_from_samples)
    t.fail("decay_until_samples", "must be greater than decay_from_samples (" +
                                      std::to_string(c.decay_from_samples) +
                                      ") when final_learning_rate is set");
  t.finish();
  r.finish();
  return s;
}

QJsonObject modelToJson(const ModelSettings& s) {
  const TrainConfig& c = s.training;
  QJsonObject training = fieldsToJson(trainFields(), c);
  training.insert("optimizer", c.optimizer == OptimizerKind::Adam       ? "adam"
                               : c.optimizer == OptimizerKind::Momentum ? "momentum"
                                                                        : "sgd");
  QJsonObject o = fieldsToJson(mlpFields(), s.mlp);
  writeFields(o, modelFields(), s);
  o.insert("training", training);
  return o;
}

}  // namespace eq
