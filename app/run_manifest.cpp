// manifest.json: see run_manifest.h. The build facts come from app/CMakeLists.txt
// (EQ_GIT_COMMIT, EQ_BUILD_FLAGS, ... as compile definitions of this file only).
#include "app/run_manifest.h"

#include <QCryptographicHash>
#include <QDir>
#include <QDirIterator>
#include <QFile>
#include <QFileInfo>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QStringList>
#include <QSysInfo>
#include <algorithm>
#include <stdexcept>

#include "app/cli.h"
#include "app/run_files.h"
#include "core/learn/forward_model.h"
#include "core/project/project.h"

#ifndef EQ_VERSION
#define EQ_VERSION "unknown"
#endif
#ifndef EQ_GIT_COMMIT
#define EQ_GIT_COMMIT "unknown"
#endif
#ifndef EQ_BUILD_TYPE
#define EQ_BUILD_TYPE "unknown"
#endif
#ifndef EQ_BUILD_FLAGS
#define EQ_BUILD_FLAGS "unknown"
#endif
#ifndef EQ_COMPILER
#define EQ_COMPILER "unknown"
#endif

namespace eq {

namespace {

// members of result .json files that are not results: timings, the worker count, the path
// the project was read from (verify may re-run from the manifest's copy) and the journal's
// bookkeeping (its size and the samples a resumed run replayed: a run killed and resumed has
// the same results as one never stopped)
const QStringList kNotResults{"timing", "wall_s",       "cpu_s",   "sum_of_run_s",
                              "jobs",   "project_file", "write_s", "journal"};

QJsonValue withoutTimings(const QJsonValue& v) {
  if (v.isObject()) {
    QJsonObject out;
    const QJsonObject o = v.toObject();
    for (auto it = o.begin(); it != o.end(); ++it) {
      if (kNotResults.contains(it.key())) continue;
      out.insert(it.key(), withoutTimings(it.value()));
    }
    return out;
  }
  if (v.isArray()) {
    QJsonArray out;
    for (const QJsonValue& e : v.toArray()) out.append(withoutTimings(e));
    return out;
  }
  return v;
}

QString sha256Hex(const QByteArray& bytes) {
  return QString::fromLatin1(QCryptographicHash::hash(bytes, QCryptographicHash::Sha256).toHex());
}

// "model name" and the ISA flags that decide the arithmetic paths, from /proc/cpuinfo
QJsonObject machineJson() {
  QString model = "unknown";
  QStringList flags;
  QFile f("/proc/cpuinfo");
  if (f.open(QIODevice::ReadOnly | QIODevice::Text)) {
    const QStringList lines = QString::fromLatin1(f.readAll()).split('\n');
    for (const QString& line : lines) {
      const int colon = line.indexOf(':');
      if (colon < 0) continue;
      const QString key = line.left(colon).trimmed(), value = line.mid(colon + 1).trimmed();
      if (key == "model name" && model == "unknown") model = value;
      if (key == "flags" && flags.isEmpty()) flags = value.split(' ', Qt::SkipEmptyParts);
    }
  }
  const QStringList relevant{"sse2",     "sse4_2",   "avx",         "avx2",
                             "fma",      "f16c",     "avx512f",     "avx512dq",
                             "avx512bw", "avx512vl", "avx512_vnni", "avx512_bf16"};
  QJsonArray isa;
  for (const QString& flag : relevant)
    if (flags.contains(flag)) isa.append(flag);
  return {{"cpu_model", model},
          {"isa_flags", isa},
          {"architecture", QSysInfo::currentCpuArchitecture()},
          {"kernel", QSysInfo::kernelType() + " " + QSysInfo::kernelVersion()},
          {"training_kernels", ForwardModel::trainingKernels()}};
}

}  // namespace

QJsonObject manifestProgramJson() {
  return {{"name", "equilibria"},        {"version", EQ_VERSION},   {"git_commit", EQ_GIT_COMMIT},
          {"build_type", EQ_BUILD_TYPE}, {"compiler", EQ_COMPILER}, {"flags", EQ_BUILD_FLAGS}};
}

QString fileSha256(const QString& path) {
  QFile f(path);
  return f.open(QIODevice::ReadOnly) ? sha256Hex(f.readAll()) : QString();
}

QString manifestFileHash(const QString& path) {
  QFile f(path);
  if (!f.open(QIODevice::ReadOnly)) return {};
  const QByteArray bytes = f.readAll();
  if (!path.endsWith(".json")) return sha256Hex(bytes);
  const QJsonDocument doc = QJsonDocument::fromJson(bytes);
  if (doc.isNull()) return sha256Hex(bytes);
  const QJsonValue clean =
      withoutTimings(doc.isObject() ? QJsonValue(doc.object()) : QJsonValue(doc.array()));
  const QJsonDocument out =
      clean.isObject() ? QJsonDocument(clean.toObject()) : QJsonDocument(clean.toArray());
  return sha256Hex(out.toJson(QJsonDocument::Compact));
}

void writeRunManifest(const QString& run_dir, const RunManifestInput& input) {
  const QString dir = QDir(run_dir).absolutePath();  // --out may be relative
  // the effective settings: the project file with the command line's overrides, no learned state
  Project effective = cli::loadWithOverrides(input.arguments, input.project_file);
  effective.dataset = Dataset{};
  effective.network.reset();
  effective.history.clear();
  const QJsonObject settings = projectToJson(effective);

  QJsonArray args, options;
  bool project_seen = false;
  for (std::size_t i = 0; i < input.arguments.size(); ++i) {
    const std::string& a = input.arguments[i];
    args.append(QString::fromStdString(a));
    if (a == "--out") {
      if (i + 1 < input.arguments.size()) args.append(QString::fromStdString(input.arguments[++i]));
      continue;
    }
    if (!project_seen && a == input.project_file) {
      project_seen = true;
      continue;
    }
    options.append(QString::fromStdString(a));
  }
  const QString project_path =
      QFileInfo(QString::fromStdString(input.project_file)).absoluteFilePath();
  const QString project_sha = fileSha256(project_path);

  // every result file under dir, sorted by relative path
  QStringList paths;
  QDirIterator it(dir, QDir::Files, QDirIterator::Subdirectories);
  while (it.hasNext()) paths.append(QDir(dir).relativeFilePath(it.next()));
  std::sort(paths.begin(), paths.end());
  QJsonArray files, not_hashed;
  for (const QString& p : paths) {
    if (p == "manifest.json") continue;
    // not results: other file kinds, the project file itself when it lies in DIR (a sweep's
    // run reads DIR/project.json; its hash is project.file_sha256) and a sweep's task state
    // (kSweepTaskStateFile: pid, host, times), which a re-run does not write
    const bool input = QFileInfo(dir + "/" + p).absoluteFilePath() == project_path;
    if ((!p.endsWith(".csv") && !p.endsWith(".json")) || input || p == kSweepTaskStateFile) {
      not_hashed.append(p);
      continue;
    }
    files.append(QJsonObject{{"path", p}, {"sha256", manifestFileHash(dir + "/" + p)}});
  }

  const QJsonObject manifest{
      {"format", kRunManifestFormat},
      {"schema_version", 1},
      {"program", manifestProgramJson()},
      {"machine", machineJson()},
      {"command", QJsonObject{{"name", QString::fromStdString(input.command)},
                              {"arguments", args},
                              {"options", options},
                              {"training_threads", input.training_threads}}},
      {"project", QJsonObject{{"file", project_path},
                              {"file_sha256", project_sha},
                              {"effective_sha256",
                               sha256Hex(QJsonDocument(settings).toJson(QJsonDocument::Compact))},
                              {"effective", settings}}},
      {"seed", QString::number(effective.seed)},
      {"hash_rule", "sha256 of the bytes; for .json files of the document without the members " +
                        kNotResults.join(", ") + " (any depth), compact, keys sorted"},
      {"files", files},
      {"not_hashed", not_hashed}};
  writeTextFile(dir + "/manifest.json", QString::fromUtf8(QJsonDocument(manifest).toJson()));
}

SweepManifestSummary writeSweepManifest(const QString& sweep_dir, const QString& project_file,
                                        const std::vector<SweepManifestRun>& runs) {
  const QString dir = QDir(sweep_dir).absolutePath();
  SweepManifestSummary summary;
  QJsonArray runs_json;
  for (const SweepManifestRun& r : runs) {
    QJsonObject entry{{"id", r.id}, {"dir", r.dir}, {"state", r.state}};
    const QString path = dir + "/" + r.dir + "/manifest.json";
    QFile f(path);
    const QJsonObject m =
        f.open(QIODevice::ReadOnly) ? QJsonDocument::fromJson(f.readAll()).object() : QJsonObject();
    if (m.value("format").toString() == kRunManifestFormat) {
      ++summary.covered;
      const QJsonObject machine = m.value("machine").toObject();
      entry.insert("manifest", r.dir + "/manifest.json");
      entry.insert("manifest_sha256", fileSha256(path));
      entry.insert(
          "results_sha256",
          sha256Hex(QJsonDocument(m.value("files").toArray()).toJson(QJsonDocument::Compact)));
      entry.insert("git_commit", m.value("program").toObject().value("git_commit"));
      entry.insert("cpu_model", machine.value("cpu_model"));
      entry.insert("training_kernels", machine.value("training_kernels"));
    } else if (r.state == "done") {
      summary.missing.append(r.id);
    }
    runs_json.append(entry);
  }
  const QString project_path = QFileInfo(project_file).absoluteFilePath();
  const QJsonObject manifest{
      {"format", kSweepManifestFormat},
      {"schema_version", 1},
      {"program", manifestProgramJson()},
      {"machine", machineJson()},
      {"sweep", QJsonObject{{"file", "sweep.json"}, {"sha256", fileSha256(dir + "/sweep.json")}}},
      {"project", QJsonObject{{"file", project_path}, {"file_sha256", fileSha256(project_path)}}},
      {"runs_with_manifest", summary.covered},
      {"finished_runs_without_manifest", QJsonArray::fromStringList(summary.missing)},
      {"runs", runs_json}};
  writeTextFile(dir + "/manifest.json", QString::fromUtf8(QJsonDocument(manifest).toJson()));
  return summary;
}

}  // namespace eq
