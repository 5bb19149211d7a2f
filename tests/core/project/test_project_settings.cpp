// Tests for core/project/project_settings and the settings tables behind it (issue 15.1): every
// tabled setting is a key of the project file, `--set` parses by the table and the loader refuses
// what the table refuses, and a struct's own validator and the loader state the same range.
#include <QtTest>

#include "core/plant/pneumatic_arm_plant.h"
#include "core/project/project.h"
#include "core/project/project_settings.h"

using namespace eq;

namespace {
template <typename F>
QString errorOf(F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return QString::fromStdString(e.what());
  }
  return {};
}
}  // namespace

class TestProjectSettings : public QObject {
  Q_OBJECT
 private slots:
  void everySettingIsAKeyOfTheProjectFile() {
    Project human = loadProject(EQ_PROJECTS_DIR "/human-arm.json");
    Project robot = loadProject(EQ_PROJECTS_DIR "/pneumatic-robot.json");
    human.robot.port = 7131;  // a non-default connection is written (plant.connection)
    human.babbling.targets.workspace_min_m = Eigen::Vector2d(-1, -1);  // written when set
    human.babbling.targets.workspace_max_m = Eigen::Vector2d(1, 1);
    const QJsonObject a = projectToJson(human), b = projectToJson(robot);
    QVERIFY(projectSettings().size() > 100);
    for (const ProjectSetting& s : projectSettings()) {
      const QStringList keys = QString::fromStdString(s.path).split('.');
      const bool found = !jsonValueAt(a, keys).isUndefined() || !jsonValueAt(b, keys).isUndefined();
      QVERIFY2(found, s.path.c_str());
      QVERIFY2(*s.info.help, s.path.c_str());  // every setting says what it does
      QVERIFY2(s.info.min <= s.info.max, s.path.c_str());
    }
    QVERIFY(findProjectSetting("model.training.epochs"));
    QVERIFY(!findProjectSetting("model.training.optimizer"));  // a choice, not a range
  }
  void setRefusesOutOfRangeWithFileFieldValueAndRange() {
    const Project p = loadProject(EQ_PROJECTS_DIR "/human-arm-fast.json");
    const QString e = errorOf([&] { applyOverride(p, "policy.lambda=-1", "p.json"); });
    QVERIFY2(e.contains("p.json (with --set policy.lambda=-1): policy.lambda: -1 is out of range "
                        "(allowed range [0, 1000000])"),
             qPrintable(e));
    const QString t = errorOf([&] { applyOverride(p, "babbling.samples=many", "p.json"); });
    QVERIFY2(t.contains("babbling.samples: 'many' is not an integer (expected an integer in "
                        "[1, 1000000])"),
             qPrintable(t));
    const QString f = errorOf([&] { applyOverride(p, "evaluation.circle_enabled=1", "p.json"); });
    QVERIFY2(f.contains("expected true or false"), qPrintable(f));
  }
  void setParsesByTheTable() {
    const Project p = loadProject(EQ_PROJECTS_DIR "/human-arm-fast.json");
    // one number for a list setting is a list of one
    const Project q = applyOverride(p, "evaluation.tracking.durations_s=5", "p.json");
    QCOMPARE(q.evaluation.tracking.durations_s, std::vector<double>{5.0});
    const Project r = applyOverride(p, "babbling.targets.start_angle_deg=90", "p.json");
    QCOMPARE(r.babbling.targets.start_angle_rad, 90 * (3.14159265358979323846 / 180.0));
    // keys outside the tables keep the generic parse (a string here)
    QCOMPARE(applyOverride(p, "babbling.targets.shape=spiral", "p.json").babbling.targets.shape,
             std::string("spiral"));
  }
  void validatorAndLoaderStateTheSameRange() {
    // the pneumatic time step: once >= 1e-7 in the loader and > 0 in the plant (issue 15.1)
    PneumaticArmParams params;
    params.time_step_s = 5e-8;
    const QString plant = errorOf([&] { PneumaticArmPlant arm(params); });
    QVERIFY2(plant.contains("PneumaticArmParams.integration.time_step_s = 5e-08 is out of range "
                            "[1e-07, 0.001] s"),
             qPrintable(plant));
    const Project p = loadProject(EQ_PROJECTS_DIR "/pneumatic-robot-fast.json");
    const QString file =
        errorOf([&] { applyOverride(p, "plant.integration.time_step_s=5e-8", "r.json"); });
    QVERIFY2(file.contains("plant.integration.time_step_s: 5e-08 is out of range (allowed range "
                           "[1e-07, 0.001])"),
             qPrintable(file));
    // the policy: the solver's validator refuses what the file refuses
    PolicyConfig policy;
    policy.u0 = Eigen::VectorXd::Constant(2, 0.1);
    policy.lambda = 2e6;
    const QString solver = errorOf([&] { validatePolicyConfig(policy, 2); });
    QVERIFY2(solver.contains("PolicyConfig.lambda = 2000000 is out of range [0, 1000000]"),
             qPrintable(solver));
  }
};

QTEST_APPLESS_MAIN(TestProjectSettings)
#include "test_project_settings.moc"
