// Project section "plant": the kind, its parameters (human_arm_json, pneumatic_arm_json), the
// controls of a remote robot and plant.connection.
#include "core/project/human_arm_json.h"
#include "core/project/pneumatic_arm_json.h"
#include "core/project/project_sections.h"

namespace eq {
namespace {

// kind "remote": the controls the robot must announce, in order (at least one, distinct)
std::vector<std::string> remoteControlsFromJson(JsonReader& plant) {
  if (!plant.has("controls"))
    plant.fail("controls", "is missing (the robot's control names in order, e.g. [\"SR\", ...])");
  const QJsonArray a = plant.array("controls");
  if (a.isEmpty()) plant.fail("controls", "must list at least one control name");
  std::vector<std::string> names;
  for (int i = 0; i < a.size(); ++i) {
    const std::string name = a[i].toString().toStdString();
    if (!a[i].isString() || name.empty())
      plant.fail("controls[" + std::to_string(i) + "]", "must be a non-empty string");
    for (const std::string& n : names)
      if (n == name) plant.fail("controls[" + std::to_string(i) + "]", "'" + name + "' repeats");
    names.push_back(name);
  }
  return names;
}

}  // namespace

int plantFromJson(JsonReader plant, Project& p) {
  p.plant_kind = plant.string("kind", "human_arm", {"human_arm", "pneumatic_arm", "remote"});
  int m = 0;
  if (p.plant_kind == "pneumatic_arm") {
    p.pneumatic_arm = pneumaticArmFromJson(plant, &p.babbling.settle);
    m = static_cast<int>(p.pneumatic_arm.msus.size());
  } else if (p.plant_kind == "remote") {
    p.robot.expected_controls = remoteControlsFromJson(plant);
    JsonReader st = plant.object("settle");
    p.babbling.settle = settleFromJson(st, defaultPneumaticSettle(PneumaticArmParams{}));
    m = static_cast<int>(p.robot.expected_controls.size());
  } else {
    p.human_arm = humanArmFromJson(plant);
    p.babbling.settle = p.human_arm.settle;
    m = static_cast<int>(p.human_arm.muscles.size());
  }
  // the robot bridge settings (kind "remote", or `--robot host:port` with any kind)
  const std::vector<std::string> expected = p.robot.expected_controls;
  p.robot = robotConnectionFromJson(plant.object("connection"));
  p.robot.expected_controls = expected;
  plant.finish();
  return m;
}

QJsonObject plantToJson(const Project& p) {
  QJsonObject o;
  if (p.plant_kind == "pneumatic_arm") {
    o = pneumaticArmToJson(p.pneumatic_arm, p.babbling.settle);
  } else if (p.plant_kind == "remote") {
    QJsonArray names;
    for (const std::string& n : p.robot.expected_controls) names.append(QString::fromStdString(n));
    o = QJsonObject{
        {"kind", "remote"}, {"controls", names}, {"settle", settleToJson(p.babbling.settle)}};
  } else {
    o = humanArmToJson(p.human_arm);
  }
  RobotConnection plain = p.robot;
  plain.expected_controls.clear();
  if (p.plant_kind == "remote" || plain != RobotConnection{})
    o.insert("connection", robotConnectionToJson(p.robot));
  return o;
}

}  // namespace eq
