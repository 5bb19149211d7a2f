#include "app/cli_sweep_plan.h"

#include <QCryptographicHash>
#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QJsonArray>
#include <QJsonDocument>
#include <QProcess>
#include <QStringList>
#include <QSysInfo>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <map>
#include <set>
#include <stdexcept>

#include "app/cli.h"
#include "app/run_manifest.h"
#include "core/project/atomic_file.h"
#include "core/project/json_reader.h"
#include "core/project/project.h"

namespace eq::cli {
namespace {

/// Splits at commas outside [brackets].
std::vector<std::string> splitTopLevel(const std::string& text) {
  std::vector<std::string> out;
  std::string part;
  int depth = 0;
  for (char c : text) {
    if (c == '[') ++depth;
    if (c == ']') --depth;
    if (c == ',' && depth == 0) {
      out.push_back(part);
      part.clear();
    } else {
      part += c;
    }
  }
  out.push_back(part);
  return out;
}

bool toNumber(const std::string& s, double* v) {
  bool ok = false;
  *v = QString::fromStdString(s).trimmed().toDouble(&ok);
  return ok;
}

std::vector<std::string> stringsOf(const QJsonValue& v) {
  std::vector<std::string> out;
  for (const QJsonValue& s : v.toArray()) out.push_back(s.toString().toStdString());
  return out;
}

/// True if `pid` is a live `equilibria sweep-task` process on this machine (not a reused pid).
bool taskProcessAlive(qint64 pid) {
  if (pid <= 0) return false;
  if (::kill(static_cast<pid_t>(pid), 0) != 0 && errno != EPERM) return false;
  QFile cmdline(QString("/proc/%1/cmdline").arg(pid));
  if (!cmdline.open(QIODevice::ReadOnly)) return true;  // no /proc: trust kill()
  return cmdline.readAll().contains("sweep-task");
}

/// Tasks and sweep-status read sweep.json and task.json while others write them: never torn.
/// (One writer for every file: core/project/atomic_file.h, with the path and the OS error.)
void writeAtomically(const QString& path, const QByteArray& bytes) {
  writeFileAtomically(path.toStdString(), bytes);
}

}  // namespace

QString SweepRun::settingLabel() const {
  QStringList parts;
  for (const auto& [key, value] : setting) parts << QString::fromStdString(key + "=" + value);
  return parts.join(", ");
}

SweepAxis parseVary(const std::string& text) {
  const size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size())
    throw UsageError("--vary " + text + ": expected key=v1,v2,... or key=FROM:TO:STEP");
  SweepAxis axis{text.substr(0, eq), {}};
  if (axis.key == "seed" || axis.key == "method")
    throw UsageError("--vary " + text + ": use --seeds / --methods for the " + axis.key);
  for (std::string part : splitTopLevel(text.substr(eq + 1))) {
    part = QString::fromStdString(part).trimmed().toStdString();
    if (part.empty()) throw UsageError("--vary " + text + ": empty value");
    if (part.front() == '[' && part.back() == ']') {  // an array setting, e.g. policy.u0
      axis.values.push_back(part.substr(1, part.size() - 2));
      continue;
    }
    const QStringList range = QString::fromStdString(part).split(':');
    if (range.size() == 3) {
      double from = 0, to = 0, step = 0;
      if (!toNumber(range[0].toStdString(), &from) || !toNumber(range[1].toStdString(), &to) ||
          !toNumber(range[2].toStdString(), &step) || step <= 0 || to < from)
        throw UsageError("--vary " + text + ": range '" + part +
                         "' must be FROM:TO:STEP with numbers, STEP > 0 and TO >= FROM");
      // inclusive of TO up to rounding; at most 1000 values
      const double count = std::floor((to - from) / step + 1e-9) + 1;
      if (count > 1000) throw UsageError("--vary " + text + ": range gives more than 1000 values");
      for (int i = 0; i < static_cast<int>(count); ++i)
        axis.values.push_back(QString::number(from + i * step, 'g', 12).toStdString());
      continue;
    }
    axis.values.push_back(part);
  }
  return axis;
}

std::vector<std::uint64_t> parseSeedList(const std::string& text) {
  std::vector<std::uint64_t> seeds;
  auto integer = [&](const QString& s) {
    bool ok = false;
    const qulonglong v = s.trimmed().toULongLong(&ok);
    if (!ok)
      throw UsageError("--seeds: '" + s.toStdString() +
                       "' is not a non-negative integer "
                       "(expected e.g. 1-10 or 1,3,5)");
    return static_cast<std::uint64_t>(v);
  };
  for (const QString& part : QString::fromStdString(text).split(',', Qt::SkipEmptyParts)) {
    const QStringList ends = part.split('-');
    if (ends.size() == 1) {
      seeds.push_back(integer(ends[0]));
    } else if (ends.size() == 2) {
      const std::uint64_t a = integer(ends[0]), b = integer(ends[1]);
      if (b < a || b - a > 10000)
        throw UsageError("--seeds: range '" + part.toStdString() + "' must be low-high");
      for (std::uint64_t s = a; s <= b; ++s) seeds.push_back(s);
    } else {
      throw UsageError("--seeds: '" + part.toStdString() + "' is not a seed or a range low-high");
    }
  }
  if (seeds.empty()) throw UsageError("--seeds: no seed given");
  return seeds;
}

void buildSweepRuns(SweepPlan& plan, const QString& dir) {
  Project base = loadProject(plan.project_file);
  for (const std::string& o : plan.common_overrides)
    base = applyOverride(base, o, plan.project_file);
  plan.project_name = base.name;
  plan.runs.clear();
  std::set<std::string> ids;
  // odometer over the axes (the last axis turns fastest), then methods, then seeds
  std::vector<size_t> at(plan.axes.size(), 0);
  for (bool more = true; more;) {
    std::vector<std::pair<std::string, std::string>> setting;
    Project varied = base;
    for (size_t a = 0; a < plan.axes.size(); ++a) {
      setting.emplace_back(plan.axes[a].key, plan.axes[a].values[at[a]]);
      varied = applyOverride(varied, plan.axes[a].key + "=" + plan.axes[a].values[at[a]],
                             plan.project_file);
    }
    for (const std::string& method : plan.methods)
      for (std::uint64_t seed : plan.seeds) {
        SweepRun run;
        run.index = static_cast<int>(plan.runs.size());
        run.method = method;
        run.seed = seed;
        run.setting = setting;
        run.overrides = plan.common_overrides;
        for (const auto& [key, value] : setting) run.overrides.push_back(key + "=" + value);
        run.overrides.push_back("seed=" + std::to_string(seed));
        const Project p = applyOverride(varied, "seed=" + std::to_string(seed), plan.project_file);
        // the id: a hash of the canonical (sorted-key, compact) JSON of what the run computes
        const QJsonObject settings{{"method", QString::fromStdString(method)},
                                   {"project", projectToJson(p)}};
        const QByteArray hash = QCryptographicHash::hash(
            QJsonDocument(settings).toJson(QJsonDocument::Compact), QCryptographicHash::Sha256);
        run.id =
            method + "-seed" + std::to_string(seed) + "-" + hash.toHex().left(10).toStdString();
        if (!ids.insert(run.id).second)
          throw UsageError("the sweep has the same run twice (" + run.settingLabel().toStdString() +
                           ", method " + method + ", seed " + std::to_string(seed) +
                           "): remove the duplicate value");
        const QString run_dir = dir + "/" + run.dir();
        if (!QDir().mkpath(run_dir))
          throw UsageError("--out: cannot create " + run_dir.toStdString());
        if (!QFile::exists(run_dir + "/project.json"))
          saveProject(p, (run_dir + "/project.json").toStdString());
        plan.runs.push_back(std::move(run));
      }
    // next axis combination
    more = false;
    for (size_t a = plan.axes.size(); a-- > 0;) {
      if (++at[a] < plan.axes[a].values.size()) {
        more = true;
        break;
      }
      at[a] = 0;
    }
  }
}

void saveSweepPlan(const SweepPlan& plan, const QString& dir) {
  QJsonArray axes, runs, submissions, seeds;
  for (const SweepAxis& a : plan.axes)
    axes.append(
        QJsonObject{{"key", QString::fromStdString(a.key)}, {"values", toJsonArray(a.values)}});
  for (std::uint64_t s : plan.seeds) seeds.append(static_cast<double>(s));
  for (const SweepRun& r : plan.runs) {
    QJsonObject setting;
    for (const auto& [key, value] : r.setting)
      setting.insert(QString::fromStdString(key), QString::fromStdString(value));
    runs.append(QJsonObject{{"index", r.index},
                            {"id", QString::fromStdString(r.id)},
                            {"method", QString::fromStdString(r.method)},
                            {"seed", static_cast<double>(r.seed)},
                            {"setting", setting},
                            {"overrides", toJsonArray(r.overrides)},
                            {"dir", r.dir()}});
  }
  for (const SweepSubmission& s : plan.submissions)
    submissions.append(QJsonObject{{"job_id", QString::fromStdString(s.job_id)},
                                   {"array", QString::fromStdString(s.array)}});
  const QJsonObject root{{"format", "equilibria-sweep"},
                         {"version", 1},
                         {"project_file", QString::fromStdString(plan.project_file)},
                         {"project", QString::fromStdString(plan.project_name)},
                         {"common_overrides", toJsonArray(plan.common_overrides)},
                         {"axes", axes},
                         {"methods", toJsonArray(plan.methods)},
                         {"seeds", seeds},
                         {"backend", QString::fromStdString(plan.backend)},
                         {"executable", QString::fromStdString(plan.executable)},
                         {"slurm_submissions", submissions},
                         {"runs", runs}};
  writeAtomically(dir + "/sweep.json", QJsonDocument(root).toJson());
}

SweepPlan loadSweepPlan(const QString& dir) {
  const QString path = dir + "/sweep.json";
  QFile f(path);
  if (!f.open(QIODevice::ReadOnly))
    throw UsageError(path.toStdString() + ": cannot be read (not a sweep directory?)");
  const QJsonObject root = QJsonDocument::fromJson(f.readAll()).object();
  if (root.value("format").toString() != "equilibria-sweep")
    throw UsageError(path.toStdString() + ": format: expected 'equilibria-sweep'");
  SweepPlan plan;
  plan.project_file = root.value("project_file").toString().toStdString();
  plan.project_name = root.value("project").toString().toStdString();
  plan.common_overrides = stringsOf(root.value("common_overrides"));
  for (const QJsonValue& a : root.value("axes").toArray())
    plan.axes.push_back({a.toObject().value("key").toString().toStdString(),
                         stringsOf(a.toObject().value("values"))});
  plan.methods = stringsOf(root.value("methods"));
  for (const QJsonValue& s : root.value("seeds").toArray())
    plan.seeds.push_back(static_cast<std::uint64_t>(s.toDouble()));
  plan.backend = root.value("backend").toString().toStdString();
  plan.executable = root.value("executable").toString().toStdString();
  for (const QJsonValue& s : root.value("slurm_submissions").toArray())
    plan.submissions.push_back({s.toObject().value("job_id").toString().toStdString(),
                                s.toObject().value("array").toString().toStdString()});
  for (const QJsonValue& v : root.value("runs").toArray()) {
    const QJsonObject o = v.toObject();
    SweepRun r;
    r.index = o.value("index").toInt();
    r.id = o.value("id").toString().toStdString();
    r.method = o.value("method").toString().toStdString();
    r.seed = static_cast<std::uint64_t>(o.value("seed").toDouble());
    r.overrides = stringsOf(o.value("overrides"));
    // the axis order of sweep.json, not the JSON object's sorted keys
    const QJsonObject setting = o.value("setting").toObject();
    for (const SweepAxis& a : plan.axes)
      r.setting.emplace_back(a.key,
                             setting.value(QString::fromStdString(a.key)).toString().toStdString());
    if (r.id.empty() || r.index != static_cast<int>(plan.runs.size()))
      throw UsageError(path.toStdString() + ": runs[" + std::to_string(plan.runs.size()) +
                       "]: missing id or index out of order");
    plan.runs.push_back(std::move(r));
  }
  return plan;
}

const char* runStateName(RunState s) {
  switch (s) {
    case RunState::NotStarted:
      return "not started";
    case RunState::Queued:
      return "queued";
    case RunState::Running:
      return "running";
    case RunState::Done:
      return "done";
    case RunState::Failed:
      return "failed";
  }
  return "?";
}

void writeTaskState(const QString& run_dir, const QJsonObject& state) {
  writeAtomically(run_dir + "/" + kSweepTaskStateFile, QJsonDocument(state).toJson());
}

QJsonObject readTaskState(const QString& run_dir) {
  QFile f(run_dir + "/" + kSweepTaskStateFile);
  if (!f.open(QIODevice::ReadOnly)) return {};
  return QJsonDocument::fromJson(f.readAll()).object();
}

RunStatus readRunStatus(const QString& dir, const SweepRun& run, const std::string& queue_state) {
  const QString run_dir = dir + "/" + run.dir();
  const QJsonObject task = readTaskState(run_dir);
  const bool here = task.value("host").toString() == QSysInfo::machineHostName();
  const bool alive = task.value("state").toString() == "running" && here &&
                     taskProcessAlive(static_cast<qint64>(task.value("pid").toDouble()));
  if (queue_state == "RUNNING" || queue_state == "COMPLETING" || alive)
    return {RunState::Running, "on " + task.value("host").toString().toStdString()};
  QJsonObject report;
  QFile rf(run_dir + "/report.json");
  if (rf.open(QIODevice::ReadOnly)) report = QJsonDocument::fromJson(rf.readAll()).object();
  const QString status = report.value("status").toString();
  if (status == "ok") return {RunState::Done, ""};
  if (!queue_state.empty()) return {RunState::Queued, "Slurm: " + queue_state};
  if (!report.isEmpty())
    return {RunState::Failed,
            status.toStdString() + ": " + report.value("message").toString().toStdString()};
  const QString state = task.value("state").toString();
  if (state == "finished")
    return {RunState::Failed, task.value("message").toString().toStdString()};
  if (state == "running")
    return {RunState::Failed, "the task stopped without a report (killed, or its node was lost)"};
  return {RunState::NotStarted, ""};
}

SweepManifestSummary writeSweepManifestOf(const SweepPlan& plan, const QString& dir,
                                          const std::vector<RunStatus>& status) {
  std::vector<SweepManifestRun> runs;
  for (const SweepRun& r : plan.runs)
    runs.push_back({QString::fromStdString(r.id), r.dir(),
                    runStateName(status.at(static_cast<std::size_t>(r.index)).state)});
  return writeSweepManifest(dir, QString::fromStdString(plan.project_file), runs);
}

std::vector<std::string> slurmQueueStates(const SweepPlan& plan) {
  std::vector<std::string> states(plan.runs.size());
  if (plan.submissions.empty()) return states;
  QStringList ids;
  for (const SweepSubmission& s : plan.submissions) ids << QString::fromStdString(s.job_id);
  QProcess squeue;
  squeue.start("squeue", {"-h", "-r", "-j", ids.join(','), "-o", "%i %T"});
  if (!squeue.waitForFinished(20000)) return states;
  // the oldest submission first, so that a later one's state wins
  std::map<std::string, std::map<int, std::string>> by_job;
  for (const QString& line : QString::fromUtf8(squeue.readAllStandardOutput()).split('\n')) {
    const QStringList f = line.trimmed().split(' ', Qt::SkipEmptyParts);
    if (f.size() != 2) continue;
    const QStringList job_task = f[0].split('_');
    if (job_task.size() != 2) continue;
    bool ok = false;
    const int task = job_task[1].toInt(&ok);
    if (ok && task >= 0 && task < static_cast<int>(states.size()))
      by_job[job_task[0].toStdString()][task] = f[1].toStdString();
  }
  for (const SweepSubmission& s : plan.submissions)
    for (const auto& [task, state] : by_job[s.job_id]) states[task] = state;
  return states;
}

}  // namespace eq::cli
