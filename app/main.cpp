// equilibria: the workbench executable. Subcommands run headless (DESIGN.md §7).
#include <QCoreApplication>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "app/cli.h"
#include "core/project/json_reader.h"

int main(int argc, char** argv) {
  QCoreApplication app(argc, argv);
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty() || args[0] == "help" || args[0] == "--help" || args[0] == "-h") {
    eq::cli::printUsage();
    return args.empty() ? 2 : 0;
  }
  const std::string command = args[0];
  args.erase(args.begin());
  try {
    if (command == "settle") return eq::cli::settleCommand(args);
    if (command == "run") return eq::cli::runCommand(args);
    if (command == "reach") return eq::cli::reachCommand(args);
    if (command == "bench") return eq::cli::benchCommand(args);
    std::fprintf(stderr, "equilibria: unknown command '%s' (try 'equilibria help')\n", command.c_str());
    return 2;
  } catch (const eq::cli::UsageError& e) {
    std::fprintf(stderr, "equilibria %s: %s\n", command.c_str(), e.what());
    return 2;
  } catch (const eq::ProjectError& e) {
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
