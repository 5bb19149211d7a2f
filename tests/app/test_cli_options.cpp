// Tests for the command-line tables (app/cli.h, app/cli_common.cpp): every subcommand refuses
// unknown options, repeated options, missing or empty values and extra arguments with exit
// code 2 and a message, before it runs; the usage lists every option (issue 16.3).
#include <QMap>
#include <QTemporaryDir>
#include <QtTest>

#include "tests/support/run_equilibria.h"

namespace {
using eq_test::Result;
Result run(const QStringList& args) { return eq_test::runEquilibria(args, 60000); }
const QString kArm = EQ_PROJECTS_DIR "/human-arm.json";

struct Option {
  QString name, kind;  // kind: flag, value, repeatable
};
struct Command {
  QString name;
  int min_positionals{0}, max_positionals{0};
  QList<Option> options;
};

// the tables as the binary reports them
QMap<QString, Command> listCommands() {
  const Result r = run({"help", "--list-options"});
  QMap<QString, Command> out;
  for (const QString& line : r.out.split('\n', Qt::SkipEmptyParts)) {
    const QStringList f = line.split('\t');
    if (f.size() != 3) continue;
    Command& c = out[f[0]];
    c.name = f[0];
    if (f[1].isEmpty()) {  // "name<TAB><TAB>POSITIONALS min max"
      const QStringList p = f[2].split(' ');
      c.min_positionals = p.value(p.size() - 2).toInt();
      c.max_positionals = p.value(p.size() - 1).toInt();
    } else {
      c.options.push_back({f[1], f[2]});
    }
  }
  return out;
}

// arguments that satisfy the command's positionals (they are checked before anything runs)
QStringList positionalsFor(const Command& c) {
  QStringList p;
  for (int i = 0; i < c.min_positionals; ++i) p << (c.name == "estop" ? "127.0.0.1:1" : kArm);
  return p;
}
QString sampleValue(const Option& o) { return o.name == "--set" ? "seed=3" : "1"; }

void expectRefused(const QStringList& args, const QString& message) {
  const Result r = run(args);
  QVERIFY2(r.code == 2, qPrintable(args.join(' ') + " -> " + QString::number(r.code) + "\n" +
                                   r.out.left(300) + r.err.left(300)));
  QVERIFY2(r.err.contains(message), qPrintable(args.join(' ') + ": " + r.err));
}
}  // namespace

class TestCliOptions : public QObject {
  Q_OBJECT
 private slots:
  void everySubcommandHasATable() {
    const QMap<QString, Command> commands = listCommands();
    for (const char* name :
         {"settle", "run", "reach", "bench", "compare", "figures", "robot-server", "estop", "gui"})
      QVERIFY2(commands.contains(name), name);
    // and the usage text lists every option of it
    for (const Command& c : commands) {
      const Result help = run({"help", c.name});
      QCOMPARE(help.code, 0);
      for (const Option& o : c.options)
        QVERIFY2(help.out.contains(o.name), qPrintable(c.name + " " + o.name));
    }
  }
  void everyOptionOfEverySubcommandIsCheckedStrictly() {
    int checked = 0;
    for (const Command& c : listCommands()) {
      const QStringList base = QStringList{c.name} + positionalsFor(c);
      expectRefused(base + QStringList{"--no-such-option"}, "unknown option '--no-such-option'");
      if (c.max_positionals >= 0) {
        QStringList extra = base;
        for (int i = static_cast<int>(positionalsFor(c).size()); i <= c.max_positionals; ++i)
          extra << kArm;
        expectRefused(extra, "unexpected argument");
      }
      for (const Option& o : c.options) {
        ++checked;
        if (o.kind == "flag") {
          expectRefused(base + QStringList{o.name, o.name}, o.name + ": given twice");
          continue;
        }
        expectRefused(base + QStringList{o.name}, o.name + ": missing value");
        expectRefused(base + QStringList{o.name, ""}, o.name + ": empty value");
        expectRefused(base + QStringList{o.name + "=" + sampleValue(o)},
                      "write the value after a space");
        if (o.kind == "value")
          expectRefused(base + QStringList{o.name, sampleValue(o), o.name, sampleValue(o)},
                        o.name + ": given twice");
      }
    }
    QVERIFY2(checked >= 30, qPrintable(QString::number(checked)));
  }
  void theCasesOfIssue16AreRefused() {
    // each of these ran (or crashed) on the main of 2026-12-17
    expectRefused({"run", kArm, "--out", "/tmp/never", "--sampels", "2"},
                  "unknown option '--sampels'");
    expectRefused({"settle", kArm, "--uu", "0.1"}, "unknown option '--uu'");
    expectRefused({"settle", kArm, kArm}, "unexpected argument");
    expectRefused(
        {"settle", kArm, "--u", "0.1,0.1,0.1,0.1,0.1,0.1", "--u", "0.2,0.2,0.2,0.2,0.2,0.2"},
        "--u: given twice");
    expectRefused({"settle", kArm, "--u", ""}, "--u: empty value");
    expectRefused({"bench", kArm, "--settles", "3x"}, "--settles: '3x' is not an integer in [1, ");
    expectRefused({"bench", kArm, "--settles", "0"}, "--settles: '0' is not an integer in [1, ");
    expectRefused({"bench", kArm, "--settles", "-1"}, "--settles: '-1' is not an integer");
    expectRefused({"run", kArm}, "");  // --out missing: the command's own usage
  }
  void aNegativeNumberIsAValueNotAnOption() {
    const Result r = run({"settle", kArm, "--u", "-0.1,0.1,0.1,0.1,0.1,0.1"});
    QCOMPARE(r.code, 2);
    QVERIFY2(r.err.contains("entry 1 (EF)"), qPrintable(r.err));  // reached the range check
  }
  void goodArgumentsStillRun() {
    QTemporaryDir dir;
    // (bench now measures the whole speed table, minutes: settle stands for the strict parser)
    const Result r = run({"settle", kArm, "--u", "0.23,0.1,0.1,0.1,0.2,0.1"});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QVERIFY2(r.out.contains("hand position"), qPrintable(r.out));
  }
};

QTEST_GUILESS_MAIN(TestCliOptions)
#include "test_cli_options.moc"
