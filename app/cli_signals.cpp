#include "app/cli_signals.h"

#include <atomic>
#include <csignal>

namespace eq::cli {
namespace {

std::atomic<int> g_stop_signal{0};
struct sigaction g_previous_int {};
struct sigaction g_previous_term {};

extern "C" void onStopSignal(int signal_number) {
  if (g_stop_signal.load() != 0) {
    // the second one: the default action (terminate) at once
    std::signal(signal_number, SIG_DFL);
    std::raise(signal_number);
    return;
  }
  g_stop_signal.store(signal_number);
}

}  // namespace

StopSignals::StopSignals() {
  g_stop_signal.store(0);
  struct sigaction action {};
  action.sa_handler = onStopSignal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, &g_previous_int);
  sigaction(SIGTERM, &action, &g_previous_term);
}

StopSignals::~StopSignals() {
  sigaction(SIGINT, &g_previous_int, nullptr);
  sigaction(SIGTERM, &g_previous_term, nullptr);
}

int StopSignals::received() { return g_stop_signal.load(); }

int StopSignals::exitCode() {
  const int s = received();
  return s == 0 ? 0 : s == SIGTERM ? 143 : 130;
}

std::string StopSignals::description() {
  return std::string("stopped by ") + (received() == SIGTERM ? "SIGTERM" : "SIGINT");
}

}  // namespace eq::cli
