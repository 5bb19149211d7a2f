#include "widgets/history_view.h"

#include <QHeaderView>
#include <QStyledItemDelegate>
#include <algorithm>

namespace eq {
namespace {

// QTreeView draws wrapped text but asks the delegate for a row height without the column's
// width, so a long result got one line, cut off: the height for the column's width here
class WrappingDelegate : public QStyledItemDelegate {
 public:
  WrappingDelegate(QTreeView* view) : QStyledItemDelegate(view), view_(view) {}
  QSize sizeHint(const QStyleOptionViewItem& option, const QModelIndex& index) const override {
    const QSize hint = QStyledItemDelegate::sizeHint(option, index);
    const int width = view_->header()->sectionSize(index.column()) - 8;  // the cell's margins
    if (width <= 0) return hint;
    const QRect text = option.fontMetrics.boundingRect(QRect(0, 0, width, 100000), Qt::TextWordWrap,
                                                       index.data().toString());
    return {hint.width(), std::max(hint.height(), text.height() + 4)};
  }

 private:
  QTreeView* view_;
};

}  // namespace

HistoryView::HistoryView(QWidget* parent) : QTreeWidget(parent) {
  setColumnCount(3);
  setHeaderLabels({tr("samples"), tr("event"), tr("result / change")});
  setRootIsDecorated(false);
  setAlternatingRowColors(true);
  header()->setSectionResizeMode(0, QHeaderView::ResizeToContents);
  header()->setSectionResizeMode(1, QHeaderView::ResizeToContents);
  header()->setSectionResizeMode(2, QHeaderView::Stretch);
  header()->setStretchLastSection(true);
  // long results wrap in their row instead of being cut at the panel's edge
  setWordWrap(true);
  setUniformRowHeights(false);
  setTextElideMode(Qt::ElideNone);
  setItemDelegate(new WrappingDelegate(this));
  // a new width, new line breaks: the rows are laid out again
  connect(header(), &QHeaderView::sectionResized, this, [this] { scheduleDelayedItemsLayout(); });
  setToolTip(
      tr("Grid evaluations, parameter edits (with the sample count at which they applied) "
         "and resets"));
}

void HistoryView::setHistory(const std::vector<HistoryEntry>& history) {
  clear();
  for (const HistoryEntry& e : history) appendEntry(e);
}

void HistoryView::appendEntry(const HistoryEntry& e) {
  QString text = QString::fromStdString(e.note);
  if (e.event == "evaluation")
    text = tr("grid %1 ± %2 mm, mean u %3")
               .arg(e.grid_mean_error_mm, 0, 'f', 2)
               .arg(e.grid_sd_error_mm, 0, 'f', 2)
               .arg(e.grid_mean_stimulation, 0, 'f', 3) +
           (e.note.empty() ? QString() : "  (" + QString::fromStdString(e.note) + ")");
  auto* item = new QTreeWidgetItem(
      this, {QString::number(e.samples), QString::fromStdString(e.event), text});
  item->setToolTip(2, text);
  scrollToItem(item);
}

}  // namespace eq
