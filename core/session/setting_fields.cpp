#include "core/session/setting_fields.h"

#include "core/project/project_settings.h"
#include "core/session/session_types.h"

#include <QJsonArray>
#include <QJsonObject>
#include <QStringList>
#include <cmath>

namespace eq {
namespace {

using K = SettingField::Kind;

K kindOf(FieldKind kind) {
  switch (kind) {
    case FieldKind::Integer:
      return K::Integer;
    case FieldKind::NumberList:
      return K::NumberList;
    case FieldKind::IntegerList:
      return K::IntegerList;
    default:
      return K::Number;
  }
}

// what the panels show: key, label and section; kind, range and help come from the settings
// tables (findProjectSetting), so a panel states no range of its own
struct PanelEntry {
  const char* key;
  const char* label;
  const char* group;
};
const PanelEntry kPanel[] = {
    {"policy.lambda", "lambda", "Policy"},
    {"policy.weights", "W (diagonal)", "Policy"},
    {"policy.u0", "u0", "Policy"},
    {"babbling.noise.sigma1", "sigma1", "Exploration"},
    {"babbling.noise.sigma2", "sigma2", "Exploration"},
    {"babbling.noise.schedule_full_until", "beta n1", "Exploration"},
    {"babbling.noise.schedule_zero_at", "beta n2", "Exploration"},
    {"babbling.samples", "budget", "Exploration"},
    {"model.training.epochs", "epochs (not 20: changes the method)", "Network"},
    {"babbling.retrain_every", "retrain every k (changes the method)", "Network"},
    {"model.training.batch_size", "batch", "Network"},
    {"model.training.learning_rate", "learning rate", "Network"},
    {"model.training.final_learning_rate", "final learning rate", "Network"},
    {"model.training.decay_from_samples", "decay from n", "Network"},
    {"model.training.decay_until_samples", "decay until n", "Network"},
    {"model.hidden_sizes", "hidden sizes", "Network"},
    {"seed", "seed", "Run"},
    {"plant.settle.speed_threshold_m_per_s", "settle tolerance (m/s)", "Run"},
    {"plant.settle.hold_time_s", "settle hold (s)", "Run"},
    {"evaluation.evaluate_every", "evaluate every K", "Run"},
};

FieldInfo infoOf(const SettingField& f) {
  const ProjectSetting* s = findProjectSetting(f.key.toStdString());
  return s ? s->info : FieldInfo{};
}

}  // namespace

QString SettingField::tooltip() const {
  return QString("<b>%1</b> (<code>%2</code>)<br>%3<br>Allowed: %4.")
      .arg(label, key, help, QString::fromStdString(infoOf(*this).rangeText()));
}

const std::vector<SettingField>& editableSettings() {
  static const std::vector<SettingField> fields = [] {
    std::vector<SettingField> out;
    for (const PanelEntry& e : kPanel) {
      const ProjectSetting* s = findProjectSetting(e.key);
      if (!s) continue;  // test_setting_fields checks that every entry has a table row
      out.push_back(
          {e.key, e.label, e.group, kindOf(s->info.kind), s->info.min, s->info.max, s->info.help});
    }
    return out;
  }();
  return fields;
}

const SettingField* findSetting(const QString& key) {
  for (const SettingField& f : editableSettings())
    if (f.key == key) return &f;
  return nullptr;
}

QJsonValue settingValue(const Project& settings, const QString& key) {
  return jsonValueAt(projectToJson(settingsOnly(settings)), key.split('.'));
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
  const ProjectSetting* setting = findProjectSetting(field.key.toStdString());
  if (!setting) {
    if (error) *error = field.key + ": not a setting of the project file";
    return QJsonValue(QJsonValue::Undefined);
  }
  std::string message;
  const QJsonValue value = parseSettingValue(*setting, text, &message);
  if (value.isUndefined() && error) *error = QString::fromStdString(message);
  return value;
}

Project withSetting(const Project& settings, const QString& key, const QJsonValue& value) {
  const QJsonObject doc =
      withJsonValueAt(projectToJson(settingsOnly(settings)), key.split('.'), value);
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
