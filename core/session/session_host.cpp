#include "core/session/session_host.h"

namespace eq {

SessionHost::SessionHost(QObject* parent) : QObject(parent) {
  registerSessionTypes();
  worker_ = new SessionWorker;  // no parent: it lives on thread_
  worker_->moveToThread(&thread_);
  connect(&thread_, &QThread::finished, worker_, &QObject::deleteLater);
  thread_.setObjectName("eq-session");
  thread_.start();
}

SessionHost::~SessionHost() { shutdown(); }

void SessionHost::shutdown() {
  if (!worker_) return;
  worker_->requestShutdown();
  thread_.quit();
  thread_.wait();
  worker_ = nullptr;  // deleted on its thread by QThread::finished -> deleteLater
}

template <typename F>
void SessionHost::post(F&& f) {
  if (!worker_) return;
  QMetaObject::invokeMethod(worker_, std::forward<F>(f), Qt::QueuedConnection);
}

void SessionHost::openProject(const QString& path) {
  post([w = worker_, path] { w->openProject(path); });
}
void SessionHost::setProject(const Project& project, const QString& path) {
  post([w = worker_, project, path] { w->setProject(project, path); });
}
void SessionHost::saveProject(const QString& path) {
  post([w = worker_, path] { w->saveProject(path); });
}
void SessionHost::runSteps(int steps) {
  post([w = worker_, steps] { w->runSteps(steps); });
}
void SessionHost::pause() {
  post([w = worker_] { w->pauseRun(); });
}
void SessionHost::resume() {
  post([w = worker_] { w->resumeRun(); });
}
void SessionHost::cancel() {
  if (!worker_) return;
  worker_->requestCancel();
  // a paused run has no step left to notice the cancel: end it explicitly
  post([w = worker_] { w->endPausedRun(); });
}
void SessionHost::resetLearner() {
  post([w = worker_] { w->resetLearner(); });
}
void SessionHost::applySetting(const QString& key, const QJsonValue& value) {
  post([w = worker_, key, value] { w->applySetting(key, value); });
}
void SessionHost::reach(const ReachRequest& request) {
  post([w = worker_, request] { w->reach(request); });
}
void SessionHost::nullspace(const NullspaceRequest& request) {
  if (worker_) worker_->postNullspace(request);
}
void SessionHost::evaluateGrid() {
  post([w = worker_] { w->evaluateGrid(); });
}
void SessionHost::evaluateCircle() {
  post([w = worker_] { w->evaluateCircle(); });
}
void SessionHost::compareMethods() {
  post([w = worker_] { w->compareMethods(); });
}
void SessionHost::evaluateStiffness() {
  post([w = worker_] { w->evaluateStiffness(); });
}

void SessionHost::recoverJournal(const QString& journal_path, const QString& project_path) {
  post(
      [w = worker_, journal_path, project_path] { w->recoverJournal(journal_path, project_path); });
}
void SessionHost::setJournalAside(const QString& journal_path) {
  post([w = worker_, journal_path] { w->setJournalAside(journal_path); });
}
void SessionHost::discardJournal() {
  post([w = worker_] { w->discardJournal(); });
}
void SessionHost::setJournaling(bool on) {
  post([w = worker_, on] { w->setJournaling(on); });
}

}  // namespace eq
