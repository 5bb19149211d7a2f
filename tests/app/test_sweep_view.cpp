// Tests for the workbench's read-only view of a collected sweep (app/gui_sweep_view.cpp): the
// comparison plot gets one bar per setting and method with the mean and the sd over seeds of
// the setting's summary.csv, the "Sweep" dock shows collect's summary; a directory that was
// not collected is refused with a message that says how to collect it.
#include <QDir>
#include <QFile>
#include <QTemporaryDir>
#include <QTextBrowser>
#include <QtTest>

#include "app/main_window.h"
#include "widgets/comparison_plot.h"

using namespace eq;

namespace {
void write(const QString& path, const QByteArray& text) {
  QDir().mkpath(QFileInfo(path).absolutePath());
  QFile f(path);
  QVERIFY(f.open(QIODevice::WriteOnly));
  f.write(text);
}
// the columns of app/compare_report.cpp's summary.csv
const QByteArray kHeader =
    "method,runs,error_mean_mm,error_sd_over_seeds_mm,within_run_sd_mm,stimulation_mean,"
    "stimulation_sd,stimulation_vs_ours,zero_component_solutions,grid_targets,"
    "dataset_zero_component,samples,error_at_300_mm,failed_reaches,failed_samples\n";
}  // namespace

class TestSweepView : public QObject {
  Q_OBJECT
  QTemporaryDir dir_;

 private slots:
  void initTestCase() {
    const QString c = dir_.path() + "/sweep/collect";
    write(c + "/collect.json",
          R"({"format": "equilibria-sweep-collect", "runs": 6, "finished": 5, "failed": [],
              "missing": 1, "settings": [{"setting": "policy.lambda=0", "dir": "setting-1"},
                                         {"setting": "policy.lambda=1", "dir": "setting-2"}]})");
    write(c + "/setting-1/summary.csv",
          kHeader +
              "ours,2,4.25,0.5,1,0.044,0.01,1,36,36,700,1200,14.5,0,0\n"
              "uniform,2,190,40,50,0.081,0.01,1.8,0.5,36,10,1200,290,1,0\n");
    write(c + "/setting-2/summary.csv",
          kHeader + "ours,1,0.9,0,0.4,0.074,0,1,0,36,86,1200,3.2,0,0\n");
    write(c + "/summary.md", "# Sweep: the test sweep\n\n5 of 6 runs finished\n");
  }

  void collectedSweepFillsTheComparisonView() {
    MainWindow w;
    w.setPromptOnClose(false);
    QString error;
    QVERIFY2(w.openSweepDirectory(dir_.path() + "/sweep", &error), qPrintable(error));
    QCOMPARE(w.comparisonPlot()->methodCount(), 3);
    const QString csv = w.comparisonPlot()->csv();
    // setting 1, ours: mean 4.25 mm, sd over seeds 0.5 mm, stimulation 0.044
    QVERIFY2(csv.contains("1:ours,\"policy.lambda=0 ours\",1,1200,4.25,0.5,0,0,0.044,"),
             qPrintable(csv));
    QVERIFY2(csv.contains("1:uniform,\"policy.lambda=0 uniform\",1,1200,190,40,0,0,0.081,"),
             qPrintable(csv));
    QVERIFY2(csv.contains("2:ours,\"policy.lambda=1 ours\",1,1200,0.9,0,0,0,0.074,"),
             qPrintable(csv));
    auto* table = w.findChild<QTextBrowser*>("sweep_table");
    QVERIFY(table);
    QVERIFY(table->toPlainText().contains("Sweep: the test sweep"));
    QCOMPARE(w.sweepDirectory(), dir_.path() + "/sweep");
  }

  void uncollectedDirectoryIsRefused() {
    MainWindow w;
    w.setPromptOnClose(false);
    QString error;
    QVERIFY(!w.openSweepDirectory(dir_.path(), &error));
    QVERIFY2(error.contains("equilibria collect"), qPrintable(error));
    QVERIFY(w.sweepDirectory().isEmpty());
  }
};

QTEST_MAIN(TestSweepView)
#include "test_sweep_view.moc"
