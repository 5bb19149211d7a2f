// Run checkpoints (docs/journal-format.md, "Checkpoints"): every so often the state a babbling
// run carries from one sample to the next (network weights, optimiser moments, both random
// streams, the counters and times of the report) is written beside the journal, so that a resume
// replays only the samples after the newest checkpoint instead of re-training the whole run.
// The journal stays the one record of the samples and the error curve; a checkpoint holds only
// what the journal cannot give cheaply, and is bound to the journal prefix it was taken with.
#pragma once

#include <QByteArray>
#include <cstdint>
#include <future>
#include <optional>
#include <string>
#include <vector>

#include "core/learn/babbler.h"
#include "core/run/run_journal.h"

namespace eq {

constexpr const char* kCheckpointFormat = "equilibria-checkpoint";
constexpr int kCheckpointVersion = 1;

/// The two files a run alternates between (checkpoint `sequence` goes to slot sequence % 2), so
/// that the one before the newest is still there if the newest is damaged:
/// DIR/checkpoint-0.eqc and DIR/checkpoint-1.eqc.
std::string checkpointPath(const std::string& dir, int slot);

/// The state of a run after `samples` samples (and the grid evaluation due after the last).
struct RunCheckpoint {
  std::uint64_t sequence{0};      ///< 1, 2, ... in the order written: the newest wins
  int samples{0};                 ///< dataset size (the journal's samples 0 .. samples - 1)
  int curve_points{0};            ///< error-curve records of the journal up to this point
  std::int64_t journal_bytes{0};  ///< the journal's length when it was taken
  std::uint32_t journal_crc{0};   ///< CRC-32 of those bytes (binds it to this journal)
  BabblerState babbler;
  double evaluation_s{0.0};  ///< the engine's grid wall time so far (report timing)
};

/// The file's bytes: a checksummed text header line, then the binary state with its CRC-32.
QByteArray encodeCheckpoint(const RunCheckpoint& checkpoint);
/// Throws std::runtime_error starting with `what` (the file) for a file that is torn, fails a
/// checksum, has another format or version, or does not parse.
RunCheckpoint decodeCheckpoint(const QByteArray& bytes, const std::string& what);

/// Writes checkpoints to `dir` on a helper thread (encoding, write, fsync and rename by
/// writeFileAtomically), so that the run goes on training meanwhile; the next write() waits for
/// the previous one. A failed write is a warning, not an error: the journal alone still
/// resumes the run. Not thread-safe: one thread calls it.
class CheckpointWriter {
 public:
  /// The first write() gets sequence `next_sequence` (after a resume: the loaded one's + 1).
  CheckpointWriter(std::string dir, std::uint64_t next_sequence = 1);
  CheckpointWriter(const CheckpointWriter&) = delete;
  CheckpointWriter& operator=(const CheckpointWriter&) = delete;
  ~CheckpointWriter();  ///< waits for the write in flight

  /// Queues `checkpoint` (its sequence is set here).
  void write(RunCheckpoint checkpoint);
  /// Waits for the write in flight.
  void wait();
  /// Checkpoints written, their bytes, and the wall time the caller spent waiting and handing
  /// over [s] (what checkpoints add to a run).
  int written() const { return written_; }
  std::int64_t bytes() const { return bytes_; }
  double write_s() const { return write_s_; }
  /// The first failure since the last call ("" if none).
  std::string takeWarning();

 private:
  void collect();

  std::string dir_;
  std::uint64_t next_sequence_;
  std::future<std::int64_t> pending_;
  int written_{0};
  std::int64_t bytes_{0};
  double write_s_{0.0};
  std::string warning_;
};

/// What a resume found: the newest checkpoint in the directory that fits the journal, and one
/// line per checkpoint file passed over (why), for the user.
struct CheckpointChoice {
  std::optional<RunCheckpoint> checkpoint;
  std::vector<std::string> notes;
};
/// Reads both slots of `dir` and picks the newest checkpoint whose journal bytes are a prefix of
/// the journal at `journal_path` (same length, same CRC-32) and whose samples and curve points
/// `recorded` holds. A damaged, torn or foreign file is passed over with a note, never an error.
CheckpointChoice findCheckpoint(const std::string& dir, const std::string& journal_path,
                                const JournalContents& recorded);
/// Removes both slots and leftover temporary files (a new run in the directory).
void removeCheckpoints(const std::string& dir);

}  // namespace eq
