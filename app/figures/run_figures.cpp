// Figures of one run directory: Fig. 4a/4b (grid, circle), 5a/5b (samples, elbow stimulation),
// 7a/7b (stiffness), this run's error curve, and for a robot run Fig. 8a-d.
#include <QDir>
#include <QFileInfo>
#include <QJsonArray>
#include <cmath>
#include <qcustomplot.h>

#include "app/figures/figures.h"
#include "core/learn/target_paths.h"
#include "core/plant/settle.h"
#include "core/project/plant_factory.h"

namespace eq::figures {
namespace {

constexpr int kDisc = QCPScatterStyle::ssDisc;
constexpr int kCircle = QCPScatterStyle::ssCircle;
constexpr int kCross = QCPScatterStyle::ssCross;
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

void drawArm(QCPAxisRect* r, const std::vector<Eigen::Vector2d>& pts, const QColor& c,
             const QString& name, QCPLegend* legend) {
  if (pts.empty()) return;
  std::vector<double> x, y;
  for (const Eigen::Vector2d& p : pts) x.push_back(p.x()), y.push_back(p.y());
  QCPCurve* arm = addCurve(r, x, y, QPen(c, 4), name, legend);
  arm->setScatterStyle(QCPScatterStyle(QCPScatterStyle::ssCircle, QPen(c, 2), Qt::white, 9));
}

QString errorText(const QJsonObject& grid) {
  return QString("%1 +- %2 mm").arg(grid.value("mean_error_mm").toDouble(), 0, 'f', 1)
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
  const QString how = from_rest ? "each reach from rest" : "random order, each from the previous equilibrium";
  addTitle(plot, QString("%1 point reaching on %2 grid targets: error %3").arg(fig)
                     .arg(g.value("count").toInt()).arg(errorText(g)));
  out.save(plot, name, QString("%1: grid reaching after %2 samples, reference (blue) vs reached (orange), "
                               "%3; error %4").arg(fig).arg(run.report.value("samples").toInt()).arg(how)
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
  QCPLegend* legend = legendOf(plot, r, Qt::AlignTop | Qt::AlignRight);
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
  setLabels(r, "hand x [m]", "hand y [m]");
  fitRanges(r, 0.1);
  const double err = c.value("mean_path_error_mm").toDouble();
  addTitle(plot, QString("Fig. 4b circle followed in %1 s: mean distance from the circle %2 mm")
                     .arg(c.value("duration_s").toDouble()).arg(err, 0, 'f', 1));
  out.save(plot, "fig4b_circle",
           QString("Fig. 4b: the static policy switched over %1 circle targets (blue) in %2 s; hand path "
                   "(orange) %3 mm from the circle on average (paper: 8 mm)")
               .arg(count).arg(c.value("duration_s").toDouble()).arg(err, 0, 'f', 1),
           900, 760, {r});
}

void samplesFigure(const RunData& run, FigureWriter& out, const QString& name, const QString& fig) {
  QCustomPlot plot;
  stylePlot(plot);
  QCPAxisRect* r = plot.axisRect();
  QCPLegend* legend = legendOf(plot, r, Qt::AlignBottom | Qt::AlignRight);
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
  addScatter(r, nx, ny, paletteColor(1), kDisc, 3, QString("samples with noise (%1)").arg(n_noisy), legend);
  addScatter(r, qx, qy, QColor(60, 60, 60), kDisc, 3, QString("samples without noise (%1)").arg(qx.size()), legend);
  if (run.project) {
    const QJsonArray x0 = run.report.value("x0_m").toArray();
    const Eigen::Vector2d c(x0.at(0).toDouble(), x0.at(1).toDouble());
    try {
      std::vector<double> tx, ty;
      for (const Eigen::Vector2d& t : trainingPath(c, run.project->babbling.targets))
        tx.push_back(t.x()), ty.push_back(t.y());
      addScatter(r, tx, ty, paletteColor(0), kPlus, 6, QString("training targets (%1)").arg(tx.size()), legend);
    } catch (const std::exception&) {
    }
  }
  // evaluation range: the box around the grid targets
  const auto gx = run.grid.values("x_ref_m"), gy = run.grid.values("y_ref_m");
  if (!gx.empty()) {
    const double x0 = *std::min_element(gx.begin(), gx.end()), x1 = *std::max_element(gx.begin(), gx.end());
    const double y0 = *std::min_element(gy.begin(), gy.end()), y1 = *std::max_element(gy.begin(), gy.end());
    addCurve(r, {x0, x1, x1, x0, x0}, {y0, y0, y1, y1, y0}, QPen(Qt::black, 2), "evaluation range", legend);
  }
  if (run.project) {
    const ArmPoses arm = armPoses(*run.project);
    drawArm(r, arm.rest, QColor(160, 160, 160), "arm at rest (u = 0)", legend);
    drawArm(r, arm.at_u0, QColor(30, 30, 30), "arm at u0 (x0)", legend);
    if (!arm.message.isEmpty()) out.note(fig + ": arm not drawn: " + arm.message);
  }
  setLabels(r, "x [m]", "y [m]");
  fitRanges(r, 0.06);
  addTitle(plot, QString("%1 sampled equilibria, training targets, evaluation range, arm").arg(fig));
  out.save(plot, name, QString("%1: the %2 sampled hand equilibria (orange: with exploration noise), the training "
                               "targets, the evaluation range (black box) and the arm at rest and at u0")
                           .arg(fig).arg(x.size()),
           900, 860, {r});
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
  for (size_t i = 0; i < u1.size(); ++i) (noisy[i] != 0 ? ax : bx).push_back(u1[i]), (noisy[i] != 0 ? ay : by).push_back(u2[i]);
  addScatter(r, bx, by, paletteColor(0), kDisc, 4, "samples without noise", legend);
  addScatter(r, ax, ay, paletteColor(1), kDisc, 4, "samples with noise", legend);
  // Pearson correlation of the two stimulations
  const double n = u1.size();
  double m1 = 0, m2 = 0, s11 = 0, s22 = 0, s12 = 0;
  for (size_t i = 0; i < u1.size(); ++i) m1 += u1[i] / n, m2 += u2[i] / n;
  for (size_t i = 0; i < u1.size(); ++i)
    s11 += (u1[i] - m1) * (u1[i] - m1), s22 += (u2[i] - m2) * (u2[i] - m2), s12 += (u1[i] - m1) * (u2[i] - m2);
  const double corr = s12 / std::sqrt(std::max(s11 * s22, 1e-30));
  // the same for the noise-free samples alone (the policy's own choices)
  double q1 = 0, q2 = 0, t11 = 0, t22 = 0, t12 = 0;
  for (size_t i = 0; i < bx.size(); ++i) q1 += bx[i] / bx.size(), q2 += by[i] / bx.size();
  for (size_t i = 0; i < bx.size(); ++i)
    t11 += (bx[i] - q1) * (bx[i] - q1), t22 += (by[i] - q2) * (by[i] - q2), t12 += (bx[i] - q1) * (by[i] - q2);
  const double corr_free = t12 / std::sqrt(std::max(t11 * t22, 1e-30));
  setLabels(r, QString("%1 (elbow flexor) stimulation u1").arg(QString::fromStdString(names[0])),
            QString("%1 (elbow extensor) stimulation u2").arg(QString::fromStdString(names[1])));
  fitRanges(r, 0.05);
  r->axis(QCPAxis::atBottom)->setRangeLower(0.0);
  r->axis(QCPAxis::atLeft)->setRangeLower(0.0);
  addTitle(plot, QString("Fig. 5b elbow flexor vs extensor stimulation in the dataset\n"
                         "correlation %1 (all samples), %2 (samples without noise)")
                     .arg(corr, 0, 'f', 2).arg(corr_free, 0, 'f', 2));
  out.save(plot, "fig5b_elbow_stimulation",
           QString("Fig. 5b: elbow flexor vs extensor stimulation of the %1 samples; correlation %2, %3 without "
                   "the noisy samples (paper: anti-correlated)").arg(u1.size()).arg(corr, 0, 'f', 2)
               .arg(corr_free, 0, 'f', 2),
           860, 760);
}

void curveFigure(const RunData& run, FigureWriter& out, const QString& name, const QString& fig) {
  if (run.curve.empty()) return;
  QCustomPlot plot;
  stylePlot(plot);
  QCPAxisRect* r = plot.axisRect();
  QCPLegend* legend = legendOf(plot, r, Qt::AlignTop | Qt::AlignRight);
  const auto n = run.curve.values("samples"), e = run.curve.values("mean_error_mm"), sd = run.curve.values("sd_error_mm");
  QCPGraph* g = addScatter(r, n, e, paletteColor(0), kDisc, 7, "grid error (mean, bars: sd over targets)", legend);
  g->setLineStyle(QCPGraph::lsLine);
  g->setPen(QPen(paletteColor(0), 2));
  auto* bars = new QCPErrorBars(r->axis(QCPAxis::atBottom), r->axis(QCPAxis::atLeft));
  bars->setDataPlottable(g);
  bars->setData(QVector<double>(sd.begin(), sd.end()));
  bars->setPen(QPen(paletteColor(0), 1));
  setLabels(r, "samples", "grid error [mm]");
  fitRanges(r, 0.08);
  r->axis(QCPAxis::atLeft)->setRangeLower(0.0);
  addTitle(plot, QString("%1 grid error every %2 samples (this run)").arg(fig)
                     .arg(n.size() > 1 ? n[1] - n[0] : n.front()));
  out.save(plot, name, QString("%1: grid error vs samples of this run (mean +- sd over the grid targets)").arg(fig),
           900, 620);
}

void stiffnessFigures(const RunData& run, FigureWriter& out) {
  const QJsonObject fb = run.report.value("stiffness_with_feedback").toObject();
  const QJsonObject nofb = run.report.value("stiffness_without_feedback").toObject();
  const QJsonArray ellipses = fb.value("ellipses").toArray();
  if (!fb.value("ok").toBool() || ellipses.isEmpty()) {
    out.note("Figs. 7a/7b skipped: the run has no stiffness evaluation (evaluation.stiffness_enabled).");
    return;
  }
  // 7a: the ellipse {K d : |d| = 1} of each measured K
  {
    QCustomPlot plot;
    stylePlot(plot);
    QCPAxisRect* r = plot.axisRect();
    QCPLegend* legend = legendOf(plot, r, Qt::AlignTop | Qt::AlignRight);
    int i = 0;
    for (const QJsonValue& v : ellipses) {
      const QJsonObject o = v.toObject();
      const QJsonArray K = o.value("K_N_per_m").toArray();
      const QJsonArray ev = o.value("eigenvalues_N_per_m").toArray();
      std::vector<double> x, y;
      for (int k = 0; k <= 180; ++k) {
        const double a = 2 * M_PI * k / 180;
        x.push_back(K.at(0).toDouble() * std::cos(a) + K.at(1).toDouble() * std::sin(a));
        y.push_back(K.at(2).toDouble() * std::cos(a) + K.at(3).toDouble() * std::sin(a));
      }
      const int k = o.value("projections").toInt();
      const QString label = k == 0 ? "u_pi = pi(x_ref)" : QString("u_%1").arg(k);
      addCurve(r, x, y, QPen(paletteColor(i++), 2.5),
               QString("%1 (%2 projections): %3 / %4 N/m").arg(label).arg(k)
                   .arg(ev.at(1).toDouble(), 0, 'f', 0).arg(ev.at(0).toDouble(), 0, 'f', 0), legend);
    }
    setLabels(r, "force per unit displacement, x [N/m]", "force per unit displacement, y [N/m]");
    fitRanges(r, 0.08);
    const QJsonArray xr = run.project ? QJsonArray{run.project->evaluation.stiffness.x_ref_m.x(),
                                                   run.project->evaluation.stiffness.x_ref_m.y()}
                                      : QJsonArray{0.5, 0.0};
    addTitle(plot, QString("Fig. 7a hand stiffness ellipses at x = (%1, %2) m").arg(xr.at(0).toDouble(), 0, 'f', 2)
                       .arg(xr.at(1).toDouble(), 0, 'f', 2));
    QStringList ks;
    for (const QJsonValue& v : ellipses) ks << QString::number(v.toObject().value("projections").toInt());
    out.save(plot, "fig7a_stiffness_ellipses",
             QString("Fig. 7a: measured hand stiffness K d for unit displacements d (major / minor eigenvalue "
                     "in the legend) after %1 nullspace projections (eq. 14)").arg(ks.join(" / ")),
             860, 800, {r});
  }
  // 7b: stimulation and muscle force vs projections (with feedback)
  const int m = controlCount(run.stiffness, "u");
  if (m == 0) return;
  const std::vector<std::string> names = controlNames(run, m);
  QCustomPlot plot;
  stylePlot(plot);
  const QJsonArray d1 = fb.value("final_drift_mm").toArray(), d0 = nofb.value("final_drift_mm").toArray();
  const std::vector<QCPAxisRect*> panels = makePanels(
      plot, 2, 1,
      QString("Fig. 7b stimulation and muscle force vs nullspace projections (eq. 14)\n"
              "final hand drift (x, y): %1, %2 mm with feedback; %3, %4 mm without")
          .arg(d1.at(0).toDouble(), 0, 'f', 1).arg(d1.at(1).toDouble(), 0, 'f', 1)
          .arg(d0.at(0).toDouble(), 0, 'f', 1).arg(d0.at(1).toDouble(), 0, 'f', 1));
  std::vector<double> k;
  std::vector<std::vector<double>> u(m), f(m);
  const auto feedback = run.stiffness.values("feedback"), proj = run.stiffness.values("projection");
  for (size_t row = 0; row < proj.size(); ++row) {
    if (feedback[row] != 1) continue;
    k.push_back(proj[row]);
    for (int i = 0; i < m; ++i) {
      u[i].push_back(run.stiffness.rows[row][run.stiffness.col(QString("u%1").arg(i + 1))]);
      f[i].push_back(run.stiffness.rows[row][run.stiffness.col(QString("force_N_%1").arg(i + 1))]);
    }
  }
  QCPLegend* legend = legendOf(plot, panels[0], Qt::AlignTop | Qt::AlignLeft);
  legend->setFillOrder(QCPLayoutGrid::foColumnsFirst);
  legend->setWrap(3);
  for (int i = 0; i < m; ++i) {
    addCurve(panels[0], k, u[i], QPen(paletteColor(i), 2), QString::fromStdString(names[i]), legend);
    addCurve(panels[1], k, f[i], QPen(paletteColor(i), 2), "", nullptr);
  }
  setLabels(panels[0], "nullspace projections", "stimulation u");
  setLabels(panels[1], "nullspace projections", "muscle force [N]");
  for (QCPAxisRect* r : panels) fitRanges(r, 0.05), r->axis(QCPAxis::atLeft)->setRangeLower(0.0);
  panels[0]->axis(QCPAxis::atLeft)->setRangeUpper(panels[0]->axis(QCPAxis::atLeft)->range().upper * 1.25);
  out.save(plot, "fig7b_stimulation_force",
           QString("Fig. 7b: muscle stimulations (top) and forces (bottom) over %5 nullspace projections with "
                   "feedback; final hand drift %1, %2 mm (paper: 1, 2 mm; without feedback 8, 20 mm, here %3, %4 mm)")
               .arg(d1.at(0).toDouble(), 0, 'f', 1).arg(d1.at(1).toDouble(), 0, 'f', 1)
               .arg(d0.at(0).toDouble(), 0, 'f', 1).arg(d0.at(1).toDouble(), 0, 'f', 1)
               .arg(k.empty() ? 0 : static_cast<int>(k.back())),
           900, 860);
}

/// Fig. 8b: mean reaching error of the noise-free training samples per batch of 100.
void trainingPrecisionFigure(const RunData& run, FigureWriter& out) {
  const auto x = run.dataset.values("x_m"), y = run.dataset.values("y_m");
  const auto xr = run.dataset.values("x_ref_m"), yr = run.dataset.values("y_ref_m");
  const auto noisy = run.dataset.values("noisy"), usable = run.dataset.values("usable");
  std::vector<double> batch, err, sd;
  for (size_t b0 = 1; b0 < x.size(); b0 += 100) {
    std::vector<double> e;
    for (size_t i = b0; i < std::min(x.size(), b0 + 100); ++i)
      if (noisy[i] == 0 && usable[i] != 0) e.push_back(1e3 * std::hypot(x[i] - xr[i], y[i] - yr[i]));
    if (e.empty()) continue;
    double mu = 0, s = 0;
    for (double v : e) mu += v / e.size();
    for (double v : e) s += (v - mu) * (v - mu);
    batch.push_back(std::min(x.size() - 1, b0 + 99));
    err.push_back(mu);
    sd.push_back(e.size() > 1 ? std::sqrt(s / (e.size() - 1)) : 0.0);
  }
  if (batch.empty()) return;
  QCustomPlot plot;
  stylePlot(plot);
  QCPAxisRect* r = plot.axisRect();
  QCPGraph* g = addScatter(r, batch, err, paletteColor(0), kDisc, 7, "", nullptr);
  g->setLineStyle(QCPGraph::lsLine);
  g->setPen(QPen(paletteColor(0), 2));
  auto* bars = new QCPErrorBars(r->axis(QCPAxis::atBottom), r->axis(QCPAxis::atLeft));
  bars->setDataPlottable(g);
  bars->setData(QVector<double>(sd.begin(), sd.end()));
  setLabels(r, "samples", "reaching error of the training reaches [mm]");
  fitRanges(r, 0.08);
  r->axis(QCPAxis::atLeft)->setRangeLower(0.0);
  addTitle(plot, "Fig. 8b mean reaching precision during training, per batch of 100 samples (no noise)");
  out.save(plot, "fig8b_training_precision",
           "Fig. 8b: mean +- sd distance of the reached equilibrium from its training target, per batch of "
           "100 samples, samples with exploration noise excluded", 900, 620);
}

/// Fig. 8c: mean stimulation per muscle over the evaluation solutions.
void meanStimulationFigure(const RunData& run, FigureWriter& out) {
  const int m = controlCount(run.grid, "u");
  if (m == 0) return;
  const std::vector<std::string> names = controlNames(run, m);
  QCustomPlot plot;
  stylePlot(plot);
  QCPAxisRect* r = plot.axisRect();
  QVector<double> keys, means;
  QSharedPointer<QCPAxisTickerText> ticker(new QCPAxisTickerText);
  for (int i = 0; i < m; ++i) {
    const auto v = run.grid.values(QString("u%1").arg(i + 1));
    double mu = 0;
    for (double x : v) mu += x / v.size();
    keys << i + 1;
    means << mu;
    ticker->addTick(i + 1, QString::fromStdString(names[i]));
  }
  auto* bars = new QCPBars(r->axis(QCPAxis::atBottom), r->axis(QCPAxis::atLeft));
  bars->setData(keys, means);
  bars->setBrush(paletteColor(0));
  bars->setPen(Qt::NoPen);
  r->axis(QCPAxis::atBottom)->setTicker(ticker);
  r->axis(QCPAxis::atBottom)->setRange(0.3, m + 0.7);
  r->axis(QCPAxis::atLeft)->setRange(0, *std::max_element(means.begin(), means.end()) * 1.2);
  setLabels(r, "muscle", "mean stimulation u (evaluation)");
  addTitle(plot, "Fig. 8c mean muscle stimulation of the learned policy on the evaluation grid");
  out.save(plot, "fig8c_mean_stimulation",
           "Fig. 8c: mean stimulation of each muscle over the evaluation grid solutions", 820, 600);
}

}  // namespace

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
  r.stiffness = readCsv(dir + "/stiffness.csv");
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
    out.note("Run " + run.dir + ": " + run.project_error + " (training targets and the arm are not drawn).");
  if (robot_panels) {
    if (!run.dataset.empty()) samplesFigure(run, out, "fig8a_samples", "Fig. 8a");
    if (!run.dataset.empty()) trainingPrecisionFigure(run, out);
    if (!run.grid.empty()) meanStimulationFigure(run, out);
    if (!run.grid.empty()) gridFigure(run, out, "fig8d_grid_reaching", "Fig. 8d", true);
    return;
  }
  if (!run.grid.empty()) gridFigure(run, out, "fig4a_grid_reaching", "Fig. 4a", false);
  circleFigure(run, out);
  if (!run.dataset.empty()) samplesFigure(run, out, "fig5a_samples", "Fig. 5a");
  if (!run.dataset.empty()) elbowFigure(run, out);
  curveFigure(run, out, "fig6a_run_error_vs_samples", "Fig. 6a (ours only)");
  stiffnessFigures(run, out);
}

}  // namespace eq::figures
