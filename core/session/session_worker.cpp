// SessionWorker: session lifecycle (open, new, save, reset), babbling runs and settings edits.
// Reaches, co-contraction and evaluations are in session_jobs.cpp.
#include "core/session/session_worker.h"

#include <QFile>
#include <QFileInfo>
#include <chrono>
#include <exception>

#include "core/project/plant_factory.h"
#include "core/session/session_state.h"
#include "core/session/setting_fields.h"

namespace eq {

SessionWorker::SessionWorker(QObject* parent) : QObject(parent) { registerSessionTypes(); }

SessionWorker::~SessionWorker() {
  session_.reset();  // its engine refers to the journal
  if (!journal_) return;
  journal_.reset();
  if (discard_journal_at_exit_.load()) QFile::remove(journal_path_);
}

void SessionWorker::requestCancel() { cancel_generation_.fetch_add(1); }

void SessionWorker::requestShutdown() {
  shutdown_.store(true);
  cancel_generation_.fetch_add(1);
}

bool SessionWorker::aborting() const {
  return shutdown_.load() || (job_active_ && cancel_generation_.load() != job_generation_);
}

void SessionWorker::beginJob() {
  job_active_ = true;
  job_generation_ = cancel_generation_.load();
}

void SessionWorker::endJob() { job_active_ = false; }

void SessionWorker::setStatus(RunStatus::Activity activity, const QString& text, int done,
                              int total, double eta_s) {
  RunStatus s;
  s.activity = activity;
  s.text = text;
  s.done = done;
  s.total = total;
  s.eta_s = eta_s;
  emit statusChanged(s);
}

void SessionWorker::idle() {
  if (paused_ && run_done_ < run_total_)
    setStatus(RunStatus::Activity::Paused,
              QString("paused at %1 / %2 steps").arg(run_done_).arg(run_total_), run_done_,
              run_total_);
  else
    setStatus(RunStatus::Activity::Idle, "ready");
}

// ---------------------------------------------------------------- session lifecycle

std::unique_ptr<SessionWorker::Session> SessionWorker::buildSession(Project project, QString* error,
                                                                    const JournalContents* replay,
                                                                    JournalWriter* journal) {
  auto s = std::make_unique<Session>();
  try {
    s->base_document = projectToJson(project);
    s->plant = std::make_unique<GuardedPlant>(makePlant(project));
    s->plant->setAbort([this] { return aborting(); });
    const int m = s->plant->info().controlCount();
    s->plant->reset(project.seed);
    s->rest = s->plant->snapshot();
    // the workbench trains on one thread (the GUI keeps a core); same bits as two
    if (project.babbling.model.training.threads == 0) project.babbling.model.training.threads = 1;
    s->engine = std::make_unique<ExperimentEngine>(*s->plant, project);
    s->babbler = &s->engine->babbler();
    if (journal) s->engine->attachJournal(journal);
    if (replay) s->engine->replay(*replay);
    if (!project.dataset.samples.empty()) {
      // continue a saved session: its dataset and network (retrained if it has none)
      ForwardModel model = makeForwardModel(m, project.x0_m, project.babbling.model, project.seed);
      if (project.network) model.setWeights(*project.network);
      s->engine->restore(project.dataset, std::move(model), project.x0_m);
      if (!project.network) s->babbler->retrain();
      s->plant->reset(project.seed);
      settle(*s->plant, project.babbling.policy.u0, project.babbling.settle);
    } else {
      std::string failure;
      if (!s->engine->initialise(&failure)) throw std::runtime_error(failure);
      project.x0_m = s->babbler->x0();
    }
    if (shutdown_.load()) throw std::runtime_error("stopped");
    s->u0_posture = s->plant->snapshot();
    // a grid evaluation cut short by a cancel is not a point of the curve
    s->engine->setAbortCheck([this] { return aborting(); });
    s->project = settingsOnly(project);
    s->project.x0_m = s->babbler->x0();
    return s;
  } catch (const std::exception& e) {
    if (error) *error = QString::fromStdString(e.what());
    return nullptr;
  }
}

void SessionWorker::install(std::unique_ptr<Session> session, const QString& path, bool after_reset,
                            std::unique_ptr<JournalWriter> journal, bool recovered) {
  // a new session ends the previous one's run
  run_total_ = run_done_ = 0;
  paused_ = false;
  ++run_generation_;
  session_ = std::move(session);
  path_ = path;
  // and its journal (the file stays: a new one replaces it at the new session's first change)
  journal_ = std::move(journal);
  journal_path_ = journal_ ? QString::fromStdString(journal_->path()) : QString();
  journal_failed_ = false;
  babbling_wall_s_.store(0.0);
  SessionSnapshot s = snapshot();
  s.after_reset = after_reset;
  s.recovered = recovered;
  emit sessionChanged(s);
  idle();
}

SessionSnapshot SessionWorker::snapshot() const {
  SessionSnapshot s;
  s.file_path = path_;
  if (!session_) return s;
  s.settings = session_->project;
  s.info = session_->plant->info();
  s.initialised = session_->babbler->initialised();
  s.x0_m = session_->babbler->x0();
  s.training_targets = session_->babbler->trainingTargets();
  s.grid_targets = session_->engine->grid();
  s.samples = session_->babbler->dataset().samples;
  s.rest = session_->rest;
  s.u0_posture = session_->u0_posture;
  s.current = session_->plant->snapshot();
  return s;
}

void SessionWorker::openProject(const QString& path) {
  if (shutdown_.load()) return;
  // a journal itself (an untitled session's, or one set aside): recovered as an untitled project
  if (path.endsWith(".eqj")) {
    recoverJournal(path, QString());
    return;
  }
  setStatus(RunStatus::Activity::Loading, "opening " + QFileInfo(path).fileName());
  Project project;
  try {
    project = loadProject(path.toStdString());
  } catch (const std::exception& e) {
    emit loadFailed(path, QString::fromStdString(e.what()));
    idle();
    return;
  }
  // the saved file's samples (a fresh project's u0 sample is measured now, not saved)
  const int project_samples = static_cast<int>(project.dataset.samples.size());
  QString error;
  std::unique_ptr<Session> s = buildSession(std::move(project), &error);
  if (!s) {
    emit loadFailed(path, path + ": " + error);
    idle();
    return;
  }
  install(std::move(s), path);
  checkRecovery(path, project_samples);
}

void SessionWorker::setProject(const Project& project, const QString& path) {
  if (shutdown_.load()) return;
  setStatus(RunStatus::Activity::Loading, "building " + QString::fromStdString(project.name));
  QString error;
  std::unique_ptr<Session> s = buildSession(project, &error);
  if (!s) {
    emit loadFailed(path, QString::fromStdString(project.name) + ": " + error);
    idle();
    return;
  }
  install(std::move(s), path);
}

void SessionWorker::saveProject(const QString& path) {
  if (!session_ || shutdown_.load()) return;
  setStatus(RunStatus::Activity::Saving, "saving " + QFileInfo(path).fileName());
  Project p = session_->project;
  p.dataset = session_->babbler->dataset();
  p.network = session_->babbler->model().weights();
  p.x0_m = session_->babbler->x0();
  try {
    eq::saveProject(p, path.toStdString());
    path_ = path;
    // the journal goes on (a recovery replays from the session's base, which the save does not
    // change); now older than the project with as many samples, it offers no recovery
    moveJournalTo(path);
    emit saved(path);
  } catch (const std::exception& e) {
    emit saveFailed(path, QString::fromStdString(e.what()));
  }
  idle();
}

void SessionWorker::resetLearner() {
  if (!session_ || shutdown_.load()) return;
  setStatus(RunStatus::Activity::Loading, "resetting the learner");
  Project fresh = session_->project;
  fresh.history.clear();
  fresh.history.push_back({0, "reset", 0, 0, 0, "learner reset: dataset and network dropped"});
  QString error;
  std::unique_ptr<Session> s = buildSession(fresh, &error);
  if (!s) {
    emit failed("reset failed: " + error);
    idle();
    return;
  }
  discardJournal();  // the dropped dataset is not offered for recovery; the next change starts anew
  install(std::move(s), path_, true);
}

void SessionWorker::appendHistory(const HistoryEntry& entry) {
  session_->project.history.push_back(entry);
  emit historyAppended(entry);
}

// ---------------------------------------------------------------- babbling

void SessionWorker::runSteps(int steps) {
  if (!session_ || shutdown_.load()) return;
  Babbler& b = *session_->babbler;
  if (b.budgetReached()) {
    emit failed(QString("the budget of %1 samples is used; raise it under Exploration > budget")
                    .arg(b.config().samples));
    return;
  }
  const int left = b.config().samples - static_cast<int>(b.dataset().samples.size());
  run_to_budget_ = steps <= 0;
  run_total_ = run_to_budget_ ? left : std::min(steps, left);
  run_done_ = 0;
  paused_ = false;
  run_generation_ = cancel_generation_.load();
  run_clock_.start();
  session_->engine->markRunStart();
  if (!run_scheduled_) {
    run_scheduled_ = true;
    QMetaObject::invokeMethod(this, &SessionWorker::babbleNext, Qt::QueuedConnection);
  }
}

void SessionWorker::pauseRun() { paused_ = true; }

void SessionWorker::resumeRun() {
  if (!session_ || !paused_) return;
  paused_ = false;
  if (run_done_ < run_total_ && !run_scheduled_) {
    run_generation_ = cancel_generation_.load();
    run_scheduled_ = true;
    QMetaObject::invokeMethod(this, &SessionWorker::babbleNext, Qt::QueuedConnection);
  }
}

void SessionWorker::endPausedRun() {
  if (!paused_) return;
  paused_ = false;
  run_total_ = run_done_;
  idle();
}

void SessionWorker::babbleNext() {
  run_scheduled_ = false;
  if (!session_ || shutdown_.load()) return;
  Babbler& b = *session_->babbler;
  if (run_to_budget_)  // a budget edited mid-run moves the end of the run
    run_total_ = run_done_ + std::max(0, b.config().samples - int(b.dataset().samples.size()));
  const bool cancelled = cancel_generation_.load() != run_generation_;
  if (cancelled) run_total_ = run_done_;
  if (paused_ || cancelled || run_done_ >= run_total_ || b.budgetReached()) {
    if (!paused_) run_total_ = run_done_;
    idle();
    return;
  }
  ensureJournal();  // before the first sample of the session
  // one sample, then (every K samples) the grid evaluation of the error curve: the engine
  ExperimentEngine& engine = *session_->engine;
  const auto t0 = std::chrono::steady_clock::now();
  StepSnapshot s;
  EngineStep step;
  try {
    step = engine.sampleOnce();
    s.report = step.report;
  } catch (const std::exception& e) {
    run_total_ = run_done_;
    emit failed(QString("babbling step failed: %1").arg(e.what()));
    idle();
    return;
  }
  babbling_wall_s_.store(
      babbling_wall_s_.load() +
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  ++run_done_;
  s.sample = b.dataset().samples.back();
  s.plant = session_->plant->snapshot();
  s.samples = static_cast<int>(b.dataset().samples.size());
  s.budget = b.config().samples;
  s.run_done = run_done_;
  s.run_total = run_total_;
  s.run_elapsed_s = run_clock_.elapsed() / 1000.0;
  s.eta_s = engine.progress(s.samples - run_done_ + run_total_).eta_s;
  session_->nullspace_valid = false;  // the plant moved
  emit stepDone(s);
  // the status line at most 10 times a second: fast runs would flood the GUI with text
  if (!status_clock_.isValid() || status_clock_.elapsed() >= 100 || run_done_ == run_total_) {
    status_clock_.start();
    setStatus(RunStatus::Activity::Babbling,
              QString("babbling %1 / %2 (sample %3 of %4)")
                  .arg(run_done_)
                  .arg(run_total_)
                  .arg(s.samples)
                  .arg(s.budget),
              run_done_, run_total_, s.eta_s);
  }
  if (engine.evaluationDue()) {
    setStatus(RunStatus::Activity::Babbling,
              QString("grid evaluation at %1 samples").arg(s.samples), run_done_, run_total_,
              s.eta_s);
    beginJob();
    job_generation_ = run_generation_;
    engine.evaluateIfDue(&step);
    const bool ok = step.evaluated && !aborting();
    endJob();
    EvaluationSnapshot ev;
    ev.kind = EvaluationSnapshot::Kind::Grid;
    ev.samples = s.samples;
    ev.during_babbling = true;
    ev.grid = step.grid;
    if (ok) {
      appendHistory({s.samples, "evaluation", ev.grid.summary.mean_error_mm,
                     ev.grid.summary.sd_error_mm, ev.grid.summary.mean_stimulation, ""});
      emit evaluationDone(ev);
    }
  }
  run_scheduled_ = true;
  QMetaObject::invokeMethod(this, &SessionWorker::babbleNext, Qt::QueuedConnection);
}

// ---------------------------------------------------------------- settings

bool SessionWorker::applySettingTo(Session& s, const QString& key, const QJsonValue& value,
                                   HistoryEntry* entry) {
  const QJsonValue before = settingValue(s.project, key);
  if (before == value) return false;
  Project next = withSetting(s.project, key, value);
  Babbler& b = *s.babbler;
  s.engine->setBabblingConfig(next.babbling);
  if (next.babbling.model.mlp.hidden_sizes != s.project.babbling.model.mlp.hidden_sizes) {
    // a new architecture: a fresh network, trained on the dataset so far
    ForwardModel model =
        makeForwardModel(s.plant->info().controlCount(), b.x0(), next.babbling.model, next.seed);
    b.restore(b.dataset(), std::move(model), b.x0());
    b.retrain();
  }
  next.history = s.project.history;
  next.x0_m = s.project.x0_m;
  s.project = next;
  if (key.startsWith("evaluation.")) s.engine->setEvaluationConfig(next.evaluation);
  QString note = key + ": " + settingText(before) + " -> " + settingText(value);
  if (key == "seed") note += " (applies at the next reset)";
  *entry = {static_cast<int>(b.dataset().samples.size()), "setting", 0, 0, 0, note.toStdString()};
  return true;
}

void SessionWorker::applySetting(const QString& key, const QJsonValue& value) {
  if (!session_ || shutdown_.load()) return;
  if (settingValue(session_->project, key) == value) return;
  ensureJournal();  // its header holds the settings before the edit
  HistoryEntry entry;
  try {
    if (!applySettingTo(*session_, key, value, &entry)) return;
  } catch (const std::exception& e) {
    emit failed(QString::fromStdString(e.what()));
    emit settingsChanged(session_->project);  // views fall back to the value in force
    return;
  }
  // a recovery replays the edit before the next sample, as it happened here
  if (journal_) {
    try {
      journal_->appendEdit(entry.samples, key, value);
    } catch (const std::exception& e) {
      emit failed(QString("journal: %1").arg(e.what()));
    }
  }
  appendHistory(entry);
  emit settingsChanged(session_->project);
}

}  // namespace eq
