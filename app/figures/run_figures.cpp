// Figures of one run directory: Fig. 4a/4b (grid, circle), 5a/5b (samples, elbow stimulation),
// this run's error curve, Fig. 7 (stiffness_figures.cpp), and for a robot run Fig. 8a-d
// (8b/8c in robot_figures.cpp).
#include <QDir>
#include <QFileInfo>
#include <QJsonArray>
#include <cmath>
#include <qcustomplot.h>

#include "app/figures/figures.h"
#include "core/eval/paper_results.h"
#include "core/learn/target_paths.h"
#include "core/plant/settle.h"
#include "core/project/plant_factory.h"

namespace eq::figures {
namespace {

constexpr int kDisc = QCPScatterStyle::ssDisc;
constexpr int kCircle = QCPScatterStyle::ssCircle;
constexpr int kPlus = QCPScatterStyle::ssPlus;

struct ArmPoses {
  std::vector<Eigen::Vector2d> rest, at_u0;  // shoulder, elbow, hand (empty if unavailable)
  QString message;
};

/// The arm at rest (u = 0) and settled at u0, from the run's trained project.
ArmPoses armPoses(const Project& p) {
  ArmPoses a;
  try {
    const std::unique_ptr<Plant> plant = makePlant(p);
    plant->reset(p.seed);
    a.rest = plant->snapshot().skeleton_points_m;
    const Equilibrium e = settle(*plant, p.babbling.policy.u0, p.babbling.settle);
    if (e.usable()) a.at_u0 = plant->snapshot().skeleton_points_m;
  } catch (const std::exception& e) {
    a.message = e.what();
  }
  return a;
}

void drawArm(QCPAxisRect* r, const std::vector<Eigen::Vector2d>& pts, const QColor& c,
             const QString& name, QCPLegend* legend) {
  if (pts.empty()) return;
  std::vector<double> x, y;
  for (const Eigen::Vector2d& p : pts) x.push_back(p.x()), y.push_back(p.y());
  QCPCurve* arm = addCurve(r, x, y, QPen(c, 4), name, legend);
  arm->setScatterStyle(QCPScatterStyle(QCPScatterStyle::ssCircle, QPen(c, 2), Qt::white, 9));
}

QString errorText(const QJsonObject& grid) {
  return QString("%1 +- %2 mm")
      .arg(grid.value("mean_error_mm").toDouble(), 0, 'f', 1)
      .arg(grid.value("sd_error_mm").toDouble(), 0, 'f', 1);
}

void gridFigure(const RunData& run, FigureWriter& out, const QString& name, const QString& fig,
                bool from_rest) {
  QCustomPlot plot;
  stylePlot(plot);
  QCPAxisRect* r = plot.axisRect();
  drawReaching(plot, r, run.grid, legendOf(plot, r, Qt::AlignTop | Qt::AlignRight));
  setLabels(r, "hand x [m]", "hand y [m]");
  fitRanges(r, 0.12);
  const QJsonObject g = run.report.value("grid").toObject();
  const QString how =
      from_rest ? "each reach from rest" : "random order, each from the previous equilibrium";
  addTitle(plot, QString("%1 point reaching on %2 grid targets: error %3")
                     .arg(fig)
                     .arg(g.value("count").toInt())
                     .arg(errorText(g)));
  out.save(plot, name,
           QString("%1: grid reaching after %2 samples, reference (blue) vs reached (orange), "
                   "%3; error %4")
               .arg(fig)
               .arg(run.report.value("samples").toInt())
               .arg(how)
               .arg(errorText(g)),
           900, 760, {r});
}

void circleFigure(const RunData& run, FigureWriter& out) {
  const QJsonObject c = run.report.value("circle").toObject();
  if (run.circle.empty() || !c.value("ok").toBool()) {
    out.note("Fig. 4b skipped: the run has no circle evaluation (evaluation.circle_enabled).");
    return;
  }
  QCustomPlot plot;
  stylePlot(plot);
  QCPAxisRect* r = plot.axisRect();
  QCPLegend* legend =
      legendOf(plot, r, Qt::AlignBottom | Qt::AlignLeft);  // a corner the circle leaves free
  const QJsonArray x0 = run.report.value("x0_m").toArray();
  const Eigen::Vector2d center(x0.at(0).toDouble(), x0.at(1).toDouble());
  const double radius = run.project ? run.project->evaluation.circle_radius_m : 0.05;
  const int count = c.value("targets").toInt(50);
  std::vector<double> cx, cy, tx, ty;
  for (int i = 0; i <= 200; ++i) {
    const double a = 2 * M_PI * i / 200;
    cx.push_back(center.x() + radius * std::cos(a));
    cy.push_back(center.y() + radius * std::sin(a));
  }
  for (const Eigen::Vector2d& t : circleTargets(center, radius, count))
    tx.push_back(t.x()), ty.push_back(t.y());
  addCurve(r, cx, cy, QPen(QColor(120, 120, 120), 1, Qt::DashLine), "reference circle", legend);
  addScatter(r, tx, ty, paletteColor(0), kDisc, 6, QString("%1 targets").arg(count), legend);
  addCurve(r, run.circle.values("x_m"), run.circle.values("y_m"), QPen(paletteColor(1), 2),
           "hand path", legend);
  // the policy's static accuracy on the same targets: what the path would be without the lag
  const bool has_static = !run.circle_static.empty();
  const double static_err = c.value("static_target_error_mm").toDouble();
  if (has_static)
    addScatter(r, run.circle_static.values("x_m"), run.circle_static.values("y_m"), paletteColor(2),
               kDisc, 4, QString("held to equilibrium (%1 mm off)").arg(static_err, 0, 'f', 1),
               legend);
  setLabels(r, "hand x [m]", "hand y [m]");
  fitRanges(r, 0.4);
  const double err = c.value("mean_path_error_mm").toDouble();
  addTitle(plot, QString("Fig. 4b circle followed in %1 s: mean distance from the circle %2 mm")
                     .arg(c.value("duration_s").toDouble())
                     .arg(err, 0, 'f', 1));
  QString caption =
      QString(
          "Fig. 4b: the static policy switched over %1 circle targets (blue) in %2 s; hand path "
          "(orange) %3 mm from the circle on average (paper: %4 mm)")
          .arg(count)
          .arg(c.value("duration_s").toDouble())
          .arg(err, 0, 'f', 1)
          .arg(paper::kCircleErrorMm);
  if (has_static)
    caption +=
        QString(
            "; the same stimulations held to equilibrium (green) end %1 mm from their targets, "
            "so the rest is the arm's lag")
            .arg(static_err, 0, 'f', 1);
  out.save(plot, "fig4b_circle", caption, 900, 760, {r});
}

void samplesFigure(const RunData& run, FigureWriter& out, const QString& name, const QString& fig,
                   bool draw_arm) {
  QCustomPlot plot;
  stylePlot(plot);
  QCPAxisRect* r = plot.axisRect();
  // the legend sits right of the plot: the samples and the arm fill the axis rect
  QCPLegend* legend = plot.legend;
  r->insetLayout()->take(legend);
  auto* side = new QCPLayoutGrid;  // legend on top, an empty element below takes the height
  plot.plotLayout()->addElement(0, 1, side);
  plot.plotLayout()->setColumnStretchFactor(1, 0.001);
  side->addElement(0, 0, legend);
  side->addElement(1, 0, new QCPLayoutElement(&plot));
  side->setRowStretchFactor(0, 0.001);
  legend->setVisible(true);
  const auto noisy = run.dataset.values("noisy"), usable = run.dataset.values("usable");
  const auto x = run.dataset.values("x_m"), y = run.dataset.values("y_m");
  std::vector<double> nx, ny, qx, qy;
  int n_noisy = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    if (usable[i] == 0) continue;
    if (noisy[i] != 0)
      nx.push_back(x[i]), ny.push_back(y[i]), ++n_noisy;
    else
      qx.push_back(x[i]), qy.push_back(y[i]);
  }
  addScatter(r, nx, ny, paletteColor(1), kDisc, 3, QString("samples with noise (%1)").arg(n_noisy),
             legend);
  addScatter(r, qx, qy, QColor(60, 60, 60), kDisc, 3,
             QString("samples without noise (%1)").arg(qx.size()), legend);
  if (run.project) {
    const QJsonArray x0 = run.report.value("x0_m").toArray();
    const Eigen::Vector2d c(x0.at(0).toDouble(), x0.at(1).toDouble());
    try {
      std::vector<double> tx, ty;
      for (const Eigen::Vector2d& t : trainingPath(c, run.project->babbling.targets))
        tx.push_back(t.x()), ty.push_back(t.y());
      addScatter(r, tx, ty, paletteColor(0), kPlus, 6,
                 QString("training targets (%1)").arg(tx.size()), legend);
    } catch (const std::exception&) {
    }
  }
  // evaluation range: the box around the grid targets
  const auto gx = run.grid.values("x_ref_m"), gy = run.grid.values("y_ref_m");
  if (!gx.empty()) {
    const double x0 = *std::min_element(gx.begin(), gx.end()),
                 x1 = *std::max_element(gx.begin(), gx.end());
    const double y0 = *std::min_element(gy.begin(), gy.end()),
                 y1 = *std::max_element(gy.begin(), gy.end());
    addCurve(r, {x0, x1, x1, x0, x0}, {y0, y0, y1, y1, y0}, QPen(Qt::black, 2), "evaluation range",
             legend);
  }
  if (run.project && draw_arm) {
    const ArmPoses arm = armPoses(*run.project);
    drawArm(r, arm.rest, QColor(160, 160, 160), "arm at rest (u = 0)", legend);
    drawArm(r, arm.at_u0, QColor(30, 30, 30), "arm at u0 (x0)", legend);
    if (!arm.message.isEmpty()) out.note(fig + ": arm not drawn: " + arm.message);
  }
  setLabels(r, "x [m]", "y [m]");
  fitRanges(r, 0.06);
  addTitle(plot, QString("%1 sampled equilibria, training targets, evaluation range%2")
                     .arg(fig)
                     .arg(draw_arm ? ", arm at rest and at u0" : ""));
  out.save(
      plot, name,
      QString("%1: the %2 sampled hand equilibria (orange: with exploration noise), the training "
              "targets, the evaluation range (black box)%3")
          .arg(fig)
          .arg(x.size())
          .arg(draw_arm ? " and the arm at rest and at u0" : ""),
      1150, 860, {r});
}

void elbowFigure(const RunData& run, FigureWriter& out) {
  const auto u1 = run.dataset.values("u1"), u2 = run.dataset.values("u2");
  const auto noisy = run.dataset.values("noisy");
  if (u1.empty() || u2.empty()) return;
  const std::vector<std::string> names = controlNames(run, controlCount(run.dataset, "u"));
  QCustomPlot plot;
  stylePlot(plot);
  QCPAxisRect* r = plot.axisRect();
  QCPLegend* legend = legendOf(plot, r, Qt::AlignTop | Qt::AlignRight);
  std::vector<double> ax, ay, bx, by;
  for (size_t i = 0; i < u1.size(); ++i)
    (noisy[i] != 0 ? ax : bx).push_back(u1[i]), (noisy[i] != 0 ? ay : by).push_back(u2[i]);
  addScatter(r, bx, by, paletteColor(0), kDisc, 4, "samples without noise", legend);
  addScatter(r, ax, ay, paletteColor(1), kDisc, 4, "samples with noise", legend);
  // Pearson correlation of the two stimulations
  const double n = u1.size();
  double m1 = 0, m2 = 0, s11 = 0, s22 = 0, s12 = 0;
  for (size_t i = 0; i < u1.size(); ++i) m1 += u1[i] / n, m2 += u2[i] / n;
  for (size_t i = 0; i < u1.size(); ++i)
    s11 += (u1[i] - m1) * (u1[i] - m1), s22 += (u2[i] - m2) * (u2[i] - m2),
        s12 += (u1[i] - m1) * (u2[i] - m2);
  const double corr = s12 / std::sqrt(std::max(s11 * s22, 1e-30));
  // the same for the noise-free samples alone (the policy's own choices)
  double q1 = 0, q2 = 0, t11 = 0, t22 = 0, t12 = 0;
  for (size_t i = 0; i < bx.size(); ++i) q1 += bx[i] / bx.size(), q2 += by[i] / bx.size();
  for (size_t i = 0; i < bx.size(); ++i)
    t11 += (bx[i] - q1) * (bx[i] - q1), t22 += (by[i] - q2) * (by[i] - q2),
        t12 += (bx[i] - q1) * (by[i] - q2);
  const double corr_free = t12 / std::sqrt(std::max(t11 * t22, 1e-30));
  setLabels(r, QString("%1 (elbow flexor) stimulation u1").arg(QString::fromStdString(names[0])),
            QString("%1 (elbow extensor) stimulation u2").arg(QString::fromStdString(names[1])));
  fitRanges(r, 0.05);
  r->axis(QCPAxis::atBottom)->setRangeLower(0.0);
  r->axis(QCPAxis::atLeft)->setRangeLower(0.0);
  addTitle(plot, QString("Fig. 5b elbow flexor vs extensor stimulation in the dataset\n"
                         "correlation %1 (all samples), %2 (samples without noise)")
                     .arg(corr, 0, 'f', 2)
                     .arg(corr_free, 0, 'f', 2));
  out.save(plot, "fig5b_elbow_stimulation",
           QString("Fig. 5b: elbow flexor vs extensor stimulation of the %1 samples; correlation "
                   "%2, %3 without "
                   "the noisy samples (paper: anti-correlated)")
               .arg(u1.size())
               .arg(corr, 0, 'f', 2)
               .arg(corr_free, 0, 'f', 2),
           860, 760);
}

void curveFigure(const RunData& run, FigureWriter& out, const QString& name, const QString& fig) {
  if (run.curve.empty()) return;
  QCustomPlot plot;
  stylePlot(plot);
  QCPAxisRect* r = plot.axisRect();
  QCPLegend* legend = legendOf(plot, r, Qt::AlignTop | Qt::AlignRight);
  const auto n = run.curve.values("samples"), e = run.curve.values("mean_error_mm"),
             sd = run.curve.values("sd_error_mm");
  QCPGraph* g = addScatter(r, n, e, paletteColor(0), kDisc, 7,
                           "grid error (mean, bars: sd over targets)", legend);
  g->setLineStyle(QCPGraph::lsLine);
  g->setPen(QPen(paletteColor(0), 2));
  auto* bars = new QCPErrorBars(r->axis(QCPAxis::atBottom), r->axis(QCPAxis::atLeft));
  bars->setDataPlottable(g);
  bars->setData(QVector<double>(sd.begin(), sd.end()));
  bars->setPen(QPen(paletteColor(0), 1));
  setLabels(r, "samples", "grid error [mm]");
  fitRanges(r, 0.08);
  r->axis(QCPAxis::atLeft)->setRangeLower(0.0);
  addTitle(plot, QString("%1 grid error every %2 samples (this run)")
                     .arg(fig)
                     .arg(n.size() > 1 ? n[1] - n[0] : n.front()));
  out.save(
      plot, name,
      QString("%1: grid error vs samples of this run (mean +- sd over the grid targets)").arg(fig),
      900, 620);
}

}  // namespace

std::vector<std::string> controlNames(const RunData& run, int m) {
  std::vector<std::string> names;
  if (run.project) {
    try {
      names = projectControlNames(*run.project);
    } catch (const std::exception&) {
    }
  }
  if (static_cast<int>(names.size()) != m) {
    names.clear();
    for (int i = 0; i < m; ++i) names.push_back("u" + std::to_string(i + 1));
  }
  return names;
}

int controlCount(const CsvTable& t, const QString& prefix) {
  int m = 0;
  while (t.col(prefix + QString::number(m + 1)) >= 0) ++m;
  return m;
}

void drawReaching(QCustomPlot& plot, QCPAxisRect* r, const CsvTable& grid, QCPLegend* legend) {
  const auto xr = grid.values("x_ref_m"), yr = grid.values("y_ref_m");
  const auto x = grid.values("x_m"), y = grid.values("y_m");
  for (size_t i = 0; i < x.size(); ++i) {
    auto* l = new QCPItemLine(&plot);
    l->setClipAxisRect(r);
    l->start->setAxes(r->axis(QCPAxis::atBottom), r->axis(QCPAxis::atLeft));
    l->end->setAxes(r->axis(QCPAxis::atBottom), r->axis(QCPAxis::atLeft));
    l->start->setCoords(xr[i], yr[i]);
    l->end->setCoords(x[i], y[i]);
    l->setPen(QPen(QColor(150, 150, 150), 1));
  }
  addScatter(r, xr, yr, paletteColor(0), kCircle, 9, "reference x_ref", legend);
  addScatter(r, x, y, paletteColor(1), kDisc, 5, "reached x", legend);
}

RunData loadRun(const QString& dir) {
  RunData r;
  r.dir = dir;
  r.report = readJson(dir + "/report.json");
  r.dataset = readCsv(dir + "/dataset.csv");
  r.grid = readCsv(dir + "/grid.csv");
  r.curve = readCsv(dir + "/error_vs_samples.csv");
  r.circle = readCsv(dir + "/circle.csv");
  r.circle_static = readCsv(dir + "/circle_static.csv");
  r.stiffness = readCsv(dir + "/stiffness.csv");
  r.tracking_circle = readCsv(dir + "/tracking_circle.csv");
  r.circle_durations = readCsv(dir + "/circle_error_vs_duration.csv");
  const QString trained = dir + "/trained-project.json";
  if (QFileInfo::exists(trained)) {
    try {
      r.project = loadProject(trained.toStdString());
    } catch (const std::exception& e) {
      r.project_error = e.what();
    }
  } else {
    r.project_error = "trained-project.json is missing";
  }
  return r;
}

void runFigures(const RunData& run, FigureWriter& out, bool robot_panels) {
  if (!run.project_error.isEmpty())
    out.note("Run " + run.dir + ": " + run.project_error +
             " (training targets and the arm are not drawn).");
  if (robot_panels) {
    if (!run.dataset.empty()) samplesFigure(run, out, "fig8a_samples", "Fig. 8a", false);
    if (!run.dataset.empty()) trainingPrecisionFigure(run, out);
    if (!run.grid.empty()) meanStimulationFigure(run, out);
    if (!run.grid.empty()) gridFigure(run, out, "fig8d_grid_reaching", "Fig. 8d", true);
    return;
  }
  if (!run.grid.empty()) gridFigure(run, out, "fig4a_grid_reaching", "Fig. 4a", false);
  circleFigure(run, out);
  if (!run.dataset.empty()) samplesFigure(run, out, "fig5a_samples", "Fig. 5a", true);
  if (!run.dataset.empty()) elbowFigure(run, out);
  curveFigure(run, out, "fig6a_run_error_vs_samples", "Fig. 6a (ours only)");
  stiffnessFigures(run, out);
  trackingFigures(run, out);
}

}  // namespace eq::figures
