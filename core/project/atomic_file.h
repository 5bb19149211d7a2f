// The one way Equilibria writes a file (project saves, run and compare outputs, figures data,
// benchmark JSON): all or nothing, and every failure is reported (issue 16.1).
#pragma once

#include <QByteArray>
#include <functional>
#include <stdexcept>
#include <string>

namespace eq {

/// A file that could not be written: "PATH: cannot be written (OS error)". Not bad input: the
/// CLI maps it to exit code 1.
class WriteError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Marker in the names of the temporary files writeFileAtomically() uses:
/// ".NAME.eq-tmp-XXXXXX" next to NAME. A leftover one (a kill between write and rename) is
/// removed by the next write of NAME.
constexpr const char* kTempFileMarker = ".eq-tmp-";

/// Writes `bytes` to `path` so that readers see either the previous file or the complete new
/// one: a temporary file in the same directory, every write checked, fsync, close checked, then
/// rename over `path` (and fsync of the directory). On failure the temporary file is removed,
/// a previous file at `path` is unchanged, and WriteError names the path and the OS error.
/// A `path` that is a symbolic link or not a regular file (a device, a directory) is refused,
/// not followed: a save never writes outside the directory it names.
void writeFileAtomically(const std::string& path, const QByteArray& bytes);

/// The same for a library that writes by file name (QCustomPlot's savePng / savePdf):
/// `produce(temp_path)` writes the whole file at `temp_path` and returns false if it could not;
/// the file is then synced and renamed over `path`, with the same checks and guarantees.
void writeFileAtomically(const std::string& path,
                         const std::function<bool(const std::string& temp_path)>& produce);

}  // namespace eq
