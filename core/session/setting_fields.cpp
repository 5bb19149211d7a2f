#include "core/session/setting_fields.h"

#include "core/session/session_types.h"

#include <QJsonArray>
#include <QJsonObject>
#include <QStringList>
#include <cmath>

namespace eq {
namespace {

using K = SettingField::Kind;

QString rangeText(const SettingField& f) {
  const QString lo = QString::number(f.min, 'g', 10), hi = QString::number(f.max, 'g', 10);
  const bool list = f.kind == K::NumberList || f.kind == K::IntegerList;
  const bool integer = f.kind == K::Integer || f.kind == K::IntegerList;
  return QString("%1%2 in [%3, %4]").arg(list ? "comma-separated, each " : "")
      .arg(integer ? "an integer" : "a number").arg(lo, hi);
}

QJsonValue lookup(const QJsonObject& root, const QStringList& keys) {
  QJsonValue v = root;
  for (const QString& k : keys) {
    if (!v.isObject()) return QJsonValue(QJsonValue::Undefined);
    v = v.toObject().value(k);
  }
  return v;
}

QJsonObject assign(QJsonObject o, const QStringList& keys, int depth, const QJsonValue& value) {
  if (depth == keys.size() - 1) {
    o.insert(keys[depth], value);
    return o;
  }
  o.insert(keys[depth], assign(o.value(keys[depth]).toObject(), keys, depth + 1, value));
  return o;
}

}  // namespace

QString SettingField::tooltip() const {
  return QString("<b>%1</b> (<code>%2</code>)<br>%3<br>Allowed: %4.").arg(label, key, help,
                                                                          rangeText(*this));
}

const std::vector<SettingField>& editableSettings() {
  static const std::vector<SettingField> fields{
      {"policy.lambda", "lambda", "Policy", K::Number, 0, 1e6,
       "Weight of ||u - u0||^2 in the policy objective (eq. 4a); 0 turns the regulariser off."},
      {"policy.weights", "W (diagonal)", "Policy", K::NumberList, 0, 1e6,
       "Per-muscle weight of ||u||_W^2 in eq. 4a, one entry per muscle."},
      {"policy.u0", "u0", "Policy", K::NumberList, 0, 1,
       "Regulariser centre and start of the policy solve; its equilibrium x0 centres the training "
       "targets (takes effect for the targets at the next reset)."},
      {"babbling.noise.sigma1", "sigma1", "Exploration", K::Number, 0, 1,
       "Noise std along (-1, 1) of an antagonist pair (eq. 12)."},
      {"babbling.noise.sigma2", "sigma2", "Exploration", K::Number, 0, 1,
       "Noise std along (1, 1) of an antagonist pair: co-contraction (eq. 12)."},
      {"babbling.noise.schedule_full_until", "beta n1", "Exploration", K::Integer, 0, 1e7,
       "beta(n) = 1 for samples n < n1 (eq. 11)."},
      {"babbling.noise.schedule_zero_at", "beta n2", "Exploration", K::Integer, 0, 1e7,
       "beta(n) decays exponentially to 0 at n2; no noise from n2 on. Must be >= n1."},
      {"babbling.samples", "budget", "Exploration", K::Integer, 1, 1e6,
       "Total number of babbling samples (the u0 sample included)."},
      {"model.training.epochs", "epochs (not 20: changes the method)", "Network", K::Integer, 0,
       100000,
       "Training epochs over the whole dataset at each retrain (warm start). The paper: 20; "
       "fewer is faster but changes the method."},
      {"babbling.retrain_every", "retrain every k (changes the method)", "Network", K::Integer, 1,
       1000000,
       "Retrain after every k-th sample only (and after the last). The paper: 1; k > 1 is a "
       "speed option that changes the method (the policy babbles k samples on a stale model)."},
      {"model.training.batch_size", "batch", "Network", K::Integer, 1, 1e6, "Minibatch size."},
      {"model.training.learning_rate", "learning rate", "Network", K::Number, 1e-9, 10,
       "Step size of the optimiser (up to the decay start)."},
      {"model.training.final_learning_rate", "final learning rate", "Network", K::Number, 0, 10,
       "Step size reached at the decay end (geometric decay over the dataset size); 0: no decay."},
      {"model.training.decay_from_samples", "decay from n", "Network", K::Integer, 0, 1e7,
       "Dataset size at which the learning rate starts to decay."},
      {"model.training.decay_until_samples", "decay until n", "Network", K::Integer, 0, 1e7,
       "Dataset size at which the final learning rate is reached."},
      {"model.hidden_sizes", "hidden sizes", "Network", K::IntegerList, 1, 100000,
       "ReLU hidden layer widths; a change rebuilds the network and retrains it on the dataset."},
      {"seed", "seed", "Run", K::Integer, 0, 9007199254740992.0,
       "Seed of every random stream (weights, noise, training); applies at the next reset."},
      {"plant.settle.speed_threshold_m_per_s", "settle tolerance (m/s)", "Run", K::Number, 1e-7, 1,
       "A reach has settled when the hand is slower than this for the hold time."},
      {"plant.settle.hold_time_s", "settle hold (s)", "Run", K::Number, 1e-3, 100,
       "How long the hand must stay below the settle tolerance."},
      {"evaluation.evaluate_every", "evaluate every K", "Run", K::Integer, 0, 1e6,
       "Grid evaluation every K samples while babbling (error curve); 0 turns it off."},
  };
  return fields;
}

const SettingField* findSetting(const QString& key) {
  for (const SettingField& f : editableSettings())
    if (f.key == key) return &f;
  return nullptr;
}

QJsonValue settingValue(const Project& settings, const QString& key) {
  return lookup(projectToJson(settingsOnly(settings)), key.split('.'));
}

QString settingText(const QJsonValue& value) {
  if (value.isDouble()) return QString::number(value.toDouble(), 'g', 6);
  if (value.isArray()) {
    QStringList parts;
    for (const QJsonValue& v : value.toArray()) parts << QString::number(v.toDouble(), 'g', 6);
    return parts.join(", ");
  }
  if (value.isBool()) return value.toBool() ? "true" : "false";
  return value.toString();
}

QJsonValue parseSettingText(const SettingField& field, const QString& text, QString* error) {
  const bool list = field.kind == K::NumberList || field.kind == K::IntegerList;
  const bool integer = field.kind == K::Integer || field.kind == K::IntegerList;
  QJsonArray values;
  const QStringList parts = text.split(',', Qt::SkipEmptyParts);
  if (parts.isEmpty() || (!list && parts.size() != 1)) {
    if (error) *error = QString("%1: expected %2").arg(field.key, rangeText(field));
    return QJsonValue(QJsonValue::Undefined);
  }
  for (const QString& part : parts) {
    bool ok = false;
    const double v = part.trimmed().toDouble(&ok);
    if (!ok || !std::isfinite(v) || (integer && v != std::floor(v))) {
      if (error)
        *error = QString("%1: '%2' is not %3").arg(field.key, part.trimmed(),
                                                   integer ? "an integer" : "a number");
      return QJsonValue(QJsonValue::Undefined);
    }
    values.append(v);
  }
  return list ? QJsonValue(values) : values.first();
}

Project withSetting(const Project& settings, const QString& key, const QJsonValue& value) {
  const QJsonObject doc = assign(projectToJson(settingsOnly(settings)), key.split('.'), 0, value);
  try {
    Project p = projectFromJson(doc, "");
    p.x0_m = settings.x0_m;
    return p;
  } catch (const ProjectError& e) {
    // the loader names the file first; a panel edit has none
    std::string what = e.what();
    if (what.rfind(": ", 0) == 0) what = what.substr(2);
    throw ProjectError(what);
  }
}

}  // namespace eq
