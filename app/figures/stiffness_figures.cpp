// Fig. 7a (stiffness ellipses) and Fig. 7b (stimulation and muscle force vs nullspace
// projections, eq. 14) from a run's report.json and stiffness.csv.
#include <QJsonArray>
#include <cmath>
#include <qcustomplot.h>

#include "app/figures/figures.h"
#include "core/eval/paper_results.h"

namespace eq::figures {

void stiffnessFigures(const RunData& run, FigureWriter& out) {
  const QJsonObject fb = run.report.value("stiffness_with_feedback").toObject();
  const QJsonObject nofb = run.report.value("stiffness_without_feedback").toObject();
  const QJsonArray ellipses = fb.value("ellipses").toArray();
  if (!fb.value("ok").toBool() || ellipses.isEmpty()) {
    out.note(
        "Figs. 7a/7b skipped: the run has no stiffness evaluation (evaluation.stiffness_enabled).");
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
               QString("%1 (%2 projections): %3 / %4 N/m")
                   .arg(label)
                   .arg(k)
                   .arg(ev.at(1).toDouble(), 0, 'f', 0)
                   .arg(ev.at(0).toDouble(), 0, 'f', 0),
               legend);
    }
    setLabels(r, "force per unit displacement, x [N/m]", "force per unit displacement, y [N/m]");
    fitRanges(r, 0.08);
    const QJsonArray xr = run.project ? QJsonArray{run.project->evaluation.stiffness.x_ref_m.x(),
                                                   run.project->evaluation.stiffness.x_ref_m.y()}
                                      : QJsonArray{0.5, 0.0};
    addTitle(plot, QString("Fig. 7a hand stiffness ellipses at x = (%1, %2) m")
                       .arg(xr.at(0).toDouble(), 0, 'f', 2)
                       .arg(xr.at(1).toDouble(), 0, 'f', 2));
    QStringList ks;
    for (const QJsonValue& v : ellipses)
      ks << QString::number(v.toObject().value("projections").toInt());
    out.save(plot, "fig7a_stiffness_ellipses",
             QString("Fig. 7a: measured hand stiffness K d for unit displacements d (major / minor "
                     "eigenvalue "
                     "in the legend) after %1 nullspace projections (eq. 14)")
                 .arg(ks.join(" / ")),
             860, 800, {r});
  }
  // 7b: stimulation and muscle force vs projections (with feedback)
  const int m = controlCount(run.stiffness, "u");
  if (m == 0) return;
  const std::vector<std::string> names = controlNames(run, m);
  QCustomPlot plot;
  stylePlot(plot);
  const QJsonArray d1 = fb.value("final_drift_mm").toArray(),
                   d0 = nofb.value("final_drift_mm").toArray();
  const std::vector<QCPAxisRect*> panels =
      makePanels(plot, 2, 1,
                 QString("Fig. 7b stimulation and muscle force vs nullspace projections (eq. 14)\n"
                         "final hand drift (x, y): %1, %2 mm with feedback; %3, %4 mm without")
                     .arg(d1.at(0).toDouble(), 0, 'f', 1)
                     .arg(d1.at(1).toDouble(), 0, 'f', 1)
                     .arg(d0.at(0).toDouble(), 0, 'f', 1)
                     .arg(d0.at(1).toDouble(), 0, 'f', 1));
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
    addCurve(panels[0], k, u[i], QPen(paletteColor(i), 2), QString::fromStdString(names[i]),
             legend);
    addCurve(panels[1], k, f[i], QPen(paletteColor(i), 2), "", nullptr);
  }
  setLabels(panels[0], "nullspace projections", "stimulation u");
  setLabels(panels[1], "nullspace projections", "muscle force [N]");
  for (QCPAxisRect* r : panels) fitRanges(r, 0.05), r->axis(QCPAxis::atLeft)->setRangeLower(0.0);
  panels[0]
      ->axis(QCPAxis::atLeft)
      ->setRangeUpper(panels[0]->axis(QCPAxis::atLeft)->range().upper * 1.25);
  out.save(plot, "fig7b_stimulation_force",
           QString("Fig. 7b: muscle stimulations (top) and forces (bottom) over %5 nullspace "
                   "projections with "
                   "feedback; final hand drift %1, %2 mm (paper: %6, %7 mm; without feedback %8, "
                   "%9 mm, here "
                   "%3, %4 mm)")
               .arg(d1.at(0).toDouble(), 0, 'f', 1)
               .arg(d1.at(1).toDouble(), 0, 'f', 1)
               .arg(d0.at(0).toDouble(), 0, 'f', 1)
               .arg(d0.at(1).toDouble(), 0, 'f', 1)
               .arg(k.empty() ? 0 : static_cast<int>(k.back()))
               .arg(paper::kDriftWithFeedbackMm[0])
               .arg(paper::kDriftWithFeedbackMm[1])
               .arg(paper::kDriftWithoutFeedbackMm[0])
               .arg(paper::kDriftWithoutFeedbackMm[1]),
           900, 860);
}

}  // namespace eq::figures
