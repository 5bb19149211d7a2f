#include "core/plant/plant.h"

#include <stdexcept>

namespace eq {

const char* stepStatusName(StepStatus s) {
  switch (s) {
    case StepStatus::Ok:
      return "ok";
    case StepStatus::SolverFailed:
      return "solver_failed";
    case StepStatus::Diverged:
      return "diverged";
    case StepStatus::Disconnected:
      return "disconnected";
    case StepStatus::Stopped:
      return "stopped";
  }
  return "unknown";
}

void Plant::setExternalHandForce(const Eigen::Vector2d&) {
  throw std::logic_error(info().kind + ": external hand forces are not supported");
}
Eigen::VectorXd Plant::saveState() const {
  throw std::logic_error(info().kind + ": exact state save is not supported");
}
void Plant::restoreState(const Eigen::VectorXd&) {
  throw std::logic_error(info().kind + ": exact state restore is not supported");
}
bool Plant::polishEquilibrium(const Eigen::VectorXd&) { return false; }

}  // namespace eq
