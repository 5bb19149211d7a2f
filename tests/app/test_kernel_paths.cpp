// Same seed, same bits whichever training kernels run (issue 17): `equilibria run` of the fast
// projects with EQ_LEARN_KERNELS=avx512, avx2 and portable, and with a two-thread team, writes
// byte-identical dataset.csv, trained-project.json (the weights) and grid.csv. A kernel set
// this CPU cannot run is skipped with a message; the others must still agree.
#include <QFile>
#include <QProcessEnvironment>
#include <QTemporaryDir>
#include <QtTest>

#include "tests/support/run_equilibria.h"

namespace {

const char* kFiles[] = {"dataset.csv", "trained-project.json", "grid.csv"};

QByteArray readAll(const QString& path) {
  QFile f(path);
  return f.open(QIODevice::ReadOnly) ? f.readAll() : QByteArray();
}

/// The CPU's kernel sets, from the error message of an impossible choice (the binary is the
/// authority on what this CPU runs: "this CPU runs: avx2, portable)").
QStringList availableSets(const QString& project, const QString& dir) {
  QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
  env.insert("EQ_LEARN_KERNELS", "none");
  const eq_test::Result r =
      eq_test::runEquilibria({"run", project, "--samples", "3", "--out", dir}, 120000, env);
  const QString key = "this CPU runs: ";
  const int at = r.err.indexOf(key);
  if (at < 0) return {};
  const QString list = r.err.mid(at + key.size()).section(')', 0, 0);
  return list.split(", ", Qt::SkipEmptyParts);
}

}  // namespace

class TestKernelPaths : public QObject {
  Q_OBJECT
 private slots:
  void everyKernelPathAndTeamSizeGivesTheSameFiles_data() {
    QTest::addColumn<QString>("project");
    QTest::newRow("human-arm-fast") << EQ_PROJECTS_DIR "/human-arm-fast.json";
    QTest::newRow("pneumatic-robot-fast") << EQ_PROJECTS_DIR "/pneumatic-robot-fast.json";
  }
  void everyKernelPathAndTeamSizeGivesTheSameFiles() {
    QFETCH(QString, project);
    QTemporaryDir tmp;
    const QStringList sets = availableSets(project, tmp.path() + "/probe");
    QVERIFY2(sets.contains("portable"), "could not learn the CPU's kernel sets from equilibria");
    for (const char* name : {"avx512", "avx2"})
      if (!sets.contains(name)) qInfo("this CPU cannot run the %s kernels: skipped", name);
    struct Variant {
      QString label, kernels, threads;
    };
    QList<Variant> variants;
    for (const QString& s : sets) variants.append({s + ", 1 thread", s, "1"});
    variants.append({sets.front() + ", 2 threads", sets.front(), "2"});
    QByteArray reference[3];
    for (int v = 0; v < variants.size(); ++v) {
      QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
      env.insert("EQ_LEARN_KERNELS", variants[v].kernels);
      env.insert("EQ_TRAIN_THREADS", variants[v].threads);
      const QString out = tmp.path() + "/run" + QString::number(v);
      const eq_test::Result r =
          eq_test::runEquilibria({"run", project, "--seed", "1", "--out", out}, 600000, env);
      QVERIFY2(r.code == 0, qPrintable(variants[v].label + ": " + r.err));
      for (int f = 0; f < 3; ++f) {
        const QByteArray bytes = readAll(out + "/" + kFiles[f]);
        QVERIFY2(!bytes.isEmpty(), kFiles[f]);
        if (v == 0) {
          reference[f] = bytes;
          continue;
        }
        int first = 0;
        while (first < bytes.size() && first < reference[f].size() &&
               bytes[first] == reference[f][first])
          ++first;
        const int line = reference[f].left(first).count('\n') + 1;
        QVERIFY2(bytes == reference[f],
                 qPrintable(QString("%1 differs from %2 in %3 from line %4")
                                .arg(variants[v].label, variants[0].label, kFiles[f])
                                .arg(line)));
      }
      qInfo("%s: %s", qPrintable(variants[v].label), v ? "same bits" : "the reference");
    }
  }
};

QTEST_GUILESS_MAIN(TestKernelPaths)
#include "test_kernel_paths.moc"
