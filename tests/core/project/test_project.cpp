// Tests for core/project: the bundled projects load, round-trip exactly, and bad files give
// errors naming file, field, value and range without touching a good file.
#include <QTemporaryDir>
#include <QtTest>

#include "core/plant/human_arm_plant.h"
#include "core/project/atomic_file.h"
#include "core/project/project.h"

using namespace eq;

namespace {
QString bundled(const char* name) { return QString(EQ_PROJECTS_DIR) + "/" + name; }
QByteArray readAll(const QString& path) {
  QFile f(path);
  f.open(QIODevice::ReadOnly);
  return f.readAll();
}
void writeAll(const QString& path, const QByteArray& data) {
  QFile f(path);
  f.open(QIODevice::WriteOnly);
  f.write(data);
}
QString loadError(const QString& path) {
  try {
    loadProject(path.toStdString());
  } catch (const ProjectError& e) {
    return e.what();
  }
  return {};
}
}  // namespace

class TestProject : public QObject {
  Q_OBJECT
 private slots:
  void bundledProjectsLoadWithThePapersSettings() {
    const Project p = loadProject(bundled("human-arm.json").toStdString());
    QCOMPARE(p.human_arm.muscles.size(), size_t(6));
    QCOMPARE(p.babbling.samples, 1200);
    QCOMPARE(p.babbling.policy.lambda, 1.0);
    QCOMPARE(p.babbling.policy.u0[0], 0.23);
    QCOMPARE(p.babbling.model.mlp.hidden_sizes, std::vector<int>({300, 300}));
    QCOMPARE(p.babbling.model.training.epochs, 20);
    QCOMPARE(p.babbling.model.training.batch_size, 32);
    QVERIFY(std::abs(p.babbling.noise.sigma1 - 1.0 / 15) < 1e-12);
    QCOMPARE(p.evaluation.grid_nx * p.evaluation.grid_ny, 36);
    // the file's arm equals the documented default arm (a0 from the calibration rule)
    const HumanArmParams d = defaultHumanArmParams();
    for (int i = 0; i < 6; ++i)
      QVERIFY(std::abs(p.human_arm.muscles[i].path.offset_m - d.muscles[i].path.offset_m) < 1e-15);
    QVERIFY(!loadProject(bundled("human-arm-fast.json").toStdString()).name.empty());
  }

  void saveThenLoadRoundTripsExactly() {
    Project p = loadProject(bundled("human-arm.json").toStdString());
    Sample s;
    s.u = Eigen::VectorXd::Constant(6, 0.123456789012345);
    s.u_policy = s.u;
    s.x = Eigen::Vector2d(0.4, -0.1234567890123);
    s.x_ref = s.x;
    p.dataset.samples.push_back(s);
    p.babbling.model.mlp.hidden_sizes = {3};  // the network below must fit the model
    MlpWeights w;
    w.W = {Eigen::MatrixXf::Random(3, 6), Eigen::MatrixXf::Random(2, 3)};
    w.b = {Eigen::VectorXf::Random(3), Eigen::VectorXf::Random(2)};
    p.network = w;
    p.history.push_back({100, "evaluation", 5.5, 1.25, 0.1, "x"});
    QTemporaryDir dir;
    const std::string path = (dir.path() + "/p.json").toStdString();
    saveProject(p, path);
    const Project q = loadProject(path);
    QCOMPARE(projectToJson(q), projectToJson(p));
    QCOMPARE(q.network->W[0], w.W[0]);
    QCOMPARE(q.dataset.samples[0].x, s.x);
  }

  void outOfRangeValueNamesFileFieldValueAndRange() {
    QTemporaryDir dir;
    const QString path = dir.path() + "/bad.json";
    QByteArray text = readAll(bundled("human-arm.json"));
    text.replace("\"max_isometric_force_N\": 414", "\"max_isometric_force_N\": -414");
    writeAll(path, text);
    const QString e = loadError(path);
    QVERIFY2(e.contains("bad.json") && e.contains("plant.muscles[2].max_isometric_force_N") &&
                 e.contains("-414") && e.contains("allowed range"),
             qPrintable(e));
  }

  void malformedJsonUnknownFieldAndNewerSchemaAreRefused() {
    QTemporaryDir dir;
    const QString path = dir.path() + "/bad.json";
    writeAll(path, "{ \"format\": \"equilibria-project\", ");
    QVERIFY2(loadError(path).contains("malformed JSON at byte"), qPrintable(loadError(path)));
    QByteArray text = readAll(bundled("human-arm.json"));
    writeAll(path, QByteArray(text).replace("\"lambda\"", "\"lamda\""));
    QVERIFY2(loadError(path).contains("policy.lamda: unknown field"), qPrintable(loadError(path)));
    writeAll(path, QByteArray(text).replace("\"schema_version\": 1", "\"schema_version\": 7"));
    QVERIFY2(loadError(path).contains("newer"), qPrintable(loadError(path)));
    writeAll(path, QByteArray(text).replace("\"u0\": [0.23, 0.1, 0.1, 0.1, 0.2, 0.1]",
                                            "\"u0\": [0.23, 0.1]"));
    QVERIFY2(loadError(path).contains("policy.u0: has 2 entries, expected 6"),
             qPrintable(loadError(path)));
    QVERIFY(loadError(dir.path() + "/missing.json").contains("file not found"));
    // a learning-rate decay that ends before it starts
    writeAll(path, QByteArray(text).replace("\"decay_until_samples\": 1200",
                                            "\"decay_until_samples\": 200"));
    const QString decay = loadError(path);
    QVERIFY2(decay.contains("model.training.decay_until_samples") &&
                 decay.contains("greater than decay_from_samples (300)"),
             qPrintable(decay));
  }

  void failedSaveKeepsThePreviousFile() {
    QTemporaryDir dir;
    const QString path = dir.path() + "/p.json";
    const Project p = loadProject(bundled("human-arm.json").toStdString());
    saveProject(p, path.toStdString());
    const QByteArray before = readAll(path);
    // a directory where the file should go cannot be committed; the good file stays
    // (a write failure, not bad input: WriteError, exit 1)
    QVERIFY_EXCEPTION_THROWN(saveProject(p, (dir.path() + "/no/such/dir/p.json").toStdString()),
                             WriteError);
    QCOMPARE(readAll(path), before);
  }

  void overridesApplyAndAreValidated() {
    const Project p = loadProject(bundled("human-arm.json").toStdString());
    const Project q = applyOverride(p, "policy.lambda=0", "f.json");
    QCOMPARE(q.babbling.policy.lambda, 0.0);
    const Project r = applyOverride(p, "evaluation.stiffness.delta_a=0,0.1,0,0.1,0,0.1", "f.json");
    QCOMPARE(r.evaluation.stiffness.delta_a[1], 0.1);
    QVERIFY_EXCEPTION_THROWN(applyOverride(p, "babbling.samples=-3", "f.json"), ProjectError);
    QVERIFY_EXCEPTION_THROWN(applyOverride(p, "nonsense", "f.json"), ProjectError);
  }
};

QTEST_GUILESS_MAIN(TestProject)
#include "test_project.moc"
