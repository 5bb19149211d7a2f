#include "core/project/pneumatic_arm_json.h"

#include <QJsonArray>
#include <array>
#include <stdexcept>

#include "core/project/human_arm_json.h"

namespace eq {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr double kTiny = 1e-9;  // lower bound of quantities that must be > 0

// one scalar field of a group: JSON key, member, allowed range (inclusive), degrees?
struct Field {
  const char* key;
  double PneumaticArmParams::*member;
  double min, max;
  bool degrees;
};

const Field kLinks[] = {
    {"upper_arm_length_m", &PneumaticArmParams::upper_arm_length_m, kTiny, 10.0, false},
    {"forearm_length_m", &PneumaticArmParams::forearm_length_m, kTiny, 10.0, false},
    {"upper_arm_mass_kg", &PneumaticArmParams::upper_arm_mass_kg, kTiny, 1e3, false},
    {"upper_arm_com_m", &PneumaticArmParams::upper_arm_com_m, 0.0, 10.0, false},
    {"upper_arm_inertia_kg_m2", &PneumaticArmParams::upper_arm_inertia_kg_m2, 0.0, 1e3, false},
    {"forearm_mass_kg", &PneumaticArmParams::forearm_mass_kg, kTiny, 1e3, false},
    {"forearm_com_m", &PneumaticArmParams::forearm_com_m, 0.0, 10.0, false},
    {"forearm_inertia_kg_m2", &PneumaticArmParams::forearm_inertia_kg_m2, 0.0, 1e3, false},
    {"gravity_m_per_s2", &PneumaticArmParams::gravity_m_per_s2, 0.0, 100.0, false},
};
const Field kJoints[] = {
    {"shoulder_min_deg", &PneumaticArmParams::shoulder_min_rad, -180.0, 180.0, true},
    {"shoulder_max_deg", &PneumaticArmParams::shoulder_max_rad, -180.0, 180.0, true},
    {"elbow_min_deg", &PneumaticArmParams::elbow_min_rad, -180.0, 180.0, true},
    {"elbow_max_deg", &PneumaticArmParams::elbow_max_rad, -180.0, 180.0, true},
    {"stop_stiffness_Nm_per_rad", &PneumaticArmParams::stop_stiffness_Nm_per_rad, kTiny, 1e6, false},
    {"stop_damping_Nm_s_per_rad", &PneumaticArmParams::stop_damping_Nm_s_per_rad, 0.0, 1e4, false},
    {"shoulder_viscous_Nm_s_per_rad", &PneumaticArmParams::shoulder_viscous_Nm_s_per_rad, 0.0, 1e3, false},
    {"elbow_viscous_Nm_s_per_rad", &PneumaticArmParams::elbow_viscous_Nm_s_per_rad, 0.0, 1e3, false},
    {"shoulder_coulomb_Nm", &PneumaticArmParams::shoulder_coulomb_Nm, 0.0, 1e3, false},
    {"elbow_coulomb_Nm", &PneumaticArmParams::elbow_coulomb_Nm, 0.0, 1e3, false},
    {"friction_element_stiffness_Nm_per_rad",
     &PneumaticArmParams::friction_element_stiffness_Nm_per_rad, kTiny, 1e5, false},
};
const Field kPam[] = {
    {"pressure_slope_N_per_bar", &PneumaticArmParams::pam_pressure_slope_N_per_bar, 0.0, 1e5, false},
    {"membrane_offset_N", &PneumaticArmParams::pam_membrane_offset_N, 0.0, 1e5, false},
    {"membrane_contraction", &PneumaticArmParams::pam_membrane_contraction, kTiny, 1.0, false},
    {"zero_slope_contraction", &PneumaticArmParams::pam_zero_slope_contraction, kTiny, 1.0, false},
    {"stretch_linear_N", &PneumaticArmParams::pam_stretch_linear_N, 0.0, 1e8, false},
    {"stretch_quadratic_N", &PneumaticArmParams::pam_stretch_quadratic_N, 0.0, 1e9, false},
    {"contraction_min", &PneumaticArmParams::pam_contraction_min, -0.5, 0.0, false},
    {"contraction_max", &PneumaticArmParams::pam_contraction_max, kTiny, 0.9, false},
    {"damping_N_s_per_m", &PneumaticArmParams::pam_damping_N_s_per_m, kTiny, 1e6, false},
};
const Field kValves[] = {
    {"max_pressure_bar", &PneumaticArmParams::max_pressure_bar, kTiny, 100.0, false},
    {"fill_time_constant_s", &PneumaticArmParams::valve_fill_time_constant_s, kTiny, 100.0, false},
    {"vent_time_constant_s", &PneumaticArmParams::valve_vent_time_constant_s, kTiny, 100.0, false},
    {"dead_band_bar", &PneumaticArmParams::valve_dead_band_bar, kTiny, 10.0, false},
};
const Field kSensor[] = {
    {"noise_sd_m", &PneumaticArmParams::sensor_noise_sd_m, 0.0, 1.0, false},
    {"temperature_drift_sd", &PneumaticArmParams::temperature_drift_sd, 0.0, 0.5, false},
};
const Field kIntegration[] = {
    {"time_step_s", &PneumaticArmParams::time_step_s, 1e-7, 0.001, false},
};

struct MsuField {
  const char* key;
  double PneumaticMsuParams::*member;
  double min, max;
  bool degrees;
};
const MsuField kMsuFields[] = {
    {"force_scale", &PneumaticMsuParams::force_scale, kTiny, 10.0, false},
    {"rest_length_m", &PneumaticMsuParams::rest_length_m, kTiny, 10.0, false},
    {"spring_stiffness_N_per_m", &PneumaticMsuParams::spring_stiffness_N_per_m, kTiny, 1e7, false},
    {"shoulder_moment_arm_m", &PneumaticMsuParams::shoulder_moment_arm_m, -1.0, 1.0, false},
    {"elbow_moment_arm_m", &PneumaticMsuParams::elbow_moment_arm_m, -1.0, 1.0, false},
    {"shoulder_anchor_deg", &PneumaticMsuParams::shoulder_anchor_rad, -180.0, 180.0, true},
    {"elbow_anchor_deg", &PneumaticMsuParams::elbow_anchor_rad, -180.0, 180.0, true},
};

template <std::size_t N>
void readGroup(JsonReader& plant, const char* group, const Field (&fields)[N],
               PneumaticArmParams& p) {
  JsonReader r = plant.object(group);
  for (const Field& f : fields) {
    const double scale = f.degrees ? kDeg : 1.0;
    p.*f.member = r.number(f.key, p.*f.member / scale, f.min, f.max) * scale;
  }
  r.finish();
}

template <std::size_t N>
QJsonObject writeGroup(const Field (&fields)[N], const PneumaticArmParams& p) {
  QJsonObject o;
  for (const Field& f : fields) o.insert(f.key, p.*f.member / (f.degrees ? kDeg : 1.0));
  return o;
}

template <std::size_t N>
std::array<double, N> array4(JsonReader& r, const char* key, const std::array<double, N>& d,
                             double min, double max) {
  Eigen::VectorXd fallback(static_cast<int>(N));
  for (std::size_t j = 0; j < N; ++j) fallback[static_cast<int>(j)] = d[j];
  const Eigen::VectorXd v = r.vector(key, fallback, static_cast<int>(N), min, max);
  std::array<double, N> out;
  for (std::size_t j = 0; j < N; ++j) out[j] = v[static_cast<int>(j)];
  return out;
}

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
  readGroup(plant, "links", kLinks, p);
  readGroup(plant, "joints", kJoints, p);
  if (!(p.shoulder_min_rad < p.shoulder_max_rad))
    plant.object("joints").fail("shoulder_min_deg", "must be below shoulder_max_deg");
  if (!(p.elbow_min_rad < p.elbow_max_rad))
    plant.object("joints").fail("elbow_min_deg", "must be below elbow_max_deg");

  // the five units, in control order; a missing key keeps that unit's default
  if (plant.has("msus")) {
    const QJsonArray msus = plant.array("msus");
    if (msus.size() != 5)
      plant.fail("msus", "has " + std::to_string(msus.size()) +
                             " entries, expected 5 (SR, SA, EE, EF, BI order)");
    for (int i = 0; i < 5; ++i) {
      JsonReader m = plant.element(msus, i, "msus");
      PneumaticMsuParams& u = p.msus[static_cast<std::size_t>(i)];
      u.name = m.string("name", u.name);
      if (u.name.empty()) m.fail("name", "must be a non-empty string");
      for (const MsuField& f : kMsuFields) {
        const double scale = f.degrees ? kDeg : 1.0;
        u.*f.member = m.number(f.key, u.*f.member / scale, f.min, f.max) * scale;
      }
      const std::string law =
          m.string("force_law", u.force_law == PamForceLaw::Fitted ? "fitted" : "realistic_dmsp10",
                   kForceLaws);
      u.force_law = law == "fitted" ? PamForceLaw::Fitted : PamForceLaw::RealisticDmsp10;
      m.finish();
    }
  }
  readGroup(plant, "pam", kPam, p);
  JsonReader h = plant.object("hysteresis");
  p.hysteresis_friction_ratio = h.number("friction_ratio", p.hysteresis_friction_ratio, 0.0, 1.0);
  p.hysteresis_presliding_ratios =
      array4(h, "presliding_ratios", p.hysteresis_presliding_ratios, kTiny, 1.0);
  p.hysteresis_weights = array4(h, "weights", p.hysteresis_weights, 0.0, 1.0);
  h.finish();
  readGroup(plant, "valves", kValves, p);
  readGroup(plant, "sensor", kSensor, p);
  readGroup(plant, "integration", kIntegration, p);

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
    QJsonObject o{{"name", QString::fromStdString(u.name)}};
    for (const MsuField& f : kMsuFields) o.insert(f.key, u.*f.member / (f.degrees ? kDeg : 1.0));
    o.insert("force_law", u.force_law == PamForceLaw::Fitted ? "fitted" : "realistic_dmsp10");
    msus.append(o);
  }
  auto arr = [](const std::array<double, 4>& a) { return QJsonArray{a[0], a[1], a[2], a[3]}; };
  return {{"kind", "pneumatic_arm"},
          {"links", writeGroup(kLinks, p)},
          {"joints", writeGroup(kJoints, p)},
          {"msus", msus},
          {"pam", writeGroup(kPam, p)},
          {"hysteresis", QJsonObject{{"friction_ratio", p.hysteresis_friction_ratio},
                                     {"presliding_ratios", arr(p.hysteresis_presliding_ratios)},
                                     {"weights", arr(p.hysteresis_weights)}}},
          {"valves", writeGroup(kValves, p)},
          {"sensor", writeGroup(kSensor, p)},
          {"integration", writeGroup(kIntegration, p)},
          {"settle", settleToJson(settle)}};
}

RobotConnection robotConnectionFromJson(JsonReader r) {
  RobotConnection c;
  c.host = r.string("host", c.host);
  if (c.host.empty()) r.fail("host", "must be a non-empty host name or address");
  c.port = r.integer("port", c.port, 1, 65535);
  c.connect_timeout_s = r.number("connect_timeout_s", c.connect_timeout_s, 0.01, 3600.0);
  c.reply_timeout_s = r.number("reply_timeout_s", c.reply_timeout_s, 0.01, 3600.0);
  c.reset_timeout_s = r.number("reset_timeout_s", c.reset_timeout_s, 0.01, 3600.0);
  c.watchdog_s = r.number("watchdog_s", c.watchdog_s, 0.05, 3600.0);
  c.max_rate_per_s = r.number("max_rate_per_s", c.max_rate_per_s, 0.0, 1e6);
  r.finish();
  return c;
}

QJsonObject robotConnectionToJson(const RobotConnection& c) {
  return {{"host", QString::fromStdString(c.host)},
          {"port", c.port},
          {"connect_timeout_s", c.connect_timeout_s},
          {"reply_timeout_s", c.reply_timeout_s},
          {"reset_timeout_s", c.reset_timeout_s},
          {"watchdog_s", c.watchdog_s},
          {"max_rate_per_s", c.max_rate_per_s}};
}

}  // namespace eq
