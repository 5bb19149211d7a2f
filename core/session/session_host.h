// Owns the worker thread (Qt's QThread documentation pattern, STYLE.md §8): the worker has no
// parent, is moved to the thread, deleted by QThread::finished -> deleteLater; shutdown() asks it
// to stop, then quit() and wait(). The GUI talks to the session only through this class.
#pragma once

#include <QJsonValue>
#include <QObject>
#include <QString>
#include <QThread>

#include "core/session/session_types.h"
#include "core/session/session_worker.h"

namespace eq {

class SessionHost : public QObject {
  Q_OBJECT

 public:
  /// Starts the worker thread.
  explicit SessionHost(QObject* parent = nullptr);
  /// Calls shutdown().
  ~SessionHost() override;

  /// The worker, for connecting its signals (auto connections queue to the receiver's thread).
  /// Null after shutdown().
  SessionWorker* worker() const { return worker_; }
  /// Cancels the running job, stops the thread and waits for it. Idempotent.
  void shutdown();
  bool running() const { return thread_.isRunning(); }

  // requests, all asynchronous
  void openProject(const QString& path);
  void setProject(const Project& project, const QString& path = {});
  void saveProject(const QString& path);
  void step() { runSteps(1); }
  void runSteps(int steps);
  void runToBudget() { runSteps(0); }
  void pause();
  void resume();
  /// Aborts the running job and the babbling run.
  void cancel();
  void resetLearner();
  void applySetting(const QString& key, const QJsonValue& value);
  void reach(const ReachRequest& request);
  void nullspace(const NullspaceRequest& request);
  void evaluateGrid();
  void evaluateCircle();
  void evaluateStiffness();
  void compareMethods();
  // the session's journal (SessionWorker::recoverJournal and friends)
  void recoverJournal(const QString& journal_path, const QString& project_path);
  void setJournalAside(const QString& journal_path);
  void discardJournal();
  void setJournaling(bool on);

 private:
  template <typename F>
  void post(F&& f);
  QThread thread_;
  SessionWorker* worker_{nullptr};
};

}  // namespace eq
