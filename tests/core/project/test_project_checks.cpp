// Tests for core/project/project_checks: settings that are valid one by one but not together
// are refused at load with file and field path, for every subcommand alike; projects that
// cannot fit in memory are refused with the estimate; hour-long runs are warned about
// (issue 16.4, 16.5).
#include <QFile>
#include <QJsonArray>
#include <QJsonDocument>
#include <QtTest>

#include "core/project/project.h"
#include "core/project/project_checks.h"

using namespace eq;

namespace {
QJsonObject bundled(const char* name) {
  QFile f(QString(EQ_PROJECTS_DIR) + "/" + name);
  f.open(QIODevice::ReadOnly);
  return QJsonDocument::fromJson(f.readAll()).object();
}
// `root` with the value at the dotted `path` replaced (or removed when `value` is undefined)
QJsonObject with(QJsonObject root, const QStringList& path, const QJsonValue& value) {
  if (path.size() == 1) {
    if (value.isUndefined())
      root.remove(path[0]);
    else
      root.insert(path[0], value);
    return root;
  }
  root.insert(path[0], with(root.value(path[0]).toObject(), path.mid(1), value));
  return root;
}
QString loadError(const QJsonObject& root) {
  try {
    projectFromJson(root, "p.json");
  } catch (const ProjectError& e) {
    return QString::fromStdString(e.what());
  }
  return {};
}
}  // namespace

class TestProjectChecks : public QObject {
  Q_OBJECT
 private slots:
  void theBundledProjectsPass() {
    for (const char* name : {"human-arm.json", "human-arm-fast.json", "pneumatic-robot.json",
                             "pneumatic-robot-fast.json"}) {
      QVERIFY2(loadError(bundled(name)).isEmpty(), qPrintable(loadError(bundled(name))));
      const Project p = projectFromJson(bundled(name), name);
      QVERIFY2(slowRunWarning(p, name).empty(), slowRunWarning(p, name).c_str());
    }
  }
  void u0AboveUMaxIsRefused() {
    const QJsonObject root =
        with(bundled("human-arm.json"), {"policy", "u_max"}, QJsonArray{1, 1, 0.05, 1, 1, 1});
    const QString e = loadError(root);
    QVERIFY2(e.startsWith("p.json: policy.u0[2]: 0.1 is above policy.u_max[2] = 0.05"),
             qPrintable(e));
  }
  void aMuscleInTwoAntagonistPairsIsRefusedAtLoad() {
    const QJsonObject root = with(bundled("human-arm.json"), {"plant", "antagonist_pairs"},
                                  QJsonArray{QJsonArray{0, 1}, QJsonArray{1, 2}});
    const QString e = loadError(root);
    QVERIFY2(e.startsWith("p.json: plant.antagonist_pairs[1]: shares a muscle with "
                          "antagonist_pairs[0]"),
             qPrintable(e));
  }
  void aTrainingPathItsSettingsCannotMakeIsRefusedAtLoad() {
    // without "rays" the star has the default 15 rays; 32 targets are not 2 x 15 x k
    const QJsonObject root =
        with(bundled("pneumatic-robot.json"), {"babbling", "targets", "rays"}, QJsonValue());
    const QString e = loadError(root);
    QVERIFY2(e.startsWith("p.json: babbling.targets."), qPrintable(e));
    QVERIFY2(e.contains("rays"), qPrintable(e));
  }
  void aNetworkThatCannotFitInMemoryIsRefusedWithTheEstimate() {
    const QJsonObject root =
        with(bundled("human-arm.json"), {"model", "hidden_sizes"}, QJsonArray{100000, 100000});
    const QString e = loadError(root);
    QVERIFY2(e.startsWith("p.json: model.hidden_sizes: a run needs about "), qPrintable(e));
    QVERIFY2(e.contains(" GB of memory") && e.contains("more than this machine's"), qPrintable(e));
    // the estimate: 1e10 weights of 4 bytes at least, whatever else is counted
    const Project p = projectFromJson(bundled("human-arm.json"), "p.json");
    Project big = p;
    big.babbling.model.mlp.hidden_sizes = {100000, 100000};
    QVERIFY(estimateResources(big).network_weights > 1e10);
    QVERIFY(estimateResources(big).memory_bytes > 4e10);
  }
  void anHourLongRunIsWarnedAboutNotRefused() {
    const QJsonObject root =
        with(bundled("human-arm-fast.json"), {"evaluation", "circle_targets"}, 100000);
    QVERIFY(loadError(root).isEmpty());
    Project p = projectFromJson(root, "p.json");
    p.babbling.samples = 3;
    // issue 16: 112 s measured for a 3-sample run with 100000 circle targets: minutes, no warning
    QVERIFY(estimateResources(p).circle_s > 30 && estimateResources(p).circle_s < 600);
    p.evaluation.circle_targets = 100000;
    p.babbling.samples = 20000;  // training grows with the square of the samples
    const std::string w = slowRunWarning(p, "p.json");
    QVERIFY2(QString::fromStdString(w).startsWith("p.json: warning: a run of this project is "
                                                  "estimated to take about "),
             w.c_str());
    QVERIFY2(QString::fromStdString(w).contains(" h on one core"), w.c_str());
  }
  void theEstimateOfTheBundledRunIsTheRightOrder() {
    // README: a 1200-sample run of human-arm.json trains 58-72 s, ~14.4 M sample-epochs
    const Project p = projectFromJson(bundled("human-arm.json"), "p.json");
    const ResourceEstimate e = estimateResources(p);
    QVERIFY2(e.training_s > 30 && e.training_s < 150, qPrintable(QString::number(e.training_s)));
    QVERIFY(e.total_s() < 600);
  }
  void aTrainedNetworkWithoutX0IsRefused() {
    // reach on such a project predicted around (0, 0) and missed by 271 mm (issue 16.5)
    Project p = projectFromJson(bundled("human-arm-fast.json"), "p.json");
    MlpWeights w;
    int previous = 6;
    for (int h : p.babbling.model.mlp.hidden_sizes) {
      w.W.push_back(Eigen::MatrixXf::Zero(h, previous));
      w.b.push_back(Eigen::VectorXf::Zero(h));
      previous = h;
    }
    w.W.push_back(Eigen::MatrixXf::Zero(2, previous));
    w.b.push_back(Eigen::VectorXf::Zero(2));
    p.network = w;
    p.x0_m = Eigen::Vector2d(0.5, 0.0);
    QJsonObject root = projectToJson(p);
    QVERIFY(loadError(root).isEmpty());
    QJsonObject state = root.value("state").toObject();
    state.remove("x0_m");
    root.insert("state", state);
    const QString e = loadError(root);
    QVERIFY2(e.startsWith("p.json: state.x0_m: is missing"), qPrintable(e));
    // a network of the wrong shape is refused at load too, not when reach sets the weights
    p.babbling.model.mlp.hidden_sizes = {16};
    const QString shape = loadError(projectToJson(p));
    QVERIFY2(shape.startsWith("p.json: state.network.layers"), qPrintable(shape));
  }
};

QTEST_APPLESS_MAIN(TestProjectChecks)
#include "test_project_checks.moc"
