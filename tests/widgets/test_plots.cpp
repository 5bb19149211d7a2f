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
    ws.setSession({{0.5, 0.0}, {0.51, 0.0}}, {{0.52, 0.01}}, {0.5, 0.0},
                  {sample(0.2, 0.1, 0.5, 0.0, true)});
    ErrorCurvePlot err;
    err.setHistory({{50, "evaluation", 12.0, 3.0, 0.12, ""},
                    {100, "setting", 0, 0, 0, "lambda"},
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

  // issue 12 item 1: points given in any order are all in view (a false "sorted" hid some)
  void theWorkspaceShowsEveryTargetAndKeepsOneToOne() {
    WorkspacePlot plot;
    plot.resize(500, 300);
    plot.show();
    QVERIFY(QTest::qWaitForWindowExposed(&plot));
    // a star around x0, rays in turn: x goes up and down along the list
    std::vector<Eigen::Vector2d> star;
    const Eigen::Vector2d x0(0.45, -0.1);
    for (int step = 1; step <= 3; ++step)
      for (int ray = 0; ray < 8; ++ray) {
        const double a = 2 * M_PI * ray / 8;
        star.push_back(x0 + 0.03 * step * Eigen::Vector2d(std::cos(a), std::sin(a)));
      }
    plot.setSession(star, {x0 + Eigen::Vector2d(0.1, 0.12)}, x0, {});
    QTest::qWait(200);
    const QCPRange x = plot.xAxis->range(), y = plot.yAxis->range();
    for (const Eigen::Vector2d& t : star)
      QVERIFY2(x.contains(t.x()) && y.contains(t.y()),
               qPrintable(QString("%1, %2").arg(t.x()).arg(t.y())));
    QVERIFY(x.contains(0.55) && y.contains(0.02));
    const double ratio =
        (plot.axisRect()->width() / x.size()) / (plot.axisRect()->height() / y.size());
    QVERIFY2(std::abs(ratio - 1) < 0.02, qPrintable(QString::number(ratio)));
  }

  // item 7: an export of another shape than the window keeps 1:1 (the circle stays a circle)
  void anEqualAspectExportKeepsOneToOne() {
    WorkspacePlot plot;
    plot.resize(400, 400);
    plot.show();
    QVERIFY(QTest::qWaitForWindowExposed(&plot));
    plot.setSession({{0.4, 0.0}, {0.5, 0.1}}, {}, {0.45, 0.05}, {});
    QTest::qWait(200);
    plot.prepareExport(QSize(1200, 500));
    // the layout at the export's size, as savePng does it
    plot.setViewport(QRect(0, 0, 1200, 500));
    plot.plotLayout()->update(QCPLayoutElement::upPreparation);
    plot.plotLayout()->update(QCPLayoutElement::upMargins);
    plot.plotLayout()->update(QCPLayoutElement::upLayout);
    const QCPRange x = plot.xAxis->range(), y = plot.yAxis->range();
    const double ratio =
        (plot.axisRect()->width() / x.size()) / (plot.axisRect()->height() / y.size());
    QVERIFY2(std::abs(ratio - 1) < 0.02, qPrintable(QString::number(ratio)));
    plot.setViewport(plot.rect());
    plot.restoreAfterExport();
  }

  // item 7: the ellipse whole, few tick labels, the axis angle without "-0"
  void theStiffnessEllipseFitsAndItsAngleHasNoMinusZero() {
    StiffnessEllipsePlot plot;
    plot.resize(520, 260);
    plot.show();
    QVERIFY(QTest::qWaitForWindowExposed(&plot));
    StiffnessResult k;
    k.ok = true;
    k.stiffness_N_per_m << 7000, 0, 0, 900;
    k.eigenvalues_N_per_m << 900, 7000;
    k.major_axis_angle_rad = -0.004;  // -0.2 degrees
    plot.setCurrent(k, "now");
    QTest::qWait(200);
    QVERIFY(plot.xAxis->range().contains(7000) && plot.xAxis->range().contains(-7000));
    QVERIFY(plot.yAxis->range().contains(900) && plot.yAxis->range().contains(-900));
    const double ratio = (plot.axisRect()->width() / plot.xAxis->range().size()) /
                         (plot.axisRect()->height() / plot.yAxis->range().size());
    QVERIFY2(std::abs(ratio - 1) < 0.02, qPrintable(QString::number(ratio)));
    // room for five-digit labels: at least 45 pixels per tick
    const int ticks = plot.xAxis->tickVectorLabels().size();
    QVERIFY2(ticks >= 2 && ticks <= plot.axisRect()->width() / 45,
             qPrintable(QString::number(ticks)));
    QVERIFY(!plot.grab().isNull());
    QString shown;
    for (int i = 0; i < plot.plotLayout()->elementCount(); ++i)
      if (auto* t = qobject_cast<QCPTextElement*>(plot.plotLayout()->elementAt(i)))
        shown += t->text();
    QVERIFY2(shown.contains("axis 0°") && !shown.contains("-0"), qPrintable(shown));
    // no stiffness: the reason in its place, not the old numbers
    plot.setCurrent({}, "No stiffness shown: the arm did not settle at this target.");
    QVERIFY(!plot.hasCurrent());
    shown.clear();
    for (int i = 0; i < plot.plotLayout()->elementCount(); ++i)
      if (auto* t = qobject_cast<QCPTextElement*>(plot.plotLayout()->elementAt(i)))
        shown += t->text();
    QVERIFY2(shown.contains("did not settle") && !shown.contains("N/m"), qPrintable(shown));
  }

  // item 9: the stiffness evaluation's ellipses appear one batch after the other
  void referencesPlayOneAfterTheOther() {
    StiffnessEllipsePlot plot;
    StiffnessResult k;
    k.ok = true;
    k.stiffness_N_per_m << 300, 0, 0, 100;
    k.eigenvalues_N_per_m << 100, 300;
    QSignalSpy played(&plot, &StiffnessEllipsePlot::referencesPlayed);
    plot.playReferences({{"0", k}, {"100", k}, {"200", k}}, 50);
    QCOMPARE(plot.referenceCount(), 0);  // none at once
    // they only ever grow, to all three (how many a poll sees in between depends on the load)
    int last = 0;
    bool shrank = false;
    QVERIFY(QTest::qWaitFor(
        [&] {
          shrank = shrank || plot.referenceCount() < last;
          last = plot.referenceCount();
          return played.count() == 1;
        },
        10000));
    QVERIFY(!shrank);
    QCOMPARE(plot.referenceCount(), 3);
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
    QContextMenuEvent event(QContextMenuEvent::Mouse, QPoint(50, 50),
                            bars.mapToGlobal(QPoint(50, 50)));
    QApplication::sendEvent(&bars, &event);
    QCOMPARE(exported.count(), 1);
    QCOMPARE(exported[0][0].toString(), QString("pdf"));
  }
};

QTEST_MAIN(TestPlots)
#include "test_plots.moc"
