// Long plain-text tooltips wrapped: Qt draws a plain tooltip as one line (the workspace's was
// 1360 px wide) and wraps only rich text, so a long plain one is shown as a paragraph.
#pragma once

#include <QObject>

namespace eq {

class WrappingToolTips : public QObject {
  Q_OBJECT

 public:
  /// Wider than this [px] on one line, a plain tooltip is shown wrapped.
  static constexpr int kMaxLine_px = 480;
  using QObject::QObject;
  /// The text a tooltip is shown with: `tip` itself, or `tip` as a wrapping paragraph.
  static QString shown(const QString& tip);

 protected:
  bool eventFilter(QObject* watched, QEvent* event) override;
};

}  // namespace eq
