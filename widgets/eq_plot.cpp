#include "widgets/eq_plot.h"

#include <QContextMenuEvent>
#include <QMenu>
#include <QMouseEvent>
#include <QResizeEvent>
#include <QWheelEvent>

namespace eq {

EqPlot::EqPlot(const QString& title, QWidget* parent) : QCustomPlot(parent), title_(title) {
  replot_timer_.setSingleShot(true);
  replot_timer_.setInterval(40);
  connect(&replot_timer_, &QTimer::timeout, this, &EqPlot::replotNow);
  setContextMenuPolicy(Qt::DefaultContextMenu);
  setNoAntialiasingOnDrag(true);
  setInteractions(QCP::iRangeDrag | QCP::iRangeZoom);
  setToolTip(tr("%1: drag to pan, wheel to zoom, right-click to export").arg(title));
  styleAxes(axisRect());
}

void EqPlot::styleAxes(QCPAxisRect* rect) {
  for (QCPAxis* a : rect->axes()) {
    a->setBasePen(QPen(QColor(90, 90, 90)));
    a->setTickPen(QPen(QColor(90, 90, 90)));
    a->setSubTickPen(QPen(QColor(140, 140, 140)));
    a->grid()->setPen(QPen(QColor(225, 225, 225), 0, Qt::SolidLine));
  }
}

void EqPlot::legendBelow(int columns) {
  // out of the axis rect's inset, into a row of its own
  if (axisRect()->insetLayout()->take(legend)) axisRect()->insetLayout()->simplify();
  legend->setVisible(true);
  QFont f = font();
  f.setPointSize(std::max(7, f.pointSize() - 2));
  legend->setFont(f);
  legend->setBorderPen(Qt::NoPen);
  legend->setBrush(Qt::NoBrush);
  legend->setWrap(columns);  // before the fill order, which rearranges the existing items
  legend->setFillOrder(QCPLegend::foColumnsFirst, true);
  legend->setRowSpacing(0);
  legend->setColumnSpacing(6);
  legend->setIconSize(12, 10);
  legend->setIconTextPadding(3);
  auto* sub = new QCPLayoutGrid;
  plotLayout()->addElement(plotLayout()->rowCount(), 0, sub);
  plotLayout()->setRowStretchFactor(plotLayout()->rowCount() - 1, 0.001);
  sub->setMargins(QMargins(4, 0, 4, 4));
  sub->addElement(0, 0, legend);
}

void EqPlot::scheduleReplot() {
  if (!replot_timer_.isActive()) replot_timer_.start();
}

void EqPlot::replotNow() {
  // a hidden plot (a tab in the back) is drawn when it is shown
  if (!isVisible()) return;
  if (auto_range_) autoRange();
  QSize rect_px = axisRect()->size();
  if (equal_aspect_) widenToEqualAspect(rect_px);
  beforeReplot();
  replot(QCustomPlot::rpQueuedRefresh);
  // the replot laid the plot out anew (first show, wider tick labels): fit again for the new
  // rect, a few times at most, since the new ranges can change the labels once more
  for (int pass = 0; equal_aspect_ && pass < 3 && axisRect()->size() != rect_px; ++pass) {
    rect_px = axisRect()->size();
    if (auto_range_) autoRange();
    widenToEqualAspect(rect_px);
    replot(QCustomPlot::rpQueuedRefresh);
  }
  ++replots_;
}

void EqPlot::widenToEqualAspect(const QSize& rect_px) {
  if (rect_px.width() <= 0 || rect_px.height() <= 0) return;
  const QCPRange x = xAxis->range(), y = yAxis->range();
  const double x_per_px = x.size() / rect_px.width(), y_per_px = y.size() / rect_px.height();
  if (x_per_px < y_per_px)
    xAxis->setRange(x.center(), y_per_px * rect_px.width(), Qt::AlignCenter);
  else
    yAxis->setRange(y.center(), x_per_px * rect_px.height(), Qt::AlignCenter);
}

void EqPlot::prepareExport(const QSize& size_px) {
  saved_x_ = xAxis->range();
  saved_y_ = yAxis->range();
  if (auto_range_) autoRange();
  if (!equal_aspect_) return;
  // the axis rect at the export size (updateLayout is what a replot does first)
  const QRect screen = viewport();
  setViewport(QRect(QPoint(0, 0), size_px));
  updateLayout();
  widenToEqualAspect(axisRect()->size());
  setViewport(screen);
  updateLayout();
}

void EqPlot::restoreAfterExport() {
  xAxis->setRange(saved_x_);
  yAxis->setRange(saved_y_);
  scheduleReplot();
}

void EqPlot::resizeEvent(QResizeEvent* event) {
  QCustomPlot::resizeEvent(event);
  if (equal_aspect_) scheduleReplot();  // the aspect depends on the size
}

void EqPlot::showEvent(QShowEvent* event) {
  QCustomPlot::showEvent(event);
  scheduleReplot();
}

void EqPlot::mousePressEvent(QMouseEvent* event) {
  if (event->button() == Qt::LeftButton) auto_range_ = false;  // the user takes over the axes
  QCustomPlot::mousePressEvent(event);
}

void EqPlot::wheelEvent(QWheelEvent* event) {
  auto_range_ = false;
  QCustomPlot::wheelEvent(event);
}

void EqPlot::contextMenuEvent(QContextMenuEvent* event) {
  QMenu menu(this);
  menu.addSection(title_);
  menu.addAction(tr("Export as PNG…"), this, [this] { emit exportRequested("png"); });
  menu.addAction(tr("Export as PDF…"), this, [this] { emit exportRequested("pdf"); });
  menu.addAction(tr("Export data as CSV…"), this, [this] { emit exportRequested("csv"); });
  menu.addSeparator();
  menu.addAction(tr("Fit to data"), this, [this] {
    auto_range_ = true;
    scheduleReplot();
  });
  menu.exec(event->globalPos());
}

}  // namespace eq
