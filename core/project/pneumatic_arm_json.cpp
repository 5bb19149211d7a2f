#include "core/project/pneumatic_arm_json.h"

#include <QJsonArray>
#include <array>
#include <stdexcept>

#include "core/project/field_json.h"
#include "core/project/human_arm_json.h"

namespace eq {
namespace {
const std::vector<std::string> kForceLaws{"fitted", "realistic_dmsp10"};
}  // namespace

SettleOptions defaultPneumaticSettle(const PneumaticArmParams& p) {
  SettleOptions s;
  s.speed_threshold_m_per_s = p.settle_speed_threshold_m_per_s;
  s.hold_time_s = p.settle_hold_s;
  s.timeout_s = p.settle_timeout_s;
  s.sample_interval_s = 0.005;
  s.polish_static = false;
  return s;
}

PneumaticArmParams pneumaticArmFromJson(JsonReader& plant, SettleOptions* settle) {
  PneumaticArmParams p;
  // the groups of pneumaticArmFieldGroups(); the five units between "joints" and the rest
  for (const FieldGroup<PneumaticArmParams>& g : pneumaticArmFieldGroups()) {
    JsonReader r = plant.object(g.key);
    readFields(r, g.fields, p);
    r.finish();
    if (std::string(g.key) != "joints") continue;
    if (!(p.shoulder_min_rad < p.shoulder_max_rad))
      r.fail("shoulder_min_deg", "must be below shoulder_max_deg");
    if (!(p.elbow_min_rad < p.elbow_max_rad))
      r.fail("elbow_min_deg", "must be below elbow_max_deg");
    if (!plant.has("msus")) continue;
    // the five units, in control order; a missing key keeps that unit's default
    const QJsonArray msus = plant.array("msus");
    if (msus.size() != 5)
      plant.fail("msus", "has " + std::to_string(msus.size()) +
                             " entries, expected 5 (SR, SA, EE, EF, BI order)");
    for (int i = 0; i < 5; ++i) {
      JsonReader m = plant.element(msus, i, "msus");
      PneumaticMsuParams& u = p.msus[static_cast<std::size_t>(i)];
      u.name = m.string("name", u.name);
      if (u.name.empty()) m.fail("name", "must be a non-empty string");
      readFields(m, pneumaticMsuFields(), u);
      const std::string law =
          m.string("force_law", u.force_law == PamForceLaw::Fitted ? "fitted" : "realistic_dmsp10",
                   kForceLaws);
      u.force_law = law == "fitted" ? PamForceLaw::Fitted : PamForceLaw::RealisticDmsp10;
      m.finish();
    }
  }

  // one settle criterion for every reach; its speed, hold and timeout are the spec's §13 ones
  JsonReader st = plant.object("settle");
  *settle = settleFromJson(st, defaultPneumaticSettle(p));
  p.settle_speed_threshold_m_per_s = settle->speed_threshold_m_per_s;
  p.settle_hold_s = settle->hold_time_s;
  p.settle_timeout_s = settle->timeout_s;
  try {
    validatePneumaticArmParams(p);
  } catch (const std::invalid_argument& e) {
    plant.fail("parameters", e.what());
  }
  return p;
}

QJsonObject pneumaticArmToJson(const PneumaticArmParams& p, const SettleOptions& settle) {
  QJsonArray msus;
  for (const PneumaticMsuParams& u : p.msus) {
    QJsonObject o = fieldsToJson(pneumaticMsuFields(), u);
    o.insert("name", QString::fromStdString(u.name));
    o.insert("force_law", u.force_law == PamForceLaw::Fitted ? "fitted" : "realistic_dmsp10");
    msus.append(o);
  }
  QJsonObject o{{"kind", "pneumatic_arm"}, {"msus", msus}, {"settle", settleToJson(settle)}};
  writeGroups(o, pneumaticArmFieldGroups(), p);
  return o;
}

RobotConnection robotConnectionFromJson(JsonReader r) {
  RobotConnection c;
  c.host = r.string("host", c.host);
  if (c.host.empty()) r.fail("host", "must be a non-empty host name or address");
  readFields(r, robotConnectionFields(), c);
  r.finish();
  return c;
}

QJsonObject robotConnectionToJson(const RobotConnection& c) {
  QJsonObject o = fieldsToJson(robotConnectionFields(), c);
  o.insert("host", QString::fromStdString(c.host));
  return o;
}

}  // namespace eq
