// The project settings a user may edit in the workbench's panels, addressed by the dotted keys of
// the project file (the same keys as `equilibria run --set`), with their allowed ranges. Values
// are validated by the project loader itself, so a panel can never accept what a file refuses.
#pragma once

#include <QJsonValue>
#include <QString>
#include <vector>

#include "core/project/project.h"

namespace eq {

/// One editable setting.
struct SettingField {
  enum class Kind { Number, Integer, NumberList, IntegerList };
  QString key;    ///< dotted project-file key, e.g. "policy.lambda"
  QString label;  ///< short label for a form
  QString group;  ///< panel section: "Policy", "Exploration", "Network", "Run"
  Kind kind{Kind::Number};
  double min{0.0}, max{0.0};  ///< allowed range (per entry for lists)
  QString help;               ///< one sentence on what it does
  /// Tooltip text: help plus the allowed range.
  QString tooltip() const;
};

/// The settings of the parameter panels (lambda, W, u0, sigma1, sigma2, n1, n2, epochs, retrain
/// period, batch, learning rate, network sizes, seed, settle tolerance, evaluation period, budget).
const std::vector<SettingField>& editableSettings();
/// The field with this key, or nullptr.
const SettingField* findSetting(const QString& key);

/// The current value of `key` in `settings` (undefined if the project has no such key).
QJsonValue settingValue(const Project& settings, const QString& key);
/// Display text of a value: numbers with up to 6 significant digits, lists comma-separated.
QString settingText(const QJsonValue& value);
/// Parses user text for `field`: a number, or a comma list for list kinds. Returns an undefined
/// value and sets `error` if the text is not of the right form (ranges are checked by
/// withSetting).
QJsonValue parseSettingText(const SettingField& field, const QString& text, QString* error);
/// `settings` with `key` set to `value`, re-validated as a whole project file. Throws ProjectError
/// ("key: problem (allowed range)") for a value the project loader refuses.
Project withSetting(const Project& settings, const QString& key, const QJsonValue& value);

}  // namespace eq
