// Tests for core/project/atomic_file: a write is all or nothing, every failure names the path
// and the OS error, a previous file survives a failed write, no temporary file is left behind,
// and a symbolic link or a device is never written through (issue 16.1).
#include <QDir>
#include <QFile>
#include <QTemporaryDir>
#include <QtTest>

#include <sys/resource.h>
#include <csignal>
#include <unistd.h>

#include "core/project/atomic_file.h"

using namespace eq;

namespace {
QByteArray readAll(const QString& path) {
  QFile f(path);
  return f.open(QIODevice::ReadOnly) ? f.readAll() : QByteArray("(unreadable)");
}
void writePlain(const QString& path, const QByteArray& data) {
  QFile f(path);
  QVERIFY(f.open(QIODevice::WriteOnly));
  f.write(data);
}
// the names in `dir` that carry the temporary-file marker
QStringList temporaries(const QString& dir) {
  QStringList out;
  for (const QString& n : QDir(dir).entryList(QDir::Files | QDir::Hidden | QDir::System))
    if (n.contains(kTempFileMarker)) out << n;
  return out;
}
QString writeError(const QString& path, const QByteArray& data) {
  try {
    writeFileAtomically(path.toStdString(), data);
  } catch (const WriteError& e) {
    return QString::fromStdString(e.what());
  }
  return {};
}
}  // namespace

class TestAtomicFile : public QObject {
  Q_OBJECT
 private slots:
  void writesAndReplacesWholeFiles() {
    QTemporaryDir dir;
    const QString path = dir.path() + "/a.csv";
    QCOMPARE(writeError(path, "first\n"), QString());
    QCOMPARE(readAll(path), QByteArray("first\n"));
    QCOMPARE(writeError(path, "second, longer\n"), QString());
    QCOMPARE(readAll(path), QByteArray("second, longer\n"));
    QCOMPARE(writeError(path, ""), QString());  // an empty file is a valid result
    QCOMPARE(readAll(path), QByteArray());
    QVERIFY(temporaries(dir.path()).isEmpty());
  }
  void aFullDiskLeavesThePreviousFileAndNoTemporary() {
    // a file-size limit makes write() fail with EFBIG part way, like a full device
    QTemporaryDir dir;
    const QString path = dir.path() + "/dataset.csv";
    writePlain(path, "previous run\n");
    struct rlimit old {};
    QVERIFY(getrlimit(RLIMIT_FSIZE, &old) == 0);
    signal(SIGXFSZ, SIG_IGN);  // report EFBIG instead of killing the process
    struct rlimit small = old;
    small.rlim_cur = 4096;
    QVERIFY(setrlimit(RLIMIT_FSIZE, &small) == 0);
    const QString e = writeError(path, QByteArray(100000, 'x'));
    setrlimit(RLIMIT_FSIZE, &old);
    QVERIFY2(e.startsWith(path + ": cannot be written ("), qPrintable(e));
    QVERIFY2(e.contains("too large"), qPrintable(e));  // strerror(EFBIG)
    QCOMPARE(readAll(path), QByteArray("previous run\n"));
    QVERIFY2(temporaries(dir.path()).isEmpty(), qPrintable(temporaries(dir.path()).join(' ')));
  }
  void aMissingDirectoryNamesThePathAndTheError() {
    QTemporaryDir dir;
    const QString path = dir.path() + "/no/such/dir/x.json";
    const QString e = writeError(path, "{}");
    QVERIFY2(e.startsWith(path + ": cannot create a temporary file"), qPrintable(e));
    QVERIFY2(e.contains("No such file or directory"), qPrintable(e));
    QVERIFY(writeError("/proc/x.json", "{}").startsWith("/proc/x.json: "));
  }
  void aSymbolicLinkIsNeitherFollowedNorReplaced() {
    QTemporaryDir out, elsewhere;
    const QString target = elsewhere.path() + "/precious.txt";
    writePlain(target, "keep me\n");
    const QString link = out.path() + "/dataset.csv";
    QVERIFY(QFile::link(target, link));
    const QString e = writeError(link, "new data\n");
    QVERIFY2(e.startsWith(link + ": is a symbolic link (to " + target + ")"), qPrintable(e));
    QCOMPARE(readAll(target), QByteArray("keep me\n"));
    QVERIFY(QFileInfo(link).isSymLink());
    QVERIFY(temporaries(out.path()).isEmpty());
  }
  void aDeviceIsNotReplaced() {
    const QString e = writeError("/dev/null", "x");
    QVERIFY2(e == "/dev/null: exists and is not a regular file; not replaced", qPrintable(e));
    QVERIFY(QFileInfo("/dev/null").exists() && !QFileInfo("/dev/null").isFile());
  }
  void aTemporaryLeftByAKillIsRemovedByTheNextWrite() {
    QTemporaryDir dir;
    const QString orphan = dir.path() + "/.report.json" + kTempFileMarker + "Ab12Cd";
    writePlain(orphan, "half a report");
    const QString other = dir.path() + "/.grid.csv" + kTempFileMarker + "Zz99Zz";
    writePlain(other, "another file's, left alone");
    QCOMPARE(writeError(dir.path() + "/report.json", "{}"), QString());
    QVERIFY(!QFile::exists(orphan));
    QVERIFY(QFile::exists(other));
  }
  void aProducerThatFailsLeavesNothing() {
    QTemporaryDir dir;
    const QString path = dir.path() + "/fig.png";
    writePlain(path, "old figure");
    QString seen;
    try {
      writeFileAtomically(path.toStdString(), [&](const std::string& temp) {
        seen = QString::fromStdString(temp);
        QFile f(seen);
        return f.open(QIODevice::WriteOnly) && f.write("partial") > 0 && false;
      });
      QFAIL("no error");
    } catch (const WriteError& e) {
      QVERIFY2(QString(e.what()).startsWith(path + ": cannot be written"), e.what());
    }
    QVERIFY(seen.contains(kTempFileMarker) && QFileInfo(seen).path() == dir.path());
    QCOMPARE(readAll(path), QByteArray("old figure"));
    QVERIFY(temporaries(dir.path()).isEmpty());
    writeFileAtomically(path.toStdString(), [&](const std::string& temp) {
      QFile f(QString::fromStdString(temp));
      return f.open(QIODevice::WriteOnly) && f.write("new figure") == 10;
    });
    QCOMPARE(readAll(path), QByteArray("new figure"));
  }
};

QTEST_APPLESS_MAIN(TestAtomicFile)
#include "test_atomic_file.moc"
