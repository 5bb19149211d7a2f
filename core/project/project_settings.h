// Every setting of a project file by its dotted key ("policy.lambda",
// "babbling.noise.sigma1"), gathered from the settings tables of the config structs
// (core/base/field_table.h). `--set` parses its values with it and the workbench builds its
// fields and tooltips from it, so neither states a range or a help text of its own.
#pragma once

#include <QJsonObject>
#include <QJsonValue>
#include <QString>
#include <QStringList>
#include <string>
#include <vector>

#include "core/base/field_table.h"

namespace eq {

/// One setting: its dotted key in the project file and what its table says about it.
struct ProjectSetting {
  std::string path;  ///< e.g. "model.training.epochs"
  FieldInfo info;
};

/// All tabled settings (sections policy, model, babbling, evaluation, plant.settle,
/// plant.connection, the pneumatic arm's groups, and the seed). Settings that are choices or
/// names (plant.kind, babbling.targets.shape, model.training.optimizer) are not in it.
const std::vector<ProjectSetting>& projectSettings();
/// The setting with this dotted key, or nullptr.
const ProjectSetting* findProjectSetting(const std::string& path);

/// Parses user text for a setting: a number, true/false, or a comma list for list kinds (one
/// number is a list of one). Returns an undefined value and sets `error` ("KEY: expected ..." or
/// "KEY: 'x' is not an integer") if the text is not of the setting's form; ranges are left to
/// the project loader, which names file, field, value and range.
QJsonValue parseSettingValue(const ProjectSetting& setting, const QString& text,
                             std::string* error);

/// The value at a dotted path of a JSON document (undefined if absent).
QJsonValue jsonValueAt(const QJsonObject& root, const QStringList& keys);
/// `root` with the value at a dotted path replaced (objects on the way created).
QJsonObject withJsonValueAt(QJsonObject root, const QStringList& keys, const QJsonValue& value);

}  // namespace eq
