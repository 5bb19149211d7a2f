// Headless subcommands of `equilibria` (DESIGN.md §7). Exit codes: 0 ok, 1 run failed, 2 bad input.
#pragma once

#include <QCoreApplication>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace eq::cli {

/// Bad command-line input: printed and mapped to exit code 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

int settleCommand(const std::vector<std::string>& args);
int runCommand(const std::vector<std::string>& args);
int reachCommand(const std::vector<std::string>& args);
int benchCommand(const std::vector<std::string>& args);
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
/// First argument that is not an option or an option's value.
std::string positional(const std::vector<std::string>& args,
                       const std::vector<std::string>& value_options);

}  // namespace eq::cli
