// The paper's figures (Driess et al. 2018, Figs. 4-8) drawn with QCustomPlot from the files that
// `equilibria run` and `equilibria compare` write, exported as PNG and PDF (works offscreen).
#pragma once

#include <QColor>
#include <QJsonObject>
#include <QString>
#include <QStringList>
#include <map>
#include <optional>
#include <vector>

#include "core/project/project.h"

class QCustomPlot;
class QCPAxis;
class QCPAxisRect;
class QCPCurve;
class QCPGraph;
class QCPLegend;

namespace eq::figures {

/// A numeric CSV file with a header row; missing file => empty table.
struct CsvTable {
  QStringList columns;
  std::vector<std::vector<double>> rows;
  QStringList text_column0;  ///< the first column as text (method names in compare CSVs)
  bool empty() const { return rows.empty(); }
  int col(const QString& name) const { return static_cast<int>(columns.indexOf(name)); }
  /// The column `name` (empty if absent).
  std::vector<double> values(const QString& name) const;
};
CsvTable readCsv(const QString& path);
QJsonObject readJson(const QString& path);

/// Saves figures as PNG and PDF into one directory and writes index.html and README.md.
class FigureWriter {
 public:
  explicit FigureWriter(QString dir) : dir_(std::move(dir)) {}
  /// Lays the plot out at width x height pixels, applies equal axis scales on the listed axis
  /// rects, saves name.png and name.pdf, and remembers the one-line caption.
  void save(QCustomPlot& plot, const QString& name, const QString& caption, int width = 900,
            int height = 680, const std::vector<QCPAxisRect*>& equal_aspect = {});
  /// A note for the index (e.g. what is missing and how to make it).
  void note(const QString& text) { notes_ << text; }
  void writeIndex(const QString& title) const;
  int count() const { return static_cast<int>(files_.size()); }
  const QStringList& notes() const { return notes_; }

 private:
  QString dir_;
  std::vector<std::pair<QString, QString>> files_;  // name, caption
  QStringList notes_;
};

/// Colours of the tab10 palette by index (0 blue: reference, 1 orange: measured).
QColor paletteColor(int i);
/// A fresh plot with the common style (fonts, grid, white background, no automatic legend).
void stylePlot(QCustomPlot& plot);
void styleAxisRect(QCPAxisRect* rect);
/// Inserts a bold title row above a single-panel plot.
void addTitle(QCustomPlot& plot, const QString& text);
/// A title above a rows x cols grid of styled panels (row-major); panel 0 is plot.axisRect().
std::vector<QCPAxisRect*> makePanels(QCustomPlot& plot, int rows, int cols, const QString& title);
void setLabels(QCPAxisRect* rect, const QString& x_label, const QString& y_label);
/// The legend inside `rect` (the plot's own legend for the main rect), created on first use.
QCPLegend* legendOf(QCustomPlot& plot, QCPAxisRect* rect, Qt::Alignment where);
/// Markers only (no line); added to `legend` if `name` is not empty and legend is not null.
QCPGraph* addScatter(QCPAxisRect* rect, const std::vector<double>& x, const std::vector<double>& y,
                     const QColor& color, int shape, double size, const QString& name,
                     QCPLegend* legend);
/// A parametric polyline (any x order).
QCPCurve* addCurve(QCPAxisRect* rect, const std::vector<double>& x, const std::vector<double>& y,
                   const QPen& pen, const QString& name, QCPLegend* legend);
/// Grid reaching: reference targets (blue circles) vs reached (orange), joined by grey lines.
void drawReaching(QCustomPlot& plot, QCPAxisRect* rect, const CsvTable& grid, QCPLegend* legend);
/// A logarithmic axis with decade ticks.
void setLogAxis(QCPAxis* axis);
/// Axis ranges around the data of the rect's plottables, widened by `margin` of each span.
void fitRanges(QCPAxisRect* rect, double margin = 0.06);

/// What a run directory (`equilibria run --out DIR`) holds.
struct RunData {
  QString dir;
  QJsonObject report;
  CsvTable dataset, grid, curve, circle, circle_static, stiffness;
  CsvTable tracking_circle, circle_durations;  ///< beyond the paper (tracking mode)
  std::optional<Project> project;              ///< trained-project.json, if present and loadable
  QString project_error;
};
RunData loadRun(const QString& dir);
/// Figs. 4a, 4b, 5a, 5b, 6a (this run's curve), 7a, 7b; or, with robot_panels, Fig. 8a-d.
/// Figures whose data are missing are skipped with a note.
void runFigures(const RunData& run, FigureWriter& out, bool robot_panels);

/// Parts of runFigures, one file each.
void stiffnessFigures(const RunData& run, FigureWriter& out);
void trainingPrecisionFigure(const RunData& run, FigureWriter& out);
void meanStimulationFigure(const RunData& run, FigureWriter& out);
/// Beyond the paper: circle error vs circle duration, static and tracking mode, and the
/// tracking circle's path.
void trackingFigures(const RunData& run, FigureWriter& out);
/// The run's control names (from its trained project), or u1..um.
std::vector<std::string> controlNames(const RunData& run, int m);
/// Number of columns prefix1, prefix2, ... in a table.
int controlCount(const CsvTable& t, const QString& prefix);

/// What a compare directory (`equilibria compare --out DIR`) holds.
struct CompareData {
  QString dir;
  QJsonObject report;
};
/// Figs. 6a and 6b, and per-method panels (grid reaching, elbow stimulation) from the first seed.
void compareFigures(const CompareData& cmp, FigureWriter& out);

}  // namespace eq::figures
