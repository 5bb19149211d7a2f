// An undoable parameter edit: redo applies the new value through the session, undo the old one.
#pragma once

#include <QJsonValue>
#include <QUndoCommand>

#include "core/session/session_host.h"

namespace eq {

class SettingCommand : public QUndoCommand {
 public:
  SettingCommand(SessionHost* host, QString key, QJsonValue old_value, QJsonValue new_value);
  void undo() override;
  void redo() override;

 private:
  SessionHost* host_;
  QString key_;
  QJsonValue old_, new_;
};

}  // namespace eq
