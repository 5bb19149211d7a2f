#include "widgets/workspace_plot.h"

namespace eq {

WorkspacePlot::WorkspacePlot(QWidget* parent) : EqPlot(tr("Workspace samples"), parent) {
  xAxis->setLabel(tr("hand x (m)"));
  yAxis->setLabel(tr("hand y (m)"));
  training_graph_ = scatter(QColor(20, 160, 160, 200), QCPScatterStyle::ssCircle, 4, tr("targets"));
  noisy_graph_ = scatter(QColor(240, 140, 40, 200), QCPScatterStyle::ssDisc, 4, tr("noisy"));
  clean_graph_ = scatter(QColor(40, 110, 200, 220), QCPScatterStyle::ssDisc, 4, tr("noise-free"));
  grid_graph_ = scatter(QColor(130, 60, 170), QCPScatterStyle::ssSquare, 6, tr("grid"));
  reached_graph_ = scatter(QColor(200, 30, 30), QCPScatterStyle::ssCross, 6, tr("reached"));
  x0_graph_ = scatter(QColor(20, 140, 60), QCPScatterStyle::ssStar, 12, tr("x0"));
  circle_curve_ = new QCPCurve(xAxis, yAxis);
  circle_curve_->setPen(QPen(QColor(20, 150, 60), 1.5));
  circle_curve_->setName(tr("circle"));
  // rich text: Qt wraps it instead of drawing one screen-wide line
  setToolTip(
      tr("<p>Workspace (paper Fig. 5a): training targets, sampled equilibria, x0, the "
         "grid and where its reaches ended, the circle's hand path. Right-click to "
         "export.</p>"));
  legendBelow(3);
  setEqualAspect(true);  // metres on both axes
}

QCPGraph* WorkspacePlot::scatter(const QColor& color, QCPScatterStyle::ScatterShape shape,
                                 double size, const QString& name) {
  QCPGraph* g = addGraph();
  g->setLineStyle(QCPGraph::lsNone);
  g->setScatterStyle(QCPScatterStyle(shape, color, color, size));
  g->setName(name);
  g->setAdaptiveSampling(false);
  return g;
}

void WorkspacePlot::setSession(const std::vector<Eigen::Vector2d>& training,
                               const std::vector<Eigen::Vector2d>& grid, const Eigen::Vector2d& x0,
                               const std::vector<Sample>& samples) {
  training_ = training;
  grid_ = grid;
  samples_ = samples;
  grid_result_ = {};
  circle_ = {};
  auto fill = [](QCPGraph* g, const std::vector<Eigen::Vector2d>& pts) {
    QVector<double> x, y;
    for (const Eigen::Vector2d& p : pts) x << p.x(), y << p.y();
    g->setData(x, y);  // not sorted by x: QCustomPlot sorts (a false "sorted" hid points)
  };
  fill(training_graph_, training_);
  fill(grid_graph_, grid_);
  fill(x0_graph_, {x0});
  reached_graph_->data()->clear();
  circle_curve_->data()->clear();
  for (QCPItemLine* l : error_lines_) removeItem(l);
  error_lines_.clear();
  rebuildSamples();
  scheduleReplot();
}

void WorkspacePlot::rebuildSamples() {
  noisy_graph_->data()->clear();
  clean_graph_->data()->clear();
  for (const Sample& s : samples_)
    if (s.x.size() >= 2) (s.noisy ? noisy_graph_ : clean_graph_)->addData(s.x[0], s.x[1]);
}

void WorkspacePlot::appendSample(const Sample& sample) {
  samples_.push_back(sample);
  if (sample.x.size() >= 2)
    (sample.noisy ? noisy_graph_ : clean_graph_)->addData(sample.x[0], sample.x[1]);
  scheduleReplot();
}

void WorkspacePlot::setGridResult(const GridEvaluation& grid) {
  grid_result_ = grid;
  reached_graph_->data()->clear();
  for (QCPItemLine* l : error_lines_) removeItem(l);
  error_lines_.clear();
  // a line from each target to where the hand settled: the error at a glance
  for (const ReachResult& r : grid.reaches) {
    if (r.x.size() < 2) continue;
    reached_graph_->addData(r.x[0], r.x[1]);
    auto* line = new QCPItemLine(this);
    line->start->setCoords(r.x_ref[0], r.x_ref[1]);
    line->end->setCoords(r.x[0], r.x[1]);
    line->setPen(QPen(QColor(200, 30, 30, 160), 1));
    error_lines_.push_back(line);
  }
  scheduleReplot();
}

void WorkspacePlot::setCircleResult(const CircleEvaluation& circle) {
  circle_ = circle;
  QVector<double> t, x, y;
  for (size_t i = 0; i < circle.hand_m.size(); ++i)
    t << double(i), x << circle.hand_m[i].x(), y << circle.hand_m[i].y();
  circle_curve_->setData(t, x, y);
  scheduleReplot();
}

void WorkspacePlot::autoRange() {
  // every point with a margin, so that markers on the edge are drawn whole
  rescaleAxes();
  xAxis->scaleRange(1.1, xAxis->range().center());
  yAxis->scaleRange(1.1, yAxis->range().center());
}

QString WorkspacePlot::csv() const {
  QString out = "kind,index,x_m,y_m,x_ref_m,y_ref_m,noisy\n";
  for (size_t i = 0; i < samples_.size(); ++i) {
    const Sample& s = samples_[i];
    if (s.x.size() < 2 || s.x_ref.size() < 2) continue;
    out += QString("sample,%1,%2,%3,%4,%5,%6\n")
               .arg(i)
               .arg(s.x[0], 0, 'g', 10)
               .arg(s.x[1], 0, 'g', 10)
               .arg(s.x_ref[0], 0, 'g', 10)
               .arg(s.x_ref[1], 0, 'g', 10)
               .arg(s.noisy ? 1 : 0);
  }
  for (size_t i = 0; i < training_.size(); ++i)
    out += QString("training_target,%1,%2,%3,,,\n")
               .arg(i)
               .arg(training_[i].x(), 0, 'g', 10)
               .arg(training_[i].y(), 0, 'g', 10);
  for (size_t i = 0; i < grid_.size(); ++i)
    out += QString("grid_target,%1,%2,%3,,,\n")
               .arg(i)
               .arg(grid_[i].x(), 0, 'g', 10)
               .arg(grid_[i].y(), 0, 'g', 10);
  for (size_t i = 0; i < grid_result_.reaches.size(); ++i) {
    const ReachResult& r = grid_result_.reaches[i];
    out += QString("grid_reached,%1,%2,%3,%4,%5,\n")
               .arg(i)
               .arg(r.x[0], 0, 'g', 10)
               .arg(r.x[1], 0, 'g', 10)
               .arg(r.x_ref[0], 0, 'g', 10)
               .arg(r.x_ref[1], 0, 'g', 10);
  }
  for (size_t i = 0; i < circle_.hand_m.size(); ++i)
    out += QString("circle_hand,%1,%2,%3,,,\n")
               .arg(i)
               .arg(circle_.hand_m[i].x(), 0, 'g', 10)
               .arg(circle_.hand_m[i].y(), 0, 'g', 10);
  return out;
}

}  // namespace eq
