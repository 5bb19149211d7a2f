// Tests for core/plant/pneumatic_arm_plant.{h,cpp} and pam_force.{h,cpp}: the sanity checks of
// shared/reference/pneumatic-robot.md §14 and its "Independent check" ([R] values). Tolerances
// are the spec's (±0.1° per joint, ±1 mm at the hand, history figures ±1 mm).
#include <QtTest>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>

#include "core/plant/arm2_dynamics.h"
#include "core/plant/pam_force.h"
#include "core/plant/pneumatic_arm_plant.h"
#include "core/plant/settle.h"

using Eigen::Vector2d;
using Eigen::VectorXd;
using eq::PneumaticArmParams;
using eq::PneumaticArmPlant;

namespace {

constexpr double kDeg = 180.0 / 3.14159265358979323846;

VectorXd vec5(double a, double b, double c, double d, double e) {
  VectorXd u(5);
  u << a, b, c, d, e;
  return u;
}
VectorXd u0() { return vec5(0.2, 0.4, 0.2, 0.2, 0.2); }

PneumaticArmParams noiseless() {
  PneumaticArmParams p;
  p.sensor_noise_sd_m = 0.0;
  return p;
}

// reach with the spec's exact §13 criterion; optionally from rest; returns the true hand [m]
Vector2d reach(PneumaticArmPlant& plant, const VectorXd& u, bool from_rest = true) {
  if (from_rest) plant.reset(1);
  const eq::PneumaticSettleResult r = plant.advanceUntilSettled(u);
  if (!r.settled) qWarning("reach timed out");
  return plant.trueHand_m();
}

// the generic settle loop: 10 ms chunks until hand speed < threshold for the hold time
double settleChunked(PneumaticArmPlant& plant, const VectorXd& u) {
  const PneumaticArmParams& p = plant.params();
  double quiet_s = 0.0, t_s = 0.0;
  while (t_s < p.settle_timeout_s && quiet_s < p.settle_hold_s - 1e-9) {
    plant.advance(u, 0.01);
    t_s += 0.01;
    quiet_s = plant.handSpeed_m_per_s() < p.settle_speed_threshold_m_per_s ? quiet_s + 0.01 : 0.0;
  }
  return t_s;
}

VectorXd randomU(std::mt19937_64& rng) {
  VectorXd u(5);
  for (int i = 0; i < 5; ++i) u[i] = static_cast<double>(rng() >> 11) * 0x1.0p-53;
  return u;
}

Vector2d qDeg(const PneumaticArmPlant& plant) { return plant.state().q_rad * kDeg; }

void compareQ(const PneumaticArmPlant& plant, double q1, double q2) {
  QVERIFY2(std::abs(qDeg(plant)[0] - q1) < 0.1, qPrintable(QString::number(qDeg(plant)[0])));
  QVERIFY2(std::abs(qDeg(plant)[1] - q2) < 0.1, qPrintable(QString::number(qDeg(plant)[1])));
}
void compareHand(const Vector2d& hand_m, double x_mm, double y_mm) {
  const QString got = QString("(%1, %2) mm").arg(hand_m[0] * 1e3).arg(hand_m[1] * 1e3);
  QVERIFY2((hand_m * 1e3 - Vector2d(x_mm, y_mm)).norm() < 1.0, qPrintable(got));
}
void print(const char* what, const PneumaticArmPlant& plant) {
  const Vector2d h = plant.trueHand_m() * 1e3, q = qDeg(plant);
  const auto f = plant.msuOutputs().force_N;
  qInfo("%s: q = (%.3f, %.3f) deg, hand = (%.1f, %.1f) mm, F = (%.1f, %.1f, %.1f, %.1f, %.1f) N",
        what, q[0], q[1], h[0], h[1], f[0], f[1], f[2], f[3], f[4]);
}

}  // namespace

class TestPneumaticArmPlant : public QObject {
  Q_OBJECT
 private slots:
  // spec §7.3 table: static force for the 20 mm (s = 1) and 10 mm (s = 0.32) classes
  void pamForceMatchesSpecTable_data() {
    QTest::addColumn<double>("p_bar");
    QTest::addColumn<double>("eps");
    QTest::addColumn<double>("sa_N");
    QTest::addColumn<double>("small_N");
    const double rows[][4] = {
        {5, 0, 1390.0, 444.8},  {5, .05, 917.5, 293.6}, {5, .10, 658.0, 210.6},
        {5, .15, 436.3, 139.6}, {5, .20, 218.0, 69.8},  {5, .25, 0.0, 0.0},
        {3, .10, 276.4, 88.5},  {2, .05, 214.3, 68.6},  {1, .02, 121.9, 39.0},
        {0, -.01, 96.0, 30.7},  {0, -.02, 234.6, 75.1}};
    for (const auto& r : rows) {
      QTest::addRow("p=%g eps=%g", r[0], r[1]) << r[0] << r[1] << r[2] << r[3];
    }
  }
  void pamForceMatchesSpecTable() {
    QFETCH(double, p_bar);
    QFETCH(double, eps);
    QFETCH(double, sa_N);
    QFETCH(double, small_N);
    const PneumaticArmParams p;
    QVERIFY(std::abs(eq::pamStaticForce_N(p, p.msus[1], p_bar, eps) - sa_N) < 0.06);
    QVERIFY(std::abs(eq::pamStaticForce_N(p, p.msus[0], p_bar, eps) - small_N) < 0.06);
  }
  void freeContractionMatchesSpecTable() {
    const PneumaticArmParams p;
    const double pressures[] = {0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0};
    const double eps_free[] = {1.87, 4.39, 9.37, 14.70, 18.12, 20.41, 23.28, 25.00};
    for (int k = 0; k < 8; ++k) {
      const double e = 100.0 * eq::pamFreeContraction(p, p.msus[3], pressures[k]);
      QVERIFY2(std::abs(e - eps_free[k]) < 0.006, qPrintable(QString::number(e)));
    }
    QCOMPARE(eq::pamFreeContraction(p, p.msus[3], 0.0), 0.0);  // limit: unpressurised
  }
  void momentArmsMatchSpec() {  // §14 item 1
    const auto m = PneumaticArmParams().msus;
    QVERIFY(std::abs(m[0].shoulder_moment_arm_m * 1e3 + 59.68) < 0.005);
    QVERIFY(std::abs(m[1].shoulder_moment_arm_m * 1e3 - 71.62) < 0.005);
    QVERIFY(std::abs(m[2].elbow_moment_arm_m * 1e3 + 122.78) < 0.005);
    QVERIFY(std::abs(m[3].elbow_moment_arm_m * 1e3 - 50.00) < 0.005);
    QVERIFY(std::abs(m[4].shoulder_moment_arm_m * 1e3 - 71.89) < 0.005);
    QVERIFY(std::abs(m[4].elbow_moment_arm_m * 1e3 - 50.00) < 0.005);
  }
  void restPoseSitsOnTheLowerStops() {  // §14 item 3
    PneumaticArmPlant plant(noiseless());
    print("rest", plant);
    compareQ(plant, 9.963, 69.979);
    compareHand(plant.trueHand_m(), 347.3, -347.9);
    QVERIFY(plant.msuOutputs().force_N.maxCoeff() < 1.0);
    QVERIFY(std::abs(plant.msuOutputs().force_N[1] - 0.51) < 0.05);
    qInfo("initial settle %.3f s (spec 0.44)", plant.restSettleTime_s());
    QVERIFY(std::abs(plant.restSettleTime_s() - 0.44) < 0.03);
    QVERIFY(plant.state().pressure_bar.isZero(0.0));
  }
  void u0FromRestSettlesMidWorkspace() {  // §14 item 4
    PneumaticArmPlant plant(noiseless());
    const Vector2d hand = reach(plant, u0());
    print("u0", plant);
    compareQ(plant, 38.10, 76.73);
    compareHand(hand, 457.4, -110.1);
    QVERIFY(std::abs(hand.norm() * 1e3 - 470.4) < 1.0);
    const VectorXd p = plant.state().pressure_bar;
    QVERIFY((p - vec5(0.995, 1.995, 0.995, 0.995, 0.995)).cwiseAbs().maxCoeff() < 0.001);
    const eq::PneumaticMsuOutputs out = plant.msuOutputs();
    QVERIFY((out.force_N - vec5(0, 39.4, 0, 14.2, 0)).cwiseAbs().maxCoeff() < 1.0);
    QVERIFY(std::abs(out.contraction[1] * 100 - 12.36) < 0.05);
    QVERIFY(std::abs(out.spring_stretch_m[1] * 1e3 - 1.97) < 0.05);
    QVERIFY(std::abs(out.contraction[3] * 100 - 3.29) < 0.05);
    QVERIFY(std::abs(out.spring_stretch_m[3] * 1e3 - 0.71) < 0.05);
  }
  void u0ReachIsFastWithoutOvershoot() {  // §13 step 3: 90 % of the q1 change in 0.453 s
    PneumaticArmPlant plant(noiseless());
    const double q_start = plant.state().q_rad[0];
    std::vector<double> q1;
    for (int k = 0; k < 3000; ++k) {
      plant.advance(u0(), 0.001);
      q1.push_back(plant.state().q_rad[0]);
    }
    const double q_end = q1.back();
    const auto it = std::find_if(q1.begin(), q1.end(),
                                 [&](double q) { return q - q_start >= 0.9 * (q_end - q_start); });
    const double t90 = 0.001 * static_cast<double>(it - q1.begin() + 1);
    const double overshoot_deg = (*std::max_element(q1.begin(), q1.end()) - q_end) * kDeg;
    qInfo("u0: 90%% of q1 at %.3f s (spec 0.453), overshoot %.4f deg", t90, overshoot_deg);
    QVERIFY(std::abs(t90 - 0.453) < 0.01);
    QVERIFY(overshoot_deg < 0.01);
  }
  void rangeOfMotionMatchesSpec() {  // §14 item 5 and clarification 5
    PneumaticArmPlant plant(noiseless());
    const Vector2d rest = plant.trueHand_m();
    compareHand(reach(plant, vec5(0, 1, 0, 1, 1)), 422.2, 140.5);
    print("u=(0,1,0,1,1)", plant);
    compareQ(plant, 66.27, 84.26);
    reach(plant, vec5(0, 1, 1, 0, 1));
    print("u=(0,1,1,0,1)", plant);
    compareQ(plant, 68.48, 70.77);
    QVERIFY((reach(plant, vec5(1, 0, 1, 0, 0)) - rest).norm() < 1e-4);  // extensors: no motion
  }
  void singleMusclesMatchSpec() {  // §14 item 6
    PneumaticArmPlant plant(noiseless());
    const double sa_q1[] = {17.85, 38.02, 52.53, 60.25, 65.06};
    for (int k = 0; k < 5; ++k) {
      reach(plant, vec5(0, 0.2 * (k + 1), 0, 0, 0));
      compareQ(plant, sa_q1[k], 69.98);
    }
    reach(plant, vec5(0, 0, 0, 1, 0));
    print("EF=1", plant);
    QVERIFY(std::abs(qDeg(plant)[1] - 84.24) < 0.1);
    QVERIFY(std::abs(plant.msuOutputs().force_N[3] - 194.0) < 2.0);
    reach(plant, vec5(0, 0, 0, 0, 1));
    compareQ(plant, 56.89, 84.05);
  }
  void coContractionMatchesSpec() {  // §14 item 7
    PneumaticArmPlant plant(noiseless());
    compareHand(reach(plant, VectorXd::Ones(5)), 466.4, 47.4);
    print("u=1", plant);
    compareQ(plant, 57.19, 77.23);
    QVERIFY((plant.msuOutputs().force_N - vec5(175.7, 132.5, 113.1, 226.6, 61.8))
                .cwiseAbs()
                .maxCoeff() < 2.0);
    compareHand(reach(plant, VectorXd::Constant(5, 0.5)), 463.0, -50.5);
    compareQ(plant, 44.69, 78.18);
  }
  void reachFromRestIsRepeatable() {  // §1: reproducible from rest; §14 item 8
    PneumaticArmPlant a(noiseless()), b(noiseless());
    const Vector2d first = reach(a, u0());
    reach(a, vec5(0.9, 0.1, 0.7, 0.3, 0.6));
    QCOMPARE(reach(a, u0()), first);  // reset() is an exact return to rest
    QCOMPARE(reach(b, u0()), first);
    // rest -> u0 -> vent to rest -> u0, all without reset(): < 0.01 mm from the fresh reach
    b.reset(1);
    b.advanceUntilSettled(u0());
    QVERIFY(b.advanceUntilSettled(VectorXd::Zero(5)).settled);
    b.advanceUntilSettled(u0());
    qInfo("rest->u0->rest->u0 vs fresh u0: %.5f mm", (b.trueHand_m() - first).norm() * 1e3);
    QVERIFY((b.trueHand_m() - first).norm() < 1e-5);
    // with sensor noise: same seed, same measurement; within 5 sigma of the truth
    PneumaticArmPlant n1, n2;
    n1.reset(7);
    n1.advanceUntilSettled(u0());
    n2.reset(7);
    n2.advanceUntilSettled(u0());
    const VectorXd y1 = n1.observe();
    QCOMPARE(y1, n2.observe());
    QVERIFY((y1 - first).cwiseAbs().maxCoeff() < 5 * 0.0007);
  }
  void historyShiftsEquilibriumByMillimetres() {  // §14 item 8
    PneumaticArmPlant plant(noiseless());
    const Vector2d fresh = reach(plant, u0());
    reach(plant, vec5(0, 1, 0, 1, 1));
    const Vector2d chained = reach(plant, u0(), false);
    const double shift_mm = (chained - fresh).norm() * 1e3;
    qInfo("u0 after (0,1,0,1,1) without rest: shift %.2f mm (spec 6.7)", shift_mm);
    compareHand(chained, 457.8, -103.4);
    QVERIFY(std::abs(shift_mm - 6.7) < 1.0);
    // SA-only descending staircase 1.0, 0.9, ..., 0.1 against fresh reaches (clarification 3)
    PneumaticArmPlant fresh_plant(noiseless());
    reach(plant, vec5(0, 1, 0, 0, 0));
    double lo = 1e9, hi = 0, argmax = 0;
    for (int k = 9; k >= 1; --k) {
      const VectorXd u = vec5(0, 0.1 * k, 0, 0, 0);
      const double d = (reach(plant, u, false) - reach(fresh_plant, u)).norm() * 1e3;
      lo = std::min(lo, d);
      if (d > hi) hi = d, argmax = 0.1 * k;
    }
    qInfo("SA staircase: %.2f-%.2f mm, peak at %.1f (spec 1.4-5.5, peak 0.4)", lo, hi, argmax);
    QVERIFY(std::abs(lo - 1.4) < 1.0 && std::abs(hi - 5.5) < 1.0);
    QVERIFY(std::abs(argmax - 0.4) < 0.15);
  }
  void randomPairsShowAFewMillimetresOfHistory() {  // §14 item 8, 200 random pairs
    PneumaticArmPlant plant(noiseless());
    std::mt19937_64 rng(2018);
    std::vector<double> d;
    for (int k = 0; k < 200; ++k) {
      const VectorXd ua = randomU(rng), ub = randomU(rng);
      const Vector2d fresh = reach(plant, ub);
      reach(plant, ua);
      d.push_back((reach(plant, ub, false) - fresh).norm() * 1e3);
    }
    std::sort(d.begin(), d.end());
    double mean = 0;
    for (double v : d) mean += v / d.size();
    qInfo("random pairs: mean %.2f, median %.2f, p90 %.2f, max %.2f mm (spec 1.7/1.1/4.2/6.2)",
          mean, d[100], d[180], d.back());
    QVERIFY(mean > 1.0 && mean < 3.0 && d.back() > 4.0 && d.back() < 10.0);
  }
  void temperatureDriftScattersReachesByAboutAMillimetre() {  // §11, clarification 8
    PneumaticArmParams p = noiseless();
    p.temperature_drift_sd = 0.003;
    PneumaticArmPlant drifting(p), ref(noiseless());
    const Vector2d nominal = reach(ref, u0());
    double ss = 0.0;
    for (std::uint64_t seed = 1; seed <= 20; ++seed) {
      drifting.reset(seed);  // one η per episode
      drifting.advanceUntilSettled(u0());
      ss += (drifting.trueHand_m() - nominal).squaredNorm() / 20.0;
    }
    qInfo("drift sd 0.003: u0 scatter %.2f mm rms (spec 0.97)", std::sqrt(ss) * 1e3);
    QVERIFY(std::sqrt(ss) > 0.4e-3 && std::sqrt(ss) < 2.0e-3);
  }
  void bareLinksConserveEnergy() {  // §4: the rigid two-link part alone is conservative
    // no units on the joints (zero moment arms), no friction, stops out of the way: a free
    // double pendulum, whose energy (kinetic + potential) the integrator must keep
    PneumaticArmParams p;
    for (eq::PneumaticMsuParams& m : p.msus) m.shoulder_moment_arm_m = m.elbow_moment_arm_m = 0;
    p.shoulder_viscous_Nm_s_per_rad = p.elbow_viscous_Nm_s_per_rad = 0;
    p.shoulder_coulomb_Nm = p.elbow_coulomb_Nm = 0;
    p.stop_damping_Nm_s_per_rad = 0;
    p.shoulder_min_rad = p.elbow_min_rad = -3.1;
    p.shoulder_max_rad = p.elbow_max_rad = 3.1;
    p.settle_timeout_s = 0.01;
    PneumaticArmPlant plant(p);
    VectorXd s = plant.saveState();
    s.segment<4>(0) << 0.6, 0.4, 0.0, 0.0;  // q, qdot: released from rest
    plant.restoreState(s);
    eq::Arm2Params links;
    links.upper_arm_length_m = p.upper_arm_length_m;
    links.forearm_length_m = p.forearm_length_m;
    links.upper_arm_mass_kg = p.upper_arm_mass_kg;
    links.forearm_mass_kg = p.forearm_mass_kg;
    links.upper_arm_com_m = p.upper_arm_com_m;
    links.forearm_com_m = p.forearm_com_m;
    links.upper_arm_inertia_kg_m2 = p.upper_arm_inertia_kg_m2;
    links.forearm_inertia_kg_m2 = p.forearm_inertia_kg_m2;
    links.gravity_m_per_s2 = p.gravity_m_per_s2;
    auto energy = [&] {
      const eq::PneumaticArmState& x = plant.state();
      return eq::arm2MechanicalEnergy_J(links, x.q_rad, x.qdot_rad_per_s);
    };
    const double e0 = energy();
    double worst = 0.0, kinetic_max = 0.0;
    for (int k = 0; k < 400; ++k) {  // 2 s
      plant.advance(VectorXd::Zero(5), 0.005);
      const eq::PneumaticArmState& x = plant.state();
      kinetic_max = std::max(
          kinetic_max, energy() - eq::arm2MechanicalEnergy_J(links, x.q_rad, Vector2d::Zero()));
      worst = std::max(worst, std::abs(energy() - e0));
    }
    qInfo("free links over 2 s: energy drift at most %.2e J of %.3f J kinetic", worst, kinetic_max);
    QVERIFY(kinetic_max > 0.05);  // it really swings
    QVERIFY(worst < 0.01 * kinetic_max);
  }
  void saveRestoreGivesIdenticalContinuation() {
    PneumaticArmPlant plant;
    plant.reset(42);
    plant.advance(vec5(0.3, 0.6, 0.1, 0.4, 0.2), 0.37);  // mid-transient, hysteresis loaded
    const VectorXd saved = plant.saveState();
    plant.advance(vec5(0.1, 0.2, 0.5, 0.1, 0.8), 0.5);
    const VectorXd y = plant.observe();
    const VectorXd after = plant.saveState();
    plant.reset(3);  // scramble, then come back
    plant.advance(VectorXd::Ones(5), 0.2);
    plant.observe();
    plant.restoreState(saved);
    QCOMPARE(plant.saveState(), saved);
    plant.advance(vec5(0.1, 0.2, 0.5, 0.1, 0.8), 0.5);
    QCOMPARE(plant.observe(), y);  // same physics and the same noise draw
    QCOMPARE(plant.saveState(), after);
    QVERIFY_EXCEPTION_THROWN(plant.restoreState(VectorXd::Zero(3)), std::invalid_argument);
  }
  void sensorNoiseIsSeededGaussian() {  // §11: σ = 0.7 mm per axis
    PneumaticArmPlant plant;
    plant.reset(5);
    const int n = 20000;
    Eigen::MatrixXd y(2, n);
    for (int k = 0; k < n; ++k) {
      const Vector2d e = Vector2d(plant.observe()) - plant.trueHand_m();
      y(0, k) = e[0];
      y(1, k) = e[1];
    }
    const Vector2d mean = y.rowwise().mean();
    const Vector2d sd = ((y.colwise() - mean).array().square().rowwise().sum() / (n - 1)).sqrt();
    qInfo("noise sd = (%.4f, %.4f) mm", sd[0] * 1e3, sd[1] * 1e3);
    QVERIFY(mean.cwiseAbs().maxCoeff() < 4 * 0.0007 / std::sqrt(n));
    QVERIFY((sd.array() / 0.0007 - 1.0).abs().maxCoeff() < 0.03);
    plant.reset(5);
    QCOMPARE(VectorXd(plant.observe() - plant.trueHand_m()), VectorXd(y.col(0)));
  }
  void invalidParamsThrowNamingField_data() {
    QTest::addColumn<QString>("field");
    QTest::addColumn<double>("value");
    // the fields are named by their project-file keys (the settings table of the params)
    QTest::newRow("length") << "links.upper_arm_length_m" << -0.3;
    QTest::newRow("dead band") << "valves.dead_band_bar" << 0.0;
    QTest::newRow("dt") << "integration.time_step_s" << 0.01;
    QTest::newRow("noise") << "sensor.noise_sd_m" << std::nan("");
    QTest::newRow("elbow range") << "elbow_max_rad" << 1.0;
    QTest::newRow("unit") << "msus[2].rest_length_m" << 0.0;
  }
  void invalidParamsThrowNamingField() {
    QFETCH(QString, field);
    QFETCH(double, value);
    PneumaticArmParams p;
    if (field == "links.upper_arm_length_m") p.upper_arm_length_m = value;
    if (field == "valves.dead_band_bar") p.valve_dead_band_bar = value;
    if (field == "integration.time_step_s") p.time_step_s = value;
    if (field == "sensor.noise_sd_m") p.sensor_noise_sd_m = value;
    if (field == "elbow_max_rad") p.elbow_max_rad = value;
    if (field == "msus[2].rest_length_m") p.msus[2].rest_length_m = value;
    try {
      PneumaticArmPlant plant(p);
      QFAIL("no exception");
    } catch (const std::invalid_argument& e) {
      qInfo("%s", e.what());
      QVERIFY(QString(e.what()).contains("PneumaticArmParams." + field + " = "));
    }
  }
  void controlsAreCheckedAndClamped() {
    PneumaticArmPlant a(noiseless()), b(noiseless());
    QVERIFY_EXCEPTION_THROWN(a.advance(VectorXd::Zero(4), 0.01), std::invalid_argument);
    QVERIFY_EXCEPTION_THROWN(a.advance(vec5(0, std::nan(""), 0, 0, 0), 0.01),
                             std::invalid_argument);
    QVERIFY_EXCEPTION_THROWN(a.advance(VectorXd::Zero(5), -1.0), std::invalid_argument);
    QVERIFY(a.advance(vec5(-1, 2, 0, 0.3, 0), 0.2).ok());
    b.advance(vec5(0, 1, 0, 0.3, 0), 0.2);
    QCOMPARE(a.saveState(), b.saveState());
    a.reset(1);
    b.reset(1);
    a.advance(u0(), 0.05);  // chunks of whole steps do not change the trajectory
    for (int k = 0; k < 50; ++k) b.advance(u0(), 0.001);
    QCOMPARE(a.saveState(), b.saveState());
    a.advance(u0(), 0.01234);  // a remainder is one shorter step
    QVERIFY(std::abs(a.time_s() - 0.06234) < 1e-12);
  }
  void infoDescribesPlant() {
    const eq::PlantInfo info = PneumaticArmPlant().info();
    QCOMPARE(info.kind, std::string("pneumatic_arm"));
    QCOMPARE(info.control_names, (std::vector<std::string>{"SR", "SA", "EE", "EF", "BI"}));
    QCOMPARE(info.observation_names, (std::vector<std::string>{"hand_x_m", "hand_y_m"}));
    QCOMPARE(info.antagonist_pairs, (std::vector<std::pair<int, int>>{{0, 1}, {2, 3}}));
    QCOMPARE(info.unpaired_controls, std::vector<int>{4});
    QVERIFY(info.has_exact_state && !info.is_deterministic);
    QVERIFY(info.control_min.isZero() && info.control_max.isOnes());
    QVERIFY(PneumaticArmPlant(noiseless()).info().is_deterministic);
    const eq::PlantSnapshot snap = PneumaticArmPlant().snapshot();
    QCOMPARE(snap.muscles.size(), size_t(5));
    QCOMPARE(snap.skeleton_points_m.size(), size_t(3));
  }
  void externalForceDisplacesHandAlongIt() {
    PneumaticArmPlant plant(noiseless());
    const VectorXd u = VectorXd::Constant(5, 0.5);
    const Vector2d x0 = reach(plant, u);
    plant.setExternalHandForce(Vector2d(0.0, 1.0));  // 1 N upwards
    plant.advanceUntilSettled(u, 3.0);
    const Vector2d dx = plant.trueHand_m() - x0;
    qInfo("1 N up moves the hand by (%.3f, %.3f) mm", dx[0] * 1e3, dx[1] * 1e3);
    QVERIFY(dx[1] > 0.0);
  }
  void resultsDoNotDependOnTimeStep() {  // §12: dt 0.1 ms to 1 ms
    PneumaticArmPlant ref(noiseless());
    for (double dt : {0.0001, 0.001}) {
      PneumaticArmParams p = noiseless();
      p.time_step_s = dt;
      PneumaticArmPlant plant(p);
      for (const VectorXd& u : {u0(), VectorXd(VectorXd::Ones(5))}) {
        const double d = (reach(plant, u) - reach(ref, u)).norm() * 1e3;
        qInfo("dt %.4f s: %.4f mm", dt, d);
        QVERIFY(d < 0.01);
      }
    }
  }
  void realisticSmallPamVariantMatchesClarification9() {
    PneumaticArmParams p = noiseless();
    for (auto& m : p.msus) {
      if (m.force_scale < 1.0) m.force_law = eq::PamForceLaw::RealisticDmsp10;
    }
    PneumaticArmPlant plant(p);
    reach(plant, u0());
    compareQ(plant, 38.05, 72.50);
    reach(plant, vec5(0, 0, 0, 1, 0));
    QVERIFY(std::abs(qDeg(plant)[1] - 84.1) < 0.1);
  }
  void settleIsFastAndGenericSettleAgrees() {  // timing; §13 settle-time percentiles
    PneumaticArmPlant plant(noiseless());
    std::mt19937_64 rng(11);
    std::vector<double> wall_ms, settle_s, diff_mm;
    for (int k = 0; k < 50; ++k) {
      const VectorXd u = randomU(rng);
      plant.reset(1);
      const auto t0 = std::chrono::steady_clock::now();
      const eq::PneumaticSettleResult r = plant.advanceUntilSettled(u);
      const auto t1 = std::chrono::steady_clock::now();
      QVERIFY(r.settled);
      wall_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
      settle_s.push_back(r.elapsed_s);
      const Vector2d exact = plant.trueHand_m();
      plant.reset(1);
      settleChunked(plant, u);
      diff_mm.push_back((plant.trueHand_m() - exact).norm() * 1e3);
    }
    std::sort(wall_ms.begin(), wall_ms.end());
    std::sort(settle_s.begin(), settle_s.end());
    qInfo(
        "settle from rest: median wall %.2f ms (max %.2f); settle time 5/50/95%% %.3f/%.3f/%.3f s"
        " (spec 1.28/1.34/1.52); generic 10 ms loop vs exact: max %.4f mm",
        wall_ms[25], wall_ms.back(), settle_s[2], settle_s[25], settle_s[47],
        *std::max_element(diff_mm.begin(), diff_mm.end()));
    QVERIFY(std::abs(settle_s[25] - 1.34) < 0.1);
    QVERIFY(*std::max_element(diff_mm.begin(), diff_mm.end()) < 0.5);
  }
  void settleReadyRequiresPressuresInTheirBand() {  // §13 step 3 through the Plant seam
    PneumaticArmPlant plant(noiseless());
    plant.reset(1);
    const eq::Plant& seam = plant;
    QVERIFY(seam.settleReady());  // vented at rest
    plant.advance(u0(), 0.01);    // the valves are still filling
    QVERIFY(!seam.settleReady());
    QCOMPARE(seam.settleReady(), plant.pressuresInBand());
    // the generic settle() (5 ms samples) stops where the spec's exact criterion does
    eq::SettleOptions o;
    o.speed_threshold_m_per_s = 1e-3;
    o.hold_time_s = 0.3;
    o.timeout_s = 6.0;
    o.sample_interval_s = 0.005;
    plant.reset(1);
    const eq::Equilibrium e = eq::settle(plant, u0(), o);
    QVERIFY(e.usable() && seam.settleReady());
    PneumaticArmPlant exact(noiseless());
    exact.advanceUntilSettled(u0());
    QVERIFY(std::abs(e.time_s - exact.time_s()) < 0.01);
    QVERIFY((plant.trueHand_m() - exact.trueHand_m()).norm() < 1e-5);
  }
};

QTEST_GUILESS_MAIN(TestPneumaticArmPlant)
#include "test_pneumatic_arm_plant.moc"
