// SessionWorker: the workbench's journal and the recovery of an interrupted session.
//
// A session journals from its first change (sample, grid point or setting edit) to
// workbenchJournalPath(project): a header that holds the project document the session was built
// from (with its dataset and network: the base), the base's samples, then every new sample, grid
// point and edit, each synced as the CLI's are (core/run/run_journal.h). A recovery builds the
// base again and replays the journal through the engine (ExperimentEngine::replay: no plant, the
// same training on the same samples, the edits before the sample they preceded), so the session
// ends with the dataset, network and error curve it had. A save does not restart the journal:
// restoring a saved network would not restore the Adam moments, random streams and target-path
// position that the next samples depend on.
#include <QDateTime>
#include <QDir>
#include <QElapsedTimer>
#include <QFile>
#include <QFileInfo>
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "core/session/session_state.h"
#include "core/session/session_worker.h"

namespace eq {

void SessionWorker::setJournaling(bool on) { journaling_ = on; }

bool SessionWorker::journalingEnabled() const {
  const char* off = std::getenv("EQ_NO_JOURNAL");  // the CLI's switch, the same meaning here
  return journaling_ && !(off && *off && std::string(off) != "0");
}

void SessionWorker::setJournalAside(const QString& journal_path) {
  if (pending_recovery_ == journal_path) pending_recovery_.clear();
  // the session changed before the answer: that journal is aside already, this one is the
  // session's own
  if (journal_ && journal_path == journal_path_) return;
  if (!QFile::exists(journal_path)) return;
  const QFileInfo f(journal_path);
  QString name = f.fileName();
  if (name.endsWith(".eqj")) name.chop(4);
  const QString aside = f.absoluteDir().filePath(
      name + ".declined-" + QDateTime::currentDateTime().toString("yyyyMMdd-HHmmss") + ".eqj");
  // std::rename, not QFile::rename: the same directory, atomic
  if (std::rename(journal_path.toLocal8Bit().constData(), aside.toLocal8Bit().constData()) != 0) {
    emit failed(QString("%1 could not be set aside as %2").arg(journal_path, aside));
    return;
  }
  emit notice(QString("the interrupted session's journal is kept as %1").arg(aside));
}

void SessionWorker::discardJournal() {
  if (!journal_) return;
  journal_.reset();
  if (session_) session_->engine->attachJournal(nullptr);
  QFile::remove(journal_path_);
  journal_path_.clear();
}

void SessionWorker::ensureJournal() {
  if (journal_ || journal_failed_ || !session_ || !journalingEnabled()) return;
  const QString path = workbenchJournalPath(path_);
  // never write over a journal the user has not answered for: the change declines it
  if (path == pending_recovery_) setJournalAside(path);
  try {
    QDir().mkpath(QFileInfo(path).absolutePath());
    auto journal = std::make_unique<JournalWriter>(
        path.toStdString(), journalSettings(session_->project), "ours", session_->base_document);
    // the base's samples, so that the journal numbers samples from 0 as the engine does
    const std::vector<Sample>& samples = session_->babbler->dataset().samples;
    for (std::size_t i = 0; i < samples.size(); ++i)
      journal->appendSample(static_cast<int>(i), samples[i]);
    journal_ = std::move(journal);
    journal_path_ = path;
    session_->engine->attachJournal(journal_.get());
  } catch (const std::exception& e) {
    journal_failed_ = true;
    emit failed(QString("no journal for this session (%1); a crash loses its work").arg(e.what()));
  }
}

void SessionWorker::moveJournalTo(const QString& project_path) {
  if (!journal_) return;
  const QString target = workbenchJournalPath(project_path);
  if (target == journal_path_) return;
  // the open file keeps its descriptor across a rename in the same file system
  if (std::rename(journal_path_.toLocal8Bit().constData(), target.toLocal8Bit().constData()) == 0) {
    journal_path_ = target;
    return;
  }
  // another file system (an untitled project's journal): copy, then append to the copy
  try {
    journal_->waitDurable();
    QFile::remove(target);
    if (!QFile::copy(journal_path_, target))
      throw std::runtime_error("cannot copy " + journal_path_.toStdString());
    const std::int64_t size = QFileInfo(target).size();
    auto moved = std::make_unique<JournalWriter>(target.toStdString(), size);
    session_->engine->attachJournal(moved.get());
    journal_ = std::move(moved);
    QFile::remove(journal_path_);
    journal_path_ = target;
  } catch (const std::exception& e) {
    emit failed(QString("the journal stays at %1: %2").arg(journal_path_, e.what()));
  }
}

void SessionWorker::checkRecovery(const QString& path, int project_samples) {
  if (!journalingEnabled()) return;
  const QString journal_path = workbenchJournalPath(path);
  const QFileInfo journal_file(journal_path);
  if (!journal_file.exists()) return;
  // a journal older than the project was saved with it (or before it): nothing to recover
  if (journal_file.lastModified() <= QFileInfo(path).lastModified()) return;
  JournalContents j;
  try {
    j = readJournal(journal_path.toStdString());
  } catch (const std::exception& e) {
    emit notice(QString("%1 is not a journal this build can recover (%2); it is left as it is")
                    .arg(journal_path, e.what()));
    return;
  }
  if (j.base.isEmpty() || static_cast<int>(j.samples.size()) <= project_samples) return;
  pending_recovery_ = journal_path;
  RecoveryOffer offer;
  offer.project_path = path;
  offer.journal_path = journal_path;
  offer.journal_samples = static_cast<int>(j.samples.size());
  offer.project_samples = project_samples;
  offer.journal_time = journal_file.lastModified().toString(Qt::ISODate);
  emit recoveryAvailable(offer);
}

void SessionWorker::recoverJournal(const QString& journal_path, const QString& project_path) {
  if (shutdown_.load()) return;
  if (journal_ && journal_path == journal_path_) {
    emit failed(QString("the session changed before the answer; the interrupted journal was kept "
                        "aside as %1.declined-*.eqj")
                    .arg(QFileInfo(journal_path).completeBaseName()));
    return;
  }
  pending_recovery_.clear();
  setStatus(RunStatus::Activity::Loading, "reading " + QFileInfo(journal_path).fileName());
  JournalContents j;
  Project base;
  std::unique_ptr<JournalWriter> journal;
  try {
    j = readJournal(journal_path.toStdString());
    if (j.base.isEmpty())
      throw std::runtime_error("it is not a workbench journal (no base project in its header)");
    base = projectFromJson(j.base, journal_path.toStdString() + " (base)");
    // appends after the valid prefix (a torn last record is cut); the replay appends nothing
    journal = std::make_unique<JournalWriter>(journal_path.toStdString(), j.valid_bytes);
  } catch (const std::exception& e) {
    emit failed(QString("recovery failed: %1: %2").arg(journal_path, e.what()));
    idle();
    return;
  }
  const int total = static_cast<int>(j.samples.size());
  beginJob();
  QString error;
  std::unique_ptr<Session> s = buildSession(base, &error, &j, journal.get());
  if (!s) {
    endJob();
    emit failed(QString("recovery failed: %1: %2").arg(journal_path, error));
    idle();
    return;
  }
  ExperimentEngine& engine = *s->engine;
  Babbler& b = *s->babbler;
  // the grid points: those of the babbling evaluations come back through the engine, the
  // others (Evaluate > Grid) go to the history where they were
  std::vector<bool> point_used(j.curve.size(), false);
  std::size_t next_edit = 0;
  auto size = [&] { return static_cast<int>(b.dataset().samples.size()); };
  auto catchUp = [&](int n) {
    for (; next_edit < j.edits.size() && j.edits[next_edit].samples <= n; ++next_edit) {
      HistoryEntry entry;
      if (applySettingTo(*s, j.edits[next_edit].key, j.edits[next_edit].value, &entry))
        s->project.history.push_back(entry);
    }
    for (std::size_t i = 0; i < j.curve.size(); ++i) {
      if (point_used[i] || j.curve[i].first != n) continue;
      point_used[i] = true;
      const ReachSummary& g = j.curve[i].second;
      s->project.history.push_back({n, "evaluation", g.mean_error_mm, g.sd_error_mm,
                                    g.mean_stimulation, "grid from the GUI"});
    }
  };
  QElapsedTimer clock;
  clock.start();
  try {
    catchUp(size());
    while (size() < total) {
      if (aborting()) throw std::runtime_error("cancelled");
      EngineStep step = engine.sampleOnce();
      const int n = size();
      if (engine.evaluationDue()) {
        for (std::size_t i = 0; i < j.curve.size(); ++i) {
          if (point_used[i] || j.curve[i].first != n) continue;
          // only a recorded point: an evaluation the session cancelled is not run now
          engine.evaluateIfDue(&step);
          point_used[i] = true;
          const ReachSummary& g = step.summary;
          s->project.history.push_back(
              {n, "evaluation", g.mean_error_mm, g.sd_error_mm, g.mean_stimulation, ""});
          break;
        }
      }
      catchUp(n);
      if (clock.elapsed() >= 100 || n == total) {
        clock.restart();
        setStatus(RunStatus::Activity::Loading,
                  QString("recovering: sample %1 of %2 replayed").arg(n).arg(total), n, total);
      }
    }
  } catch (const std::exception& e) {
    endJob();
    const bool cancelled = aborting() || std::string(e.what()) == "cancelled";
    const int reached = size();
    s.reset();
    journal.reset();
    // the journal is as it was: the offer comes again when the project is opened again
    emit failed(cancelled ? QString("recovery cancelled; %1 is kept").arg(journal_path)
                          : QString("recovery failed at sample %1: %2").arg(reached).arg(e.what()));
    idle();
    return;
  }
  endJob();
  install(std::move(s), project_path, false, std::move(journal), true);
  emit notice(QString("recovered %1 samples from %2").arg(total).arg(journal_path));
}

}  // namespace eq
