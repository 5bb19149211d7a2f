#include "widgets/parameter_panel.h"

#include <QFormLayout>
#include <QGroupBox>
#include <QLabel>
#include <QLineEdit>
#include <QToolTip>
#include <QVBoxLayout>

#include "core/session/setting_fields.h"

namespace eq {

ParameterPanel::ParameterPanel(QWidget* parent) : QWidget(parent) {
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(6, 6, 6, 6);
  std::map<QString, QFormLayout*> groups;
  for (const SettingField& f : editableSettings()) {
    if (!groups.count(f.group)) {
      auto* box = new QGroupBox(f.group, this);
      groups[f.group] = new QFormLayout(box);
      groups[f.group]->setFieldGrowthPolicy(QFormLayout::AllNonFixedFieldsGrow);
      layout->addWidget(box);
    }
    auto* edit = new QLineEdit(this);
    edit->setObjectName(f.key);
    edit->setToolTip(f.tooltip());
    edit->setEnabled(false);
    auto* label = new QLabel(f.label, this);
    label->setToolTip(f.tooltip());
    groups[f.group]->addRow(label, edit);
    fields_[f.key] = edit;
    const QString key = f.key;
    connect(edit, &QLineEdit::editingFinished, this, [this, key] { commit(key); });
  }
  error_ = new QLabel(this);
  error_->setWordWrap(true);
  error_->setStyleSheet("color: #b00020;");
  error_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  layout->addWidget(error_);
  auto* hint = new QLabel(tr("Edits apply from the next babbling step; Ctrl+Z undoes them."), this);
  hint->setWordWrap(true);
  hint->setStyleSheet("color: #666;");
  layout->addWidget(hint);
  layout->addStretch(1);
}

ParameterPanel::~ParameterPanel() {
  // the fields lose focus while QWidget tears them down, after our members are gone
  for (auto& [key, edit] : fields_) edit->disconnect(this);
}

void ParameterPanel::setSettings(const Project& settings) {
  settings_ = settings;
  has_settings_ = true;
  for (auto& [key, edit] : fields_) {
    const QJsonValue v = settingValue(settings, key);
    edit->setEnabled(!v.isUndefined());
    if (!edit->hasFocus() || !edit->isModified()) {
      edit->setText(settingText(v));
      edit->setCursorPosition(0);  // long lists show their start
    }
    edit->setModified(false);
    edit->setStyleSheet(QString());
  }
}

QLineEdit* ParameterPanel::field(const QString& key) const {
  const auto it = fields_.find(key);
  return it == fields_.end() ? nullptr : it->second;
}

void ParameterPanel::refuse(QLineEdit* edit, const QString& message) {
  last_error_ = message;
  error_->setText(tr("Refused: %1").arg(message));
  // keep the value in force
  edit->setText(settingText(settingValue(settings_, edit->objectName())));
  edit->setModified(false);
  edit->setStyleSheet("QLineEdit { border: 1px solid #b00020; }");
  if (edit->isVisible())
    QToolTip::showText(edit->mapToGlobal(QPoint(0, edit->height())), message, edit);
  emit editRefused(message);
}

void ParameterPanel::commit(const QString& key) {
  QLineEdit* edit = field(key);
  const SettingField* f = findSetting(key);
  if (!edit || !f || !has_settings_) return;
  const QJsonValue old_value = settingValue(settings_, key);
  if (edit->text().trimmed() == settingText(old_value)) return;
  QString error;
  const QJsonValue value = parseSettingText(*f, edit->text(), &error);
  if (value.isUndefined()) return refuse(edit, error);
  try {
    settings_ = withSetting(settings_, key, value);
  } catch (const std::exception& e) {
    return refuse(edit, QString::fromStdString(e.what()));
  }
  if (value == old_value) return;
  last_error_.clear();
  error_->clear();
  edit->setStyleSheet(QString());
  edit->setText(settingText(value));
  edit->setModified(false);
  emit settingEdited(key, old_value, value);
}

}  // namespace eq
