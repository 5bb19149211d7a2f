// Beyond the paper (issue 13): the circle's error against its duration for the paper's static
// mode and the tracking mode, and the tracking circle's hand path.
#include <QJsonArray>
#include <cmath>
#include <qcustomplot.h>

#include "app/figures/figures.h"
#include "core/eval/paper_results.h"

namespace eq::figures {

void trackingFigures(const RunData& run, FigureWriter& out) {
  const CsvTable& d = run.circle_durations;
  if (d.empty()) {
    out.note(
        "Circle error vs duration skipped: the run has no tracking evaluation "
        "(evaluation.tracking.enabled).");
    return;
  }
  {
    QCustomPlot plot;
    stylePlot(plot);
    QCPAxisRect* r = plot.axisRect();
    QCPLegend* legend = legendOf(plot, r, Qt::AlignTop | Qt::AlignRight);
    const auto t = d.values("duration_s");
    const auto s = d.values("static_mean_path_error_mm");
    const auto k = d.values("tracking_mean_path_error_mm");
    for (const auto& [values, name, colour] :
         {std::tuple{s, QString("static policy (the paper's mode)"), 0},
          std::tuple{k, QString("tracking mode (lead, feedback)"), 1}}) {
      QCPGraph* g =
          addScatter(r, t, values, paletteColor(colour), QCPScatterStyle::ssDisc, 8, name, legend);
      g->setLineStyle(QCPGraph::lsLine);
      g->setPen(QPen(paletteColor(colour), 2));
    }
    addScatter(r, {5.0}, {paper::kCircleErrorMm}, QColor(80, 80, 80), QCPScatterStyle::ssSquare, 10,
               "paper, static, 5 s", legend);
    setLabels(r, "circle duration [s] (log scale)",
              "mean distance from the circle [mm] (log scale)");
    setLogAxis(r->axis(QCPAxis::atBottom));
    setLogAxis(r->axis(QCPAxis::atLeft));
    double lo = paper::kCircleErrorMm, hi = paper::kCircleErrorMm;
    for (double v : s) lo = std::min(lo, v), hi = std::max(hi, v);
    for (double v : k) lo = std::min(lo, v), hi = std::max(hi, v);
    r->axis(QCPAxis::atLeft)->setRange(std::max(lo, 1e-3) / 1.5, hi * 1.5);
    r->axis(QCPAxis::atBottom)->setRange(t.front() / 1.3, t.back() * 1.3);
    addTitle(plot, "Circle error vs duration: static policy and tracking mode");
    out.save(
        plot, "circle_error_vs_duration",
        "Beyond the paper: mean distance of the hand from the circle for circles of 1 to 20 s, "
        "the paper's static policy (blue) and the tracking mode (orange: phase lead from the "
        "arm's step response and eq. 8 feedback at 50 Hz)",
        900, 640);
  }
  if (run.tracking_circle.empty()) return;
  QCustomPlot plot;
  stylePlot(plot);
  QCPAxisRect* r = plot.axisRect();
  QCPLegend* legend = legendOf(plot, r, Qt::AlignBottom | Qt::AlignLeft);
  const CsvTable& c = run.tracking_circle;
  addCurve(r, c.values("x_ref_m"), c.values("y_ref_m"),
           QPen(QColor(120, 120, 120), 1, Qt::DashLine), "reference circle", legend);
  if (!run.circle.empty())
    addCurve(r, run.circle.values("x_m"), run.circle.values("y_m"), QPen(paletteColor(0), 1.5),
             "static policy", legend);
  addCurve(r, c.values("x_m"), c.values("y_m"), QPen(paletteColor(1), 2), "tracking mode", legend);
  setLabels(r, "hand x [m]", "hand y [m]");
  fitRanges(r, 0.4);
  const QJsonObject tr = run.report.value("tracking").toObject();
  addTitle(plot,
           QString("Circle in %1 s: static %2 mm, tracking %3 mm from the circle")
               .arg(tr.value("duration_s").toDouble())
               .arg(run.report.value("circle").toObject().value("mean_path_error_mm").toDouble(), 0,
                    'f', 1)
               .arg(tr.value("mean_path_error_mm").toDouble(), 0, 'f', 1));
  out.save(plot, "tracking_circle",
           "Beyond the paper: the hand on the circle with the static policy (blue, the paper's "
           "Fig. 4b) and with the tracking mode (orange)",
           900, 760, {r});
}

}  // namespace eq::figures
