// Headless subcommands of `equilibria` (DESIGN.md §7). Exit codes: 0 ok, 1 run failed, 2 bad input.
#pragma once

#include <QCoreApplication>
#include <QJsonObject>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace eq {
struct Project;
class Plant;
}  // namespace eq

namespace eq::cli {

/// Bad command-line input: printed and mapped to exit code 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

int settleCommand(const std::vector<std::string>& args);
int runCommand(const std::vector<std::string>& args);
int reachCommand(const std::vector<std::string>& args);
/// `stiffen TRAINED_PROJECT [--target x,y] (--min-stiffness N | --scale S)`: stiffness on
/// command by the drift-free nullspace walk; exit 1 when the request was not reached.
int stiffenCommand(const std::vector<std::string>& args);
/// `track TRAINED_PROJECT [--durations ...]`: circle error of the static and the tracking mode.
int trackCommand(const std::vector<std::string>& args);
/// `bench PROJECT [--quick] [--settles N] [--json FILE] [--no-peer]`: the table of issue 11.
int benchCommand(const std::vector<std::string>& args);
/// n settles from rest at u ~ U[0, 0.5]^m on the project's plant; prints and returns figures.
QJsonObject settleBenchmark(const Project& project, int n);
/// `equilibria gui [PROJECT] [--screenshot FILE] [--steps N] [--size WxH]`: the workbench.
int guiCommand(const std::vector<std::string>& args);
/// True when DISPLAY or WAYLAND_DISPLAY is set.
bool displayAvailable();
/// True when this build has the workbench (EQ_BUILD_GUI).
bool guiAvailable();
/// `compare PROJECT --out DIR [--methods ...] [--seeds ...]`: the paper's method comparison.
int compareCommand(const std::vector<std::string>& args);
/// `figures INPUT... --out DIR`: the paper's figures (PNG + PDF) from run / compare directories.
int figuresCommand(const std::vector<std::string>& args);
/// `verify RUN_DIR [--keep DIR]`: re-runs a run or compare from its manifest.json and says
/// "same bits" (exit 0) or names the first difference (file, line, sample; exit 1).
int verifyCommand(const std::vector<std::string>& args);
/// `robot-server PROJECT --port P [--host H] [--once] [--watchdog S] [--inject-fault KIND@N]`:
/// serves the project's simulated plant over the robot protocol (docs/robot-protocol.md).
int robotServerCommand(const std::vector<std::string>& args);
/// `estop HOST:PORT [--timeout S]`: emergency stop of a robot (zero stimulation, latched).
int estopCommand(const std::vector<std::string>& args);
/// `sweep PROJECT --out DIR [--vary key=values]... [--methods ...] [--seeds 1-10]
/// [--backend local|slurm] ...`, or `sweep DIR --resubmit-failed`: many runs, one process each.
int sweepCommand(const std::vector<std::string>& args);
/// `sweep-task DIR --index I`: runs (or resumes) run I of a sweep; what a worker or a Slurm
/// array task executes.
int sweepTaskCommand(const std::vector<std::string>& args);
/// `sweep-status DIR`: done / running / failed / not started per run.
int sweepStatusCommand(const std::vector<std::string>& args);
/// `collect DIR`: tables, figures, runs.csv and the failed runs of a (partial) sweep.
int collectCommand(const std::vector<std::string>& args);
/// Runs a subcommand and maps its exceptions to the exit codes (message on stderr): UsageError,
/// ProjectError and std::invalid_argument -> 2, any other exception -> 1.
int runReportingErrors(const std::string& command, int (*run)(const std::vector<std::string>&),
                       const std::vector<std::string>& args);
/// The Qt application object for a command: QCoreApplication, or a QApplication (widgets,
/// QCustomPlot) when `gui` is true; a QApplication without a display uses the offscreen platform.
std::unique_ptr<QCoreApplication> makeApplication(int& argc, char** argv, bool gui);
/// Prints the usage text to stdout.
void printUsage();

// shared argument helpers
std::vector<double> parseNumberList(const std::string& text, const std::string& option);
/// Value after `--name` (or empty if absent); throws UsageError if the value is missing.
std::string optionValue(const std::vector<std::string>& args, const std::string& name);
std::vector<std::string> optionValues(const std::vector<std::string>& args, const std::string& name);
bool hasFlag(const std::vector<std::string>& args, const std::string& name);
/// The project file with --samples, --seed and --set applied (throws ProjectError).
eq::Project loadWithOverrides(const std::vector<std::string>& args, const std::string& file);
/// The project's plant, or with `--robot host:port` a RemotePlant standing in for it (using the
/// project's plant.connection settings). Throws std::invalid_argument for a bad address and
/// std::runtime_error if the robot cannot be reached.
std::unique_ptr<eq::Plant> makePlantFromArgs(const eq::Project& project,
                                             const std::vector<std::string>& args);
/// First argument that is not an option or an option's value.
std::string positional(const std::vector<std::string>& args,
                       const std::vector<std::string>& value_options);

}  // namespace eq::cli
