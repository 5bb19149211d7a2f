#include "core/session/session_types.h"

#include <QCoreApplication>
#include <QDir>
#include <QFileInfo>
#include <QStandardPaths>
#include <mutex>

namespace eq {

// Qt 5 copies queued signal arguments into `operator new(sizeof(T))` memory: 16-byte alignment
template <typename... T>
constexpr bool queueable() {
  return ((alignof(T) <= 16) && ...);
}
static_assert(
    queueable<Project, SessionSnapshot, StepSnapshot, RunStatus, ReachRequest, ReachPhase,
              NullspaceRequest, NullspaceState, EvaluationSnapshot, PlantSnapshot, HistoryEntry,
              RecoveryOffer>(),
    "a session signal type needs more than 16-byte alignment (a fixed-size Eigen member?)");

void registerSessionTypes() {
  static std::once_flag once;
  std::call_once(once, [] {
    qRegisterMetaType<eq::Project>("eq::Project");
    qRegisterMetaType<eq::SessionSnapshot>("eq::SessionSnapshot");
    qRegisterMetaType<eq::StepSnapshot>("eq::StepSnapshot");
    qRegisterMetaType<eq::RunStatus>("eq::RunStatus");
    qRegisterMetaType<eq::ReachRequest>("eq::ReachRequest");
    qRegisterMetaType<eq::ReachPhase>("eq::ReachPhase");
    qRegisterMetaType<eq::NullspaceRequest>("eq::NullspaceRequest");
    qRegisterMetaType<eq::NullspaceState>("eq::NullspaceState");
    qRegisterMetaType<eq::EvaluationSnapshot>("eq::EvaluationSnapshot");
    qRegisterMetaType<eq::PlantSnapshot>("eq::PlantSnapshot");
    qRegisterMetaType<eq::HistoryEntry>("eq::HistoryEntry");
    qRegisterMetaType<eq::RecoveryOffer>("eq::RecoveryOffer");
  });
}

QString workbenchJournalPath(const QString& project_path) {
  if (project_path.isEmpty()) {
    // one per process: a second untitled project in the same window replaces the first's
    const QString dir =
        QStandardPaths::writableLocation(QStandardPaths::AppDataLocation) + "/journals";
    return dir + QString("/untitled-%1.journal.eqj").arg(QCoreApplication::applicationPid());
  }
  const QFileInfo f(project_path);
  return f.absoluteDir().filePath(f.completeBaseName() + ".journal.eqj");
}

Project settingsOnly(const Project& p) {
  Project s = p;
  s.dataset = Dataset{};
  s.network.reset();
  return s;
}

}  // namespace eq
