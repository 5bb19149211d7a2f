// MainWindow: a collected sweep (`equilibria collect DIR`) shown read-only in the comparison
// view: one bar per setting and method (grid error mean +- sd over seeds, mean stimulation, from
// each setting's summary.csv) and a "Sweep" dock with collect's summary.md and its figures.
#include <QDir>
#include <QDockWidget>
#include <QFile>
#include <QFileDialog>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QStatusBar>
#include <QTextBrowser>
#include <map>
#include <vector>

#include "app/main_window.h"
#include "widgets/comparison_plot.h"

namespace eq {
namespace {

QByteArray readAll(const QString& path) {
  QFile f(path);
  return f.open(QIODevice::ReadOnly) ? f.readAll() : QByteArray();
}

/// The rows of a compare summary.csv (app/compare_report.cpp) as column -> text.
std::vector<std::map<QString, QString>> readSummaryCsv(const QString& path) {
  std::vector<std::map<QString, QString>> rows;
  const QList<QByteArray> lines = readAll(path).trimmed().split('\n');
  if (lines.size() < 2) return rows;
  const QStringList header = QString::fromUtf8(lines[0]).split(',');
  for (int i = 1; i < lines.size(); ++i) {
    const QStringList fields = QString::fromUtf8(lines[i]).split(',');
    std::map<QString, QString> row;
    for (int c = 0; c < header.size() && c < fields.size(); ++c) row[header[c]] = fields[c];
    rows.push_back(row);
  }
  return rows;
}

}  // namespace

void MainWindow::openSweepDialog() {
  const QString dir = QFileDialog::getExistingDirectory(this, tr("Open sweep directory"));
  if (dir.isEmpty()) return;
  QString error;
  if (!openSweepDirectory(dir, &error)) showError(tr("Cannot show the sweep"), error);
}

bool MainWindow::openSweepDirectory(const QString& dir, QString* error) {
  // the collected summary: DIR/collect, or a collect directory itself
  QString collected = dir + "/collect";
  if (!QFile::exists(collected + "/collect.json")) collected = dir;
  const QJsonObject collect =
      QJsonDocument::fromJson(readAll(collected + "/collect.json")).object();
  if (collect.value("format").toString() != "equilibria-sweep-collect") {
    if (error)
      *error = tr("%1 has no collected sweep (collect/collect.json). The workbench only reads a "
                  "sweep: run 'equilibria collect %1' first.")
                   .arg(dir);
    return false;
  }
  // one bar per (setting, method): "K:method", the setting in the label
  std::vector<MethodResult> results;
  for (const QJsonValue& v : collect.value("settings").toArray()) {
    const QJsonObject s = v.toObject();
    const QString sub = s.value("dir").toString();
    for (const auto& row : readSummaryCsv(collected + "/" + sub + "/summary.csv")) {
      MethodResult r;
      const QString method = row.count("method") ? row.at("method") : QString();
      r.name = (sub.mid(sub.lastIndexOf('-') + 1) + ":" + method).toStdString();
      r.label = (s.value("setting").toString() + " " + method).trimmed().toStdString();
      r.ok = row.count("runs") && row.at("runs").toInt() > 0;
      if (!r.ok) r.message = "no finished run";
      auto number = [&](const char* column) {
        return row.count(column) ? row.at(column).toDouble() : 0.0;
      };
      r.samples = static_cast<int>(number("samples"));
      r.grid.mean_error_mm = number("error_mean_mm");
      r.grid.sd_error_mm = number("error_sd_over_seeds_mm");  // over seeds, as in the table
      r.grid.mean_stimulation = number("stimulation_mean");
      r.grid.count = static_cast<int>(number("grid_targets"));
      results.push_back(r);
    }
  }
  comparison_->setResults(results);
  comparison_dock_->raise();

  // the table and the figures, read-only
  auto* browser = findChild<QTextBrowser*>("sweep_table");
  if (!browser) {
    browser = new QTextBrowser(this);
    browser->setObjectName("sweep_table");
    browser->setOpenLinks(false);
    QDockWidget* dock = addDock(browser, tr("Sweep"), "dock_sweep", Qt::RightDockWidgetArea);
    tabifyDockWidget(comparison_dock_, dock);
    view_menu_->addAction(dock->toggleViewAction());
  }
  QString md = QString::fromUtf8(readAll(collected + "/summary.md"));
  for (const QJsonValue& v : collect.value("settings").toArray()) {
    const QString sub = v.toObject().value("dir").toString();
    const QStringList pngs =
        QDir(collected + "/" + sub + "/figures").entryList({"*.png"}, QDir::Files, QDir::Name);
    if (!pngs.isEmpty())
      md += QString("\n\n## Figures of %1 (%2)\n\n")
                .arg(sub, v.toObject().value("setting").toString());
    for (const QString& png : pngs) md += QString("![%1](%2/figures/%1)\n\n").arg(png, sub);
  }
  browser->setSearchPaths({collected});
  browser->setMarkdown(md);
  sweep_dir_ = dir;
  statusBar()->showMessage(tr("sweep %1: %2 of %3 runs finished, %4 setting(s) (read-only)")
                               .arg(dir)
                               .arg(collect.value("finished").toInt())
                               .arg(collect.value("runs").toInt())
                               .arg(collect.value("settings").toArray().size()),
                           20000);
  return true;
}

}  // namespace eq
