// equilibria: the workbench executable. Subcommands run headless (DESIGN.md §7).
#include <QCoreApplication>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "app/cli.h"

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  // on a desktop, `equilibria` and `equilibria PROJECT.json` open the workbench
  const auto isProjectFile = [](const std::string& a) {
    return a.size() > 5 && (a.rfind(".json") == a.size() - 5 || a.rfind(".eqproj") == a.size() - 7);
  };
  if (eq::cli::guiAvailable() && eq::cli::displayAvailable() &&
      (args.empty() || (args.size() == 1 && isProjectFile(args[0]))))
    args.insert(args.begin(), "gui");
  if (args.empty()) {
    eq::cli::printUsage();
    return 2;
  }
  const std::string command = args[0];
  args.erase(args.begin());
  // the command's table (app/cli.h) checks the arguments before anything runs
  const eq::cli::CommandSpec* found = eq::cli::findCommand(command);
  const bool help = command == "help" || command == "--help" || command == "-h";
  if (!found && !help) {
    std::fprintf(stderr, "equilibria: unknown command '%s' (try 'equilibria help')\n",
                 command.c_str());
    return 2;
  }
  std::unique_ptr<QCoreApplication> app =
      eq::cli::makeApplication(argc, argv, found && found->needs_gui_application);
  if (help) return eq::cli::runReportingErrors(command, eq::cli::helpCommand, args);
  try {
    eq::cli::checkArgs(*found, args);  // before anything runs
  } catch (const eq::cli::UsageError& e) {
    std::fprintf(stderr, "equilibria %s: %s\n", command.c_str(), e.what());
    return 2;
  }
  return eq::cli::runReportingErrors(command, found->run, args);
}
