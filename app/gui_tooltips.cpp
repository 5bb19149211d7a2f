#include "app/gui_tooltips.h"

#include <QHelpEvent>
#include <QTextDocument>
#include <QToolTip>
#include <QWidget>

namespace eq {

QString WrappingToolTips::shown(const QString& tip) {
  if (tip.isEmpty() || Qt::mightBeRichText(tip) ||
      QFontMetrics(QToolTip::font()).horizontalAdvance(tip) <= kMaxLine_px)
    return tip;
  return "<p>" + tip.toHtmlEscaped() + "</p>";  // rich text: QToolTip wraps it
}

bool WrappingToolTips::eventFilter(QObject* watched, QEvent* event) {
  if (event->type() != QEvent::ToolTip || !watched->isWidgetType())
    return QObject::eventFilter(watched, event);
  auto* widget = static_cast<QWidget*>(watched);
  const QString tip = widget->toolTip();
  const QString text = shown(tip);
  if (text == tip) return QObject::eventFilter(watched, event);  // Qt shows it as it is
  QToolTip::showText(static_cast<QHelpEvent*>(event)->globalPos(), text, widget);
  return true;
}

}  // namespace eq
