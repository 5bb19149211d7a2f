#include "core/project/human_arm_json.h"

#include <cmath>

#include "core/project/field_json.h"

namespace eq {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr double kBig = 1e9;

struct MtuField {
  const char* key;
  double MtuParams::*member;
  double min, max;
};
// primary MTU parameters with their plausible ranges (muscle-model.md §6)
const MtuField kMtuFields[] = {
    {"max_isometric_force_N", &MtuParams::max_isometric_force_N, 1e-3, 1e5},
    {"optimal_fiber_length_m", &MtuParams::optimal_fiber_length_m, 1e-3, 1.0},
    {"tendon_slack_length_m", &MtuParams::tendon_slack_length_m, 1e-4, 2.0},
    {"width_descending", &MtuParams::width_descending, 1e-3, 5.0},
    {"width_ascending", &MtuParams::width_ascending, 1e-3, 5.0},
    {"exponent_descending", &MtuParams::exponent_descending, 1.0, 10.0},
    {"exponent_ascending", &MtuParams::exponent_ascending, 1.0, 10.0},
    {"hill_a_rel0", &MtuParams::hill_a_rel0, 1e-3, 10.0},
    {"hill_b_rel0_per_s", &MtuParams::hill_b_rel0_per_s, 1e-3, 100.0},
    {"eccentric_slope_factor", &MtuParams::eccentric_slope_factor, 1.0, 10.0},
    {"eccentric_force_factor", &MtuParams::eccentric_force_factor, 1.0001, 10.0},
    {"pee_rest_length_rel", &MtuParams::pee_rest_length_rel, 0.1, 3.0},
    {"pee_exponent", &MtuParams::pee_exponent, 1.0, 10.0},
    {"pee_force_rel", &MtuParams::pee_force_rel, 0.0, 100.0},
    {"sde_damping_scale", &MtuParams::sde_damping_scale, 0.0, 100.0},
    {"sde_min_damping_rel", &MtuParams::sde_min_damping_rel, 0.0, 1.0},
    {"see_nonlinear_strain", &MtuParams::see_nonlinear_strain, 1e-5, 1.0},
    {"see_linear_strain", &MtuParams::see_linear_strain, 1e-5, 1.0},
    {"see_transition_force_N", &MtuParams::see_transition_force_N, 1e-3, 1e5},
};

Eigen::Vector2d degrees2(JsonReader& r, const char* key, const Eigen::Vector2d& fallback_rad,
                         double min_deg, double max_deg) {
  return r.vector(key, fallback_rad / kDeg, 2, min_deg, max_deg) * kDeg;
}

}  // namespace

SettleOptions settleFromJson(JsonReader& r, const SettleOptions& d) {
  SettleOptions s = d;
  s.record_trajectory = SettleOptions{}.record_trajectory;  // not a setting
  readFields(r, settleFields(), s);
  r.finish();
  if (s.hold_time_s >= s.timeout_s) r.fail("hold_time_s", "must be below timeout_s");
  if (s.sample_interval_s > s.hold_time_s) r.fail("sample_interval_s", "must not exceed hold_time_s");
  return s;
}

QJsonObject settleToJson(const SettleOptions& s) { return fieldsToJson(settleFields(), s); }

HumanArmParams humanArmFromJson(JsonReader& plant) {
  const HumanArmParams d = defaultHumanArmParams();
  HumanArmParams p = d;

  JsonReader sk = plant.object("skeleton");
  Arm2Params& a = p.skeleton;
  a.upper_arm_length_m = sk.number("upper_arm_length_m", a.upper_arm_length_m, 1e-3, 5.0);
  a.forearm_length_m = sk.number("forearm_length_m", a.forearm_length_m, 1e-3, 5.0);
  a.upper_arm_mass_kg = sk.number("upper_arm_mass_kg", a.upper_arm_mass_kg, 1e-3, 1e3);
  a.forearm_mass_kg = sk.number("forearm_mass_kg", a.forearm_mass_kg, 1e-3, 1e3);
  a.upper_arm_com_m = sk.number("upper_arm_com_m", a.upper_arm_com_m, 0.0, 5.0);
  a.forearm_com_m = sk.number("forearm_com_m", a.forearm_com_m, 0.0, 5.0);
  a.upper_arm_inertia_kg_m2 = sk.number("upper_arm_inertia_kg_m2", a.upper_arm_inertia_kg_m2, 1e-6, 100.0);
  a.forearm_inertia_kg_m2 = sk.number("forearm_inertia_kg_m2", a.forearm_inertia_kg_m2, 1e-6, 100.0);
  a.gravity_m_per_s2 = sk.number("gravity_m_per_s2", a.gravity_m_per_s2, 0.0, 100.0);
  a.joint_min_rad = degrees2(sk, "joint_min_deg", a.joint_min_rad, -360, 360);
  a.joint_max_rad = degrees2(sk, "joint_max_deg", a.joint_max_rad, -360, 360);
  a.limit_stiffness_Nm_per_rad = sk.number("limit_stiffness_Nm_per_rad", a.limit_stiffness_Nm_per_rad, 0.0, 1e6);
  a.limit_damping_Nms_per_rad = sk.number("limit_damping_Nms_per_rad", a.limit_damping_Nms_per_rad, 0.0, 1e4);
  a.joint_damping_Nms_per_rad = sk.number("joint_damping_Nms_per_rad", a.joint_damping_Nms_per_rad, 0.0, 1e4);
  sk.finish();
  for (int j = 0; j < 2; ++j)
    if (!(a.joint_min_rad[j] < a.joint_max_rad[j]))
      sk.fail("joint_min_deg", "joint " + std::to_string(j) + ": min must be below joint_max_deg");

  JsonReader act = plant.object("activation");
  HatzeParams& h = p.activation;
  h.rate_per_s = act.number("rate_per_s", h.rate_per_s, 1e-3, 1e4);
  h.calcium_c_mol_per_l = act.number("calcium_c_mol_per_l", h.calcium_c_mol_per_l, 1e-12, 1.0);
  h.eta_l_per_mol = act.number("eta_l_per_mol", h.eta_l_per_mol, 1e-3, 1e12);
  h.length_pole_k = act.number("length_pole_k", h.length_pole_k, 1.0001, 100.0);
  h.activity_min = act.number("activity_min", h.activity_min, 1e-6, 0.5);
  h.exponent_nu = act.number("exponent_nu", h.exponent_nu, 0.1, 20.0);
  act.finish();

  if (plant.has("muscles")) {
    const QJsonArray muscles = plant.array("muscles");
    if (muscles.isEmpty()) plant.fail("muscles", "must list at least one muscle");
    p.muscles.clear();
    for (int i = 0; i < muscles.size(); ++i) {
      JsonReader m = plant.element(muscles, i, "muscles");
      ArmMuscle muscle;
      muscle.name = m.string("name", "");
      if (muscle.name.empty()) m.fail("name", "is missing (a non-empty string)");
      MtuParams& mtu = muscle.mtu;
      for (const MtuField& f : kMtuFields) {
        const bool required = f.member == &MtuParams::max_isometric_force_N ||
                              f.member == &MtuParams::optimal_fiber_length_m ||
                              f.member == &MtuParams::tendon_slack_length_m;
        mtu.*f.member = required ? m.requiredNumber(f.key, f.min, f.max)
                                 : m.number(f.key, mtu.*f.member, f.min, f.max);
      }
      // the generic set scales the SEE transition force with F_max (arm-model.md §9)
      if (!m.raw().contains("see_transition_force_N"))
        mtu.see_transition_force_N = 0.4 * mtu.max_isometric_force_N;
      JsonReader path = m.object("path");
      muscle.path.linear_m_per_rad = path.vector("linear_m_per_rad", Eigen::Vector2d::Zero(), 2, -1, 1);
      muscle.path.quadratic_m_per_rad2 = path.vector("quadratic_m_per_rad2", Eigen::Vector2d::Zero(), 2, -1, 1);
      muscle.path.reference_rad = degrees2(path, "reference_deg", muscle.path.reference_rad, -360, 360);
      muscle.optimum_posture_rad = degrees2(path, "optimum_posture_deg", Eigen::Vector2d::Zero(), -360, 360);
      const bool explicit_offset = path.has("offset_m");
      muscle.path.offset_m = path.number("offset_m", 0.0, 0.0, 10.0);
      path.finish();
      m.finish();
      try {
        deriveMtuConstants(muscle.mtu);
      } catch (const std::invalid_argument& e) {
        m.fail("parameters", e.what());
      }
      p.muscles.push_back(muscle);
      // a0 from the calibration rule unless the file gives it (arm-model.md §6.3)
      if (!explicit_offset) {
        ArmMuscle& last = p.muscles.back();
        last.path.offset_m = 0.0;
        last.path.offset_m = last.mtu.optimal_fiber_length_m + last.mtu.tendon_slack_length_m -
                             musclePathLength_m(last.path, last.optimum_posture_rad);
      }
    }
  }

  if (plant.has("antagonist_pairs")) {
    const QJsonArray pairs = plant.array("antagonist_pairs");
    p.antagonist_pairs.clear();
    const int n = static_cast<int>(p.muscles.size());
    for (int i = 0; i < pairs.size(); ++i) {
      const QJsonArray pr = pairs[i].toArray();
      if (pr.size() != 2 || !pr[0].isDouble() || !pr[1].isDouble())
        plant.fail("antagonist_pairs[" + std::to_string(i) + "]", "must be a pair of muscle indices");
      const int a0 = pr[0].toInt(-1), b0 = pr[1].toInt(-1);
      if (a0 < 0 || b0 < 0 || a0 >= n || b0 >= n || a0 == b0)
        plant.fail("antagonist_pairs[" + std::to_string(i) + "]",
                   "indices must be two different muscles in [0, " + std::to_string(n - 1) + "]");
      for (size_t j = 0; j < p.antagonist_pairs.size(); ++j) {
        const auto& [a1, b1] = p.antagonist_pairs[j];
        if (a0 == a1 || a0 == b1 || b0 == a1 || b0 == b1)
          plant.fail("antagonist_pairs[" + std::to_string(i) + "]",
                     "shares a muscle with antagonist_pairs[" + std::to_string(j) +
                         "] (each muscle is in at most one pair)");
      }
      p.antagonist_pairs.emplace_back(a0, b0);
    }
  }
  p.min_fiber_length_rel = plant.number("min_fiber_length_rel", p.min_fiber_length_rel, 1e-3, 0.99);

  JsonReader ig = plant.object("integrator");
  IntegratorParams& i = p.integrator;
  i.relative_tolerance = ig.number("relative_tolerance", i.relative_tolerance, 1e-13, 1e-2);
  i.absolute_tolerance_angle_rad = ig.number("absolute_tolerance_angle_rad", i.absolute_tolerance_angle_rad, 1e-15, 1e-2);
  i.absolute_tolerance_velocity_rad_per_s = ig.number("absolute_tolerance_velocity_rad_per_s", i.absolute_tolerance_velocity_rad_per_s, 1e-15, 1e-1);
  i.absolute_tolerance_fiber_m = ig.number("absolute_tolerance_fiber_m", i.absolute_tolerance_fiber_m, 1e-16, 1e-3);
  i.absolute_tolerance_calcium = ig.number("absolute_tolerance_calcium", i.absolute_tolerance_calcium, 1e-16, 1e-2);
  i.max_step_s = ig.number("max_step_s", i.max_step_s, 1e-6, 1.0);
  i.max_steps_per_advance = ig.integer("max_steps_per_advance", i.max_steps_per_advance, 10, 100000000);
  ig.finish();

  JsonReader st = plant.object("settle");
  p.settle = settleFromJson(st, d.settle);
  try {
    validateHumanArmParams(p);
  } catch (const std::invalid_argument& e) {
    plant.fail("parameters", e.what());
  }
  return p;
}

QJsonObject humanArmToJson(const HumanArmParams& p) {
  const Arm2Params& a = p.skeleton;
  QJsonObject sk{{"upper_arm_length_m", a.upper_arm_length_m},
                 {"forearm_length_m", a.forearm_length_m},
                 {"upper_arm_mass_kg", a.upper_arm_mass_kg},
                 {"forearm_mass_kg", a.forearm_mass_kg},
                 {"upper_arm_com_m", a.upper_arm_com_m},
                 {"forearm_com_m", a.forearm_com_m},
                 {"upper_arm_inertia_kg_m2", a.upper_arm_inertia_kg_m2},
                 {"forearm_inertia_kg_m2", a.forearm_inertia_kg_m2},
                 {"gravity_m_per_s2", a.gravity_m_per_s2},
                 {"joint_min_deg", toJsonArray(Eigen::VectorXd(a.joint_min_rad / kDeg))},
                 {"joint_max_deg", toJsonArray(Eigen::VectorXd(a.joint_max_rad / kDeg))},
                 {"limit_stiffness_Nm_per_rad", a.limit_stiffness_Nm_per_rad},
                 {"limit_damping_Nms_per_rad", a.limit_damping_Nms_per_rad},
                 {"joint_damping_Nms_per_rad", a.joint_damping_Nms_per_rad}};
  const HatzeParams& h = p.activation;
  QJsonObject act{{"rate_per_s", h.rate_per_s},       {"calcium_c_mol_per_l", h.calcium_c_mol_per_l},
                  {"eta_l_per_mol", h.eta_l_per_mol}, {"length_pole_k", h.length_pole_k},
                  {"activity_min", h.activity_min},   {"exponent_nu", h.exponent_nu}};
  QJsonArray muscles;
  for (const ArmMuscle& m : p.muscles) {
    QJsonObject o{{"name", QString::fromStdString(m.name)}};
    for (const MtuField& f : kMtuFields) o.insert(f.key, m.mtu.*f.member);
    o.insert("path", QJsonObject{
                         {"linear_m_per_rad", toJsonArray(Eigen::VectorXd(m.path.linear_m_per_rad))},
                         {"quadratic_m_per_rad2", toJsonArray(Eigen::VectorXd(m.path.quadratic_m_per_rad2))},
                         {"reference_deg", toJsonArray(Eigen::VectorXd(m.path.reference_rad / kDeg))},
                         {"optimum_posture_deg", toJsonArray(Eigen::VectorXd(m.optimum_posture_rad / kDeg))},
                         {"offset_m", m.path.offset_m}});
    muscles.append(o);
  }
  QJsonArray pairs;
  for (const auto& [x, y] : p.antagonist_pairs) pairs.append(QJsonArray{x, y});
  const IntegratorParams& i = p.integrator;
  QJsonObject ig{{"relative_tolerance", i.relative_tolerance},
                 {"absolute_tolerance_angle_rad", i.absolute_tolerance_angle_rad},
                 {"absolute_tolerance_velocity_rad_per_s", i.absolute_tolerance_velocity_rad_per_s},
                 {"absolute_tolerance_fiber_m", i.absolute_tolerance_fiber_m},
                 {"absolute_tolerance_calcium", i.absolute_tolerance_calcium},
                 {"max_step_s", i.max_step_s},
                 {"max_steps_per_advance", i.max_steps_per_advance}};
  return {{"kind", "human_arm"},        {"skeleton", sk},
          {"activation", act},          {"muscles", muscles},
          {"antagonist_pairs", pairs},  {"min_fiber_length_rel", p.min_fiber_length_rel},
          {"integrator", ig},           {"settle", settleToJson(p.settle)}};
}

}  // namespace eq
