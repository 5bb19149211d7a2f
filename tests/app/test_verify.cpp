// Tests for app/run_manifest.cpp and app/cli_verify.cpp: a run writes manifest.json with the
// hashes of its files; `verify` re-runs it and says "same bits" (exit 0), or names the file,
// line and sample of the first difference (exit 1).
#include <QCryptographicHash>
#include <QFile>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QTemporaryDir>
#include <QtTest>

#include "tests/support/run_equilibria.h"

namespace {

using eq_test::Result;
Result run(const QStringList& args) { return eq_test::runEquilibria(args); }

QJsonObject readJson(const QString& path) {
  QFile f(path);
  if (!f.open(QIODevice::ReadOnly)) return {};
  return QJsonDocument::fromJson(f.readAll()).object();
}

QByteArray sha256(const QByteArray& bytes) {
  return QCryptographicHash::hash(bytes, QCryptographicHash::Sha256).toHex();
}

// a short run of the fast arm: 30 samples, no circle, a short stiffness run
const QStringList kRun{"run",       EQ_PROJECTS_DIR "/human-arm-fast.json",
                       "--samples", "30",
                       "--seed",    "3",
                       "--set",     "evaluation.circle_enabled=false",
                       "--set",     "evaluation.stiffness.projections=3",
                       "--set",     "evaluation.stiffness.measure_at=0,3"};

}  // namespace

class TestVerify : public QObject {
  Q_OBJECT

 private slots:
  void manifestRecordsTheRunAndItsFileHashes() {
    QTemporaryDir dir;
    QCOMPARE(run(kRun + QStringList{"--out", dir.path()}).code, 0);
    const QJsonObject m = readJson(dir.path() + "/manifest.json");
    QCOMPARE(m.value("format").toString(), QString("equilibria-run-manifest"));
    QCOMPARE(m.value("seed").toString(), QString("3"));
    QVERIFY(!m.value("program").toObject().value("git_commit").toString().isEmpty());
    QVERIFY(!m.value("program").toObject().value("flags").toString().isEmpty());
    const QString kernels = m.value("machine").toObject().value("training_kernels").toString();
    QVERIFY2(kernels == "avx512" || kernels == "portable" || kernels == "avx2",
             qPrintable(kernels));
    // the project file's hash is the SHA-256 of its bytes (independent computation here)
    QFile project(EQ_PROJECTS_DIR "/human-arm-fast.json");
    QVERIFY(project.open(QIODevice::ReadOnly));
    QCOMPARE(m.value("project").toObject().value("file_sha256").toString().toLatin1(),
             sha256(project.readAll()));
    // the effective settings carry the overrides
    const QJsonObject effective = m.value("project").toObject().value("effective").toObject();
    QCOMPARE(effective.value("seed").toDouble(), 3.0);
    // dataset.csv: the hash of its bytes; report.json: of its timing-free compact form
    bool saw_dataset = false, saw_report = false;
    for (const QJsonValue& v : m.value("files").toArray()) {
      const QJsonObject f = v.toObject();
      const QString path = f.value("path").toString();
      QFile file(dir.path() + "/" + path);
      QVERIFY2(file.open(QIODevice::ReadOnly), qPrintable(path));
      const QByteArray bytes = file.readAll();
      QVERIFY2(f.value("sha256").toString().size() == 64, qPrintable(path));
      if (path == "dataset.csv") {
        saw_dataset = true;
        QCOMPARE(f.value("sha256").toString().toLatin1(), sha256(bytes));
      }
      if (path == "report.json") {
        saw_report = true;
        QJsonObject o = QJsonDocument::fromJson(bytes).object();
        o.remove("timing");
        o.remove("journal");  // the journal's bookkeeping: a resumed run has the same results
        QCOMPARE(f.value("sha256").toString().toLatin1(),
                 sha256(QJsonDocument(o).toJson(QJsonDocument::Compact)));
      }
    }
    QVERIFY(saw_dataset && saw_report);
  }

  void verifySaysSameBitsThenFindsAChangedSample() {
    QTemporaryDir dir;
    QCOMPARE(run(kRun + QStringList{"--out", dir.path()}).code, 0);
    const Result same = run({"verify", dir.path()});
    QVERIFY2(same.code == 0, qPrintable(same.out + same.err));
    QVERIFY2(same.out.contains("same bits"), qPrintable(same.out));

    // a run whose dataset says something else at sample 7 (line 9: header, sample 0 on line 2)
    QFile f(dir.path() + "/dataset.csv");
    QVERIFY(f.open(QIODevice::ReadOnly));
    QList<QByteArray> lines = f.readAll().split('\n');
    f.close();
    QVERIFY(lines.size() > 10);
    QVERIFY(lines[8].startsWith("7,"));
    lines[8] = lines[8].replace(",", ",9");
    const QByteArray changed = lines.join('\n');
    QVERIFY(f.open(QIODevice::WriteOnly | QIODevice::Truncate));
    f.write(changed);
    f.close();
    // ... recorded as such in its manifest
    QJsonObject m = readJson(dir.path() + "/manifest.json");
    QJsonArray files = m.value("files").toArray();
    for (int i = 0; i < files.size(); ++i) {
      QJsonObject e = files[i].toObject();
      if (e.value("path") == "dataset.csv")
        e.insert("sha256", QString::fromLatin1(sha256(changed)));
      files[i] = e;
    }
    m.insert("files", files);
    QFile mf(dir.path() + "/manifest.json");
    QVERIFY(mf.open(QIODevice::WriteOnly | QIODevice::Truncate));
    mf.write(QJsonDocument(m).toJson());
    mf.close();
    const Result diff = run({"verify", dir.path()});
    QCOMPARE(diff.code, 1);
    QVERIFY2(diff.out.contains("dataset.csv, line 9 (sample 7)"), qPrintable(diff.out));
  }

  void notARunDirectoryIsBadInput() {
    QTemporaryDir dir;
    const Result r = run({"verify", dir.path()});
    QCOMPARE(r.code, 2);
    QVERIFY2(r.err.contains("manifest.json"), qPrintable(r.err));
  }
};

QTEST_GUILESS_MAIN(TestVerify)
#include "test_verify.moc"
