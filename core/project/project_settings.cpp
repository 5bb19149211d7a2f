#include "core/project/project_settings.h"

#include <QJsonArray>
#include <cmath>

#include "core/eval/evaluation_config.h"
#include "core/learn/babbler.h"
#include "core/plant/human_arm_params.h"
#include "core/plant/pneumatic_arm_params.h"
#include "core/plant/robot_connection.h"
#include "core/plant/settle.h"

namespace eq {
namespace {

template <class S>
void add(std::vector<ProjectSetting>& out, const std::string& section,
         const std::vector<Field<S>>& table) {
  for (const Field<S>& f : table) out.push_back({section + "." + f.key, f});
}

std::vector<ProjectSetting> gather() {
  std::vector<ProjectSetting> out;
  // the seed is read by JsonReader::seed (an integer up to 2^53, stored as a JSON number)
  FieldInfo seed;
  seed.key = "seed";
  seed.kind = FieldKind::Integer;
  seed.min = 0;
  seed.max = 9007199254740992.0;
  seed.help = "Seed of every random stream (weights, noise, training); applies at the next reset.";
  out.push_back({"seed", seed});
  // the sections in the order of the file (project_sections.h reads them the same way)
  add(out, "plant", humanArmFields());  // kind "human_arm"
  add(out, "plant.skeleton", arm2Fields());
  add(out, "plant.activation", hatzeFields());
  add(out, "plant.integrator", integratorFields());
  add(out, "plant.settle", settleFields());
  add(out, "plant.connection", robotConnectionFields());
  for (const FieldGroup<PneumaticArmParams>& g : pneumaticArmFieldGroups())
    add(out, std::string("plant.") + g.key, g.fields);
  add(out, "policy", policyFields());
  add(out, "model", mlpFields());
  add(out, "model", modelFields());
  add(out, "model.training", trainFields());
  add(out, "babbling", babblingFields());
  add(out, "babbling.noise", noiseFields());
  add(out, "babbling.targets", targetPathFields());
  add(out, "evaluation", evaluationFields());
  add(out, "evaluation.stiffness", stiffnessModulationFields());
  add(out, "evaluation.stiffness", stiffnessProbeFields());
  add(out, "evaluation.stiffness.drift_free", driftFreeSwitchFields());
  add(out, "evaluation.stiffness.drift_free", driftControlFields());
  add(out, "evaluation.tracking", trackingFields());
  add(out, "evaluation.stiffen", stiffenFields());
  return out;
}

}  // namespace

const std::vector<ProjectSetting>& projectSettings() {
  static const std::vector<ProjectSetting> all = gather();
  return all;
}

const ProjectSetting* findProjectSetting(const std::string& path) {
  for (const ProjectSetting& s : projectSettings())
    if (s.path == path) return &s;
  return nullptr;
}

QJsonValue parseSettingValue(const ProjectSetting& setting, const QString& text,
                             std::string* error) {
  const FieldInfo& f = setting.info;
  const auto failed = [&](const std::string& problem) {
    if (error) *error = setting.path + ": " + problem;
    return QJsonValue(QJsonValue::Undefined);
  };
  if (f.kind == FieldKind::Flag) {
    const QString t = text.trimmed();
    if (t != "true" && t != "false") return failed("expected " + f.rangeText());
    return QJsonValue(t == "true");
  }
  QJsonArray values;
  const QStringList parts = text.split(',', Qt::SkipEmptyParts);
  if (parts.isEmpty() || (!f.isList() && parts.size() != 1))
    return failed("expected " + f.rangeText());
  for (const QString& part : parts) {
    bool ok = false;
    const double v = part.trimmed().toDouble(&ok);
    if (!ok || !std::isfinite(v) || (f.isInteger() && v != std::floor(v)))
      return failed("'" + part.trimmed().toStdString() + "' is not " +
                    (f.isInteger() ? "an integer" : "a number") + " (expected " + f.rangeText() +
                    ")");
    values.append(v);
  }
  return f.isList() ? QJsonValue(values) : values.first();
}

QJsonValue jsonValueAt(const QJsonObject& root, const QStringList& keys) {
  QJsonValue v = root;
  for (const QString& k : keys) {
    if (!v.isObject()) return QJsonValue(QJsonValue::Undefined);
    v = v.toObject().value(k);
  }
  return v;
}

QJsonObject withJsonValueAt(QJsonObject root, const QStringList& keys, const QJsonValue& value) {
  if (keys.isEmpty()) return root;
  if (keys.size() == 1) {
    root.insert(keys[0], value);
    return root;
  }
  root.insert(keys[0], withJsonValueAt(root.value(keys[0]).toObject(), keys.mid(1), value));
  return root;
}

}  // namespace eq
