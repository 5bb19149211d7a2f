#include <QString>
#include <QStringList>
#include <algorithm>
#include <cstdio>
#include <exception>

#include "app/cli.h"
#include "core/project/json_reader.h"

namespace eq::cli {

void printUsage() {
  std::printf(
      "Equilibria: learn static muscle-stimulation policies (Driess et al., ICRA 2018)\n\n"
      "usage: equilibria <command> [options]\n\n"
      "  settle PROJECT --u u1,...,um      settle the plant from rest at u; print the equilibrium\n"
      "  run PROJECT --out DIR [--samples N] [--seed S] [--set key=value ...] [--robot HOST:PORT]\n"
      "      [--method ours|distal|weighted|uniform|lambda0|nonoise]\n"
      "                                    babble, evaluate (grid, circle, stiffness), write a report\n"
      "  reach PROJECT --target x,y        solve the policy of a trained project and reach x_ref\n"
      "  stiffen PROJECT [--target x,y] (--min-stiffness N_PER_M | --scale S)\n"
      "                                    co-contract a trained project's arm until the measured\n"
      "                                    hand stiffness meets the request (drift-free eq. 14)\n"
      "  track PROJECT [--durations 1,2,5,10,20]\n"
      "                                    circle error of the static and the tracking mode\n"
      "  bench PROJECT [--settles N] [--json FILE]\n"
      "                                    settle benchmark (median/max wall time per settle)\n"
      "  compare PROJECT --out DIR [--methods ours,distal,weighted,uniform,lambda0,nonoise]\n"
      "          [--seeds 1,2,3] [--samples N] [--jobs J] [--set key=value ...]\n"
      "                                    the paper's method comparison (Fig. 6), runs in parallel\n"
      "  compare --summarize DIR           rewrite DIR's table and claims from its compare.json\n"
      "  sweep PROJECT --out DIR [--vary key=v1,v2|FROM:TO:STEP ...] [--methods ...]\n"
      "          [--seeds 1-10] [--samples N] [--set key=value ...] [--backend local|slurm]\n"
      "          [--jobs J] [--partition P] [--time T] [--cpus-per-task C] [--mem M]\n"
      "          [--sbatch-arg ARG ...] [--dry-run]\n"
      "                                    many runs, one process each, here or on Slurm\n"
      "  sweep DIR --resubmit-failed       run the failed and missing runs of a sweep again\n"
      "  sweep-task DIR --index I          run (or resume) run I of a sweep (a worker's job)\n"
      "  sweep-status DIR                  done / running / failed / not started per run\n"
      "  collect DIR                       tables, figures and runs.csv of a (partial) sweep\n"
      "  figures INPUT... --out DIR        the paper's figures (PNG + PDF) from run or compare\n"
      "                                    directories, report.json, or a project (runs it first)\n"
      "  robot-server PROJECT [--port P] [--host H] [--once] [--watchdog S] [--inject-fault KIND@N]\n"
      "                                    serve the project's simulated plant over the robot\n"
      "                                    protocol (docs/robot-protocol.md)\n"
      "  estop HOST:PORT [--timeout S]     emergency stop of a robot: zero stimulation, latched\n"
      "  gui [PROJECT] [--screenshot FILE [--steps N] [--size WxH] [--panels DIR] [--hold S]]\n"
      "                                    the desktop workbench (default: projects/human-arm.json);\n"
      "                                    --screenshot runs a short tour and saves a PNG, no display\n"
      "                                    needed; --shots DIR [--shot-prefix P] also saves each\n"
      "                                    stage (startup, babbling, reach, circle, stiffness).\n"
      "                                    With a display, 'equilibria' alone opens it.\n"
      "  help                              this text\n\n"
      "Exit codes: 0 ok, 1 run failed, 2 bad input.\n");
}

std::vector<double> parseNumberList(const std::string& text, const std::string& option) {
  std::vector<double> out;
  for (const QString& part : QString::fromStdString(text).split(',')) {
    bool ok = false;
    const double v = part.trimmed().toDouble(&ok);
    if (!ok) throw UsageError(option + ": '" + part.toStdString() + "' is not a number");
    out.push_back(v);
  }
  return out;
}

std::string optionValue(const std::vector<std::string>& args, const std::string& name) {
  for (size_t i = 0; i < args.size(); ++i)
    if (args[i] == name) {
      if (i + 1 >= args.size()) throw UsageError(name + ": missing value");
      return args[i + 1];
    }
  return {};
}

std::vector<std::string> optionValues(const std::vector<std::string>& args, const std::string& name) {
  std::vector<std::string> out;
  for (size_t i = 0; i < args.size(); ++i)
    if (args[i] == name) {
      if (i + 1 >= args.size()) throw UsageError(name + ": missing value");
      out.push_back(args[++i]);
    }
  return out;
}

bool hasFlag(const std::vector<std::string>& args, const std::string& name) {
  return std::find(args.begin(), args.end(), name) != args.end();
}

std::string positional(const std::vector<std::string>& args,
                       const std::vector<std::string>& value_options) {
  for (size_t i = 0; i < args.size(); ++i) {
    if (std::find(value_options.begin(), value_options.end(), args[i]) != value_options.end()) {
      ++i;
      continue;
    }
    if (args[i].rfind("--", 0) == 0) continue;
    return args[i];
  }
  return {};
}

int runReportingErrors(const std::string& command, int (*run)(const std::vector<std::string>&),
                       const std::vector<std::string>& args) {
  try {
    return run(args);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "equilibria %s: %s\n", command.c_str(), e.what());
    return 2;
  } catch (const ProjectError& e) {
    std::fprintf(stderr, "equilibria %s: %s\n", command.c_str(), e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "equilibria %s: invalid setting: %s\n", command.c_str(), e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "equilibria %s: failed: %s\n", command.c_str(), e.what());
    return 1;
  }
}

}  // namespace eq::cli
