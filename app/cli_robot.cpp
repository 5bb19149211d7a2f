// `equilibria robot-server` (a simulated plant over the robot protocol), `equilibria estop`,
// and the `--robot host:port` option shared by the plant-using commands.
#include <atomic>
#include <csignal>
#include <cstdio>
#include <memory>

#include "app/cli.h"
#include "core/plant/remote_plant.h"
#include "core/plant/robot_server.h"
#include "core/project/plant_factory.h"
#include "core/project/project.h"

namespace eq::cli {

const CommandSpec kRobotServerCommand{
    "robot-server",
    "PROJECT",
    1,
    1,
    "serve the project's simulated plant over the robot protocol (docs/robot-protocol.md)",
    robotServerCommand,
    false,
    {{"--port", "P", "TCP port (0: any free port)"},
     {"--host", "H", "address to listen on"},
     {"--once", nullptr, "serve one controlling client, then exit"},
     {"--watchdog", "S", "default watchdog in seconds"},
     {"--inject-fault", "KIND@N", "a simulated fault, for tests"},
     {"--seed", "S", "the project's seed"},
     {"--set", "KEY=VALUE", "any dotted key of the project file", OptionSpec::kRepeatable}}};

const CommandSpec kEstopCommand{"estop",
                                "HOST:PORT",
                                1,
                                1,
                                "emergency stop of a robot: zero stimulation, latched",
                                estopCommand,
                                false,
                                {{"--timeout", "S", "give up after S seconds"}}};
namespace {

std::atomic<bool> g_stop_serving{false};
void onSignal(int) { g_stop_serving.store(true); }

double secondsOption(const std::vector<std::string>& args, const std::string& name, double fallback,
                     double min, double max) {
  const std::string text = optionValue(args, name);
  if (text.empty()) return fallback;
  const std::vector<double> v = parseNumberList(text, name);
  if (v.size() != 1 || !(v[0] >= min && v[0] <= max))
    throw UsageError(name + ": '" + text + "' must be one number in [" + std::to_string(min) +
                     ", " + std::to_string(max) + "]");
  return v[0];
}

}  // namespace

std::unique_ptr<Plant> makePlantFromArgs(const Project& project,
                                         const std::vector<std::string>& args) {
  const std::string robot = optionValue(args, "--robot");
  if (robot.empty()) return makePlant(project);
  return makeRemotePlant(project, parseRobotAddress(robot, project.robot));
}

int robotServerCommand(const std::vector<std::string>& args) {
  const std::string file =
      positional(args, {"--port", "--host", "--watchdog", "--inject-fault", "--set", "--seed"});
  if (file.empty())
    throw UsageError(
        "usage: equilibria robot-server PROJECT [--port P] [--host H] [--once] "
        "[--watchdog S] [--inject-fault KIND@N] [--set key=value]");
  const Project project = loadWithOverrides(args, file);
  if (project.plant_kind == "remote")
    throw UsageError(file + ": plant.kind is 'remote'; robot-server serves a simulated plant");
  RobotServerOptions options;
  options.host = optionValue(args, "--host").empty() ? options.host : optionValue(args, "--host");
  options.port = static_cast<int>(secondsOption(args, "--port", options.port, 0, 65535));
  options.once = hasFlag(args, "--once");
  options.default_watchdog_s =
      secondsOption(args, "--watchdog", options.default_watchdog_s, 0.05, options.max_watchdog_s);
  if (!optionValue(args, "--inject-fault").empty())
    options.fault = parseRobotFault(optionValue(args, "--inject-fault"));
  options.log = [](const std::string& line) {
    std::fprintf(stderr, "robot-server: %s\n", line.c_str());
    std::fflush(stderr);
  };
  const std::unique_ptr<Plant> plant = makePlant(project);
  plant->reset(project.seed);
  RobotServer server(*plant, options);
  const int port = server.listen();
  std::string names;
  for (const std::string& n : plant->info().control_names) names += (names.empty() ? "" : ",") + n;
  std::printf("robot-server: serving '%s' (%s; controls %s) on %s:%d\n", project.name.c_str(),
              plant->info().kind.c_str(), names.c_str(), options.host.c_str(), port);
  std::fflush(stdout);
  // Ctrl-C / SIGTERM end the loop cleanly (clients see the connection close)
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  if (!server.serve(g_stop_serving)) {
    std::fprintf(stderr, "robot-server: exiting after the injected 'die' fault\n");
    return 3;
  }
  return 0;
}

int estopCommand(const std::vector<std::string>& args) {
  const std::string address = positional(args, {"--timeout"});
  if (address.empty()) throw UsageError("usage: equilibria estop HOST:PORT [--timeout S]");
  RobotConnection c = parseRobotAddress(address);
  c.connect_timeout_s = c.reply_timeout_s = secondsOption(args, "--timeout", 2.0, 0.01, 3600.0);
  try {
    std::printf("%s\n", sendEmergencyStop(c).c_str());
  } catch (const std::runtime_error& e) {
    std::fprintf(stderr, "equilibria estop: NOT STOPPED: %s\n", e.what());
    return 1;
  }
  return 0;
}

}  // namespace eq::cli
