#include "core/project/human_arm_json.h"

#include <cmath>

#include "core/project/field_json.h"

namespace eq {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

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
  if (s.sample_interval_s > s.hold_time_s)
    r.fail("sample_interval_s", "must not exceed hold_time_s");
  return s;
}

QJsonObject settleToJson(const SettleOptions& s) { return fieldsToJson(settleFields(), s); }

HumanArmParams humanArmFromJson(JsonReader& plant) {
  const HumanArmParams d = defaultHumanArmParams();
  HumanArmParams p = d;

  JsonReader sk = plant.object("skeleton");
  Arm2Params& a = p.skeleton;
  readFields(sk, arm2Fields(), a);
  sk.finish();
  for (int j = 0; j < 2; ++j)
    if (!(a.joint_min_rad[j] < a.joint_max_rad[j]))
      sk.fail("joint_min_deg", "joint " + std::to_string(j) + ": min must be below joint_max_deg");

  JsonReader act = plant.object("activation");
  readFields(act, hatzeFields(), p.activation);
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
      for (const Field<MtuParams>& f : mtuFields()) {
        const bool required = f.number == &MtuParams::max_isometric_force_N ||
                              f.number == &MtuParams::optimal_fiber_length_m ||
                              f.number == &MtuParams::tendon_slack_length_m;
        if (required && !m.has(f.key)) m.requiredNumber(f.key, f.min, f.max);  // names it
        f.set(mtu, readFieldValues(m, f, f.values(mtu), -1));
      }
      // the generic set scales the SEE transition force with F_max (arm-model.md §9)
      if (!m.raw().contains("see_transition_force_N"))
        mtu.see_transition_force_N = 0.4 * mtu.max_isometric_force_N;
      JsonReader path = m.object("path");
      muscle.path.linear_m_per_rad =
          path.vector("linear_m_per_rad", Eigen::Vector2d::Zero(), 2, -1, 1);
      muscle.path.quadratic_m_per_rad2 =
          path.vector("quadratic_m_per_rad2", Eigen::Vector2d::Zero(), 2, -1, 1);
      muscle.path.reference_rad =
          degrees2(path, "reference_deg", muscle.path.reference_rad, -360, 360);
      muscle.optimum_posture_rad =
          degrees2(path, "optimum_posture_deg", Eigen::Vector2d::Zero(), -360, 360);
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
        plant.fail("antagonist_pairs[" + std::to_string(i) + "]",
                   "must be a pair of muscle indices");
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
  readFields(plant, humanArmFields(), p);

  JsonReader ig = plant.object("integrator");
  readFields(ig, integratorFields(), p.integrator);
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
  const QJsonObject sk = fieldsToJson(arm2Fields(), p.skeleton);
  const QJsonObject act = fieldsToJson(hatzeFields(), p.activation);
  QJsonArray muscles;
  for (const ArmMuscle& m : p.muscles) {
    QJsonObject o = fieldsToJson(mtuFields(), m.mtu);
    o.insert("name", QString::fromStdString(m.name));
    o.insert(
        "path",
        QJsonObject{
            {"linear_m_per_rad", toJsonArray(Eigen::VectorXd(m.path.linear_m_per_rad))},
            {"quadratic_m_per_rad2", toJsonArray(Eigen::VectorXd(m.path.quadratic_m_per_rad2))},
            {"reference_deg", toJsonArray(Eigen::VectorXd(m.path.reference_rad / kDeg))},
            {"optimum_posture_deg", toJsonArray(Eigen::VectorXd(m.optimum_posture_rad / kDeg))},
            {"offset_m", m.path.offset_m}});
    muscles.append(o);
  }
  QJsonArray pairs;
  for (const auto& [x, y] : p.antagonist_pairs) pairs.append(QJsonArray{x, y});
  const QJsonObject ig = fieldsToJson(integratorFields(), p.integrator);
  QJsonObject o{{"kind", "human_arm"},
                {"skeleton", sk},
                {"activation", act},
                {"muscles", muscles},
                {"antagonist_pairs", pairs},
                {"integrator", ig},
                {"settle", settleToJson(p.settle)}};
  writeFields(o, humanArmFields(), p);
  return o;
}

}  // namespace eq
