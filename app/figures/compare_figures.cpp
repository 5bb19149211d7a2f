// Figures of a compare directory: Fig. 6a (error vs samples per method), Fig. 6b (accuracy and
// stimulation per method after the full budget), and per-method panels from the first seed.
#include <QJsonArray>
#include <cmath>
#include <map>
#include <qcustomplot.h>

#include "app/figures/figures.h"
#include "core/eval/paper_results.h"
#include "core/learn/baselines.h"

namespace eq::figures {
namespace {

/// Colour of a method: its index in the paper's order, so that ours is always blue.
QColor methodColor(const QString& name) {
  const auto& all = allMethods();
  for (size_t i = 0; i < all.size(); ++i)
    if (QString::fromStdString(all[i].name) == name) return paletteColor(static_cast<int>(i));
  return paletteColor(7);
}

double meanOf(const QJsonArray& a) {
  double s = 0;
  for (const QJsonValue& v : a) s += v.toDouble();
  return a.isEmpty() ? NAN : s / a.size();
}
double sdOf(const QJsonArray& a) {
  if (a.size() < 2) return 0.0;
  const double mu = meanOf(a);
  double s = 0;
  for (const QJsonValue& v : a) s += (v.toDouble() - mu) * (v.toDouble() - mu);
  return std::sqrt(s / (a.size() - 1));
}

struct MethodCurve {
  QString name, label;
  std::vector<double> samples, mean, sd;
};

/// Mean and sd over seeds of each method's grid error at each evaluated sample count.
std::vector<MethodCurve> curves(const QJsonObject& report) {
  std::vector<MethodCurve> out;
  for (const QJsonValue& sv : report.value("summary").toArray()) {
    const QJsonObject s = sv.toObject();
    MethodCurve c;
    c.name = s.value("method").toString();
    c.label = s.value("label").toString();
    std::map<int, std::vector<double>> at;
    for (const QJsonValue& rv : report.value("runs").toArray()) {
      const QJsonObject r = rv.toObject();
      if (r.value("method").toString() != c.name || !r.value("ok").toBool()) continue;
      for (const QJsonValue& pv : r.value("error_vs_samples").toArray())
        at[pv.toObject().value("samples").toInt()].push_back(
            pv.toObject().value("mean_error_mm").toDouble());
    }
    for (const auto& [n, v] : at) {
      QJsonArray a;
      for (double x : v) a.append(x);
      c.samples.push_back(n);
      c.mean.push_back(meanOf(a));
      c.sd.push_back(sdOf(a));
    }
    if (!c.samples.empty()) out.push_back(c);
  }
  return out;
}

void errorCurvesFigure(const CompareData& cmp, FigureWriter& out) {
  const std::vector<MethodCurve> cs = curves(cmp.report);
  if (cs.empty()) return;
  const int seeds = cmp.report.value("seeds").toArray().size();
  QCustomPlot plot;
  stylePlot(plot);
  QCPAxisRect* r = plot.axisRect();
  QCPLegend* legend = legendOf(plot, r, Qt::AlignTop | Qt::AlignRight);
  double lo = 1e9, hi = 0, n_max = 0;
  for (const MethodCurve& c : cs) {
    const QColor col = methodColor(c.name);
    if (seeds > 1) {  // a band of +- 1 sd over seeds
      std::vector<double> up, dn;
      for (size_t i = 0; i < c.mean.size(); ++i)
        up.push_back(c.mean[i] + c.sd[i]),
            dn.push_back(std::max(c.mean[i] - c.sd[i], 0.3 * c.mean[i]));
      QCPGraph* gu = addScatter(r, c.samples, up, col, QCPScatterStyle::ssNone, 0, "", nullptr);
      QCPGraph* gd = addScatter(r, c.samples, dn, col, QCPScatterStyle::ssNone, 0, "", nullptr);
      for (QCPGraph* g : {gu, gd}) g->setLineStyle(QCPGraph::lsLine), g->setPen(Qt::NoPen);
      gu->setBrush(QColor(col.red(), col.green(), col.blue(), 45));
      gu->setChannelFillGraph(gd);
      for (double v : dn) lo = std::min(lo, v);
      for (double v : up) hi = std::max(hi, v);
    }
    QCPGraph* g =
        addScatter(r, c.samples, c.mean, col, QCPScatterStyle::ssDisc, 6, c.label, legend);
    g->setLineStyle(QCPGraph::lsLine);
    g->setPen(QPen(col, 2.2));
    for (double v : c.mean) lo = std::min(lo, v), hi = std::max(hi, v);
    n_max = std::max(n_max, c.samples.back());
  }
  // the paper's values after 1200 samples (Sec. V-A), as open squares
  if (n_max >= paper::kBudgetSamples) {
    const std::vector<std::pair<QString, double>> paper_values{
        {"ours", paper::kGridMeanErrorMm},
        {"uniform", paper::kUniformMeanErrorMm},
        {"lambda0", paper::kLambda0MeanErrorMm}};
    bool first = true;
    for (const auto& [name, v] : paper_values) {
      bool present = false;
      for (const MethodCurve& c : cs) present = present || c.name == name;
      if (!present) continue;
      QCPGraph* g = addScatter(r, {1200.0}, {v}, methodColor(name), QCPScatterStyle::ssSquare, 11,
                               first ? "paper, after 1200 samples" : "", first ? legend : nullptr);
      g->setScatterStyle(
          QCPScatterStyle(QCPScatterStyle::ssSquare, QPen(methodColor(name), 2), Qt::NoBrush, 12));
      lo = std::min(lo, v), hi = std::max(hi, v);
      first = false;
    }
  }
  setLabels(r, "samples", "grid error [mm] (log scale)");
  setLogAxis(r->axis(QCPAxis::atLeft));
  r->axis(QCPAxis::atLeft)->setRange(lo / 1.6, hi * 1.6);
  r->axis(QCPAxis::atBottom)->setRange(0, n_max * 1.04);
  addTitle(plot, QString("Fig. 6a evolution of the evaluation error (%1 seed%2%3)")
                     .arg(seeds)
                     .arg(seeds > 1 ? "s" : "")
                     .arg(seeds > 1 ? ", mean +- sd" : ""));
  out.save(plot, "fig6a_error_vs_samples",
           QString("Fig. 6a: grid error vs samples for every method (mean over %1 seed(s), band +- "
                   "sd), with the "
                   "paper's values after 1200 samples")
               .arg(seeds),
           960, 680);
}

void barsFigure(const CompareData& cmp, FigureWriter& out) {
  const QJsonArray summary = cmp.report.value("summary").toArray();
  if (summary.isEmpty()) return;
  QCustomPlot plot;
  stylePlot(plot);
  const int budget = cmp.report.value("samples").toInt();
  const std::vector<QCPAxisRect*> panels = makePanels(
      plot, 1, 2,
      QString("Fig. 6b comparison after %1 samples (mean +- sd over seeds)").arg(budget));
  QSharedPointer<QCPAxisTickerText> ticker(new QCPAxisTickerText);
  double e_hi = 0, s_hi = 0;
  int k = 0;
  for (const QJsonValue& v : summary) {
    const QJsonObject s = v.toObject();
    if (s.value("runs").toInt() == 0) continue;
    ++k;
    const QString name = s.value("method").toString();
    QString tick = s.value("label").toString();
    if (tick.contains(", ") || tick.contains(" ("))
      tick.replace(", ", ",\n").replace(" (", "\n(");
    else
      tick.replace(tick.indexOf(' '), tick.contains(' ') ? 1 : 0, "\n");
    ticker->addTick(k, tick);
    const QJsonArray err = s.value("error_mm").toArray(),
                     stim = s.value("mean_stimulation").toArray();
    const double values[2] = {meanOf(err), meanOf(stim)}, sds[2] = {sdOf(err), sdOf(stim)};
    for (int p = 0; p < 2; ++p) {
      QCPAxisRect* r = panels[p];
      auto* bars = new QCPBars(r->axis(QCPAxis::atBottom), r->axis(QCPAxis::atLeft));
      // QCPBars draws from the base value to base + value; on the log axis the base is 0.1 mm
      const double base = p == 0 ? 0.1 : 0.0;
      bars->setBaseValue(base);
      bars->setData({double(k)}, {values[p] - base});
      bars->setWidth(0.65);
      bars->setBrush(methodColor(name));
      bars->setPen(Qt::NoPen);
      auto* eb = new QCPErrorBars(r->axis(QCPAxis::atBottom), r->axis(QCPAxis::atLeft));
      eb->setDataPlottable(bars);
      eb->setData({sds[p]});
      eb->setPen(QPen(Qt::black, 1.5));
      auto* label = new QCPItemText(&plot);
      label->setClipToAxisRect(false);
      label->position->setAxes(r->axis(QCPAxis::atBottom), r->axis(QCPAxis::atLeft));
      label->position->setCoords(k,
                                 p == 0 ? (values[p] + sds[p]) * 1.12 : values[p] + sds[p] + 0.01);
      label->setPositionAlignment(Qt::AlignHCenter | Qt::AlignBottom);
      label->setText(p == 0 ? QString::number(values[p], 'f', values[p] < 10 ? 2 : 1)
                            : QString::number(values[p], 'f', 3));
      label->setFont(QFont("DejaVu Sans", 9));
    }
    e_hi = std::max(e_hi, values[0] + sds[0]);
    s_hi = std::max(s_hi, values[1] + sds[1]);
  }
  for (QCPAxisRect* r : panels) {
    r->axis(QCPAxis::atBottom)->setTicker(ticker);
    r->axis(QCPAxis::atBottom)->setRange(0.4, k + 0.6);
    r->axis(QCPAxis::atBottom)->setTickLabelFont(QFont("DejaVu Sans", 8));
    r->axis(QCPAxis::atBottom)->grid()->setVisible(false);
  }
  setLogAxis(panels[0]->axis(QCPAxis::atLeft));
  panels[0]->axis(QCPAxis::atLeft)->setRange(0.1, e_hi * 2.5);  // the bars' base
  panels[1]->axis(QCPAxis::atLeft)->setRange(0, s_hi * 1.2);
  setLabels(panels[0], "", "grid error [mm] (log scale)");
  setLabels(panels[1], "", "mean stimulation u");
  out.save(
      plot, "fig6b_accuracy_stimulation",
      QString(
          "Fig. 6b: grid error (left, log scale) and mean stimulation of the solutions (right) per "
          "method after %1 samples; bars +- sd over seeds")
          .arg(budget),
      1200, 640);
}

/// One panel per method from its first seed's files: grid reaching or elbow stimulation.
void perMethodFigure(const CompareData& cmp, FigureWriter& out, bool elbow) {
  std::vector<std::pair<QString, QString>> runs;  // label, dir
  QStringList seen;
  int first_seed = 0;
  for (const QJsonValue& sv : cmp.report.value("summary").toArray()) {
    const QString name = sv.toObject().value("method").toString();
    for (const QJsonValue& rv : cmp.report.value("runs").toArray()) {
      const QJsonObject r = rv.toObject();
      if (r.value("method").toString() != name || !r.value("ok").toBool() || seen.contains(name))
        continue;
      seen << name;
      runs.emplace_back(sv.toObject().value("label").toString(),
                        cmp.dir + "/" + r.value("dir").toString());
      first_seed = r.value("seed").toInt();
    }
  }
  if (runs.empty()) return;
  const int cols = std::min<int>(3, static_cast<int>(runs.size()));
  const int rows = (static_cast<int>(runs.size()) + cols - 1) / cols;
  QCustomPlot plot;
  stylePlot(plot);
  const std::vector<QCPAxisRect*> panels = makePanels(
      plot, rows, cols,
      elbow
          ? QString(
                "Elbow flexor (u1) vs extensor (u2) stimulation in each method's dataset (seed %1)")
                .arg(first_seed)
          : QString("Grid reaching after the full budget, reference (blue) vs reached (orange), "
                    "seed %1")
                .arg(first_seed));
  std::vector<QCPAxisRect*> equal;
  for (size_t i = 0; i < runs.size(); ++i) {
    QCPAxisRect* r = panels[i];
    if (elbow) {
      const CsvTable d = readCsv(runs[i].second + "/dataset.csv");
      const auto u1 = d.values("u1"), u2 = d.values("u2");
      int zero = 0;
      for (size_t j = 0; j < u1.size(); ++j) zero += (u1[j] < 1e-3 || u2[j] < 1e-3) ? 1 : 0;
      addScatter(r, u1, u2, paletteColor(0), QCPScatterStyle::ssDisc, 3, "", nullptr);
      setLabels(r, "u1 (EF)", "u2 (EE)");
      r->axis(QCPAxis::atBottom)->setRange(-0.02, 1.0);
      r->axis(QCPAxis::atLeft)->setRange(-0.02, 1.0);
      r->axis(QCPAxis::atTop)->setVisible(true);
      r->axis(QCPAxis::atTop)->setTicks(false);
      r->axis(QCPAxis::atTop)
          ->setLabel(runs[i].first + QString(": %1 with u1 or u2 = 0").arg(zero));
      equal.push_back(r);
    } else {
      const CsvTable g = readCsv(runs[i].second + "/grid.csv");
      drawReaching(plot, r, g, nullptr);
      double e = 0;
      for (double v : g.values("error_mm")) e += v / std::max<size_t>(1, g.rows.size());
      setLabels(r, "hand x [m]", "hand y [m]");
      fitRanges(r, 0.08);
      r->axis(QCPAxis::atTop)->setVisible(true);
      r->axis(QCPAxis::atTop)->setTicks(false);
      r->axis(QCPAxis::atTop)->setLabel(runs[i].first + QString(": %1 mm").arg(e, 0, 'f', 1));
      equal.push_back(r);
    }
    r->axis(QCPAxis::atTop)->setLabelFont(QFont("DejaVu Sans", 9, QFont::Bold));
  }
  // a shared range on the grid panels, so that the methods compare at one scale
  if (!elbow) {
    QCPRange xr = panels[0]->axis(QCPAxis::atBottom)->range(),
             yr = panels[0]->axis(QCPAxis::atLeft)->range();
    for (size_t i = 1; i < runs.size(); ++i) {
      xr.expand(panels[i]->axis(QCPAxis::atBottom)->range());
      yr.expand(panels[i]->axis(QCPAxis::atLeft)->range());
    }
    for (size_t i = 0; i < runs.size(); ++i)
      panels[i]->axis(QCPAxis::atBottom)->setRange(xr),
          panels[i]->axis(QCPAxis::atLeft)->setRange(yr);
  }
  for (size_t i = runs.size(); i < panels.size(); ++i) panels[i]->setVisible(false);
  if (elbow)
    out.save(plot, "fig5b_elbow_stimulation_per_method",
             QString("Elbow flexor vs extensor stimulation in each method's dataset (first seed); "
                     "points on the axes are samples with a zero component (paper: %1 of %2 for "
                     "lambda = 0, %3 for lambda = 1)")
                 .arg(paper::kLambda0DatasetZeroSamples)
                 .arg(paper::kBudgetSamples)
                 .arg(paper::kOursDatasetZeroSamples),
             400 * cols, 370 * rows + 40, equal);
  else
    out.save(plot, "fig6c_grid_reaching_per_method",
             "Grid reaching of every method after the full budget (first seed), one scale for all "
             "panels",
             400 * cols, 370 * rows + 40, equal);
}

}  // namespace

void compareFigures(const CompareData& cmp, FigureWriter& out) {
  errorCurvesFigure(cmp, out);
  barsFigure(cmp, out);
  perMethodFigure(cmp, out, false);
  perMethodFigure(cmp, out, true);
}

}  // namespace eq::figures
