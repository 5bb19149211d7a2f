// MainWindow wiring: worker signals -> views, view signals -> session requests.
#include <QFileDialog>
#include <QLabel>
#include <QMessageBox>
#include <QStatusBar>
#include <QUndoStack>

#include "app/gui_setting_command.h"
#include "app/main_window.h"
#include "core/eval/paper_results.h"
#include "widgets/antagonist_scatter.h"
#include "widgets/arm_view.h"
#include "widgets/cocontraction_panel.h"
#include "widgets/comparison_plot.h"
#include "widgets/error_curve_plot.h"
#include "widgets/history_view.h"
#include "widgets/parameter_panel.h"
#include "widgets/plot_export.h"
#include "widgets/reach_panel.h"
#include "widgets/run_controls.h"
#include "widgets/stiffness_ellipse_plot.h"
#include "widgets/stimulation_bars.h"
#include "widgets/stimulation_histogram.h"
#include "widgets/workspace_plot.h"

namespace eq {

void MainWindow::connectSession() {
  SessionWorker* w = host_->worker();
  connect(w, &SessionWorker::sessionChanged, this, &MainWindow::showSession);
  connect(w, &SessionWorker::stepDone, this, &MainWindow::showStep);
  connect(w, &SessionWorker::statusChanged, this, &MainWindow::showStatus);
  connect(w, &SessionWorker::reachPhase, player_, &ReachPlayer::enqueue);
  connect(w, &SessionWorker::reachPhase, this, [this](const ReachPhase& p) {
    if (p.index == 0) arm_->setTarget(p.x_ref_m, p.reachable);
    last_reach_settled_ = p.settled;  // the stiffness that follows is measured where this ended
  });
  connect(w, &SessionWorker::nullspaceChanged, this, &MainWindow::showNullspace);
  connect(w, &SessionWorker::evaluationDone, this, &MainWindow::showEvaluation);
  connect(w, &SessionWorker::settingsChanged, this, [this](const Project& settings) {
    params_->setSettings(settings);
    settings_ = settings;
    budget_ = settings.babbling.samples;
    run_->setSamples(samples_, budget_);
    updateEvaluationActions(settings);
  });
  connect(w, &SessionWorker::historyAppended, this, [this](const HistoryEntry& e) {
    error_->appendEntry(e);
    history_->appendEntry(e);
    setDirty(true);
  });
  connect(w, &SessionWorker::plantChanged, this, [this](const PlantSnapshot& s) {
    if (!player_->playing()) arm_->setSnapshot(s);
  });
  connect(w, &SessionWorker::failed, this, [this](const QString& message) {
    last_error_ = message;
    statusBar()->showMessage(message, 10000);
  });
  connect(w, &SessionWorker::notice, this,
          [this](const QString& message) { statusBar()->showMessage(message, 15000); });
  connect(w, &SessionWorker::recoveryAvailable, this, &MainWindow::offerRecovery);
  connect(w, &SessionWorker::loadFailed, this, [this](const QString& path, const QString& message) {
    pending_template_ = false;
    last_error_ = message;
    showError(tr("Could not open the project"),
              tr("%1\n\nThe open project is unchanged.").arg(message));
    emit loadFailed(message);
  });
  connect(w, &SessionWorker::saved, this, [this](const QString& path) {
    path_ = path;
    dirty_ = false;
    updateTitle();  // the new file name even when nothing was modified
    addRecent(path);
    statusBar()->showMessage(tr("saved %1").arg(path), 5000);
    emit projectSaved(path);
    if (close_after_save_) close();
  });
  connect(w, &SessionWorker::saveFailed, this, [this](const QString&, const QString& message) {
    close_after_save_ = false;
    last_error_ = message;
    showError(tr("Could not save the project"), message);
  });
}

void MainWindow::connectViews() {
  // the body and reaching
  connect(player_, &ReachPlayer::frame, arm_, &ArmView::setSnapshot);
  connect(player_, &ReachPlayer::phaseShown, this, [this](const ReachPhase& p) {
    reach_->addPhase(p);
    bars_->setStimulation({}, p.u,
                          p.index == 0 ? tr("policy u") : tr("u after feedback %1").arg(p.index));
    statusBar()->showMessage(
        tr("%1: hand error %2 mm")
            .arg(p.index == 0 ? tr("policy") : tr("feedback step %1").arg(p.index))
            .arg(1e3 * p.error_m, 0, 'f', 2),
        5000);
    if (p.last) emit reachShown(p);
  });
  connect(reach_, &ReachPanel::playbackSpeedChanged, player_, &ReachPlayer::setSpeed);
  // the stiffness evaluation's ellipses grow in the arm view as in the stiffness plot
  connect(stiffness_, &StiffnessEllipsePlot::referenceShown, this,
          [this](int, const QString& label, const StiffnessResult& k) {
            if (ellipse_m_per_N_per_m_ > 0 && k.ok)
              arm_->addStiffnessEllipse(ellipse_center_m_, k.stiffness_N_per_m, label,
                                        ellipse_m_per_N_per_m_);
          });
  connect(arm_, &ArmView::targetClicked, this, [this](QPointF x) {
    reachTo({x.x(), x.y()}, true);
  });
  connect(arm_, &ArmView::targetDragged, this, [this](QPointF x) {
    reachTo({x.x(), x.y()}, false);
  });
  connect(cocontraction_, &CocontractionPanel::nullspaceRequested, this,
          [this](const NullspaceRequest& r) { host_->nullspace(r); });
  // parameters: every accepted edit is an undoable command
  connect(params_, &ParameterPanel::settingEdited, this,
          [this](const QString& key, const QJsonValue& old_value, const QJsonValue& new_value) {
            undo_->push(new SettingCommand(host_, key, old_value, new_value));
          });
  connect(params_, &ParameterPanel::editRefused, this, [this](const QString& message) {
    statusBar()->showMessage(tr("refused: %1").arg(message), 10000);
  });
  // run controls
  connect(run_, &RunControls::stepRequested, this, [this] { host_->step(); });
  connect(run_, &RunControls::runRequested, this, [this](int n) { host_->runSteps(n); });
  connect(run_, &RunControls::runToBudgetRequested, this, [this] { host_->runToBudget(); });
  connect(run_, &RunControls::pauseRequested, this, [this] { host_->pause(); });
  connect(run_, &RunControls::resumeRequested, this, [this] { host_->resume(); });
  connect(run_, &RunControls::cancelRequested, this, &MainWindow::cancelWithMessage);
  connect(run_, &RunControls::resetRequested, this, &MainWindow::confirmReset);
  // every plot exports from its context menu
  for (EqPlot* p : std::initializer_list<EqPlot*>{workspace_, error_, histogram_, bars_, scatter_,
                                                  stiffness_, comparison_})
    connect(p, &EqPlot::exportRequested, this,
            [this, p](const QString& format) { exportPlot(p, format); });
}

void MainWindow::reachTo(const Eigen::Vector2d& x, bool clear) {
  if (clear) player_->clear();
  arm_->clearPath();
  reach_->startTarget(x);
  arm_->setTarget(x, true);
  host_->reach(reach_->makeRequest(x));
}

void MainWindow::showSession(const SessionSnapshot& s) {
  if (s.after_reset) {
    // same project, same file (an untitled project stays untitled)
  } else if (pending_template_) {
    path_.clear();  // a template opens as a new, untitled project
    pending_template_ = false;
  } else {
    path_ = s.file_path;
    if (!path_.isEmpty()) addRecent(path_);
  }
  project_name_ = QString::fromStdString(s.settings.name);
  settings_ = s.settings;
  plant_kind_ = QString::fromStdString(s.info.kind);
  const std::vector<std::string>& names = s.info.control_names;
  std::vector<Eigen::Vector2d> reached;
  for (const Sample& smp : s.samples)
    if (smp.x.size() >= 2) reached.emplace_back(smp.x[0], smp.x[1]);
  player_->clear();
  clearMeasurements();
  stiffness_->setReferences({});
  run_->clearStep();
  last_reach_settled_ = true;
  // the human arm has neither sensor noise nor hysteresis; the pneumatic arm and robots may
  history_dependent_plant_ = s.info.kind != "human_arm";
  arm_->setReferencePostures(s.rest, s.u0_posture);
  arm_->setTrainingTargets(s.training_targets);
  arm_->setGridTargets(s.grid_targets);
  arm_->setEquilibria(reached);
  arm_->setSnapshot(s.current);
  arm_->clearTarget();
  workspace_->setSession(s.training_targets, s.grid_targets, s.x0_m, s.samples);
  histogram_->setMuscleNames(names);
  histogram_->setSamples(s.samples);
  if (!s.info.antagonist_pairs.empty()) {
    const auto [a, b] = s.info.antagonist_pairs.front();
    scatter_->setPair(a, b, QString::fromStdString(names[a]), QString::fromStdString(names[b]));
  }
  scatter_->setSamples(s.samples);
  bars_->setMuscleNames(names);
  if (!s.samples.empty()) bars_->setStimulation(s.samples.back().u_policy, s.samples.back().u);
  error_->setHistory(s.settings.history);
  history_->setHistory(s.settings.history);
  params_->setSettings(s.settings);
  const StiffnessModulationConfig& st = s.settings.evaluation.stiffness;
  cocontraction_->setMuscleNames(names);
  cocontraction_->setDefaults(st.delta_a, st.feedback_gain, st.nullspace_step);
  run_->setMuscleNames(names);
  samples_ = static_cast<int>(s.samples.size());
  budget_ = s.settings.babbling.samples;
  run_->setSamples(samples_, budget_);
  reach_->setModelState(samples_, history_dependent_plant_);
  updateEvaluationActions(s.settings);
  if (!s.after_reset) undo_->clear();     // a reset keeps the edits undoable
  dirty_ = s.after_reset || s.recovered;  // a recovered session is not saved yet
  updateTitle();  // the file's name, also when the modified flag did not change
  // a first-time user: what to do first
  const QString hint = samples_ < ReachPanel::kFewSamples
                           ? tr("Step (F10) or Run (F5) to babble; then click in the arm view to "
                                "reach. Help > Manual (F1).")
                           : tr("Click in the arm view to reach; drag for a sequence.");
  arm_->setHint(hint);
  statusBar()->showMessage(tr("%1: %2 samples, x0 = (%3, %4) m")
                               .arg(project_name_)
                               .arg(samples_)
                               .arg(s.x0_m.x(), 0, 'f', 3)
                               .arg(s.x0_m.y(), 0, 'f', 3),
                           8000);
  emit sessionReady();
}

void MainWindow::showStep(const StepSnapshot& s) {
  // data goes into the plots at once (they coalesce redraws); labels at most every 40 ms
  workspace_->appendSample(s.sample);
  histogram_->appendSample(s.sample);
  scatter_->appendSample(s.sample);
  if (s.sample.x.size() >= 2) arm_->appendEquilibrium({s.sample.x[0], s.sample.x[1]});
  samples_ = s.samples;
  budget_ = s.budget;
  run_->setSamples(samples_, budget_);  // at once: the progress bar counts these samples
  pending_step_ = s;
  has_pending_step_ = true;
  if (!step_timer_.isActive()) step_timer_.start();
  setDirty(true);
}

void MainWindow::flushStep() {
  if (!has_pending_step_) return;
  has_pending_step_ = false;
  const StepSnapshot& s = pending_step_;
  if (!player_->playing()) {
    arm_->setSnapshot(s.plant);
    arm_->setTarget({s.report.x_ref[0], s.report.x_ref[1]}, s.report.policy_constraint_met);
  }
  bars_->setStimulation(s.report.u_policy, s.report.u, tr("applied u (with noise)"));
  run_->setStep(s);
  reach_->setModelState(s.samples, history_dependent_plant_);
  if (s.samples >= ReachPanel::kFewSamples) arm_->setHint(QString());
}

void MainWindow::showStatus(const RunStatus& s) {
  status_ = s;
  run_->setStatus(s);
  QString text = s.text;
  if (s.total > 0 && s.activity == RunStatus::Activity::Babbling && s.eta_s >= 0)
    text += tr(" — about %1 left").arg(formatDuration(s.eta_s));
  activity_->setText(text);
}

void MainWindow::showNullspace(const NullspaceState& s) {
  const QString caveat = s.hasStiffness() ? stiffnessCaveat(*s.stiffness) : QString();
  if (caveat.isEmpty()) {
    cocontraction_->setState(s);
  } else {
    // measured, but not the arm's own stiffness: say why instead of showing the number
    NullspaceState shown = s;
    shown.stiffness.reset();
    cocontraction_->setState(shown);
    cocontraction_->setStiffnessNote(caveat);
    stiffness_->setCurrent({}, caveat);
  }
  if (!player_->playing()) {
    arm_->setSnapshot(s.plant);
    bars_->setStimulation({}, s.u, tr("u after %1 projections").arg(s.projections));
  }
  if (s.hasStiffness() && caveat.isEmpty())
    stiffness_->setCurrent(*s.stiffness, s.projections == 0
                                             ? tr("at the reached posture")
                                             : tr("after %1 projections").arg(s.projections));
}

QString MainWindow::stiffnessCaveat(const StiffnessResult& k) const {
  // the arm's stiffness ellipses are within a factor of about 10 (paper Fig. 7a; 229 / 24 N/m
  // here); a factor of 100 means something else holds the hand, e.g. a joint limit
  constexpr double kMaxEigenvalueRatio = 100.0;
  if (reach_->modelUntrained())
    return tr("No stiffness shown: the model is untrained (babble first).");
  if (!last_reach_settled_) return tr("No stiffness shown: the arm did not settle at this target.");
  const double soft = k.eigenvalues_N_per_m[0], stiff = k.eigenvalues_N_per_m[1];
  if (soft <= 0) return tr("No stiffness shown: this posture is not a stable equilibrium.");
  if (stiff > kMaxEigenvalueRatio * soft)
    return tr("No stiffness shown: one direction is %1 times stiffer than the other; the arm is "
              "probably held by a joint limit.")
        .arg(stiff / soft, 0, 'f', 0);
  return {};
}

void MainWindow::clearMeasurements() {
  arm_->clearPath();
  reach_->clear();
  cocontraction_->clear();
  stiffness_->setCurrent({}, QString());
  arm_->clearTarget();
}

void MainWindow::confirmReset() {
  if (prompt_on_close_) {
    const QString paused =
        status_.activity == RunStatus::Activity::Paused ? tr(", the paused run") : QString();
    const auto answer = QMessageBox::question(
        this, tr("Reset the learner"),
        tr("Drop the dataset (%1 samples)%2 and the network, and start again from u0?\n\n"
           "This cannot be undone; save first to keep them.")
            .arg(samples_)
            .arg(paused),
        QMessageBox::Reset | QMessageBox::Cancel, QMessageBox::Cancel);
    if (answer != QMessageBox::Reset) return;
  }
  host_->resetLearner();
}

void MainWindow::cancelWithMessage() {
  // Esc says what it stopped
  QString what;
  switch (status_.activity) {
    case RunStatus::Activity::Babbling:
    case RunStatus::Activity::Paused:
      what = tr("babbling cancelled at %1 samples").arg(samples_);
      break;
    case RunStatus::Activity::Evaluating:
      what = tr("evaluation cancelled");
      break;
    case RunStatus::Activity::Reaching:
      what = tr("reach cancelled");
      break;
    case RunStatus::Activity::Nullspace:
      what = tr("co-contraction cancelled");
      break;
    default:
      what = tr("cancelled");
      break;
  }
  host_->cancel();
  statusBar()->showMessage(what, 8000);
}

void MainWindow::updateEvaluationActions(const Project& settings) {
  // a project can switch an evaluation off (the pneumatic robot: both, its description says why)
  const EvaluationConfig& e = settings.evaluation;
  circle_action_->setEnabled(e.circle_enabled);
  stiffness_action_->setEnabled(e.stiffness_enabled);
  circle_action_->setStatusTip(e.circle_enabled
                                   ? tr("Follow a circle around x0 (paper Fig. 4b)")
                                   : tr("Off in this project (evaluation.circle_enabled)"));
  stiffness_action_->setStatusTip(
      e.stiffness_enabled ? tr("Nullspace projections with and without feedback (Fig. 7)")
                          : tr("Off in this project (evaluation.stiffness_enabled)"));
}

void MainWindow::showEvaluation(const EvaluationSnapshot& e) {
  setDirty(true);
  // an evaluation moves the arm: the last reach's log, drift and stiffness are no longer shown
  if (!e.during_babbling) clearMeasurements();
  switch (e.kind) {
    case EvaluationSnapshot::Kind::Grid: {
      workspace_->setGridResult(e.grid);
      const ReachSummary& g = e.grid.summary;
      statusBar()->showMessage(tr("grid at %1 samples: %2 ± %3 mm (max %4 mm), mean u %5")
                                   .arg(e.samples)
                                   .arg(g.mean_error_mm, 0, 'f', 2)
                                   .arg(g.sd_error_mm, 0, 'f', 2)
                                   .arg(g.max_error_mm, 0, 'f', 2)
                                   .arg(g.mean_stimulation, 0, 'f', 3),
                               10000);
      break;
    }
    case EvaluationSnapshot::Kind::Circle:
      workspace_->setCircleResult(e.circle);
      // the hand's path over the circle, at the reach playback speed
      arm_->playPath(e.circle.time_s, e.circle.hand_m, e.circle.targets, reach_->playbackSpeed(),
                     e.circle_frame_times_s, e.circle_frames);
      statusBar()->showMessage(tr("circle: mean distance from the circle %1 mm (paper: %2 mm)")
                                   .arg(e.circle.mean_path_error_mm, 0, 'f', 2)
                                   .arg(paper::kCircleErrorMm),
                               10000);
      break;
    case EvaluationSnapshot::Kind::Compare: {
      comparison_->setResults(e.methods);
      comparison_dock_->raise();
      QStringList parts;
      for (const MethodResult& m : e.methods)
        parts << QString("%1 %2 mm")
                     .arg(QString::fromStdString(m.name))
                     .arg(m.ok ? QString::number(m.grid.mean_error_mm, 'f', 1) : tr("failed"));
      statusBar()->showMessage(
          tr("comparison after %1 samples: %2").arg(e.samples).arg(parts.join(", ")), 20000);
      break;
    }
    case EvaluationSnapshot::Kind::Stiffness: {
      std::vector<std::pair<QString, StiffnessResult>> refs;
      for (const auto& [k, r] : e.with_feedback.ellipses)
        refs.emplace_back(tr("%1 projections").arg(k), r);
      stiffness_->setCurrent({}, tr("stiffness modulation with feedback (paper Fig. 7a)"));
      // the arm view draws the same ellipses at the target, the stiffest 8 cm across its major
      // half-axis: the arm is about 0.6 m long, a smaller one would hide under the hand
      double stiffest_N_per_m = 0;
      for (const auto& [k, r] : e.with_feedback.ellipses)
        if (r.ok) stiffest_N_per_m = std::max(stiffest_N_per_m, r.eigenvalues_N_per_m[1]);
      ellipse_m_per_N_per_m_ = stiffest_N_per_m > 0 ? 0.08 / stiffest_N_per_m : 0.0;
      // (no target crosshair: its "hand N mm away" would be the run without feedback's drift)
      ellipse_center_m_ = settings_.evaluation.stiffness.x_ref_m;
      stiffness_->playReferences(refs);  // one batch of projections after the other
      statusBar()->showMessage(
          tr("stiffness: hand drift %1 mm with feedback, %2 mm without (paper: %3-%4 vs %5-%6)")
              .arg(e.with_feedback.max_drift_mm, 0, 'f', 2)
              .arg(e.without_feedback.max_drift_mm, 0, 'f', 2)
              .arg(paper::kDriftWithFeedbackMm[0])
              .arg(paper::kDriftWithFeedbackMm[1])
              .arg(paper::kDriftWithoutFeedbackMm[0])
              .arg(paper::kDriftWithoutFeedbackMm[1]),
          15000);
      break;
    }
  }
}

void MainWindow::exportPlot(EqPlot* plot, const QString& format) {
  const QString filter = format == "csv"   ? tr("CSV (*.csv)")
                         : format == "pdf" ? tr("PDF (*.pdf)")
                                           : tr("PNG (*.png)");
  const QString name = plot->title().toLower().replace(' ', '-') + "." + format;
  QString path =
      QFileDialog::getSaveFileName(this, tr("Export %1").arg(plot->title()), name, filter);
  if (path.isEmpty()) return;
  if (!path.endsWith("." + format)) path += "." + format;
  QString error;
  if (eq::exportPlot(*plot, path, &error))
    statusBar()->showMessage(tr("exported %1").arg(path), 5000);
  else
    showError(tr("Export failed"), error);
}

}  // namespace eq
