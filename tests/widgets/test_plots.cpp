// Tests for the plots in widgets/ (eq_plot, plot_export and each plot): they take value data,
// coalesce redraws and export PNG, PDF and CSV.
#include <QtTest>

#include <QTemporaryDir>

#include "widgets/antagonist_scatter.h"
#include "widgets/comparison_plot.h"
#include "widgets/error_curve_plot.h"
#include "widgets/plot_export.h"
#include "widgets/stiffness_ellipse_plot.h"
#include "widgets/stimulation_bars.h"
#include "widgets/stimulation_histogram.h"
#include "widgets/workspace_plot.h"

using namespace eq;

namespace {
Sample sample(double ef, double ee, double x, double y, bool noisy) {
  Sample s;
  s.u = Eigen::VectorXd::Constant(6, 0.1);
  s.u[0] = ef;
  s.u[1] = ee;
  s.u_policy = s.u;
  s.x = Eigen::Vector2d(x, y);
  s.x_ref = s.x;
  s.noisy = noisy;
  return s;
}
const std::vector<std::string> kNames{"EF", "EE", "BiF", "BiE", "SF", "SE"};
}  // namespace

class TestPlots : public QObject {
  Q_OBJECT

 private slots:
  void redrawsAreCoalesced() {
    WorkspacePlot plot;
    plot.resize(400, 300);
    plot.show();
    QVERIFY(QTest::qWaitForWindowExposed(&plot));
    QTest::qWait(100);
    const int before = plot.replotCount();
    for (int i = 0; i < 500; ++i) plot.appendSample(sample(0.2, 0.1, 0.5 + 1e-4 * i, 0.0, i % 2));
    QCOMPARE(plot.replotCount(), before);  // nothing drawn synchronously
    QTRY_VERIFY(plot.replotCount() > before);
    QTest::qWait(120);
    QVERIFY(plot.replotCount() <= before + 2);
    QCOMPARE(plot.sampleCount(), 500);
  }

  void everyPlotExportsPngPdfAndCsv() {
    QTemporaryDir dir;
    WorkspacePlot ws;
    ws.setSession({{0.5, 0.0}, {0.51, 0.0}}, {{0.52, 0.01}}, {0.5, 0.0}, {sample(0.2, 0.1, 0.5, 0.0, true)});
    ErrorCurvePlot err;
    err.setHistory({{50, "evaluation", 12.0, 3.0, 0.12, ""}, {100, "setting", 0, 0, 0, "lambda"},
                    {100, "evaluation", 5.0, 2.0, 0.13, ""}});
    QCOMPARE(err.pointCount(), 2);
    StimulationHistogram hist;
    hist.setMuscleNames(kNames);
    hist.setSamples({sample(0.25, 0.05, 0.5, 0, false), sample(0.95, 1.0, 0.5, 0, false)});
    QCOMPARE(hist.count(0, 2), 1);
    QCOMPARE(hist.count(0, 9), 1);
    QCOMPARE(hist.count(1, 9), 1);  // u = 1 falls in the last bin
    StimulationBars bars;
    bars.setMuscleNames(kNames);
    bars.setStimulation(Eigen::VectorXd::Constant(6, 0.1), Eigen::VectorXd::Constant(6, 0.2));
    AntagonistScatter sc;
    sc.setSamples({sample(0.3, 0.05, 0.5, 0, true), sample(0.1, 0.2, 0.5, 0, false)});
    QCOMPARE(sc.pointCount(), 2);
    StiffnessEllipsePlot st;
    StiffnessResult k;
    k.ok = true;
    k.stiffness_N_per_m << 300, 50, 50, 100;
    k.eigenvalues_N_per_m << 88, 312;
    st.setCurrent(k, "now");
    QVERIFY(st.hasCurrent());
    ComparisonPlot cmp;
    MethodResult ours;
    ours.name = "ours";
    ours.ok = true;
    ours.samples = 200;
    ours.grid.mean_error_mm = 2.1;
    MethodResult uniform = ours;
    uniform.name = "uniform";
    uniform.grid.mean_error_mm = 80;
    cmp.setResults({ours, uniform});
    QCOMPARE(cmp.methodCount(), 2);
    QVERIFY(cmp.csv().contains("uniform"));
    int n = 0;
    for (EqPlot* p : std::initializer_list<EqPlot*>{&ws, &err, &hist, &bars, &sc, &st, &cmp}) {
      for (const char* suffix : {"png", "pdf", "csv"}) {
        const QString path = dir.filePath(QString("plot%1.%2").arg(n).arg(suffix));
        QString error;
        QVERIFY2(exportPlot(*p, path, &error, 600, 400), qPrintable(error));
        QVERIFY2(QFileInfo(path).size() > 20, qPrintable(path));
      }
      QFile csv(dir.filePath(QString("plot%1.csv").arg(n)));
      QVERIFY(csv.open(QIODevice::ReadOnly));
      const QList<QByteArray> lines = csv.readAll().split('\n');
      QVERIFY2(lines.size() >= 2, qPrintable(p->title()));  // header and data
      ++n;
    }
    QImage png(dir.filePath("plot0.png"));
    QCOMPARE(png.size(), QSize(600, 400));
    QString error;
    QVERIFY(!exportPlot(ws, dir.filePath("plot.bmp"), &error));
    QVERIFY(error.contains("unknown format"));
  }

  void errorCurveCsvHasTheEvaluations() {
    ErrorCurvePlot err;
    err.appendEntry({50, "evaluation", 12.5, 3.0, 0.12, ""});
    err.appendEntry({60, "setting", 0, 0, 0, "x"});
    const QStringList lines = err.csv().trimmed().split('\n');
    QCOMPARE(lines.size(), 2);
    QVERIFY(lines[1].startsWith("50,12.5,3"));
  }

  void contextMenuOffersTheExports() {
    StimulationBars bars;
    bars.resize(300, 200);
    bars.show();
    QVERIFY(QTest::qWaitForWindowExposed(&bars));
    QSignalSpy exported(&bars, &EqPlot::exportRequested);
    // pick "Export as PDF" from the menu that the right click opens
    QTimer::singleShot(200, [] {
      QMenu* menu = qobject_cast<QMenu*>(QApplication::activePopupWidget());
      QVERIFY(menu);
      for (QAction* a : menu->actions())
        if (a->text().contains("PDF")) a->trigger();
      menu->close();
    });
    QContextMenuEvent event(QContextMenuEvent::Mouse, QPoint(50, 50), bars.mapToGlobal(QPoint(50, 50)));
    QApplication::sendEvent(&bars, &event);
    QCOMPARE(exported.count(), 1);
    QCOMPARE(exported[0][0].toString(), QString("pdf"));
  }
};

QTEST_MAIN(TestPlots)
#include "test_plots.moc"
