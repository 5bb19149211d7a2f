// `equilibria figures`: the paper's figures from real runs, as PNG and PDF, with an index.
// Inputs: run directories (`equilibria run`), their report.json, compare directories
// (`equilibria compare`) or their compare.json, or a project file (then it is run first).
#include <QDir>
#include <QFileInfo>
#include <cstdio>

#include "app/cli.h"
#include "app/figures/figures.h"

namespace eq::cli {

const CommandSpec kFiguresCommand{
    "figures",
    "INPUT...",
    1,
    -1,
    "the paper's figures (PNG + PDF) from run or compare directories, report.json, or a project "
    "(run first)",
    figuresCommand,
    true,
    {{"--out", "DIR", "output directory"},
     {"--panels", "auto|arm|robot", "which figure set (default auto)"},
     {"--samples", "N", "for a project input: the babbling budget of its run"},
     {"--seed", "S", "for a project input: the seed of its run"},
     {"--set", "KEY=VALUE", "for a project input: a setting of its run", OptionSpec::kRepeatable}}};
namespace {

enum class InputKind { Run, Compare, Project };

struct Input {
  InputKind kind;
  QString path;  // a directory for Run / Compare, the file for Project
};

Input classify(const std::string& arg) {
  const QFileInfo info(QString::fromStdString(arg));
  if (!info.exists()) throw UsageError(arg + ": no such file or directory");
  if (info.isDir()) {
    const QDir d(info.absoluteFilePath());
    if (d.exists("compare.json")) return {InputKind::Compare, d.absolutePath()};
    if (d.exists("report.json")) return {InputKind::Run, d.absolutePath()};
    throw UsageError(
        arg + ": neither a run directory (report.json) nor a compare directory (compare.json)");
  }
  if (info.fileName() == "report.json") return {InputKind::Run, info.absolutePath()};
  if (info.fileName() == "compare.json") return {InputKind::Compare, info.absolutePath()};
  const QJsonObject o = figures::readJson(info.absoluteFilePath());
  if (o.value("format").toString() == "equilibria-compare")
    return {InputKind::Compare, info.absolutePath()};
  if (o.value("format").toString() == kProjectFormat)
    return {InputKind::Project, info.absoluteFilePath()};
  throw UsageError(arg + ": not a run report, compare report or project file");
}

}  // namespace

int figuresCommand(const std::vector<std::string>& args) {
  const std::vector<std::string> value_options{"--out", "--samples", "--seed", "--set", "--panels"};
  std::vector<std::string> inputs;
  for (size_t i = 0; i < args.size(); ++i) {
    if (std::find(value_options.begin(), value_options.end(), args[i]) != value_options.end()) {
      ++i;
      continue;
    }
    if (args[i].rfind("--", 0) != 0) inputs.push_back(args[i]);
  }
  const std::string out = optionValue(args, "--out");
  if (inputs.empty() || out.empty())
    throw UsageError(
        "usage: equilibria figures RUN_DIR|report.json|COMPARE_DIR|PROJECT ... --out DIR "
        "[--panels auto|arm|robot] (a project is run first: [--samples N] [--seed S] [--set k=v])");
  const std::string panels =
      optionValue(args, "--panels").empty() ? "auto" : optionValue(args, "--panels");
  if (panels != "auto" && panels != "arm" && panels != "robot")
    throw UsageError("--panels: '" + panels + "' (allowed: auto, arm, robot)");
  std::vector<Input> classified;
  for (const std::string& a : inputs) classified.push_back(classify(a));
  const QString dir = QDir(QString::fromStdString(out)).absolutePath();
  if (!QDir().mkpath(dir)) throw UsageError("--out: cannot create " + out);

  figures::FigureWriter writer(dir);
  bool have_run = false, have_compare = false;
  for (const Input& in : classified) {
    QString run_dir = in.path;
    if (in.kind == InputKind::Project) {
      // run the project (babbling + evaluations) into DIR/run, then draw from that
      run_dir = dir + "/run";
      std::vector<std::string> run_args{in.path.toStdString(), "--out", run_dir.toStdString()};
      for (const char* o : {"--samples", "--seed"})
        if (!optionValue(args, o).empty())
          run_args.insert(run_args.end(), {o, optionValue(args, o)});
      for (const std::string& s : optionValues(args, "--set"))
        run_args.insert(run_args.end(), {"--set", s});
      std::fprintf(stderr, "figures: %s is a project; running it into %s first\n",
                   in.path.toStdString().c_str(), run_dir.toStdString().c_str());
      const int code = runCommand(run_args);
      if (code != 0) return code;
      writer.note("The run was made by `equilibria figures` from " + in.path + " into " + run_dir +
                  ".");
    }
    if (in.kind == InputKind::Compare) {
      figures::CompareData cmp{in.path, figures::readJson(in.path + "/compare.json")};
      figures::compareFigures(cmp, writer);
      have_compare = true;
      continue;
    }
    const figures::RunData run = figures::loadRun(run_dir);
    const std::string kind = run.project ? run.project->plant_kind : "human_arm";
    const bool robot = panels == "robot" || (panels == "auto" && kind != "human_arm");
    figures::runFigures(run, writer, robot);
    have_run = true;
  }
  if (!have_compare)
    writer.note(
        "Figs. 6a/6b (method comparison) need a compare directory: `equilibria compare PROJECT "
        "--out CMP`, then `equilibria figures RUN CMP --out DIR`.");
  if (!have_run)
    writer.note(
        "Figs. 4, 5 and 7 need a run directory: `equilibria run PROJECT --out RUN`, then "
        "`equilibria figures RUN CMP --out DIR`.");
  writer.writeIndex("Equilibria: the figures of Driess et al. 2018 from real runs");
  std::printf("%d figures (PNG + PDF) in %s; index: %s/index.html, %s/README.md\n", writer.count(),
              dir.toStdString().c_str(), dir.toStdString().c_str(), dir.toStdString().c_str());
  for (const QString& n : writer.notes()) std::printf("note: %s\n", n.toStdString().c_str());
  return writer.count() > 0 ? 0 : 1;
}

}  // namespace eq::cli
