// The run journal (docs/journal-format.md): an append-only file of checksummed records that
// holds every sample of a run (accepted or excluded, with its reason) and every point of its
// error curve, each flushed to disk (fdatasync) before the model trains on it. A killed run
// resumes from it: the recorded samples are replayed (never measured again) and the run goes on.
#pragma once

#include <Eigen/Core>
#include <QJsonObject>
#include <QJsonValue>
#include <QString>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>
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

/// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320) of `size` bytes; `previous`: the CRC
/// of the bytes before them (zlib's convention: crc32(b, nb, crc32(a, na)) is the CRC of a
/// followed by b).
std::uint32_t crc32(const char* data, std::size_t size, std::uint32_t previous = 0);

/// A setting edited while the run went (the workbench's journal): `key` (dotted, see
/// core/session/setting_fields.h) took `value` when the dataset held `samples` samples.
struct JournalEdit {
  int samples{0};
  QString key;
  QJsonValue value;
};

/// What a journal holds once read: the settings it was started with, the samples and curve
/// points in order, and whether the run finished.
struct JournalContents {
  QJsonObject settings;  ///< journalSettings() of the project that started it
  std::string method{"ours"};
  std::vector<Sample> samples;                      ///< index 0: the u0 sample
  std::vector<std::pair<int, ReachSummary>> curve;  ///< (dataset size, grid summary)
  /// The workbench's journal: the project document (with its state) the session started from,
  /// and the settings edited since, in order. Empty for the CLI's journals.
  QJsonObject base;
  std::vector<JournalEdit> edits;
  bool finished{false};           ///< an "end" record: the run and its files are complete
  bool has_header{true};          ///< false: the file is empty or its header torn (a kill
                                  ///< right at the start): nothing was recorded
  std::int64_t valid_bytes{0};    ///< length of the valid prefix (a torn tail is cut here)
  std::int64_t dropped_bytes{0};  ///< bytes of a torn last record, dropped
};

/// The settings a journal is bound to: the project document without its state and history.
QJsonObject journalSettings(const Project& project);
/// One line per dotted key whose value differs ("babbling.samples: 150 in the journal, 300
/// now"); empty when the settings are equal.
std::vector<std::string> settingsDifferences(const QJsonObject& journal, const QJsonObject& now);

/// Reads a journal. A torn last record (no newline, bad checksum, bad JSON) is dropped and
/// counted in dropped_bytes; an empty file or a torn header gives has_header false. Throws
/// std::runtime_error naming the file and byte offset for a
/// file that is not a journal, has an unknown version, or is damaged before its last record.
JournalContents readJournal(const std::string& path);

/// Appends records to a journal. Each record goes to the file with one write() when append*()
/// returns (so it survives a kill of the process); a helper thread then makes it durable
/// (fdatasync) while the caller goes on (the model trains), and waitDurable() waits for that:
/// the engine calls it before it measures the next sample, so a power cut loses at most the
/// sample in flight too. Not thread-safe: one thread appends.
class JournalWriter {
 public:
  /// Creates `path` (replacing any file there) with a header record. `base`: the project
  /// document a workbench session started from (header field `base`; empty: none).
  JournalWriter(const std::string& path, const QJsonObject& settings, const std::string& method,
                const QJsonObject& base = {});
  /// Opens an existing journal to append, cutting it to `valid_bytes` (drops a torn tail).
  JournalWriter(const std::string& path, std::int64_t valid_bytes);
  JournalWriter(const JournalWriter&) = delete;
  JournalWriter& operator=(const JournalWriter&) = delete;
  ~JournalWriter();

  /// Blocks until every record appended so far is on disk; throws std::runtime_error (naming
  /// the file) if a sync failed.
  void waitDurable();
  void appendSample(int index, const Sample& sample);
  void appendCurvePoint(int samples, const ReachSummary& summary);
  /// A setting edited between samples (the workbench), at dataset size `samples`.
  void appendEdit(int samples, const QString& key, const QJsonValue& value);
  /// The run and its output files are complete (durable when it returns).
  void appendEnd();
  /// Wall time the caller spent in writes and waiting for syncs so far [s] (what the journal
  /// adds to a run), and bytes written by this writer.
  double write_s() const { return write_s_; }
  std::int64_t bytes() const { return bytes_; }
  /// Length of the journal file and the CRC-32 of all its bytes after the last append: what a
  /// checkpoint is bound to (core/run/run_checkpoint.h).
  std::int64_t fileSize() const { return file_size_; }
  std::uint32_t fileCrc() const { return file_crc_; }
  const std::string& path() const { return path_; }

 private:
  void appendRecord(const QJsonObject& record);
  void startSyncThread();
  void syncLoop();

  std::string path_;
  int fd_{-1};
  double write_s_{0.0};
  std::int64_t bytes_{0};
  std::int64_t file_size_{0};
  std::uint32_t file_crc_{0};
  // the sync thread: records written (seq) and made durable so far
  std::mutex mutex_;
  std::condition_variable changed_;
  std::int64_t written_seq_{0}, synced_seq_{0};
  int sync_errno_{0};
  bool stop_{false};
  std::thread sync_thread_;
};

}  // namespace eq
