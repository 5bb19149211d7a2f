#include "core/session/session_types.h"

#include <mutex>

namespace eq {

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
  });
}

Project settingsOnly(const Project& p) {
  Project s = p;
  s.dataset = Dataset{};
  s.network.reset();
  return s;
}

}  // namespace eq
