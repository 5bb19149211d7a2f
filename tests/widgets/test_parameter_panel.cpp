// Tests for widgets/parameter_panel: a valid edit is emitted, an invalid one refused with a
// message and the previous value kept.
#include <QtTest>

#include <QLineEdit>

#include "core/session/session_types.h"
#include "widgets/parameter_panel.h"

using namespace eq;

class TestParameterPanel : public QObject {
  Q_OBJECT
  Project project_;

  void type(QLineEdit* edit, const QString& text) {
    edit->setFocus();
    edit->selectAll();
    QTest::keyClicks(edit, text);
    QTest::keyClick(edit, Qt::Key_Return);
  }

 private slots:
  void initTestCase() {
    registerSessionTypes();
    project_ = settingsOnly(loadProject(EQ_PROJECTS_DIR "/human-arm-fast.json"));
  }

  void showsTheSettingsWithRangesInTooltips() {
    ParameterPanel panel;
    panel.setSettings(project_);
    QCOMPARE(panel.field("policy.lambda")->text(), QString("1"));
    QCOMPARE(panel.field("model.hidden_sizes")->text(), QString("128, 128"));
    QCOMPARE(panel.field("policy.u0")->text(), QString("0.23, 0.1, 0.1, 0.1, 0.2, 0.1"));
    QVERIFY(panel.field("babbling.noise.sigma1")->toolTip().contains("[0, 1]"));
    QVERIFY(panel.field("policy.lambda")->isEnabled());
  }

  void validEditIsEmitted() {
    ParameterPanel panel;
    panel.setSettings(project_);
    panel.show();
    QSignalSpy edited(&panel, &ParameterPanel::settingEdited);
    type(panel.field("policy.lambda"), "0.5");
    QCOMPARE(edited.count(), 1);
    QCOMPARE(edited[0][0].toString(), QString("policy.lambda"));
    QCOMPARE(edited[0][1].value<QJsonValue>().toDouble(), 1.0);
    QCOMPARE(edited[0][2].value<QJsonValue>().toDouble(), 0.5);
    QVERIFY(panel.lastError().isEmpty());
  }

  void invalidValueIsRefusedAndThePreviousValueKept_data() {
    QTest::addColumn<QString>("key");
    QTest::addColumn<QString>("text");
    QTest::addColumn<QString>("previous");
    QTest::addColumn<QString>("message");
    QTest::newRow("negative lambda") << "policy.lambda"
                                     << "-1"
                                     << "1"
                                     << "allowed range [0, 1000000]";
    QTest::newRow("sigma above 1") << "babbling.noise.sigma1"
                                   << "2"
                                   << "0.0666667"
                                   << "allowed range [0, 1]";
    QTest::newRow("not a number") << "model.training.learning_rate"
                                  << "fast"
                                  << "0.003"
                                  << "not a number";
    QTest::newRow("u0 too short") << "policy.u0"
                                  << "0.1, 0.2"
                                  << "0.23, 0.1, 0.1, 0.1, 0.2, 0.1"
                                  << "expected 6";
    QTest::newRow("n1 after n2") << "babbling.noise.schedule_full_until"
                                 << "500"
                                 << "40"
                                 << "schedule_zero_at";
    QTest::newRow("zero batch") << "model.training.batch_size"
                                << "0"
                                << "32"
                                << "allowed range [1, 1000000]";
  }
  void invalidValueIsRefusedAndThePreviousValueKept() {
    QFETCH(QString, key);
    QFETCH(QString, text);
    QFETCH(QString, previous);
    QFETCH(QString, message);
    ParameterPanel panel;
    panel.setSettings(project_);
    panel.show();
    QSignalSpy edited(&panel, &ParameterPanel::settingEdited);
    QSignalSpy refused(&panel, &ParameterPanel::editRefused);
    type(panel.field(key), text);
    QCOMPARE(edited.count(), 0);
    QCOMPARE(refused.count(), 1);
    QVERIFY2(refused[0][0].toString().contains(message), qPrintable(refused[0][0].toString()));
    QCOMPARE(panel.field(key)->text(), previous);
    QVERIFY(!panel.lastError().isEmpty());
  }

  void appliedSettingsReplaceTheFields() {
    ParameterPanel panel;
    panel.setSettings(project_);
    Project changed = project_;
    changed.babbling.policy.lambda = 0.25;
    panel.setSettings(changed);
    QCOMPARE(panel.field("policy.lambda")->text(), QString("0.25"));
  }
};

QTEST_MAIN(TestParameterPanel)
#include "test_parameter_panel.moc"
