// Tests for core/plant/human_arm_plant: the [V] checks of arm-model.md §§11-12, physics checks
// without reference data, and failure reporting.
#include <QtTest>
#include <cmath>

#include "core/plant/arm2_dynamics.h"
#include "core/plant/human_arm_plant.h"
#include "core/plant/settle.h"

using namespace eq;
Q_DECLARE_METATYPE(Eigen::VectorXd)

namespace {
constexpr double kDeg = M_PI / 180.0;
Eigen::VectorXd vec(std::initializer_list<double> v) {
  Eigen::VectorXd x(static_cast<int>(v.size()));
  int i = 0;
  for (double d : v) x[i++] = d;
  return x;
}
const Eigen::VectorXd kU0 = vec({0.23, 0.1, 0.1, 0.1, 0.2, 0.1});

HumanArmParams tightParams() {
  HumanArmParams p = defaultHumanArmParams();
  p.integrator.relative_tolerance = 1e-10;
  p.integrator.absolute_tolerance_angle_rad = 1e-11;
  p.integrator.absolute_tolerance_velocity_rad_per_s = 1e-10;
  p.integrator.absolute_tolerance_fiber_m = 1e-13;
  p.integrator.absolute_tolerance_calcium = 1e-12;
  p.integrator.max_step_s = 1e-3;
  p.integrator.max_steps_per_advance = 100000;
  return p;
}
}  // namespace

class TestHumanArmPlant : public QObject {
  Q_OBJECT
 private slots:
  void pathLengthsAndMomentArmsMatchReference_data() {
    QTest::addColumn<int>("muscle");
    QTest::addColumn<double>("q1_deg");
    QTest::addColumn<double>("q2_deg");
    QTest::addColumn<double>("length_m");
    QTest::addColumn<double>("r_sh_m");
    QTest::addColumn<double>("r_el_m");
    // arm-model.md §12.2 at P0 (0, 0), P1 (90, 90), P2 (49.393, 77.760)
    const double rows[][6] = {{0, 0, 0, 0.26400, 0, 0.01400},
                              {0, 90, 90, 0.23214, 0, 0.02657},
                              {0, 49.393, 77.760, 0.23763, 0, 0.02486},
                              {1, 0, 0, 0.24616, 0, -0.02500},
                              {1, 90, 90, 0.28000, 0, -0.01809},
                              {1, 49.393, 77.760, 0.27604, 0, -0.01903},
                              {2, 0, 0, 0.36755, 0.03, 0.01600},
                              {2, 90, 90, 0.28123, 0.03, 0.03391},
                              {2, 49.393, 77.760, 0.30948, 0.03, 0.03147},
                              {3, 0, 0, 0.28479, -0.03, -0.03000},
                              {3, 90, 90, 0.37114, -0.03, -0.01995},
                              {3, 49.393, 77.760, 0.34547, -0.03, -0.02131},
                              {4, 0, 0, 0.17824, 0.03, 0},
                              {4, 90, 90, 0.13111, 0.03, 0},
                              {4, 49.393, 77.760, 0.15237, 0.03, 0},
                              {5, 0, 0, 0.14840, -0.03, 0},
                              {5, 90, 90, 0.19553, -0.03, 0},
                              {5, 49.393, 77.760, 0.17427, -0.03, 0}};
    for (const auto& r : rows)
      QTest::addRow("m%d_%g_%g", int(r[0]), r[1], r[2])
          << int(r[0]) << r[1] << r[2] << r[3] << r[4] << r[5];
  }
  void pathLengthsAndMomentArmsMatchReference() {
    QFETCH(int, muscle);
    QFETCH(double, q1_deg);
    QFETCH(double, q2_deg);
    QFETCH(double, length_m);
    QFETCH(double, r_sh_m);
    QFETCH(double, r_el_m);
    const HumanArmParams p = defaultHumanArmParams();
    const MusclePath& path = p.muscles[muscle].path;
    const Eigen::Vector2d q(q1_deg * kDeg, q2_deg * kDeg);
    // printed to 5 decimals: half a unit of the last digit
    QVERIFY(std::abs(musclePathLength_m(path, q) - length_m) <= 5.1e-6);
    const Eigen::Vector2d R = -musclePathGradient_m_per_rad(path, q);
    QVERIFY(std::abs(R[0] - r_sh_m) <= 5.1e-6 && std::abs(R[1] - r_el_m) <= 5.1e-6);
    // moment arm = -dl/dq by central differences (§12.2)
    for (int j = 0; j < 2; ++j) {
      Eigen::Vector2d h = Eigen::Vector2d::Zero();
      h[j] = 1e-5;
      const double fd = -(musclePathLength_m(path, q + h) - musclePathLength_m(path, q - h)) / 2e-5;
      QVERIFY(std::abs(fd - R[j]) < 1e-9);
    }
  }

  void pathOffsetsFollowTheCalibrationRule() {
    // arm-model.md §6.2, exact values to 7 decimals
    const double a0[] = {0.2640000, 0.2461584, 0.3204305, 0.3319126, 0.1311121, 0.1955280};
    const HumanArmParams p = defaultHumanArmParams();
    for (int i = 0; i < 6; ++i) QVERIFY(std::abs(p.muscles[i].path.offset_m - a0[i]) < 5.1e-8);
  }

  void restPostureHangsWithSlightlyFlexedElbow() {
    const HumanArmPlant arm(defaultHumanArmParams());
    const ArmStaticEquilibrium& rest = arm.restEquilibrium();
    // arm-model.md §11: (6.84, 12.43) deg, hand (0.1467, -0.6211), forces 7.1 5.4 44.7 1.5 12.2 3.2
    QVERIFY(std::abs(rest.q_rad[0] / kDeg - 6.8364) < 1e-3);
    QVERIFY(std::abs(rest.q_rad[1] / kDeg - 12.4322) < 1e-3);
    QVERIFY((rest.hand_m - Eigen::Vector2d(0.14667, -0.62115)).norm() < 1e-5);
    const double forces[] = {7.10, 5.41, 44.69, 1.51, 12.22, 3.17};
    for (int i = 0; i < 6; ++i) QVERIFY(std::abs(rest.force_N[i] - forces[i]) < 0.006);
  }

  void staticEquilibriaMatchReferenceTable_data() {
    QTest::addColumn<Eigen::VectorXd>("u");
    QTest::addColumn<double>("q1_deg");
    QTest::addColumn<double>("q2_deg");
    QTest::addColumn<double>("x_m");
    QTest::addColumn<double>("y_m");
    // arm-model.md §15.1 (re-implementation digits of the §11 table)
    QTest::newRow("u0") << kU0 << 49.6361 << 77.4921 << 0.50094 << 0.00088;
    QTest::newRow("uniform 0.1") << Eigen::VectorXd(Eigen::VectorXd::Constant(6, 0.1)) << 26.4936
                                 << 34.4312 << 0.42888 << -0.43837;
    QTest::newRow("u0 + 0.1") << Eigen::VectorXd(kU0.array() + 0.1) << 38.0213 << 55.3788 << 0.52274
                              << -0.22367;
    QTest::newRow("u0 + 0.2") << Eigen::VectorXd(kU0.array() + 0.2) << 31.3476 << 40.7547 << 0.47764
                              << -0.36623;
    QTest::newRow("all 1") << Eigen::VectorXd(Eigen::VectorXd::Ones(6)) << 25.7954 << 15.0059
                           << 0.35206 << -0.53028;
  }
  void staticEquilibriaMatchReferenceTable() {
    QFETCH(Eigen::VectorXd, u);
    QFETCH(double, q1_deg);
    QFETCH(double, q2_deg);
    QFETCH(double, x_m);
    QFETCH(double, y_m);
    HumanArmPlant arm(defaultHumanArmParams());
    // reached from rest by simulation, then the exact static solve from the settled posture
    arm.reset(0);
    SettleOptions o;
    o.polish_static = false;
    const Equilibrium e = settle(arm, u, o);
    QVERIFY(e.usable());
    // the settle criterion leaves at most ~0.9 mm of creep (arm-model.md §15.3)
    QVERIFY((e.x - Eigen::Vector2d(x_m, y_m)).norm() < 1.5e-3);
    const ArmStaticEquilibrium s = arm.staticEquilibrium(u, arm.state().head<2>());
    QVERIFY(s.converged);
    QVERIFY(std::abs(s.q_rad[0] / kDeg - q1_deg) < 2e-4 &&
            std::abs(s.q_rad[1] / kDeg - q2_deg) < 2e-4);
    QVERIFY(std::abs(s.hand_m.x() - x_m) < 1e-5 && std::abs(s.hand_m.y() - y_m) < 1e-5);
  }

  void muscleStatesAtU0MatchReference() {
    const HumanArmPlant arm(defaultHumanArmParams());
    const ArmStaticEquilibrium s = arm.staticEquilibrium(kU0, Eigen::Vector2d(0.87, 1.35));
    QVERIFY(s.converged);
    // arm-model.md §11 per-muscle table: l_CE/l_opt, F_MTU, a
    const double rel[] = {0.647, 0.893, 0.737, 0.953, 0.831, 0.763};
    const double force[] = {377.4, 289.8, 32.9, 142.3, 456.5, 114.3};
    const double act[] = {0.430, 0.190, 0.097, 0.236, 0.574, 0.110};
    for (int i = 0; i < 6; ++i) {
      const double l_opt = arm.params().muscles[i].mtu.optimal_fiber_length_m;
      QVERIFY(std::abs(s.fiber_length_m[i] / l_opt - rel[i]) < 6e-4);
      QVERIFY(std::abs(s.force_N[i] - force[i]) < 0.06);
      QVERIFY(std::abs(s.activity[i] - act[i]) < 6e-4);
    }
  }

  void stepResponseFromRestMatchesReference() {
    HumanArmPlant arm(tightParams());
    arm.reset(0);
    // arm-model.md §12.4: t, q1, q2 (deg), hand (m), a (EF..SE); RK4 at 0.1 ms
    const double rows[][11] = {
        {0.05, 6.98, 12.31, 0.1475, -0.6210, .210, .011, .050, .009, .201, .009},
        {0.10, 7.16, 16.94, 0.1745, -0.6106, .456, .028, .151, .020, .483, .020},
        {0.20, 14.69, 41.64, 0.3555, -0.4835, .554, .085, .216, .066, .654, .044},
        {0.30, 36.02, 55.91, 0.5145, -0.2387, .533, .127, .164, .138, .616, .079},
        {0.50, 59.78, 70.40, 0.5214, 0.0593, .472, .169, .094, .247, .523, .128},
        {1.00, 51.19, 76.27, 0.5051, 0.0088, .437, .186, .097, .239, .567, .113},
        {2.00, 49.70, 77.43, 0.5011, 0.0011, .430, .189, .097, .236, .574, .110}};
    double t = 0.0;
    for (const auto& r : rows) {
      QVERIFY(arm.advance(kU0, r[0] - t).ok());
      t = r[0];
      const PlantSnapshot s = arm.snapshot();
      // half a unit of the printed digit plus the reference's own 0.005 deg spread (§15.1)
      QVERIFY2(std::abs(s.joint_angles_rad[0] / kDeg - r[1]) < 0.01,
               qPrintable(QString::number(t)));
      QVERIFY2(std::abs(s.joint_angles_rad[1] / kDeg - r[2]) < 0.01,
               qPrintable(QString::number(t)));
      QVERIFY(std::abs(s.hand_m.x() - r[3]) < 1e-4 && std::abs(s.hand_m.y() - r[4]) < 1e-4);
      for (int i = 0; i < 6; ++i) QVERIFY(std::abs(s.muscles[i].activation - r[5 + i]) < 1e-3);
    }
  }

  void staticStiffnessAtU0MatchesReference() {
    HumanArmPlant arm(defaultHumanArmParams());
    const ArmStaticEquilibrium s = arm.staticEquilibrium(kU0, Eigen::Vector2d(0.87, 1.35));
    // arm-model.md §12.5 / §15.2 c: [[491.1, 90.3], [90.3, 86.2]] N/m with J(q_eq)
    const Eigen::Matrix2d K = arm.staticHandStiffness_N_per_m(kU0, s.q_rad);
    QVERIFY(std::abs(K(0, 0) - 491.1) < 0.5 && std::abs(K(0, 1) - 90.3) < 0.5);
    QVERIFY(std::abs(K(1, 1) - 86.2) < 0.5);
    // the plant-independent probe measurement (0.2 N, hold 12 s) agrees to 0.1 N/m (§15.2 c)
    arm.reset(0);
    QVERIFY(settle(arm, kU0, SettleOptions{}).usable());
    const StiffnessResult m = measureStiffness(arm, kU0);
    QVERIFY(m.ok);
    QVERIFY((m.stiffness_N_per_m - K).cwiseAbs().maxCoeff() < 1.0);
    QVERIFY(std::abs(m.eigenvalues_N_per_m[1] - 510.3) < 1.0);
    QVERIFY(std::abs(m.eigenvalues_N_per_m[0] - 67.0) < 0.5);
    QVERIFY(std::abs(m.major_axis_angle_rad / kDeg - 12.0) < 0.5);
  }

  void settledArmHasZeroNetJointTorque() {
    HumanArmPlant arm(defaultHumanArmParams());
    arm.reset(0);
    const Equilibrium e = settle(arm, kU0, SettleOptions{});
    QVERIFY(e.usable());
    Eigen::VectorXd ydot(arm.stateSize());
    ArmMuscleState ms;
    arm.rightHandSide(arm.state(), kU0, Eigen::Vector2d::Zero(), ydot.data(), &ms);
    const Eigen::Vector2d q = arm.state().head<2>();
    const Eigen::Vector2d net =
        ms.muscle_torque_Nm - arm2GravityTorque_Nm(arm.params().skeleton, q) +
        arm2LimitTorque_Nm(arm.params().skeleton, q, Eigen::Vector2d::Zero());
    QVERIFY(net.norm() < 1e-6);
    QVERIFY(ydot.cwiseAbs().maxCoeff() < 1e-6);  // every state at rest, every CE isometric
  }

  void energyIsConservedWithoutMusclesLimitsOrDamping() {
    HumanArmParams p = tightParams();
    p.muscles.clear();
    p.antagonist_pairs.clear();
    p.skeleton.limit_stiffness_Nm_per_rad = 0.0;
    p.skeleton.limit_damping_Nms_per_rad = 0.0;
    HumanArmPlant arm(p);
    Eigen::VectorXd y(4);
    y << 1.2, 0.4, 0.0, 2.0;  // a swing through the hanging posture
    arm.setState(y);
    const double e0 = arm2MechanicalEnergy_J(p.skeleton, y.head<2>(), y.tail<2>());
    double worst = 0.0;
    for (int k = 0; k < 200; ++k) {
      QVERIFY(arm.advance(Eigen::VectorXd(), 0.01).ok());
      const Eigen::VectorXd s = arm.state();
      worst = std::max(worst,
                       std::abs(arm2MechanicalEnergy_J(p.skeleton, s.head<2>(), s.tail<2>()) - e0));
    }
    QVERIFY2(worst < 1e-6 * std::abs(e0) + 1e-7, qPrintable(QString::number(worst)));
  }

  void sameStimulationFromRestIsBitIdentical() {
    HumanArmPlant a(defaultHumanArmParams()), b(defaultHumanArmParams());
    const Eigen::VectorXd u = vec({0.3, 0.2, 0.1, 0.25, 0.4, 0.05});
    a.reset(7);
    b.reset(7);
    settle(a, kU0, SettleOptions{});  // history on a must not matter after reset
    a.reset(7);
    const Equilibrium ea = settle(a, u, SettleOptions{}), eb = settle(b, u, SettleOptions{});
    QCOMPARE(ea.x, eb.x);
    QCOMPARE(a.state(), b.state());
  }

  void solverFailureIsReportedAndStateKept() {
    HumanArmPlant arm(defaultHumanArmParams());
    arm.reset(0);
    // a corrupted CE length makes every right-hand side non-finite: CVODE must give up
    Eigen::VectorXd bad = arm.state();
    bad[4] = std::nan("");
    arm.setState(bad);
    const StepResult r = arm.advance(kU0, 0.5);
    QCOMPARE(r.status, StepStatus::SolverFailed);
    QVERIFY2(QString::fromStdString(r.message).contains("CV_"), r.message.c_str());
    QVERIFY(std::isnan(arm.state()[4]));  // the failed step was not kept as a new state
    QCOMPARE(arm.time_s(), 0.0);
    const Equilibrium e = settle(arm, kU0, SettleOptions{});
    QVERIFY(!e.usable());
    QVERIFY(!e.step.ok());
    // the plant recovers with a reset
    arm.reset(0);
    QVERIFY(settle(arm, kU0, SettleOptions{}).usable());
  }

  void wrongControlCountThrows() {
    HumanArmPlant arm(defaultHumanArmParams());
    QVERIFY_EXCEPTION_THROWN(arm.advance(Eigen::VectorXd::Zero(5), 0.01), std::invalid_argument);
  }

  void invalidMuscleParameterIsRejectedByName() {
    HumanArmParams p = defaultHumanArmParams();
    p.muscles[3].mtu.max_isometric_force_N = -5;
    try {
      HumanArmPlant arm(p);
      QFAIL("no exception");
    } catch (const std::invalid_argument& e) {
      QVERIFY2(QString(e.what()).contains("muscles[3]"), e.what());
      QVERIFY2(QString(e.what()).contains("max_isometric_force_N"), e.what());
    }
  }
};

QTEST_GUILESS_MAIN(TestHumanArmPlant)
#include "test_human_arm_plant.moc"
