// equilibria: the workbench executable. Subcommands run headless (DESIGN.md §7).
#include <QCoreApplication>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "app/cli.h"

namespace {

// one entry per subcommand; `needs_gui_application` commands get a QApplication (QCustomPlot,
// widgets), the rest a QCoreApplication so they run without any display
struct Command {
  const char* name;
  int (*run)(const std::vector<std::string>&);
  bool needs_gui_application;
};
const Command kCommands[] = {
    {"settle", eq::cli::settleCommand, false},
    {"run", eq::cli::runCommand, false},
    {"reach", eq::cli::reachCommand, false},
    {"stiffen", eq::cli::stiffenCommand, false},
    {"track", eq::cli::trackCommand, false},
    {"bench", eq::cli::benchCommand, false},
    {"compare", eq::cli::compareCommand, false},
    {"verify", eq::cli::verifyCommand, false},
    {"figures", eq::cli::figuresCommand, true},
    {"robot-server", eq::cli::robotServerCommand, false},
    {"estop", eq::cli::estopCommand, false},
    {"sweep", eq::cli::sweepCommand, false},
    {"sweep-task", eq::cli::sweepTaskCommand, false},
    {"sweep-status", eq::cli::sweepStatusCommand, false},
    {"collect", eq::cli::collectCommand, true},
    {"gui", eq::cli::guiCommand, true},
};

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  // on a desktop, `equilibria` and `equilibria PROJECT.json` open the workbench
  const auto isProjectFile = [](const std::string& a) {
    return a.size() > 5 && (a.rfind(".json") == a.size() - 5 || a.rfind(".eqproj") == a.size() - 7);
  };
  if (eq::cli::guiAvailable() && eq::cli::displayAvailable() &&
      (args.empty() || (args.size() == 1 && isProjectFile(args[0]))))
    args.insert(args.begin(), "gui");
  if (args.empty() || args[0] == "help" || args[0] == "--help" || args[0] == "-h") {
    eq::cli::printUsage();
    return args.empty() ? 2 : 0;
  }
  const std::string command = args[0];
  args.erase(args.begin());
  const Command* found = nullptr;
  for (const Command& c : kCommands)
    if (command == c.name) found = &c;
  if (!found) {
    std::fprintf(stderr, "equilibria: unknown command '%s' (try 'equilibria help')\n", command.c_str());
    return 2;
  }
  std::unique_ptr<QCoreApplication> app = eq::cli::makeApplication(argc, argv, found->needs_gui_application);
  return eq::cli::runReportingErrors(command, found->run, args);
}
