// A seeded, bounded fuzz test of the project loader (issue 16.8): mutants of every bundled
// project go through parseProject() in process. Each must be accepted or refused with a
// ProjectError that names the file and then a field path or a byte offset; any other
// exception, a crash or a hang fails the test. Prints the counts (files, mutants, refusals by
// kind) and writes them to project_fuzz_counts.txt in the working directory.
#include <QDir>
#include <QFile>
#include <QRegularExpression>
#include <QtTest>
#include <chrono>
#include <cstdio>

#include "core/base/rng.h"
#include "core/project/project.h"

using namespace eq;

namespace {

constexpr int kMutantsPerFile = 3000;

// values a careless edit or an unfriendly file puts in place of a number or a string
const char* const kNastyValues[] = {
    "4294967296",  "-1",         "0",    "1e308",        "-1e308", "NaN", "1e-320",
    "100000",      "\"\"",       "null", "true",         "[]",     "{}",  "[100000, 100000]",
    "\"\\u0000\"", "2147483648", "0.5",  "[[0,1],[0,1]]"};

QByteArray mutate(QByteArray t, Rng& rng) {
  const int kinds = 8;
  const int edits = 1 + rng.uniformInt(3);
  for (int e = 0; e < edits && !t.isEmpty(); ++e) {
    const int at = rng.uniformInt(t.size());
    const int len = 1 + rng.uniformInt(std::min(64, t.size() - at));
    switch (rng.uniformInt(kinds)) {
      case 0:  // one byte flipped to anything (NUL and control bytes included)
        t[at] = static_cast<char>(rng.uniformInt(256));
        break;
      case 1:  // a span deleted
        t.remove(at, len);
        break;
      case 2: {  // a span copied elsewhere: duplicate keys, repeated entries
        const QByteArray span = t.mid(at, len);
        t.insert(rng.uniformInt(t.size()), span);
        break;
      }
      case 3: {  // a number replaced by a nasty value
        static const QRegularExpression number("-?[0-9][0-9.eE+-]*");
        const QRegularExpressionMatch m = number.match(QString::fromLatin1(t), at);
        if (m.hasMatch())
          t.replace(m.capturedStart(), m.capturedLength(),
                    kNastyValues[rng.uniformInt(int(std::size(kNastyValues)))]);
        break;
      }
      case 4: {  // a whole "key": value line duplicated just after itself
        const int start = t.lastIndexOf('\n', at) + 1;
        const int end = t.indexOf('\n', at);
        if (end > start) t.insert(end + 1, t.mid(start, end - start + 1));
        break;
      }
      case 5:  // truncated
        t.truncate(at);
        break;
      case 6: {  // a key's line removed (a missing field)
        const int start = t.lastIndexOf('\n', at) + 1;
        const int end = t.indexOf('\n', at);
        if (end > start) t.remove(start, end - start + 1);
        break;
      }
      default:  // a long string value
        t.insert(at, "\"" + QByteArray(1000 + rng.uniformInt(100000), 'x') + "\"");
        break;
    }
  }
  return t;
}

}  // namespace

class TestProjectFuzz : public QObject {
  Q_OBJECT
 private slots:
  void mutantsAreAcceptedOrRefusedNamingTheField() {
    const QStringList files = QDir(EQ_PROJECTS_DIR).entryList({"*.json"}, QDir::Files);
    QVERIFY(files.size() >= 4);
    // "file: a.b[3].c: ...", "file: byte N: ...", "file: malformed JSON at byte N: ..."
    // a path segment is a name with [index] suffixes, or an odd key quoted: 'a b'
    const QString segment = R"((?:[A-Za-z_][A-Za-z0-9_]*|'[^']*')(?:\[\d+\])*)";
    const QRegularExpression field("^" + segment + "(?:\\." + segment + ")*(?: / [a-z_.]+)?: ");
    const QRegularExpression offset(R"(^(byte \d+: |malformed JSON at byte \d+: ))");
    int mutants = 0, accepted = 0, named_field = 0, named_offset = 0, whole_document = 0;
    const auto t0 = std::chrono::steady_clock::now();
    for (const QString& name : files) {
      QFile f(QString(EQ_PROJECTS_DIR) + "/" + name);
      QVERIFY(f.open(QIODevice::ReadOnly));
      const QByteArray original = f.readAll();
      Rng rng(Rng::deriveSeed(20260416, static_cast<std::uint64_t>(qHash(name))));
      const std::string file = "fuzz/" + name.toStdString();
      for (int k = 0; k < kMutantsPerFile; ++k, ++mutants) {
        const QByteArray text = mutate(original, rng);
        try {
          parseProject(text, file);
          ++accepted;
        } catch (const ProjectError& e) {
          const QString message = QString::fromUtf8(e.what());
          QVERIFY2(message.startsWith(QString::fromStdString(file) + ": "), e.what());
          const QString rest = message.mid(int(file.size()) + 2);
          QVERIFY2(!message.contains(QChar(0)), "a NUL in the message");
          QVERIFY2(message.size() < 1000, qPrintable(message.left(200)));
          if (offset.match(rest).hasMatch())
            ++named_offset;
          else if (rest == "the top level must be a JSON object")
            ++whole_document;
          else if (field.match(rest).hasMatch())
            ++named_field;
          else
            QFAIL(qPrintable("refusal names no field or offset: " + message.left(300)));
        } catch (const std::exception& e) {
          QFAIL(qPrintable(
              QString("mutant %1 of %2: not a ProjectError: %3").arg(k).arg(name, e.what())));
        }
      }
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const QString counts =
        QString(
            "files fuzzed %1, mutants %2, accepted %3, refused naming a field %4, "
            "naming a byte offset %5, whole document %6, %7 s\n")
            .arg(files.size())
            .arg(mutants)
            .arg(accepted)
            .arg(named_field)
            .arg(named_offset)
            .arg(whole_document)
            .arg(seconds, 0, 'f', 1);
    std::printf("%s", counts.toUtf8().constData());
    QFile out("project_fuzz_counts.txt");
    if (out.open(QIODevice::WriteOnly)) out.write(counts.toUtf8());
    QCOMPARE(accepted + named_field + named_offset + whole_document, mutants);
    QVERIFY(named_field > mutants / 10);  // the mutants reach the field checks, not only the parser
  }
  void everyDuplicatedKeyLineIsRefusedNamingTheKey() {
    // QJsonDocument keeps the last of two equal keys; the loader must refuse them (issue 16.4)
    int lines = 0;
    for (const QString& name : QDir(EQ_PROJECTS_DIR).entryList({"*.json"}, QDir::Files)) {
      QFile f(QString(EQ_PROJECTS_DIR) + "/" + name);
      QVERIFY(f.open(QIODevice::ReadOnly));
      const QList<QByteArray> original = f.readAll().split('\n');
      const QRegularExpression key_line(R"re(^\s*"([A-Za-z0-9_]+)":\s*[^{}\[\]]*,\s*$)re");
      for (int i = 0; i < original.size(); ++i) {
        const QRegularExpressionMatch m = key_line.match(QString::fromUtf8(original[i]));
        if (!m.hasMatch()) continue;  // scalar "key": value, lines only
        QList<QByteArray> copy = original;
        copy.insert(i + 1, original[i]);
        ++lines;
        try {
          parseProject(copy.join('\n'), "dup.json");
          QFAIL(qPrintable(name + ": line " + QString::number(i + 1) + " twice was accepted"));
        } catch (const ProjectError& e) {
          const QString message = e.what();
          QVERIFY2(message.startsWith("dup.json: ") &&
                       message.contains(m.captured(1) + ": given twice in one object"),
                   e.what());
        }
      }
    }
    std::printf("duplicated key lines refused: %d\n", lines);
    QVERIFY(lines > 100);
  }
};

QTEST_APPLESS_MAIN(TestProjectFuzz)
#include "test_project_fuzz.moc"
