// `equilibria verify RUN_DIR`: re-runs a run (or compare) from its manifest.json into a
// temporary directory and compares every hashed file: "same bits", or the first difference.
#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QStringList>
#include <QTemporaryDir>
#include <algorithm>
#include <cstdio>

#include "app/cli.h"
#include "app/run_files.h"
#include "app/run_manifest.h"

namespace eq::cli {

namespace {

QJsonObject readManifest(const QString& dir) {
  QFile f(dir + "/manifest.json");
  if (!f.open(QIODevice::ReadOnly))
    throw UsageError((dir + "/manifest.json: cannot be read (not a run directory?)").toStdString());
  const QJsonObject m = QJsonDocument::fromJson(f.readAll()).object();
  if (m.value("format").toString() == kSweepManifestFormat)
    throw UsageError((dir +
                      "/manifest.json: a sweep's manifest; verify one of its runs: "
                      "equilibria verify " +
                      dir + "/runs/<id>")
                         .toStdString());
  if (m.value("format").toString() != kRunManifestFormat)
    throw UsageError((dir + "/manifest.json: format: not " + kRunManifestFormat).toStdString());
  return m;
}

QStringList fileLines(const QString& path) {
  QFile f(path);
  if (!f.open(QIODevice::ReadOnly | QIODevice::Text)) return {};
  return QString::fromUtf8(f.readAll()).split('\n');
}

// where the original and the re-run of one file first differ, in words
QString firstDifference(const QString& original, const QString& rerun, const QString& name,
                        const QString& recorded_sha) {
  if (!QFileInfo::exists(rerun)) return name + ": the re-run did not write it";
  if (manifestFileHash(original) != recorded_sha)
    return name +
           ": differs; the original file is gone or was changed after the run, so no "
           "line can be named";
  const QStringList a = fileLines(original), b = fileLines(rerun);
  for (int i = 0; i < std::max(a.size(), b.size()); ++i) {
    const QString la = i < a.size() ? a[i] : "<end of file>";
    const QString lb = i < b.size() ? b[i] : "<end of file>";
    if (la == lb) continue;
    QString where = QString("%1, line %2").arg(name).arg(i + 1);
    if (name.endsWith(".csv") && i > 0 && la.section(',', 0, 0).toInt() >= 0 &&
        name.endsWith("dataset.csv"))
      where += QString(" (sample %1)").arg(la.section(',', 0, 0));
    return where + "\n  original: " + la.left(240) + "\n  re-run:   " + lb.left(240);
  }
  return name + ": the lines agree; the difference is in a .json number's formatting";
}

std::vector<std::string> jsonStrings(const QJsonArray& a) {
  std::vector<std::string> out;
  for (const QJsonValue& v : a) out.push_back(v.toString().toStdString());
  return out;
}

}  // namespace

const CommandSpec kVerifyCommand{
    "verify",
    "RUN_DIR",
    1,
    1,
    "re-run a run or compare from its manifest.json: 'same bits' or the first difference",
    verifyCommand,
    false,
    {{"--keep", "DIR", "keep the re-run in DIR (default: a temporary directory)"}}};

int verifyCommand(const std::vector<std::string>& args) {
  const std::string dir_text = positional(args, {"--keep"});
  if (dir_text.empty()) throw UsageError("usage: equilibria verify RUN_DIR [--keep DIR]");
  const QString dir = QFileInfo(QString::fromStdString(dir_text)).absoluteFilePath();
  const QJsonObject manifest = readManifest(dir);
  const QJsonObject command = manifest.value("command").toObject();
  const QJsonObject project = manifest.value("project").toObject();
  const QString name = command.value("name").toString();
  std::vector<std::string> options = jsonStrings(command.value("options").toArray());
  if (hasFlag(options, "--robot") ||
      project.value("effective").toObject().value("plant").toObject().value("kind") == "remote")
    throw UsageError("verify: a run on a robot cannot be repeated bit for bit");
  int (*rerun)(const std::vector<std::string>&) = nullptr;
  if (name == "run") rerun = runCommand;
  if (name == "compare") rerun = compareCommand;
  if (!rerun)
    throw UsageError(("manifest.json: command.name: '" + name + "' cannot be re-run (run, compare)")
                         .toStdString());

  // another program may round differently: say so, and still compare
  const QJsonObject program = manifest.value("program").toObject();
  const QJsonObject self = manifestProgramJson();
  if (program.value("git_commit") != self.value("git_commit") ||
      program.value("version") != self.value("version") ||
      program.value("flags") != self.value("flags"))
    std::fprintf(stderr,
                 "verify: note: recorded by equilibria %s (commit %s, flags %s); this is %s "
                 "(commit %s, flags %s): same bits are only promised for the same program\n",
                 qPrintable(program.value("version").toString()),
                 qPrintable(program.value("git_commit").toString()),
                 qPrintable(program.value("flags").toString()),
                 qPrintable(self.value("version").toString()),
                 qPrintable(self.value("git_commit").toString()),
                 qPrintable(self.value("flags").toString()));

  QTemporaryDir tmp;
  if (!tmp.isValid()) throw std::runtime_error("verify: cannot create a temporary directory");
  const std::string keep = optionValue(args, "--keep");
  const QString out = keep.empty() ? tmp.path() + "/rerun" : QString::fromStdString(keep);
  if (!QDir().mkpath(out)) throw UsageError("--keep: cannot create " + out.toStdString());

  // the project: the same file if it is unchanged, else the manifest's effective settings (the
  // command line's --samples, --seed and --set are already applied in them)
  QString project_file = project.value("file").toString();
  if (fileSha256(project_file) != project.value("file_sha256").toString()) {
    std::fprintf(stderr,
                 "verify: %s is gone or changed since the run; using the settings in "
                 "manifest.json\n",
                 qPrintable(project_file));
    project_file = tmp.path() + "/project.json";
    writeTextFile(project_file,
                  QString::fromUtf8(QJsonDocument(project.value("effective").toObject()).toJson()));
    std::vector<std::string> kept;
    for (std::size_t i = 0; i < options.size(); ++i) {
      if (options[i] == "--samples" || options[i] == "--seed" || options[i] == "--set") {
        ++i;
        continue;
      }
      kept.push_back(options[i]);
    }
    options = kept;
  }
  std::vector<std::string> rerun_args{project_file.toStdString(), "--out", out.toStdString()};
  rerun_args.insert(rerun_args.end(), options.begin(), options.end());
  std::fprintf(stderr, "verify: re-running 'equilibria %s", qPrintable(name));
  for (const std::string& a : rerun_args) std::fprintf(stderr, " %s", a.c_str());
  std::fprintf(stderr, "'\n");
  const int rc = rerun(rerun_args);
  if (rc != 0) {
    std::printf("verify: the re-run failed (exit code %d)\n", rc);
    return 1;
  }

  // every recorded file, in the manifest's order
  int compared = 0;
  for (const QJsonValue& v : manifest.value("files").toArray()) {
    const QJsonObject entry = v.toObject();
    const QString rel = entry.value("path").toString();
    const QString recorded = entry.value("sha256").toString();
    ++compared;
    if (manifestFileHash(out + "/" + rel) == recorded) continue;
    std::printf("verify: DIFFERENT BITS: first difference in %s\n",
                qPrintable(firstDifference(dir + "/" + rel, out + "/" + rel, rel, recorded)));
    if (!keep.empty()) std::printf("verify: the re-run is in %s\n", keep.c_str());
    return 1;
  }
  std::printf("verify: same bits (%d files of %s re-run and compared)\n", compared,
              qPrintable(dir));
  return 0;
}

}  // namespace eq::cli
