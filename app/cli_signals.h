// SIGINT / SIGTERM for the long CLI commands (`run`, `compare`): the first signal asks the
// command to stop cleanly (finish the sample in flight, keep the journal consistent, write the
// report with status "interrupted", exit 130 / 143 with the command that resumes); a second
// SIGINT or SIGTERM stops the process at once (every journal record up to then is synced).
#pragma once

#include <string>

namespace eq::cli {

/// Installs the handlers for its lifetime and restores the previous ones. One at a time.
/// Thread-safe to query: received() is an atomic load (compare's worker threads poll it).
class StopSignals {
 public:
  StopSignals();
  ~StopSignals();
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;
  /// The first stop signal received (SIGINT or SIGTERM), 0 if none.
  static int received();
  static bool requested() { return received() != 0; }
  /// 130 for SIGINT, 143 for SIGTERM (128 + the signal number), 0 if none.
  static int exitCode();
  /// "stopped by SIGINT" / "stopped by SIGTERM".
  static std::string description();
};

}  // namespace eq::cli
