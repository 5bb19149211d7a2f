// Builds the plant a project describes (the only place that knows the concrete plant kinds).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/plant/plant.h"
#include "core/plant/robot_connection.h"
#include "core/project/project.h"

namespace eq {

/// A new plant for `project.plant_kind`: HumanArmPlant, PneumaticArmPlant, or for "remote" a
/// RemotePlant connected to project.robot. Throws ProjectError for an unknown kind,
/// std::invalid_argument / std::runtime_error from the plant's own validation or connection.
std::unique_ptr<Plant> makePlant(const Project& project);

/// The control names of the project's plant, in order (muscles, MSUs, or plant.controls),
/// without building it.
std::vector<std::string> projectControlNames(const Project& project);

/// A RemotePlant for `connection` that must announce the project's controls: `--robot
/// host:port` with any project (the robot stands in for the project's own plant). Throws
/// std::runtime_error if the robot cannot be reached or announces other controls.
std::unique_ptr<Plant> makeRemotePlant(const Project& project, const RobotConnection& connection);

}  // namespace eq
