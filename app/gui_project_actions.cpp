// MainWindow project files: new from a template, open, save, save as, recent files, the prompt on
// closing with unsaved changes, the manual and the About box.
#include <QCloseEvent>
#include <QCoreApplication>
#include <QDateTime>
#include <QDialog>
#include <QDialogButtonBox>
#include <QDir>
#include <QFileDialog>
#include <QFileInfo>
#include <QMenu>
#include <QMessageBox>
#include <QPushButton>
#include <QSettings>
#include <QStatusBar>
#include <QTextBrowser>
#include <QVBoxLayout>

#include "app/main_window.h"

namespace eq {
namespace {
constexpr int kMaxRecent = 8;
const char* kFilter = "Equilibria projects (*.json *.eqproj);;All files (*)";
// Open also recovers a journal (an untitled session's, or one kept aside as .declined)
const char* kOpenFilter =
    "Equilibria projects (*.json *.eqproj);;Session journals (*.eqj);;All files (*)";
}  // namespace

void MainWindow::openProject(const QString& path) {
  pending_template_ = false;
  host_->cancel();
  host_->openProject(QFileInfo(path).absoluteFilePath());
}

void MainWindow::newFromTemplate(const QString& template_path) {
  const bool asked = dirty_ && prompt_on_close_;
  if (asked && QMessageBox::question(this, tr("Unsaved changes"),
                                     tr("Discard the unsaved changes of %1?").arg(project_name_)) !=
                   QMessageBox::Yes)
    return;
  host_->cancel();
  leaveSession(asked);
  pending_template_ = true;
  host_->openProject(template_path);
}

void MainWindow::saveProjectAs(const QString& path) {
  host_->saveProject(QFileInfo(path).absoluteFilePath());
}

void MainWindow::openDialog() {
  const bool asked = dirty_ && prompt_on_close_;
  if (asked && QMessageBox::question(this, tr("Unsaved changes"),
                                     tr("Discard the unsaved changes of %1?").arg(project_name_)) !=
                   QMessageBox::Yes)
    return;
  const QString dir = path_.isEmpty() ? projectsDir() : QFileInfo(path_).absolutePath();
  const QString path = QFileDialog::getOpenFileName(this, tr("Open project"), dir, tr(kOpenFilter));
  if (path.isEmpty()) return;
  leaveSession(asked);
  openProject(path);
}

void MainWindow::leaveSession(bool discarded) {
  // unsaved work the user was not asked about keeps its journal (offered again on opening)
  if (discarded || !dirty_) host_->discardJournal();
}

void MainWindow::offerRecovery(const RecoveryOffer& offer) {
  const QString file = QFileInfo(offer.project_path).fileName();
  auto* box =
      new QMessageBox(QMessageBox::Question, tr("Recover the interrupted session?"),
                      tr("The last session of %1 was interrupted before it was saved.").arg(file),
                      QMessageBox::NoButton, this);
  box->setObjectName("recovery");
  const QString saved = offer.project_samples == 0
                            ? tr("the saved project has none")
                            : tr("the saved project %1").arg(offer.project_samples);
  box->setInformativeText(
      tr("Its journal holds %1 samples (%2), last written %3.\n\n"
         "Recover replays the journal: the dataset, the network and the error curve as they were "
         "(this retrains on every sample, as the session did). Open the saved project keeps the "
         "journal aside as a .declined file.")
          .arg(offer.journal_samples)
          .arg(saved)
          .arg(QDateTime::fromString(offer.journal_time, Qt::ISODate)
                   .toString("yyyy-MM-dd HH:mm:ss")));
  box->setDetailedText(tr("Journal: %1").arg(offer.journal_path));
  QPushButton* recover = box->addButton(tr("Recover"), QMessageBox::AcceptRole);
  box->addButton(tr("Open the saved project"), QMessageBox::RejectRole);
  box->setDefaultButton(recover);
  box->setAttribute(Qt::WA_DeleteOnClose);
  connect(box, &QMessageBox::finished, this, [this, box, recover, offer] {
    if (box->clickedButton() == recover)
      host_->recoverJournal(offer.journal_path, offer.project_path);
    else
      host_->setJournalAside(offer.journal_path);
  });
  box->open();  // window-modal, the event loop (and the worker's status) keep running
  emit recoveryOffered(offer);
}

bool MainWindow::save() {
  if (path_.isEmpty()) return saveAsDialog();
  saveProjectAs(path_);
  return true;
}

bool MainWindow::saveAsDialog() {
  const QString suggestion = path_.isEmpty() ? QDir::homePath() + "/untitled.json" : path_;
  QString path = QFileDialog::getSaveFileName(this, tr("Save project as"), suggestion, tr(kFilter));
  if (path.isEmpty()) return false;
  if (QFileInfo(path).suffix().isEmpty()) path += ".json";
  saveProjectAs(path);
  return true;
}

void MainWindow::addRecent(const QString& path) {
  QSettings settings;
  QStringList recent = settings.value("recentFiles").toStringList();
  recent.removeAll(path);
  recent.prepend(path);
  while (recent.size() > kMaxRecent) recent.removeLast();
  settings.setValue("recentFiles", recent);
  updateRecentMenu();
}

void MainWindow::updateRecentMenu() {
  recent_menu_->clear();
  const QStringList recent = QSettings().value("recentFiles").toStringList();
  for (int i = 0; i < recent.size(); ++i) {
    const QString path = recent[i];
    QAction* a =
        recent_menu_->addAction(QString("&%1 %2").arg(i + 1).arg(QFileInfo(path).fileName()), this,
                                [this, path] { openProject(path); });
    a->setToolTip(path);
    a->setStatusTip(path);
  }
  recent_menu_->setEnabled(!recent.isEmpty());
}

void MainWindow::setDirty(bool dirty) {
  if (dirty_ == dirty) return;
  dirty_ = dirty;
  updateTitle();
}

void MainWindow::updateTitle() {
  // as Qt applications do: the file name, "*" while modified, the application
  const QString file = path_.isEmpty() ? tr("untitled") : QFileInfo(path_).fileName();
  setWindowTitle(QString("%1[*] — Equilibria").arg(file));
  setWindowModified(dirty_);
}

void MainWindow::showError(const QString& title, const QString& message) {
  statusBar()->showMessage(message, 10000);
  // non-modal: the event loop (and the session) keep running
  auto* box = new QMessageBox(QMessageBox::Warning, title, message, QMessageBox::Ok, this);
  box->setAttribute(Qt::WA_DeleteOnClose);
  box->open();
}

void MainWindow::about() {
  QMessageBox::about(
      this, tr("About Equilibria"),
      tr("<h3>Equilibria %1</h3>"
         "<p>A workbench for learning static muscle-stimulation policies of redundant "
         "musculoskeletal systems.</p>"
         "<p>It implements D. Driess, H. Zimmermann, S. Wolfen, D. Suissa, D. Haeufle, D. Hennes, "
         "M. Toussaint and S. Schmitt, <i>Learning to Control Redundant Musculoskeletal Systems "
         "with Neural Networks and SQP: Exploiting Muscle Properties</i>, ICRA 2018: goal-directed "
         "muscle babbling, a neural forward model of the equilibria, an SQP policy, feedback "
         "through the muscle Jacobian and stiffness control in its nullspace.</p>"
         "<p>GPL-3.0-or-later. Plots: QCustomPlot. Solvers: SUNDIALS CVODE, NLopt SLSQP.</p>")
          .arg(QCoreApplication::applicationVersion()));
}

void MainWindow::showManual() {
  // resources/manual.html, non-modal: it can stay open beside the workbench
  auto* dialog = findChild<QDialog*>("manual");
  if (!dialog) {
    dialog = new QDialog(this);
    dialog->setObjectName("manual");
    dialog->setWindowTitle(tr("Equilibria manual"));
    auto* layout = new QVBoxLayout(dialog);
    auto* text = new QTextBrowser(dialog);
    text->setSource(QUrl("qrc:/equilibria/manual.html"));
    text->setOpenExternalLinks(true);
    layout->addWidget(text);
    auto* buttons = new QDialogButtonBox(QDialogButtonBox::Close, dialog);
    connect(buttons, &QDialogButtonBox::rejected, dialog, &QDialog::hide);
    layout->addWidget(buttons);
    dialog->resize(620, std::min(760, height() - 40));
  }
  dialog->show();
  dialog->raise();
}

void MainWindow::closeEvent(QCloseEvent* event) {
  if (dirty_ && prompt_on_close_ && !close_after_save_) {
    const auto answer = QMessageBox::question(
        this, tr("Unsaved changes"),
        tr("Save the changes to %1 before closing?").arg(project_name_),
        QMessageBox::Save | QMessageBox::Discard | QMessageBox::Cancel, QMessageBox::Save);
    if (answer == QMessageBox::Cancel) return event->ignore();
    if (answer == QMessageBox::Save) {
      // close once the worker reports the save
      host_->cancel();
      if (save()) close_after_save_ = true;
      return event->ignore();
    }
  }
  // saved or discarded: nothing is left to recover (unsaved work not asked about keeps its journal)
  if ((!dirty_ || (prompt_on_close_ && !close_after_save_)) && host_->worker())
    host_->worker()->discardJournalAtExit();
  QSettings settings;
  settings.setValue("window/geometry", saveGeometry());
  settings.setValue("window/state", saveState());
  closing_ = true;
  player_->clear();
  host_->shutdown();  // cancels the running job and joins the worker thread
  event->accept();
}

}  // namespace eq
