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

// ---- the command-line tables -------------------------------------------------------------
// Every subcommand has one CommandSpec. It drives the strict parsing (main() calls checkArgs()
// before the command runs: unknown options, repeated options, missing or empty values and extra
// arguments are exit 2), the usage text (`equilibria help [COMMAND]`) and the test that
// enumerates every option (tests/app/test_cli_options.cpp, via `equilibria help --list-options`).
//
// Adding a subcommand takes three steps:
//   1. in its app/cli_<name>.cpp, at the top:
//        const CommandSpec kSweepCommand{
//            "sweep", "PROJECT", 1, 1, "run a grid of settings, one run per point",
//            sweepCommand, false,
//            {{"--out", "DIR", "directory for the runs"},
//             {"--set", "KEY=VALUE", "a project setting (see run)", OptionSpec::kRepeatable},
//             {"--dry-run", nullptr, "print the points, run nothing"}}};
//   2. declare it below (`extern const CommandSpec kSweepCommand;`) with its entry function;
//   3. add `&kSweepCommand` to commands() in app/cli_common.cpp (the order of the usage text).
// The command itself then reads its options with optionValue() / optionValues() / hasFlag() /
// integerOption() / numberOption(), all of which may assume checkArgs() has passed.

/// One option of a subcommand: `--name VALUE` (value != nullptr) or the flag `--name`.
struct OptionSpec {
  static constexpr bool kRepeatable = true;
  const char* name;        ///< "--samples"
  const char* value;       ///< placeholder of its value in the usage ("N"); nullptr: a flag
  const char* help;        ///< one line of the usage text
  bool repeatable{false};  ///< may be given more than once (`--set`); otherwise twice is an error
};

/// One subcommand: name, positional arguments, options, entry point.
struct CommandSpec {
  const char* name;         ///< "run"
  const char* positionals;  ///< usage of the positional arguments: "PROJECT", "INPUT..."
  int min_positionals;      ///< fewer is exit 2
  int max_positionals;      ///< more is exit 2; -1: any number
  const char* summary;      ///< what the command does, one line
  int (*run)(const std::vector<std::string>& args);
  bool needs_gui_application;  ///< a QApplication (widgets, QCustomPlot), not QCoreApplication
  std::vector<OptionSpec> options;
};

/// Every subcommand, in the order of the usage text.
const std::vector<const CommandSpec*>& commands();
/// The command named `name`, or nullptr.
const CommandSpec* findCommand(const std::string& name);
/// Checks `args` (after the subcommand's name) against `spec` and returns its positional
/// arguments. Throws UsageError for an unknown option, a non-repeatable option given twice, a
/// missing or empty value, or too few / too many positional arguments.
std::vector<std::string> checkArgs(const CommandSpec& spec, const std::vector<std::string>& args);
/// "equilibria run PROJECT [--out DIR] [--samples N] ...".
std::string synopsis(const CommandSpec& spec);

extern const CommandSpec kSettleCommand, kRunCommand, kReachCommand, kStiffenCommand, kTrackCommand,
    kBenchCommand, kCompareCommand, kSweepCommand, kSweepTaskCommand, kSweepStatusCommand,
    kCollectCommand, kFiguresCommand, kRobotServerCommand, kEstopCommand, kGuiCommand,
    kVerifyCommand;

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
/// Prints the usage text to stdout: every command's synopsis and summary.
void printUsage();
/// `equilibria help [COMMAND | --list-options]`: the usage, one command's options with their
/// help, or every option as "command<TAB>option<TAB>flag|value|repeatable" lines (for tests).
int helpCommand(const std::vector<std::string>& args);

// shared argument helpers
std::vector<double> parseNumberList(const std::string& text, const std::string& option);
/// The integer value of `--name` (or `fallback` if absent): all of it must be an integer in
/// [min, max], else UsageError ("--settles: '3x' is not an integer in [1, 10000000]").
long long integerOption(const std::vector<std::string>& args, const std::string& name,
                        long long fallback, long long min, long long max);
/// The same for one real number in [min, max].
double numberOption(const std::vector<std::string>& args, const std::string& name, double fallback,
                    double min, double max);
/// Value after `--name` (or empty if absent); throws UsageError if the value is missing.
std::string optionValue(const std::vector<std::string>& args, const std::string& name);
std::vector<std::string> optionValues(const std::vector<std::string>& args,
                                      const std::string& name);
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
