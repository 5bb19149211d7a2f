// ParameterPanel: the editable settings (setting_fields.h) as validated fields, grouped. Each
// field's tooltip gives the allowed range; an invalid value is refused with a message and the
// previous value is kept. Accepted edits are emitted (MainWindow makes them undoable).
#pragma once

#include <QJsonValue>
#include <QString>
#include <QWidget>
#include <map>

#include "core/project/project.h"

class QLabel;
class QLineEdit;

namespace eq {

class ParameterPanel : public QWidget {
  Q_OBJECT

 public:
  explicit ParameterPanel(QWidget* parent = nullptr);
  ~ParameterPanel() override;

  /// Shows the settings in force (after a load or an applied edit).
  void setSettings(const Project& settings);
  /// The field of a setting key (tests), or nullptr.
  QLineEdit* field(const QString& key) const;
  /// The last refusal message (empty if the last edit was accepted).
  QString lastError() const { return last_error_; }

 signals:
  void settingEdited(const QString& key, const QJsonValue& old_value, const QJsonValue& new_value);
  void editRefused(const QString& message);

 private:
  void commit(const QString& key);
  void refuse(QLineEdit* edit, const QString& message);
  Project settings_;
  bool has_settings_{false};
  std::map<QString, QLineEdit*> fields_;
  QLabel* error_;
  QString last_error_;
};

}  // namespace eq
