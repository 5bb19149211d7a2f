// SessionWorker (DESIGN.md §5, STYLE.md §8): a QObject on its own QThread that owns the plant,
// the learner (model + dataset) and the project settings. The GUI sends requests as queued slot
// calls and receives value snapshots through queued signals; it never touches the plant.
//
// Long jobs yield to the worker's event loop between babbling steps, so requests (settings
// edits, pause, a reach) are handled between steps. A running evaluation, reach or co-contraction
// update is aborted through requestCancel(), which is deliberately not a slot: it must act while
// the worker is busy.
#pragma once

#include <QElapsedTimer>
#include <QJsonValue>
#include <QObject>
#include <QString>
#include <atomic>
#include <memory>
#include <mutex>

#include "core/run/run_journal.h"
#include "core/session/guarded_plant.h"
#include "core/session/session_types.h"

namespace eq {

class SessionWorker : public QObject {
  Q_OBJECT

 public:
  explicit SessionWorker(QObject* parent = nullptr);
  ~SessionWorker() override;

  // thread-safe; callable from any thread
  /// Aborts the running job (evaluation, reach, co-contraction update) and the babbling run.
  void requestCancel();
  /// Aborts everything for good: later requests do nothing (used when the window closes).
  void requestShutdown();
  /// Posts a co-contraction request; only the latest pending one is carried out, and a newer
  /// one aborts an older one between projections.
  void postNullspace(const NullspaceRequest& request);
  /// At the worker's end (the window closes) its journal is removed: the session was saved or
  /// its changes discarded, so there is nothing to recover.
  void discardJournalAtExit() { discard_journal_at_exit_.store(true); }
  /// Test hook: wall time of all babbling steps so far [s].
  double babblingWallTime_s() const { return babbling_wall_s_.load(); }

 public slots:
  /// Loads a project file and replaces the session; on failure the session is untouched and
  /// loadFailed(path, why) is emitted. A journal (`*.eqj`) is recovered (recoverJournal) as an
  /// untitled project.
  void openProject(const QString& path);
  /// Replaces the session by `project` (a template or a project built in memory); `path` may be
  /// empty (unsaved).
  void setProject(const eq::Project& project, const QString& path);
  /// Saves the session (settings, dataset, network, history) atomically.
  void saveProject(const QString& path);
  /// Runs `steps` babbling steps (<= 0: up to the budget), one per event-loop turn.
  void runSteps(int steps);
  void pauseRun();
  void resumeRun();
  /// Ends a paused run (a cancel while paused): the status goes back to idle.
  void endPausedRun();
  /// A new learner with the current settings (dataset and network dropped).
  void resetLearner();
  /// Journals (session_recovery.cpp): every sample, grid point and setting edit of the session
  /// goes to workbenchJournalPath(project) from the first change on. false (scripted tours):
  /// no journal and no recovery offers; so does the environment variable EQ_NO_JOURNAL=1.
  void setJournaling(bool on);
  /// Rebuilds the session of an interrupted run from `journal_path`: the journal's base project,
  /// then its samples and edits replayed through the engine (no plant). A long, cancellable job;
  /// on success the recovered session (file `project_path`) replaces the open one and goes on
  /// appending to the journal.
  void recoverJournal(const QString& journal_path, const QString& project_path);
  /// Declined recovery: renames the journal to NAME.declined-<time>.eqj beside it.
  void setJournalAside(const QString& journal_path);
  /// Closes and removes the session's journal (its changes were discarded).
  void discardJournal();
  /// Applies one setting (dotted key, see setting_fields.h) from the next step on.
  void applySetting(const QString& key, const QJsonValue& value);
  /// Reaches a target: the policy, the transient as frames, then feedback steps (eq. 8).
  void reach(const eq::ReachRequest& request);
  void evaluateGrid();
  void evaluateCircle();
  void evaluateStiffness();
  /// The paper's method comparison (core/learn/baselines.h): every method babbles the project's
  /// budget from u0 on a fresh plant and is evaluated on the grid. Cancellable.
  void compareMethods();

 signals:
  void sessionChanged(eq::SessionSnapshot snapshot);
  void loadFailed(QString path, QString message);
  void saved(QString path);
  void saveFailed(QString path, QString message);
  void stepDone(eq::StepSnapshot step);
  void statusChanged(eq::RunStatus status);
  void reachPhase(eq::ReachPhase phase);
  void nullspaceChanged(eq::NullspaceState state);
  void evaluationDone(eq::EvaluationSnapshot evaluation);
  void settingsChanged(eq::Project settings);
  void historyAppended(eq::HistoryEntry entry);
  void plantChanged(eq::PlantSnapshot snapshot);
  /// A request failed; the session stays as it was.
  void failed(QString message);
  /// Something the user should read (a journal set aside, a session recovered).
  void notice(QString message);
  /// The opened project has an interrupted session in its journal; recoverJournal() or
  /// setJournalAside() answers. Until then no journal replaces that file.
  void recoveryAvailable(eq::RecoveryOffer offer);

 private:
  struct Session;
  void babbleNext();
  void processNullspace();
  /// Stiffness on command (NullspaceRequest::min_stiffness_N_per_m or stiffen_scale) at x_ref.
  void stiffenOnCommand(const NullspaceRequest& request, const Eigen::Vector2d& x_ref);
  void install(std::unique_ptr<Session> session, const QString& path, bool after_reset = false,
               std::unique_ptr<JournalWriter> journal = {}, bool recovered = false);
  /// `replay`: the journal of a recovery, replayed by the engine (attached to `journal`).
  std::unique_ptr<Session> buildSession(Project project, QString* error,
                                        const JournalContents* replay = nullptr,
                                        JournalWriter* journal = nullptr);
  /// One setting on `s` (throws for a refused value); the history entry, or false when the value
  /// is unchanged. The edit of applySetting() and of a recovery's replay.
  bool applySettingTo(Session& s, const QString& key, const QJsonValue& value, HistoryEntry* entry);
  // journal (session_recovery.cpp)
  bool journalingEnabled() const;
  /// Starts the session's journal if it has none: header with the base project, its samples.
  void ensureJournal();
  /// After opening `path` with `project_samples` samples: offer a recovery if its journal holds
  /// an interrupted session.
  void checkRecovery(const QString& path, int project_samples);
  /// After a save to `path`: the journal follows the project (renamed beside it).
  void moveJournalTo(const QString& path);
  void setStatus(RunStatus::Activity activity, const QString& text, int done = 0, int total = 0,
                 double eta_s = -1.0);
  void idle();
  bool aborting() const;
  void beginJob();
  void endJob();
  void appendHistory(const HistoryEntry& entry);
  GridEvaluation runGrid();
  StiffnessResult measureLiveStiffness(const Eigen::VectorXd& u);
  SessionSnapshot snapshot() const;

  std::unique_ptr<Session> session_;
  QString path_;
  // journal (worker thread only, but discard_journal_at_exit_)
  std::unique_ptr<JournalWriter> journal_;  ///< the session engine writes to it
  QString journal_path_;
  QString pending_recovery_;  ///< a journal offered for recovery, not answered yet
  bool journaling_{true};
  bool journal_failed_{false};  ///< could not be created: said once, not retried every sample
  std::atomic<bool> discard_journal_at_exit_{false};
  // run state (worker thread only)
  int run_total_{0}, run_done_{0};
  bool run_to_budget_{false};
  bool paused_{false};
  bool run_scheduled_{false};
  std::uint64_t reach_resets_{0};  ///< reaches from rest so far (each reseeds the sensor noise)
  int run_generation_{0};
  QElapsedTimer run_clock_, status_clock_;
  // cancellation
  std::atomic<bool> shutdown_{false};
  std::atomic<int> cancel_generation_{0};
  bool job_active_{false};
  int job_generation_{0};
  std::atomic<double> babbling_wall_s_{0.0};
  // co-contraction requests
  std::mutex nullspace_mutex_;
  NullspaceRequest nullspace_latest_;
  std::atomic<int> nullspace_generation_{0};
  int nullspace_handled_{0};
};

}  // namespace eq
