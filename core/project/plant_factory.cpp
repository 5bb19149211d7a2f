#include "core/project/plant_factory.h"

#include "core/plant/human_arm_plant.h"

namespace eq {

std::unique_ptr<Plant> makePlant(const Project& project) {
  if (project.plant_kind == "human_arm") return std::make_unique<HumanArmPlant>(project.human_arm);
  throw ProjectError("plant.kind: '" + project.plant_kind + "' is not a known plant kind");
}

}  // namespace eq
