// Tests for core/session/setting_fields: panel edits are validated exactly as project files are.
#include <QtTest>

#include "core/session/setting_fields.h"

using namespace eq;

class TestSettingFields : public QObject {
  Q_OBJECT
  Project base_;

 private slots:
  void initTestCase() { base_ = loadProject(EQ_PROJECTS_DIR "/human-arm-fast.json"); }

  void everyFieldHasAValueInTheBundledProject() {
    // every panel entry found its row in the settings tables (none was dropped)
    QCOMPARE(editableSettings().size(), size_t(20));  // the entries of kPanel
    for (const SettingField& f : editableSettings()) {
      QVERIFY2(!settingValue(base_, f.key).isUndefined(), qPrintable(f.key));
      QVERIFY(f.tooltip().contains("Allowed"));
    }
  }

  void tooltipNamesTheRange() {
    const SettingField* f = findSetting("policy.lambda");
    QVERIFY(f);
    QVERIFY(f->tooltip().contains("[0, 1000000]"));
  }

  void parseSettingText_data() {
    QTest::addColumn<QString>("key");
    QTest::addColumn<QString>("text");
    QTest::addColumn<bool>("ok");
    QTest::newRow("number") << "policy.lambda"
                            << "0.5" << true;
    QTest::newRow("not a number") << "policy.lambda"
                                  << "abc" << false;
    QTest::newRow("integer") << "model.training.epochs"
                             << "10" << true;
    QTest::newRow("fraction for an integer") << "model.training.epochs"
                                             << "2.5" << false;
    QTest::newRow("list") << "model.hidden_sizes"
                          << "64, 32" << true;
    QTest::newRow("single layer list") << "model.hidden_sizes"
                                       << "64" << true;
    QTest::newRow("two numbers for one") << "policy.lambda"
                                         << "1,2" << false;
    QTest::newRow("empty") << "babbling.noise.sigma1"
                           << "" << false;
  }
  void parseSettingText() {
    QFETCH(QString, key);
    QFETCH(QString, text);
    QFETCH(bool, ok);
    QString error;
    const QJsonValue v = eq::parseSettingText(*findSetting(key), text, &error);
    QCOMPARE(!v.isUndefined(), ok);
    QCOMPARE(error.isEmpty(), ok);
  }

  void validValueIsApplied() {
    const Project p = withSetting(base_, "policy.lambda", 0.25);
    QCOMPARE(p.babbling.policy.lambda, 0.25);
    const Project q = withSetting(base_, "model.hidden_sizes", QJsonArray{64});
    QCOMPARE(q.babbling.model.mlp.hidden_sizes, std::vector<int>{64});
    const Project r = withSetting(base_, "plant.settle.speed_threshold_m_per_s", 2e-3);
    QCOMPARE(r.babbling.settle.speed_threshold_m_per_s, 2e-3);
  }

  void outOfRangeIsRefusedWithTheRange() {
    try {
      withSetting(base_, "policy.lambda", -1.0);
      QFAIL("accepted a negative lambda");
    } catch (const ProjectError& e) {
      const QString what = e.what();
      QVERIFY2(what.startsWith("policy.lambda"), qPrintable(what));
      QVERIFY2(what.contains("allowed range [0, 1000000]"), qPrintable(what));
    }
  }

  void speedOptionsAreLabelledAndValidated() {
    // retrain_every and epochs change the paper's method: the panel says so, the loader checks
    for (const char* key : {"babbling.retrain_every", "model.training.epochs"}) {
      const SettingField* f = findSetting(key);
      QVERIFY2(f, key);
      QVERIFY2(f->label.contains("changes the method"), qPrintable(f->label));
    }
    QCOMPARE(withSetting(base_, "babbling.retrain_every", 4.0).babbling.retrain_every, 4);
    try {
      withSetting(base_, "babbling.retrain_every", 0.0);
      QFAIL("accepted retrain_every = 0");
    } catch (const ProjectError& e) {
      const QString what = e.what();
      QVERIFY2(what.startsWith("babbling.retrain_every"), qPrintable(what));
      QVERIFY2(what.contains("allowed range [1, 1000000]"), qPrintable(what));
    }
  }

  void crossFieldRuleIsChecked() {
    // n1 must not exceed n2
    QVERIFY_EXCEPTION_THROWN(withSetting(base_, "babbling.noise.schedule_full_until", 5000.0),
                             ProjectError);
    // W needs one entry per muscle
    QVERIFY_EXCEPTION_THROWN(withSetting(base_, "policy.weights", QJsonArray{1, 1}), ProjectError);
  }
};

QTEST_GUILESS_MAIN(TestSettingFields)
#include "test_setting_fields.moc"
