// The run journal (docs/journal-format.md): an append-only file of checksummed records that
// holds every sample of a run (accepted or excluded, with its reason) and every point of its
// error curve, each flushed to disk (fdatasync) before the model trains on it. A killed run
// resumes from it: the recorded samples are replayed (never measured again) and the run goes on.
#pragma once

#include <Eigen/Core>
#include <QJsonObject>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "core/eval/evaluation.h"
#include "core/learn/babbler.h"
#include "core/project/project.h"

namespace eq {

constexpr const char* kJournalFormat = "equilibria-journal";
constexpr int kJournalVersion = 1;
/// The journal's file name inside a run directory.
constexpr const char* kJournalFileName = "journal.eqj";

/// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320) of `size` bytes.
std::uint32_t crc32(const char* data, std::size_t size);

/// What a journal holds once read: the settings it was started with, the samples and curve
/// points in order, and whether the run finished.
struct JournalContents {
  QJsonObject settings;             ///< journalSettings() of the project that started it
  std::string method{"ours"};
  std::vector<Sample> samples;      ///< index 0: the u0 sample
  std::vector<std::pair<int, ReachSummary>> curve;  ///< (dataset size, grid summary)
  bool finished{false};             ///< an "end" record: the run and its files are complete
  bool has_header{true};            ///< false: the file is empty or its header torn (a kill
                                    ///< right at the start): nothing was recorded
  std::int64_t valid_bytes{0};      ///< length of the valid prefix (a torn tail is cut here)
  std::int64_t dropped_bytes{0};    ///< bytes of a torn last record, dropped
};

/// The settings a journal is bound to: the project document without its state and history.
QJsonObject journalSettings(const Project& project);
/// One line per dotted key whose value differs ("babbling.samples: 150 in the journal, 300
/// now"); empty when the settings are equal.
std::vector<std::string> settingsDifferences(const QJsonObject& journal, const QJsonObject& now);

/// Reads a journal. A torn last record (no newline, bad checksum, bad JSON) is dropped and
/// counted in dropped_bytes; an empty file or a torn header gives has_header false. Throws std::runtime_error naming the file and byte offset for a
/// file that is not a journal, has an unknown version, or is damaged before its last record.
JournalContents readJournal(const std::string& path);

/// Appends records to a journal; every append is on disk (fdatasync) when it returns.
class JournalWriter {
 public:
  /// Creates `path` (replacing any file there) with a header record.
  JournalWriter(const std::string& path, const QJsonObject& settings, const std::string& method);
  /// Opens an existing journal to append, cutting it to `valid_bytes` (drops a torn tail).
  JournalWriter(const std::string& path, std::int64_t valid_bytes);
  JournalWriter(const JournalWriter&) = delete;
  JournalWriter& operator=(const JournalWriter&) = delete;
  ~JournalWriter();

  void appendSample(int index, const Sample& sample);
  void appendCurvePoint(int samples, const ReachSummary& summary);
  /// The run and its output files are complete.
  void appendEnd();
  /// Wall time spent writing and syncing so far [s], and bytes written by this writer.
  double write_s() const { return write_s_; }
  std::int64_t bytes() const { return bytes_; }
  const std::string& path() const { return path_; }

 private:
  void appendRecord(const QJsonObject& record);

  std::string path_;
  int fd_{-1};
  double write_s_{0.0};
  std::int64_t bytes_{0};
};

}  // namespace eq
