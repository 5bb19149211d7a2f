// Tests for core/project/pneumatic_arm_json.{h,cpp} and the pneumatic kinds of core/project:
// the bundled robot project holds the paper's Sec. V-B settings and exactly the spec's robot,
// round-trips, reports bad fields precisely; makePlant builds the robot; the babbler learns on
// its five muscles with the unpaired biarticular unit.
#include <QJsonDocument>
#include <QTemporaryDir>
#include <QtTest>

#include "core/eval/evaluation.h"
#include "core/learn/babbler.h"
#include "core/learn/exploration_noise.h"
#include "core/plant/pneumatic_arm_plant.h"
#include "core/project/plant_factory.h"
#include "core/project/pneumatic_arm_json.h"
#include "core/project/project.h"

using namespace eq;

namespace {

const std::string kRobot = EQ_PROJECTS_DIR "/pneumatic-robot.json";
const std::string kRobotFast = EQ_PROJECTS_DIR "/pneumatic-robot-fast.json";

QJsonObject robotJson() { return projectToJson(loadProject(kRobot)); }

// the error of loading `root` after setting plant.<group>.<key> = value (or "" if it loads)
QString errorWith(QJsonObject root, const QStringList& path, const QJsonValue& value) {
  std::function<QJsonObject(QJsonObject, int)> set = [&](QJsonObject o, int depth) {
    if (depth == path.size() - 1) {
      o.insert(path[depth], value);
      return o;
    }
    o.insert(path[depth], set(o.value(path[depth]).toObject(), depth + 1));
    return o;
  };
  try {
    projectFromJson(set(root, 0), "robot.json");
  } catch (const ProjectError& e) {
    return e.what();
  }
  return {};
}

}  // namespace

class TestPneumaticArmJson : public QObject {
  Q_OBJECT
 private slots:
  void robotProjectHasThePapersSettings() {  // DESIGN.md §4, paper Sec. V-B
    const Project p = loadProject(kRobot);
    QCOMPARE(p.plant_kind, std::string("pneumatic_arm"));
    Eigen::VectorXd u0(5);
    u0 << 0.2, 0.4, 0.2, 0.2, 0.2;
    QCOMPARE(p.babbling.policy.u0, u0);
    QCOMPARE(p.babbling.samples, 700);
    QCOMPARE(p.babbling.noise.sigma1, 0.3);
    QCOMPARE(p.babbling.noise.sigma2, 0.14);
    QCOMPARE(p.babbling.noise.noisy_samples_limit, 200);
    QVERIFY(!p.babbling.noise.schedule_enabled);
    QVERIFY(p.babbling.reach_from_rest);
    QCOMPARE(p.evaluation.grid_nx * p.evaluation.grid_ny, 32);
    QVERIFY(p.evaluation.grid_from_rest);
    QCOMPARE(p.babbling.model.mlp.hidden_sizes, std::vector<int>({300, 300}));
    QCOMPARE(p.babbling.model.training.epochs, 20);
    QCOMPARE(p.babbling.model.training.batch_size, 32);
    // the spec's training star (8 rays x 2 steps of 1 cm) and evaluation rectangle (20 x 42 mm)
    QCOMPARE(p.babbling.targets.rays, 8);
    QCOMPARE(p.babbling.targets.targets_per_pass, 32);
    QCOMPARE(p.babbling.targets.step_m, 0.01);
    QCOMPARE(2 * p.evaluation.grid_half_width_x_m, 0.02);
    QCOMPARE(2 * p.evaluation.grid_half_width_y_m, 0.042);
    // the spec's settle criterion (§13: 1 mm/s for 0.3 s, timeout 6 s)
    QCOMPARE(p.babbling.settle.speed_threshold_m_per_s, 0.001);
    QCOMPARE(p.babbling.settle.hold_time_s, 0.3);
    QCOMPARE(p.babbling.settle.timeout_s, 6.0);
    QVERIFY(!p.evaluation.circle_enabled && !p.evaluation.stiffness_enabled);
  }

  void robotProjectHoldsExactlyTheSpecRobot() {
    // every parameter is in the file, and equals the documented default (the spec with [R])
    const Project p = loadProject(kRobot);
    const QJsonObject file = pneumaticArmToJson(p.pneumatic_arm, p.babbling.settle);
    const QJsonObject defaults =
        pneumaticArmToJson(PneumaticArmParams{}, defaultPneumaticSettle(PneumaticArmParams{}));
    QCOMPARE(file, defaults);
    QCOMPARE(p.pneumatic_arm.msus[3].elbow_moment_arm_m, 0.05);
    QCOMPARE(p.pneumatic_arm.msus[4].name, std::string("BI"));
    QVERIFY(std::abs(p.pneumatic_arm.elbow_max_rad * 180 / M_PI - 84.0) < 1e-12);
    // and the fast variant differs only in learning settings
    const Project f = loadProject(kRobotFast);
    QCOMPARE(pneumaticArmToJson(f.pneumatic_arm, f.babbling.settle), defaults);
  }

  void saveThenLoadRoundTripsExactly() {
    Project p = loadProject(kRobot);
    p.pneumatic_arm.msus[2].force_law = PamForceLaw::RealisticDmsp10;
    p.pneumatic_arm.shoulder_min_rad = 0.1234567890123;
    p.pneumatic_arm.hysteresis_weights[1] = 0.3;
    p.pneumatic_arm.temperature_drift_sd = 0.003;
    p.robot.port = 7000;
    p.robot.max_rate_per_s = 0.0;
    Sample s;
    s.u = Eigen::VectorXd::Constant(5, 0.123456789012345);
    s.u_policy = s.u;
    s.x = Eigen::Vector2d(0.45, -0.1234567890123);
    s.x_ref = s.x;
    s.noisy = true;
    p.dataset.samples.push_back(s);
    QTemporaryDir dir;
    const std::string path = (dir.path() + "/robot.json").toStdString();
    saveProject(p, path);
    const Project q = loadProject(path);
    QCOMPARE(projectToJson(q), projectToJson(p));
    QCOMPARE(q.pneumatic_arm.msus[2].force_law, PamForceLaw::RealisticDmsp10);
    QCOMPARE(q.robot.port, 7000);
    QCOMPARE(q.dataset.samples[0].u, s.u);
    // saved once more, the file is byte for byte the same
    const std::string path2 = (dir.path() + "/robot2.json").toStdString();
    saveProject(q, path2);
    QFile a(QString::fromStdString(path)), b(QString::fromStdString(path2));
    a.open(QIODevice::ReadOnly);
    b.open(QIODevice::ReadOnly);
    QCOMPARE(a.readAll(), b.readAll());
  }

  void badFieldsNameFileFieldValueAndRange_data() {
    QTest::addColumn<QStringList>("path");
    QTest::addColumn<QJsonValue>("value");
    QTest::addColumn<QString>("message");
    QTest::newRow("range") << QStringList{"plant", "joints", "elbow_max_deg"} << QJsonValue(200)
                           << "robot.json: plant.joints.elbow_max_deg: 200 is out of range "
                              "(allowed range [-180, 180])";
    QTest::newRow("order") << QStringList{"plant", "joints", "elbow_min_deg"} << QJsonValue(85)
                           << "plant.joints.elbow_min_deg: must be below elbow_max_deg";
    QTest::newRow("positive") << QStringList{"plant", "valves", "fill_time_constant_s"}
                              << QJsonValue(0)
                              << "plant.valves.fill_time_constant_s: 0 is out of range";
    QTest::newRow("type") << QStringList{"plant", "sensor", "noise_sd_m"} << QJsonValue("big")
                          << "plant.sensor.noise_sd_m: must be a number";
    QTest::newRow("unknown") << QStringList{"plant", "pam", "stiffnes"} << QJsonValue(1)
                             << "plant.pam.stiffnes: unknown field";
    QTest::newRow("msus") << QStringList{"plant", "msus"} << QJsonValue(QJsonArray{QJsonObject{}})
                          << "plant.msus: has 1 entries, expected 5";
    QTest::newRow("hysteresis") << QStringList{"plant", "hysteresis", "weights"}
                                << QJsonValue(QJsonArray{0.25, 0.25})
                                << "plant.hysteresis.weights: has 2 entries, expected 4";
    QTest::newRow("kind")
        << QStringList{"plant", "kind"} << QJsonValue("octopus")
        << "plant.kind: 'octopus' is not one of: human_arm, pneumatic_arm, remote";
    QTest::newRow("u0 size") << QStringList{"policy", "u0"}
                             << QJsonValue(QJsonArray{0.1, 0.1, 0.1, 0.1, 0.1, 0.1})
                             << "policy.u0: has 6 entries, expected 5";
    QTest::newRow("port")
        << QStringList{"plant", "connection", "port"} << QJsonValue(70000)
        << "plant.connection.port: 70000 is out of range (allowed range [1, 65535])";
    QTest::newRow("settle") << QStringList{"plant", "settle", "hold_time_s"} << QJsonValue(7)
                            << "plant.settle.hold_time_s: must be below timeout_s";
  }
  void badFieldsNameFileFieldValueAndRange() {
    QFETCH(QStringList, path);
    QFETCH(QJsonValue, value);
    QFETCH(QString, message);
    const QString error = errorWith(robotJson(), path, value);
    QVERIFY2(error.contains(message), qPrintable(error));
  }

  void badUnitFieldIsNamedWithItsIndex() {
    QJsonObject root = robotJson();
    QJsonObject plant = root["plant"].toObject();
    QJsonArray msus = plant["msus"].toArray();
    QJsonObject ef = msus[3].toObject();
    ef["rest_length_m"] = -0.2;
    msus[3] = ef;
    plant["msus"] = msus;
    root["plant"] = plant;
    QString error;
    try {
      projectFromJson(root, "robot.json");
    } catch (const ProjectError& e) {
      error = e.what();
    }
    QVERIFY2(error.contains("plant.msus[3].rest_length_m: -0.2 is out of range"),
             qPrintable(error));
  }

  void overridesReachEveryPlantField() {
    Project p = loadProject(kRobot);
    p = applyOverride(p, "plant.sensor.noise_sd_m=0", kRobot);
    QCOMPARE(p.pneumatic_arm.sensor_noise_sd_m, 0.0);
    p = applyOverride(p, "plant.valves.dead_band_bar=0.01", kRobot);
    QCOMPARE(p.pneumatic_arm.valve_dead_band_bar, 0.01);
    p = applyOverride(p, "plant.settle.timeout_s=8", kRobot);
    QCOMPARE(p.pneumatic_arm.settle_timeout_s, 8.0);  // one criterion: the plant's and settle()'s
    QCOMPARE(p.babbling.settle.timeout_s, 8.0);
    p = applyOverride(p, "plant.connection.max_rate_per_s=0", kRobot);
    QCOMPARE(p.robot.max_rate_per_s, 0.0);
    QVERIFY_EXCEPTION_THROWN(applyOverride(p, "plant.valves.dead_band_bar=-1", kRobot),
                             ProjectError);
  }

  void remoteKindNeedsItsControls() {
    QJsonObject root = robotJson();
    root["plant"] =
        QJsonObject{{"kind", "remote"},
                    {"controls", QJsonArray{"SR", "SA", "EE", "EF", "BI"}},
                    {"connection", QJsonObject{{"host", "robot.local"}, {"port", 7000}}}};
    const Project p = projectFromJson(root, "remote.json");
    QCOMPARE(p.robot.host, std::string("robot.local"));
    QCOMPARE(p.robot.expected_controls.size(), size_t(5));
    QCOMPARE(projectControlNames(p), p.robot.expected_controls);
    QCOMPARE(projectToJson(projectFromJson(projectToJson(p), "again")), projectToJson(p));
    root["plant"] = QJsonObject{{"kind", "remote"}};
    QVERIFY(errorWith(root, {"seed"}, 1).contains("plant.controls: is missing"));
    root["plant"] = QJsonObject{{"kind", "remote"}, {"controls", QJsonArray{"a", "a"}}};
    QVERIFY(errorWith(root, {"seed"}, 1).contains("plant.controls[1]: 'a' repeats"));
  }

  void makePlantBuildsTheRobotAtTheSpecsU0() {  // spec §14 item 4
    const Project p = loadProject(kRobot);
    const std::unique_ptr<Plant> plant = makePlant(p);
    QCOMPARE(plant->info().kind, std::string("pneumatic_arm"));
    QCOMPARE(plant->info().controlCount(), 5);
    plant->reset(1);
    const Equilibrium e = settle(*plant, p.babbling.policy.u0, p.babbling.settle);
    QVERIFY(e.usable());
    QVERIFY(std::abs(e.x[0] - 0.4574) < 0.003 && std::abs(e.x[1] + 0.1101) < 0.003);
    const PlantSnapshot s = plant->snapshot();
    QVERIFY(std::abs(s.joint_angles_rad[0] * 180 / M_PI - 38.10) < 0.1);
    QVERIFY(std::abs(s.joint_angles_rad[1] * 180 / M_PI - 76.73) < 0.1);
  }

  void explorationNoiseCoversTheUnpairedBiarticularUnit() {
    // antagonist blocks for (SR, SA) and (EE, EF); BI gets the documented lone variance
    const Project p = loadProject(kRobot);
    const PlantInfo info = makePlant(p)->info();
    const Eigen::MatrixXd sigma = noiseCovariance(5, info.antagonist_pairs, p.babbling.noise);
    const double s1 = 0.3, s2 = 0.14;
    QVERIFY(std::abs(sigma(0, 0) - 0.5 * (s1 * s1 + s2 * s2)) < 1e-15);
    QVERIFY(std::abs(sigma(0, 1) - 0.5 * (s2 * s2 - s1 * s1)) < 1e-15);
    QVERIFY(std::abs(sigma(2, 3) - sigma(0, 1)) < 1e-15);
    QVERIFY(std::abs(sigma(4, 4) - 0.5 * (s1 * s1 + s2 * s2)) < 1e-15);
    QCOMPARE(sigma.row(4).sum(), sigma(4, 4));  // uncorrelated with the pairs
    // the first 200 samples are noisy at full strength, none after (no schedule)
    QCOMPARE(noiseScale(0, p.babbling.noise), 1.0);
    QCOMPARE(noiseScale(199, p.babbling.noise), 1.0);
    QCOMPARE(noiseScale(200, p.babbling.noise), 0.0);
  }

  void babblingLearnsOnTheFiveMuscleRobot() {
    const Project p = loadProject(kRobotFast);
    const std::unique_ptr<Plant> plant = makePlant(p);
    Babbler b(*plant, p.babbling);
    QVERIFY(b.initialise());
    b.run(p.babbling.samples);
    QCOMPARE(int(b.dataset().samples.size()), p.babbling.samples);
    int noisy = 0;
    for (const Sample& s : b.dataset().samples) noisy += s.noisy ? 1 : 0;
    QCOMPARE(noisy, p.babbling.noise.noisy_samples_limit - 1);  // samples 1..limit-1 (0 is u0)
    const EvaluationConfig& e = p.evaluation;
    const TargetList grid =
        evaluationGrid(b.x0(), e.grid_half_width_x_m, e.grid_half_width_y_m, e.grid_nx, e.grid_ny);
    const GridEvaluation g =
        evaluateGrid(*plant, b.model(), p.babbling.policy, grid, p.babbling.settle, true, 5);
    qInfo("fast robot, %d samples: grid error %.2f +- %.2f mm", p.babbling.samples,
          g.summary.mean_error_mm, g.summary.sd_error_mm);
    QCOMPARE(g.summary.failed, 0);
    QVERIFY(g.summary.mean_error_mm < 8.0);  // the paper's robot result is the bar
  }
};

QTEST_GUILESS_MAIN(TestPneumaticArmJson)
#include "test_pneumatic_arm_json.moc"
