#include "core/project/plant_factory.h"

#include "core/plant/human_arm_plant.h"
#include "core/plant/pneumatic_arm_plant.h"
#include "core/plant/remote_plant.h"

namespace eq {

std::unique_ptr<Plant> makePlant(const Project& project) {
  if (project.plant_kind == "human_arm") return std::make_unique<HumanArmPlant>(project.human_arm);
  if (project.plant_kind == "pneumatic_arm")
    return std::make_unique<PneumaticArmPlant>(project.pneumatic_arm);
  if (project.plant_kind == "remote") return makeRemotePlant(project, project.robot);
  throw ProjectError("plant.kind: '" + project.plant_kind + "' is not a known plant kind");
}

std::vector<std::string> projectControlNames(const Project& project) {
  std::vector<std::string> names;
  if (project.plant_kind == "human_arm") {
    for (const ArmMuscle& m : project.human_arm.muscles) names.push_back(m.name);
  } else if (project.plant_kind == "pneumatic_arm") {
    for (const PneumaticMsuParams& m : project.pneumatic_arm.msus) names.push_back(m.name);
  } else {
    names = project.robot.expected_controls;
  }
  return names;
}

std::unique_ptr<Plant> makeRemotePlant(const Project& project, const RobotConnection& connection) {
  RobotConnection c = connection;
  c.expected_controls = projectControlNames(project);
  return std::make_unique<RemotePlant>(c);
}

}  // namespace eq
