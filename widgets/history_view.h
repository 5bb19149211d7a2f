// HistoryView: the project history (evaluations, setting edits, resets) as a table.
#pragma once

#include <QTreeWidget>
#include <vector>

#include "core/project/project.h"

namespace eq {

class HistoryView : public QTreeWidget {
  Q_OBJECT

 public:
  explicit HistoryView(QWidget* parent = nullptr);
  void setHistory(const std::vector<HistoryEntry>& history);
  void appendEntry(const HistoryEntry& entry);
};

}  // namespace eq
