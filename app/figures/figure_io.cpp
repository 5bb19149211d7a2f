// CSV/JSON reading, common plot style, and PNG/PDF export with an index page.
#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QJsonDocument>
#include <QTextStream>
#include <qcustomplot.h>
#include <stdexcept>

#include "app/figures/figures.h"
#include "core/project/atomic_file.h"

namespace eq::figures {

std::vector<double> CsvTable::values(const QString& name) const {
  const int c = col(name);
  std::vector<double> v;
  if (c < 0) return v;
  for (const auto& r : rows) v.push_back(c < static_cast<int>(r.size()) ? r[c] : NAN);
  return v;
}

CsvTable readCsv(const QString& path) {
  CsvTable t;
  QFile f(path);
  if (!f.open(QIODevice::ReadOnly | QIODevice::Text)) return t;
  QTextStream in(&f);
  if (in.atEnd()) return t;
  t.columns = in.readLine().trimmed().split(',');
  while (!in.atEnd()) {
    const QString line = in.readLine().trimmed();
    if (line.isEmpty()) continue;
    const QStringList parts = line.split(',');
    std::vector<double> row;
    for (const QString& p : parts) {
      bool ok = false;
      const double v = p.toDouble(&ok);
      row.push_back(ok ? v : NAN);
    }
    t.text_column0 << parts.value(0);
    t.rows.push_back(std::move(row));
  }
  return t;
}

QJsonObject readJson(const QString& path) {
  QFile f(path);
  if (!f.open(QIODevice::ReadOnly)) return {};
  return QJsonDocument::fromJson(f.readAll()).object();
}

QColor paletteColor(int i) {
  static const QColor kTab10[] = {
      QColor(31, 119, 180),  QColor(255, 127, 14), QColor(44, 160, 44),   QColor(214, 39, 40),
      QColor(148, 103, 189), QColor(140, 86, 75),  QColor(227, 119, 194), QColor(127, 127, 127),
      QColor(188, 189, 34),  QColor(23, 190, 207)};
  return kTab10[((i % 10) + 10) % 10];
}

void styleAxisRect(QCPAxisRect* rect) {
  QFont label("DejaVu Sans", 11), ticks("DejaVu Sans", 10);
  for (QCPAxis* a : rect->axes()) {
    a->setLabelFont(label);
    a->setTickLabelFont(ticks);
    a->grid()->setPen(QPen(QColor(220, 220, 220), 1, Qt::DotLine));
    a->grid()->setSubGridVisible(false);
  }
}

namespace {
void styleLegend(QCPLegend* l) {
  l->setFont(QFont("DejaVu Sans", 10));
  l->setBrush(QColor(255, 255, 255, 230));
  l->setBorderPen(QPen(QColor(180, 180, 180)));
}
}  // namespace

void stylePlot(QCustomPlot& plot) {
  plot.setBackground(Qt::white);
  plot.setAntialiasedElements(QCP::aeAll);
  plot.setAutoAddPlottableToLegend(false);
  styleAxisRect(plot.axisRect());
  styleLegend(plot.legend);
}

void addTitle(QCustomPlot& plot, const QString& text) {
  plot.plotLayout()->insertRow(0);
  plot.plotLayout()->addElement(
      0, 0, new QCPTextElement(&plot, text, QFont("DejaVu Sans", 12, QFont::Bold)));
}

std::vector<QCPAxisRect*> makePanels(QCustomPlot& plot, int rows, int cols, const QString& title) {
  // row 0: the title; row 1: a grid of panels, the first of which is the plot's own axis rect
  QCPAxisRect* main = plot.axisRect();
  plot.plotLayout()->take(main);
  plot.plotLayout()->simplify();
  auto* grid = new QCPLayoutGrid;
  plot.plotLayout()->addElement(
      0, 0, new QCPTextElement(&plot, title, QFont("DejaVu Sans", 12, QFont::Bold)));
  plot.plotLayout()->addElement(1, 0, grid);
  // panels of one column share left/right margins, of one row top/bottom, so that axes line up
  std::vector<QCPMarginGroup*> col_groups, row_groups;
  for (int c = 0; c < cols; ++c) col_groups.push_back(new QCPMarginGroup(&plot));
  for (int r = 0; r < rows; ++r) row_groups.push_back(new QCPMarginGroup(&plot));
  std::vector<QCPAxisRect*> panels;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      QCPAxisRect* rect = panels.empty() ? main : new QCPAxisRect(&plot);
      grid->addElement(r, c, rect);
      styleAxisRect(rect);
      rect->setMarginGroup(QCP::msLeft | QCP::msRight, col_groups[c]);
      rect->setMarginGroup(QCP::msTop | QCP::msBottom, row_groups[r]);
      panels.push_back(rect);
    }
  return panels;
}

void setLabels(QCPAxisRect* rect, const QString& x_label, const QString& y_label) {
  rect->axis(QCPAxis::atBottom)->setLabel(x_label);
  rect->axis(QCPAxis::atLeft)->setLabel(y_label);
}

QCPLegend* legendOf(QCustomPlot& plot, QCPAxisRect* rect, Qt::Alignment where) {
  QCPLegend* legend = nullptr;
  if (rect == plot.axisRect() && plot.legend) {
    legend = plot.legend;
  } else {
    for (int i = 0; i < rect->insetLayout()->elementCount(); ++i)
      if (auto* l = qobject_cast<QCPLegend*>(rect->insetLayout()->elementAt(i))) legend = l;
    if (!legend) {
      legend = new QCPLegend;
      rect->insetLayout()->addElement(legend, where);
      legend->setLayer("legend");
      styleLegend(legend);
    }
  }
  legend->setVisible(true);
  for (int i = 0; i < rect->insetLayout()->elementCount(); ++i)
    if (rect->insetLayout()->elementAt(i) == legend)
      rect->insetLayout()->setInsetAlignment(i, where);
  return legend;
}

QCPGraph* addScatter(QCPAxisRect* rect, const std::vector<double>& x, const std::vector<double>& y,
                     const QColor& color, int shape, double size, const QString& name,
                     QCPLegend* legend) {
  QCPGraph* g =
      rect->parentPlot()->addGraph(rect->axis(QCPAxis::atBottom), rect->axis(QCPAxis::atLeft));
  g->setData(QVector<double>(x.begin(), x.end()), QVector<double>(y.begin(), y.end()), false);
  g->setLineStyle(QCPGraph::lsNone);
  const auto s = static_cast<QCPScatterStyle::ScatterShape>(shape);
  const bool filled = s == QCPScatterStyle::ssDisc || s == QCPScatterStyle::ssSquare ||
                      s == QCPScatterStyle::ssDiamond || s == QCPScatterStyle::ssTriangle;
  g->setScatterStyle(
      QCPScatterStyle(s, QPen(color, 1.5), filled ? QBrush(color) : Qt::NoBrush, size));
  g->setName(name);
  if (legend && !name.isEmpty()) legend->addItem(new QCPPlottableLegendItem(legend, g));
  return g;
}

QCPCurve* addCurve(QCPAxisRect* rect, const std::vector<double>& x, const std::vector<double>& y,
                   const QPen& pen, const QString& name, QCPLegend* legend) {
  auto* c = new QCPCurve(rect->axis(QCPAxis::atBottom), rect->axis(QCPAxis::atLeft));
  c->setData(QVector<double>(x.begin(), x.end()), QVector<double>(y.begin(), y.end()));
  c->setPen(pen);
  c->setName(name);
  if (legend && !name.isEmpty()) legend->addItem(new QCPPlottableLegendItem(legend, c));
  return c;
}

void fitRanges(QCPAxisRect* rect, double margin) {
  QCPAxis* x = rect->axis(QCPAxis::atBottom);
  QCPAxis* y = rect->axis(QCPAxis::atLeft);
  bool first = true;
  for (QCPAbstractPlottable* p : rect->plottables()) {
    bool ok = false;
    const QCPRange kx = p->getKeyRange(ok);
    if (!ok) continue;
    const QCPRange ky = p->getValueRange(ok);
    if (!ok) continue;
    if (first) {
      x->setRange(kx);
      y->setRange(ky);
      first = false;
    } else {
      x->setRange(qMin(x->range().lower, kx.lower), qMax(x->range().upper, kx.upper));
      y->setRange(qMin(y->range().lower, ky.lower), qMax(y->range().upper, ky.upper));
    }
  }
  for (QCPAxis* a : {x, y}) {
    double span = a->range().size();
    if (span <= 0) span = 1e-3;
    a->setRange(a->range().lower - margin * span, a->range().upper + margin * span);
  }
}

void FigureWriter::save(QCustomPlot& plot, const QString& name, const QString& caption, int width,
                        int height, const std::vector<QCPAxisRect*>& equal_aspect) {
  // a hidden widget gets no resize event: lay out on an explicit viewport of the output size
  plot.resize(width, height);
  plot.setViewport(QRect(0, 0, width, height));
  plot.replot(QCustomPlot::rpImmediateRefresh);
  // equal scales: widen whichever axis is too tight so that 1 m is as long on x as on y (twice:
  // new tick labels may change the rect's size)
  for (int pass = 0; pass < 2 && !equal_aspect.empty(); ++pass) {
    for (QCPAxisRect* r : equal_aspect) {
      QCPAxis* x = r->axis(QCPAxis::atBottom);
      QCPAxis* y = r->axis(QCPAxis::atLeft);
      const double w = std::max(1, r->width()), h = std::max(1, r->height());
      const double sx = x->range().size() / w, sy = y->range().size() / h;
      if (sx > sy)
        y->setRange(y->range().center() - 0.5 * sx * h, y->range().center() + 0.5 * sx * h);
      else
        x->setRange(x->range().center() - 0.5 * sy * w, x->range().center() + 0.5 * sy * w);
    }
    plot.replot(QCustomPlot::rpImmediateRefresh);
  }
  const QString base = dir_ + "/" + name;
  writeFileAtomically((base + ".png").toStdString(), [&](const std::string& temp) {
    return plot.savePng(QString::fromStdString(temp), width, height, 1.0, -1, 96);
  });
  writeFileAtomically((base + ".pdf").toStdString(), [&](const std::string& temp) {
    return plot.savePdf(QString::fromStdString(temp), width, height);
  });
  files_.emplace_back(name, caption);
}

void FigureWriter::writeIndex(const QString& title) const {
  QString md = "# " + title + "\n\n";
  QString html =
      "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>" + title.toHtmlEscaped() +
      "</title><style>body{font-family:sans-serif;max-width:1000px;margin:auto}"
      "figure{margin:2em 0}img{max-width:100%;border:1px solid #ddd}</style></head><body>\n<h1>" +
      title.toHtmlEscaped() + "</h1>\n<ul>\n";
  for (const auto& [name, caption] : files_) {
    md += QString("- [`%1.png`](%1.png) ([pdf](%1.pdf)): %2\n").arg(name, caption);
    html += QString("<li><a href=\"#%1\">%1</a>: %2</li>\n").arg(name, caption.toHtmlEscaped());
  }
  html += "</ul>\n";
  if (!notes_.isEmpty()) {
    md += "\nNotes:\n\n";
    html += "<h2>Notes</h2><ul>\n";
    for (const QString& n : notes_) {
      md += "- " + n + "\n";
      html += "<li>" + n.toHtmlEscaped() + "</li>\n";
    }
    html += "</ul>\n";
  }
  for (const auto& [name, caption] : files_)
    html += QString(
                "<figure id=\"%1\"><img src=\"%1.png\" alt=\"%1\"><figcaption><b>%1</b>: %2 "
                "(<a href=\"%1.pdf\">pdf</a>)</figcaption></figure>\n")
                .arg(name, caption.toHtmlEscaped());
  html += "</body></html>\n";
  for (const auto& [file, text] :
       {std::pair<QString, QString>{"README.md", md}, {"index.html", html}}) {
    writeFileAtomically((dir_ + "/" + file).toStdString(), text.toUtf8());
  }
}

void setLogAxis(QCPAxis* a) {
  a->setScaleType(QCPAxis::stLogarithmic);
  QSharedPointer<QCPAxisTickerLog> t(new QCPAxisTickerLog);
  t->setSubTickCount(8);
  a->setTicker(t);
  a->setNumberFormat("gb");
  a->setNumberPrecision(3);
}

}  // namespace eq::figures
