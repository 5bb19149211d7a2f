// EqPlot: the base of every plot. A QCustomPlot whose redraws are coalesced (at most one replot
// per 40 ms, as PlotJuggler's _replot_timer), with a context menu that asks for an export to PNG,
// PDF or CSV. The plot itself writes no file: MainWindow answers exportRequested (plot_export.h).
#pragma once

#include <QString>
#include <QTimer>
#include <qcustomplot.h>

namespace eq {

class EqPlot : public QCustomPlot {
  Q_OBJECT

 public:
  explicit EqPlot(const QString& title, QWidget* parent = nullptr);

  /// Redraws within 40 ms; repeated calls in that window cost nothing.
  void scheduleReplot();
  /// The plotted data as CSV (header line first).
  virtual QString csv() const = 0;
  QString title() const { return title_; }
  /// Number of replots done (tests check the coalescing).
  int replotCount() const { return replots_; }
  QSize sizeHint() const override { return {420, 300}; }
  /// true: a unit is as long on x as on y (hand positions, stiffness ellipses), on screen and
  /// in exports.
  bool equalAspect() const { return equal_aspect_; }
  /// Lays the plot out as an export of `size_px` would, fits the data (until the user pans or
  /// zooms) and keeps the aspect for that size. exportPlot calls it; restoreAfterExport undoes it.
  void prepareExport(const QSize& size_px);
  void restoreAfterExport();
  QSize minimumSizeHint() const override { return {200, 150}; }

 signals:
  /// "png", "pdf" or "csv".
  void exportRequested(const QString& format);

 protected:
  void contextMenuEvent(QContextMenuEvent* event) override;
  void showEvent(QShowEvent* event) override;
  void resizeEvent(QResizeEvent* event) override;
  void setEqualAspect(bool on) { equal_aspect_ = on; }
  /// Called just before each coalesced replot (e.g. to keep an aspect ratio).
  virtual void beforeReplot() {}
  /// Fits the axes to the data; called before a replot until the user pans or zooms.
  virtual void autoRange() { rescaleAxes(); }
  void mousePressEvent(QMouseEvent* event) override;
  void wheelEvent(QWheelEvent* event) override;
  /// Applies the common look to an axis rect.
  static void styleAxes(QCPAxisRect* rect);
  /// Shows the legend in a row under the plot, wrapping after `columns` entries.
  void legendBelow(int columns);

 private:
  void replotNow();
  /// Widens the x or the y range about its centre until a unit is as long on both axes in an
  /// axis rect of `rect_px`: ranges only grow, so nothing fitted leaves the view.
  void widenToEqualAspect(const QSize& rect_px);
  QString title_;
  QTimer replot_timer_;
  int replots_{0};
  bool auto_range_{true};
  bool equal_aspect_{false};
  QCPRange saved_x_, saved_y_;
};

}  // namespace eq
