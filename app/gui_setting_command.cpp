#include "app/gui_setting_command.h"

#include "core/session/setting_fields.h"

namespace eq {

SettingCommand::SettingCommand(SessionHost* host, QString key, QJsonValue old_value,
                               QJsonValue new_value)
    : host_(host), key_(std::move(key)), old_(std::move(old_value)), new_(std::move(new_value)) {
  const SettingField* f = findSetting(key_);
  setText(QObject::tr("%1 = %2").arg(f ? f->label : key_, settingText(new_)));
}

void SettingCommand::undo() { host_->applySetting(key_, old_); }

void SettingCommand::redo() { host_->applySetting(key_, new_); }

}  // namespace eq
