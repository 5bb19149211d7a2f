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
  QSize minimumSizeHint() const override { return {200, 150}; }

 signals:
  /// "png", "pdf" or "csv".
  void exportRequested(const QString& format);

 protected:
  void contextMenuEvent(QContextMenuEvent* event) override;
  void showEvent(QShowEvent* event) override;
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
  QString title_;
  QTimer replot_timer_;
  int replots_{0};
  bool auto_range_{true};
};

}  // namespace eq
