#include <QString>
#include <QStringList>
#include <algorithm>
#include <cstdio>
#include <exception>

#include "app/cli.h"
#include "core/project/json_reader.h"

namespace eq::cli {

const std::vector<const CommandSpec*>& commands() {
  static const std::vector<const CommandSpec*> all{
      &kSettleCommand,  &kRunCommand,         &kReachCommand,       &kStiffenCommand,
      &kTrackCommand,   &kBenchCommand,       &kCompareCommand,     &kVerifyCommand,
      &kSweepCommand,   &kSweepTaskCommand,   &kSweepStatusCommand, &kCollectCommand,
      &kFiguresCommand, &kRobotServerCommand, &kEstopCommand,       &kGuiCommand};
  return all;
}

const CommandSpec* findCommand(const std::string& name) {
  for (const CommandSpec* c : commands())
    if (name == c->name) return c;
  return nullptr;
}

std::string synopsis(const CommandSpec& spec) {
  std::string s = std::string("equilibria ") + spec.name;
  if (*spec.positionals) s += std::string(" ") + spec.positionals;
  for (const OptionSpec& o : spec.options)
    s += std::string(" [") + o.name + (o.value ? std::string(" ") + o.value : "") + "]" +
         (o.repeatable ? "..." : "");
  return s;
}

namespace {
// a value is quoted in messages, at most this long (a 10 MB argument is not echoed whole)
std::string quote(const std::string& text) {
  constexpr size_t kMax = 60;
  return "'" + (text.size() > kMax
                    ? text.substr(0, kMax) + "...' (" + std::to_string(text.size()) + " characters)"
                    : text + "'");
}
}  // namespace

std::vector<std::string> checkArgs(const CommandSpec& spec, const std::vector<std::string>& args) {
  const std::string usage =
      "; usage: " + synopsis(spec) + " (see 'equilibria help " + spec.name + "')";
  std::vector<std::string> positionals;
  std::vector<std::string> seen;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a.size() < 2 || a[0] != '-') {
      positionals.push_back(a);
      continue;
    }
    const OptionSpec* option = nullptr;
    for (const OptionSpec& o : spec.options)
      if (a == o.name) option = &o;
    if (!option) {
      const size_t eq = a.find('=');
      for (const OptionSpec& o : spec.options)
        if (eq != std::string::npos && a.substr(0, eq) == o.name)
          throw UsageError(quote(a) + (o.value ? std::string(": write the value after a space (") +
                                                     o.name + " " + o.value + ")"
                                               : std::string(": ") + o.name + " takes no value"));
      throw UsageError("unknown option " + quote(a) + usage);
    }
    if (!option->repeatable && std::find(seen.begin(), seen.end(), a) != seen.end())
      throw UsageError(a + ": given twice (once is allowed)");
    seen.push_back(a);
    if (!option->value) continue;
    if (i + 1 >= args.size() || args[i + 1].rfind("--", 0) == 0)
      throw UsageError(a + ": missing value (" + option->value + ")");
    if (args[++i].empty()) throw UsageError(a + ": empty value (expected " + option->value + ")");
  }
  if (static_cast<int>(positionals.size()) < spec.min_positionals)
    throw UsageError(std::string("missing ") + spec.positionals + usage);
  if (spec.max_positionals >= 0 && static_cast<int>(positionals.size()) > spec.max_positionals)
    throw UsageError("unexpected argument " + quote(positionals[spec.max_positionals]) +
                     " (takes " + spec.positionals + ")" + usage);
  return positionals;
}

void printUsage() {
  std::printf(
      "Equilibria: learn static muscle-stimulation policies (Driess et al., ICRA 2018)\n\n"
      "usage: equilibria <command> [options]\n\n");
  for (const CommandSpec* c : commands())
    std::printf("  %s\n      %s\n", synopsis(*c).c_str(), c->summary);
  std::printf(
      "  equilibria help [COMMAND]\n      this text, or one command's options\n\n"
      "With a display, 'equilibria' alone opens the workbench.\n"
      "Exit codes: 0 ok, 1 run failed, 2 bad input.\n");
}

int helpCommand(const std::vector<std::string>& args) {
  if (args.empty()) {
    printUsage();
    return 0;
  }
  if (args.size() == 1 && args[0] == "--list-options") {
    for (const CommandSpec* c : commands()) {
      std::printf("%s\t\t%s %d %d\n", c->name, c->positionals, c->min_positionals,
                  c->max_positionals);
      for (const OptionSpec& o : c->options)
        std::printf("%s\t%s\t%s\n", c->name, o.name,
                    !o.value       ? "flag"
                    : o.repeatable ? "repeatable"
                                   : "value");
    }
    return 0;
  }
  const CommandSpec* c = args.size() == 1 ? findCommand(args[0]) : nullptr;
  if (!c) throw UsageError("help: expected one command name or --list-options");
  std::printf("usage: %s\n\n%s\n\n", synopsis(*c).c_str(), c->summary);
  for (const OptionSpec& o : c->options) {
    const std::string head = std::string(o.name) + (o.value ? std::string(" ") + o.value : "");
    std::printf("  %-24s %s%s\n", head.c_str(), o.help, o.repeatable ? " (repeatable)" : "");
  }
  return 0;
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

long long integerOption(const std::vector<std::string>& args, const std::string& name,
                        long long fallback, long long min, long long max) {
  const std::string text = optionValue(args, name);
  if (text.empty()) return fallback;
  size_t used = 0;
  long long v = 0;
  try {
    v = std::stoll(text, &used, 10);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || v < min || v > max)
    throw UsageError(name + ": " + quote(text) + " is not an integer in [" + std::to_string(min) +
                     ", " + std::to_string(max) + "]");
  return v;
}

double numberOption(const std::vector<std::string>& args, const std::string& name, double fallback,
                    double min, double max) {
  const std::string text = optionValue(args, name);
  if (text.empty()) return fallback;
  bool ok = false;
  const double v = QString::fromStdString(text).trimmed().toDouble(&ok);
  if (!ok || !(v >= min && v <= max))
    throw UsageError(name + ": " + quote(text) + " is not a number in [" +
                     QString::number(min).toStdString() + ", " +
                     QString::number(max).toStdString() + "]");
  return v;
}

std::string optionValue(const std::vector<std::string>& args, const std::string& name) {
  for (size_t i = 0; i < args.size(); ++i)
    if (args[i] == name) {
      if (i + 1 >= args.size()) throw UsageError(name + ": missing value");
      return args[i + 1];
    }
  return {};
}

std::vector<std::string> optionValues(const std::vector<std::string>& args,
                                      const std::string& name) {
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
