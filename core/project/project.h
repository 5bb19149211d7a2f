// A project: plant model, learning and evaluation settings, seed, dataset, network weights and
// history in one JSON document with a schema version (DESIGN.md §6).
#pragma once

#include <Eigen/Core>
#include <QJsonObject>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/eval/evaluation_config.h"
#include "core/learn/babbler.h"
#include "core/plant/human_arm_params.h"
#include "core/plant/pneumatic_arm_params.h"
#include "core/plant/robot_connection.h"
#include "core/project/json_reader.h"

namespace eq {

constexpr const char* kProjectFormat = "equilibria-project";
constexpr int kProjectSchemaVersion = 1;

/// A babbling history entry (error vs samples, setting changes).
struct HistoryEntry {
  int samples{0};
  std::string event;  ///< "evaluation", "setting", ...
  double grid_mean_error_mm{0.0};
  double grid_sd_error_mm{0.0};
  double grid_mean_stimulation{0.0};
  std::string note;
};

struct Project {
  std::string name;
  std::string description;
  std::uint64_t seed{1};
  std::string plant_kind{"human_arm"};  ///< "human_arm", "pneumatic_arm" or "remote"
  HumanArmParams human_arm;             ///< kind "human_arm"
  PneumaticArmParams pneumatic_arm;     ///< kind "pneumatic_arm"
  /// plant.connection: the robot of kind "remote" (expected_controls = plant.controls), and
  /// the settings `--robot host:port` uses with any other kind.
  RobotConnection robot;
  BabblingConfig babbling;
  EvaluationConfig evaluation;
  // learned state (optional: a fresh project has none)
  Dataset dataset;
  std::optional<MlpWeights> network;
  Eigen::Vector2d x0_m{Eigen::Vector2d::Zero()};
  std::vector<HistoryEntry> history;
};

/// Parses and validates a project document; `file` names it in errors.
/// Throws ProjectError("file: field: problem (allowed range)").
Project projectFromJson(const QJsonObject& root, const std::string& file);
QJsonObject projectToJson(const Project& p);

/// Parses the text of a project file (what loadProject() reads); `file` names it in errors.
/// Refuses duplicate keys, NUL bytes (checkJsonText) and malformed JSON with the byte offset.
Project parseProject(const QByteArray& text, const std::string& file);
/// Loads a project file. Throws ProjectError for a missing file, malformed JSON (with the
/// offset), a wrong format name, a newer schema version, or any invalid field.
Project loadProject(const std::string& path);
/// Saves atomically (writeFileAtomically): a failed save leaves the previous file intact.
/// Throws WriteError (path and OS error) if the file cannot be written.
void saveProject(const Project& p, const std::string& path);

/// Applies a "key=value" override with a dotted key of the JSON document
/// (e.g. "babbling.samples=300", "policy.lambda=0"); re-validates the whole project.
Project applyOverride(const Project& p, const std::string& assignment, const std::string& file);

}  // namespace eq
