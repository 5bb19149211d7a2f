// The robot's Fig. 8b (training precision per batch of 100) and Fig. 8c (mean stimulation per
// muscle) from a run directory; Fig. 8a and 8d share the arm's samples and grid figures.
#include <QJsonArray>
#include <cmath>
#include <qcustomplot.h>

#include "app/figures/figures.h"

namespace eq::figures {
namespace {

constexpr int kDisc = QCPScatterStyle::ssDisc;

void computePrecision(const RunData& run, std::vector<double>* batch, std::vector<double>* err,
                      std::vector<double>* sd) {
  const auto x = run.dataset.values("x_m"), y = run.dataset.values("y_m");
  const auto xr = run.dataset.values("x_ref_m"), yr = run.dataset.values("y_ref_m");
  const auto noisy = run.dataset.values("noisy"), usable = run.dataset.values("usable");
  for (size_t b0 = 1; b0 < x.size(); b0 += 100) {
    std::vector<double> e;
    for (size_t i = b0; i < std::min(x.size(), b0 + 100); ++i)
      if (noisy[i] == 0 && usable[i] != 0)
        e.push_back(1e3 * std::hypot(x[i] - xr[i], y[i] - yr[i]));
    if (e.empty()) continue;
    double mu = 0, s = 0;
    for (double v : e) mu += v / e.size();
    for (double v : e) s += (v - mu) * (v - mu);
    batch->push_back(std::min(x.size() - 1, b0 + 99));
    err->push_back(mu);
    sd->push_back(e.size() > 1 ? std::sqrt(s / (e.size() - 1)) : 0.0);
  }
}

}  // namespace

/// Fig. 8b: mean reaching error of the noise-free training samples per batch of 100.
void trainingPrecisionFigure(const RunData& run, FigureWriter& out) {
  std::vector<double> batch, err, sd;
  const CsvTable table = readCsv(run.dir + "/precision_per_batch.csv");  // as `run` reports it
  if (!table.empty()) {
    batch = table.values("last_sample");
    err = table.values("mean_error_mm");
    sd = table.values("sd_error_mm");
  } else {
    computePrecision(run, &batch, &err, &sd);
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
  addTitle(plot,
           "Fig. 8b mean reaching precision during training, per batch of 100 samples (no noise)");
  out.save(plot, "fig8b_training_precision",
           "Fig. 8b: mean +- sd distance of the reached equilibrium from its training target, per "
           "batch of "
           "100 samples, samples with exploration noise excluded",
           900, 620);
}

/// Fig. 8c: mean stimulation per muscle on the evaluation grid (and over the noise-free training
/// samples where `run` wrote stimulation_per_muscle.csv).
void meanStimulationFigure(const RunData& run, FigureWriter& out) {
  QStringList names;
  std::vector<double> grid_u, train_u;
  const CsvTable table = readCsv(run.dir + "/stimulation_per_muscle.csv");
  if (!table.empty()) {
    names = table.text_column0;
    grid_u = table.values("grid_mean_u");
    train_u = table.values("training_mean_u");
  } else {
    const int m = controlCount(run.grid, "u");
    for (const std::string& n : controlNames(run, m)) names << QString::fromStdString(n);
    for (int i = 0; i < m; ++i) {
      const auto v = run.grid.values(QString("u%1").arg(i + 1));
      double mu = 0;
      for (double x : v) mu += x / v.size();
      grid_u.push_back(mu);
    }
  }
  if (grid_u.empty()) return;
  QCustomPlot plot;
  stylePlot(plot);
  QCPAxisRect* r = plot.axisRect();
  QCPLegend* legend = legendOf(plot, r, Qt::AlignTop | Qt::AlignRight);
  QSharedPointer<QCPAxisTickerText> ticker(new QCPAxisTickerText);
  QVector<double> keys;
  for (int i = 0; i < names.size(); ++i) keys << i + 1, ticker->addTick(i + 1, names[i]);
  auto* group = new QCPBarsGroup(&plot);
  double top = 0;
  int set = 0;
  for (const auto& [values, label] :
       {std::pair<const std::vector<double>*, QString>{&grid_u, "evaluation grid"},
        {&train_u, "training samples without noise"}}) {
    if (values->empty()) continue;
    auto* bars = new QCPBars(r->axis(QCPAxis::atBottom), r->axis(QCPAxis::atLeft));
    bars->setData(keys, QVector<double>(values->begin(), values->end()));
    bars->setWidth(train_u.empty() ? 0.6 : 0.38);
    bars->setBrush(paletteColor(set++));
    bars->setPen(Qt::NoPen);
    bars->setBarsGroup(group);
    bars->setName(label);
    legend->addItem(new QCPPlottableLegendItem(legend, bars));
    top = std::max(top, *std::max_element(values->begin(), values->end()));
  }
  r->axis(QCPAxis::atBottom)->setTicker(ticker);
  r->axis(QCPAxis::atBottom)->setRange(0.3, names.size() + 0.7);
  r->axis(QCPAxis::atBottom)->grid()->setVisible(false);
  r->axis(QCPAxis::atLeft)->setRange(0, top * 1.3);
  setLabels(r, "muscle", "mean stimulation u");
  addTitle(plot, "Fig. 8c mean muscle stimulation of the learned policy");
  out.save(plot, "fig8c_mean_stimulation",
           "Fig. 8c: mean stimulation of each muscle on the evaluation grid and over the "
           "noise-free training "
           "samples",
           860, 600);
}

}  // namespace eq::figures
