// Internal to SessionWorker: what one open project owns on the worker thread.
#pragma once

#include <memory>

#include "core/learn/babbler.h"
#include "core/run/experiment_engine.h"
#include "core/session/guarded_plant.h"
#include "core/session/session_worker.h"

namespace eq {

struct SessionWorker::Session {
  Project project;                           ///< settings and history (no dataset, no network)
  std::unique_ptr<GuardedPlant> plant;       ///< declared before the engine, which refers to it
  std::unique_ptr<ExperimentEngine> engine;  ///< the run: learner, grid schedule, curve, ETA
  Babbler* babbler{nullptr};                 ///< the engine's learner (engine->babbler())
  PlantSnapshot rest, u0_posture;
  /// The project document the session was built from (with dataset and network): the base of
  /// its journal, from which a recovery rebuilds it before replaying the journal.
  QJsonObject base_document;

  // the current reach target and the stimulation that holds it (base of co-contraction)
  bool has_target{false};
  Eigen::Vector2d target{Eigen::Vector2d::Zero()};
  Eigen::VectorXd base_u;

  // co-contraction (eq. 14) progress from base_u
  bool nullspace_valid{false};
  int nullspace_k{0};
  Eigen::VectorXd nullspace_u, nullspace_delta;
  Eigen::Vector2d nullspace_x{Eigen::Vector2d::Zero()};
  bool nullspace_feedback{true};
  double nullspace_gain{0.5}, nullspace_step{0.01};

  ~Session() {
    babbler = nullptr;
    engine.reset();
    plant.reset();
  }
};

}  // namespace eq
