// Tests of core/muscle/haeufle_mtu.cpp against shared/reference/muscle-model.md (§3 worked
// examples, §9 reference vectors from the authors' Matlab under Octave, §9.5 unit checks) and
// arm-model.md §9 / §12.3 (generic 2019 set, signed tendon length).
#include <QtTest>
#include <cmath>
#include <functional>
#include <stdexcept>

#include "core/muscle/haeufle_mtu.h"
#include "core/muscle/hatze_activation.h"
#include "tests/core/muscle/test_support.h"

using namespace eq;
using eq::test::msg;
using eq::test::printed;

namespace {

bool nearRel(double x, double ref, double rtol) {
  return std::fabs(x - ref) <= rtol * std::fabs(ref);
}

// q at a trial fiber length for the Hatze steady state gamma = u (muscle-model.md §5)
std::function<double(double)> hatzeSteadyState(const MtuParams& p, double u) {
  const double l_opt = p.optimal_fiber_length_m;
  return [l_opt, u](double l_ce) { return hatzeActivity(HatzeParams{}, u, l_ce, l_opt); };
}

}  // namespace

class TestHaeufleMtu : public QObject {
  Q_OBJECT

 private slots:
  void derivedConstantsMatchAuthorsOctaveValues();
  void genericFlexorConstantsMatchArmModel();
  void invalidParametersThrowNamingTheField();
  void forceLengthIsOneAtOptimum();
  void parallelForceIsTwiceFmaxAtReferenceLength();
  void slackTendonGivesZeroForce();
  void tendonForceIsContinuousWithContinuousSlope();
  void ceForceAtZeroVelocityIsIsometricOnBothBranches();
  void eccentricSlopeIsSeTimesConcentricSlope();
  void workedExamplesMatchIndependentEvaluation();
  void reproducesAuthorsVectors();
  void equilibriumRowsGiveZeroVelocity();
  void isometricLengthFindsInitialStateOfAuthors();
  void isometricLengthIsNegativeForSlackTendon();
  void flexorStaticRowsMatchArmModel_data();
  void flexorStaticRowsMatchArmModel();
  void flexorDynamicRowsMatchArmModel();
  void isometricStepResponseMatchesReference();
};

void TestHaeufleMtu::derivedConstantsMatchAuthorsOctaveValues() {
  // §6: the same formulas in double give Octave's %.17g values bit for bit
  const MtuParams m = haeufleExampleMuscle2014();
  VERIFY_NEAR(m.pee_rest_length_m, 0.082799999999999999, 0.0);
  VERIFY_NEAR(m.pee_stiffness, 8143619.7554184021, 0.0);
  VERIFY_NEAR(m.sde_max_damping_Ns_per_m, 514.49275362318838, 0.0);
  VERIFY_NEAR(m.see_nonlinear_end_length_m, 0.17930999999999997, 0.0);
  VERIFY_NEAR(m.see_exponent, 2.5, 0.0);
  VERIFY_NEAR(m.see_nonlinear_stiffness, 124323976.71089637, 0.0);
  VERIFY_NEAR(m.see_linear_stiffness_N_per_m, 194254.44596443229, 0.0);
  const MtuParams g = haeufleGenericMuscle2019(1420.0, 0.092, 0.182);
  VERIFY_NEAR(g.pee_rest_length_m, 0.087399999999999992, 0.0);
  VERIFY_NEAR(g.pee_stiffness, 6257829.9985881168, 0.0);
  VERIFY_NEAR(g.sde_max_damping_Ns_per_m, 463.04347826086956, 0.0);
  VERIFY_NEAR(g.see_nonlinear_end_length_m, 0.18973499999999999, 0.0);
  VERIFY_NEAR(g.see_nonlinear_stiffness, 107943759.71920751, 0.0);
  VERIFY_NEAR(g.see_linear_stiffness_N_per_m, 183581.12475759536, 0.0);
}

void TestHaeufleMtu::genericFlexorConstantsMatchArmModel() {
  // arm-model.md §9, EF example, to the printed precision
  const MtuParams p = haeufleGenericMuscle2019(1422.0, 0.092, 0.172);
  VERIFY_NEAR(p.pee_stiffness, 6.2666e6, printed(1e2));
  VERIFY_NEAR(p.pee_rest_length_m, 0.08740, printed(1e-5));
  VERIFY_NEAR(p.sde_max_damping_Ns_per_m, 463.70, printed(1e-2));
  VERIFY_NEAR(p.see_nonlinear_end_length_m, 0.17931, printed(1e-5));
  VERIFY_NEAR(p.see_nonlinear_stiffness, 1.2450e8, printed(1e4));
  VERIFY_NEAR(p.see_linear_stiffness_N_per_m, 1.9453e5, printed(1e1));
  VERIFY_NEAR(p.see_transition_force_N, 568.8, printed(1e-1));
}

void TestHaeufleMtu::invalidParametersThrowNamingTheField() {
  struct Case {
    const char* field;
    std::function<void(MtuParams&)> spoil;
  };
  const Case cases[] = {
      {"max_isometric_force_N", [](MtuParams& p) { p.max_isometric_force_N = -5.0; }},
      {"optimal_fiber_length_m", [](MtuParams& p) { p.optimal_fiber_length_m = 0.0; }},
      {"width_ascending", [](MtuParams& p) { p.width_ascending = NAN; }},
      {"hill_b_rel0_per_s", [](MtuParams& p) { p.hill_b_rel0_per_s = INFINITY; }},
      {"eccentric_force_factor", [](MtuParams& p) { p.eccentric_force_factor = 1.0; }},
      {"pee_rest_length_rel", [](MtuParams& p) { p.pee_rest_length_rel = 1.5; }},
      {"sde_min_damping_rel", [](MtuParams& p) { p.sde_min_damping_rel = 1.5; }},
      {"tendon_slack_length_m", [](MtuParams& p) { p.tendon_slack_length_m = -0.172; }},
      {"see_linear_strain", [](MtuParams& p) { p.see_linear_strain = 0.0; }},
  };
  for (const Case& c : cases) {
    MtuParams p = haeufleExampleMuscle2014();
    c.spoil(p);
    try {
      deriveMtuConstants(p);
      QFAIL(qPrintable(QStringLiteral("no throw for ") + QLatin1String(c.field)));
    } catch (const std::invalid_argument& e) {
      const QString what = QString::fromUtf8(e.what());
      QVERIFY2(what.contains(QLatin1String(c.field)) && what.contains(QLatin1String("allowed")),
               qPrintable(what));
    }
  }
  // the message carries the offending value too
  try {
    haeufleGenericMuscle2019(-5.0, 0.092, 0.172);
    QFAIL("negative F_max accepted");
  } catch (const std::invalid_argument& e) {
    QVERIFY2(QString::fromUtf8(e.what()).contains(QLatin1String("= -5 ")), e.what());
  }
}

void TestHaeufleMtu::forceLengthIsOneAtOptimum() {
  const MtuParams p = haeufleExampleMuscle2014();
  QCOMPARE(isometricForceLengthFactor(p, p.optimal_fiber_length_m), 1.0);
  QVERIFY(nearRel(isometricForceLengthFactor(p, 0.5 * p.optimal_fiber_length_m),
                  0.05417954203364482, 1e-15));
  // F_isom stays positive down to l_CE = 0 (§2.1)
  QVERIFY(nearRel(isometricForceLengthFactor(p, 0.0), std::exp(-std::pow(1.0 / 0.35, 3.0)), 1e-14));
}

void TestHaeufleMtu::parallelForceIsTwiceFmaxAtReferenceLength() {
  const MtuParams p = haeufleExampleMuscle2014();
  QVERIFY(nearRel(parallelElasticForce_N(p, 1.35 * p.optimal_fiber_length_m),
                  2.0 * p.max_isometric_force_N, 1e-12));
  QCOMPARE(parallelElasticForce_N(p, p.pee_rest_length_m), 0.0);
  QCOMPARE(parallelElasticForce_N(p, 0.5 * p.pee_rest_length_m), 0.0);
}

void TestHaeufleMtu::slackTendonGivesZeroForce() {
  const MtuParams p = haeufleExampleMuscle2014();
  QCOMPARE(serialElasticForce_N(p, p.tendon_slack_length_m), 0.0);
  QCOMPARE(serialElasticForce_N(p, 0.99 * p.tendon_slack_length_m), 0.0);
  QCOMPARE(serialElasticForce_N(p, -0.01), 0.0);
  // l_CE > l_MTU: signed tendon is slack, the authors' |l_MTU - l_CE| stretches it (§7 item 8)
  const MtuResult s = evaluateMtu(p, 0.3, 0.1, 0.0, 0.5, true);
  QCOMPARE(s.see_force_N, 0.0);
  QVERIFY(std::isfinite(s.fiber_velocity_m_per_s) && std::isfinite(s.mtu_force_N));
  QVERIFY(evaluateMtu(p, 0.3, 0.1, 0.0, 0.5, false).see_force_N > 0.0);
}

void TestHaeufleMtu::tendonForceIsContinuousWithContinuousSlope() {
  const MtuParams p = haeufleExampleMuscle2014();
  const double l = p.see_nonlinear_end_length_m;
  const double below = std::nextafter(l, 0.0);
  QCOMPARE(serialElasticForce_N(p, l), 568.0);
  QVERIFY(nearRel(serialElasticForce_N(p, below), 568.0, 1e-12));
  // analytic slope of the toe at its end equals K_l (nu_SEE = dU_nll / dU_l)
  const double toe_slope = p.see_exponent * p.see_nonlinear_stiffness *
                           std::pow(l - p.tendon_slack_length_m, p.see_exponent - 1.0);
  QVERIFY(nearRel(toe_slope, p.see_linear_stiffness_N_per_m, 1e-12));
  const double h = 1e-8;
  const double left = (serialElasticForce_N(p, l) - serialElasticForce_N(p, l - h)) / h;
  const double right = (serialElasticForce_N(p, l + h) - serialElasticForce_N(p, l)) / h;
  QVERIFY2(nearRel(left, right, 1e-5), qPrintable(msg("slope", left, right)));
}

void TestHaeufleMtu::ceForceAtZeroVelocityIsIsometricOnBothBranches() {
  const MtuParams p = haeufleExampleMuscle2014();
  for (double q : {0.001, 0.2, 1.0})
    for (double rel : {0.6, 1.0, 1.3}) {
      const double l = rel * p.optimal_fiber_length_m;
      const double iso = p.max_isometric_force_N * q * isometricForceLengthFactor(p, l);
      QVERIFY(nearRel(contractileForce_N(p, l, 0.0, q, false), iso, 1e-14));
      QVERIFY(nearRel(contractileForce_N(p, l, 0.0, q, true), iso, 1e-14));
    }
}

void TestHaeufleMtu::eccentricSlopeIsSeTimesConcentricSlope() {
  const MtuParams p = haeufleExampleMuscle2014();
  // central differences of each branch's (smooth) hyperbola at v = 0; h well below the
  // eccentric |B_rel,e l_opt| (~2e-3 m/s at q = 0.01)
  const double h = 1e-7;
  for (double q : {0.01, 0.5, 1.0})
    for (double rel : {0.7, 1.0, 1.2}) {
      const double l = rel * p.optimal_fiber_length_m;
      const double con =
          (contractileForce_N(p, l, h, q, false) - contractileForce_N(p, l, -h, q, false)) /
          (2.0 * h);
      const double ecc =
          (contractileForce_N(p, l, h, q, true) - contractileForce_N(p, l, -h, q, true)) /
          (2.0 * h);
      VERIFY_REL(ecc / con, p.eccentric_slope_factor, 1e-6);
    }
}

void TestHaeufleMtu::workedExamplesMatchIndependentEvaluation() {
  // muscle-model.md §3, worked examples 1 (concentric) and 2 (eccentric), 12 significant digits
  const MtuParams p = haeufleExampleMuscle2014();
  struct Ex {
    double l_mtu, v_mtu, v_ce, f_see, f_ce, f_sde, f_mtu;
    MtuBranch branch;
  };
  const Ex ex[] = {
      {0.26744, -0.2, -0.403351335324, 86.2881185758, 28.092807924, 7.91771843692, 94.2058370127,
       MtuBranch::Concentric},
      {0.2726, 0.2, 0.0114922673636, 818.588235294, 812.87984146, 60.404635255, 878.992870549,
       MtuBranch::Eccentric},
  };
  for (const Ex& e : ex) {
    const MtuResult r = evaluateMtu(p, 0.092, e.l_mtu, e.v_mtu, 0.5, false);
    QVERIFY(r.branch == e.branch);
    QCOMPARE(r.isometric_factor, 1.0);
    VERIFY_REL(r.fiber_velocity_m_per_s, e.v_ce, 2e-11);
    VERIFY_REL(r.see_force_N, e.f_see, 1e-11);
    VERIFY_REL(r.ce_force_N, e.f_ce, 1e-11);
    VERIFY_REL(r.sde_force_N, e.f_sde, 1e-11);
    VERIFY_REL(r.mtu_force_N, e.f_mtu, 1e-11);
  }
  VERIFY_REL(evaluateMtu(p, 0.092, 0.26744, -0.2, 0.5, false).pee_force_N, 66.1130290887, 1e-11);
}

void TestHaeufleMtu::reproducesAuthorsVectors() {
  // muscle-model.md §9.1 / §9.4: every row, authors' |l_MTU - l_CE| mode
  const test::ReferenceCsv csv = test::readReferenceCsv(QStringLiteral("haeufle_vectors.csv"));
  QVERIFY2(csv.error.isEmpty(), qPrintable(csv.error));
  QCOMPARE(csv.rows.size(), 1584);
  const MtuParams p = haeufleExampleMuscle2014();
  struct Col {
    const char* name;
    double atol;
    double MtuResult::*field;
    test::DeviationStat stat;
  };
  Col cols[] = {{"dlCE", 1e-11, &MtuResult::fiber_velocity_m_per_s, {}},
                {"F_MTU", 1e-8, &MtuResult::mtu_force_N, {}},
                {"F_SEE", 1e-8, &MtuResult::see_force_N, {}},
                {"F_PEE", 1e-8, &MtuResult::pee_force_N, {}},
                {"F_isom", 1e-14, &MtuResult::isometric_factor, {}},
                {"F_CE", 1e-8, &MtuResult::ce_force_N, {}},
                {"F_SDE", 1e-8, &MtuResult::sde_force_N, {}}};
  const int id = csv.column("case_id"), grp = csv.column("group"), br = csv.column("branch");
  const int iq = csv.column("q"), il = csv.column("lCE"), im = csv.column("lMTU"),
            iv = csv.column("dlMTU");
  QStringList failures;
  int branch_checked = 0;
  for (int row = 0; row < csv.rows.size(); ++row) {
    const MtuResult r = evaluateMtu(p, csv.number(row, il), csv.number(row, im),
                                    csv.number(row, iv), csv.number(row, iq), false);
    const QString where = QStringLiteral("case %1 (%2)").arg(csv.text(row, id), csv.text(row, grp));
    for (Col& c : cols) {
      const double ref = csv.number(row, csv.column(c.name));
      if (!c.stat.add(r.*c.field, ref, c.atol, 1e-9, row))
        failures << where + QStringLiteral(" column ") + QLatin1String(c.name) +
                        QStringLiteral(": ") + msg("", r.*c.field, ref);
    }
    const double v_ref = csv.number(row, csv.column("dlCE"));
    if (std::fabs(v_ref) >= 1e-12) {
      ++branch_checked;
      const QString want = csv.text(row, br);
      const QString got = r.branch == MtuBranch::Eccentric    ? QStringLiteral("ecc")
                          : r.branch == MtuBranch::Concentric ? QStringLiteral("con")
                                                              : QStringLiteral("noroot");
      if (got != want) failures << where + QStringLiteral(" column branch: ") + got + "/" + want;
    }
  }
  for (const Col& c : cols)
    qInfo("%-6s worst |dev|/tol = %.3g (|dev| = %.3g) at case %s", c.name, c.stat.worst_ratio,
          c.stat.worst_abs, qPrintable(csv.text(c.stat.worst_row, id)));
  qInfo("branch compared in %d rows", branch_checked);
  QVERIFY2(failures.isEmpty(),
           qPrintable(QStringLiteral("%1 mismatches, first: ").arg(failures.size()) +
                      failures.mid(0, 10).join(QStringLiteral("; "))));
}

void TestHaeufleMtu::equilibriumRowsGiveZeroVelocity() {
  // §9.5: grid_equil rows with dlMTU = 0 are isometric equilibria
  const test::ReferenceCsv csv = test::readReferenceCsv(QStringLiteral("haeufle_vectors.csv"));
  QVERIFY2(csv.error.isEmpty(), qPrintable(csv.error));
  const MtuParams p = haeufleExampleMuscle2014();
  int n = 0;
  for (int row = 0; row < csv.rows.size(); ++row) {
    if (csv.text(row, csv.column("group")) != QLatin1String("grid_equil") ||
        csv.number(row, csv.column("dlMTU")) != 0.0)
      continue;
    ++n;
    const MtuResult r =
        evaluateMtu(p, csv.number(row, csv.column("lCE")), csv.number(row, csv.column("lMTU")), 0.0,
                    csv.number(row, csv.column("q")), false);
    QVERIFY2(std::fabs(r.fiber_velocity_m_per_s) < 1e-12,
             qPrintable(QStringLiteral("case ") + csv.text(row, 0) +
                        msg(" dlCE", r.fiber_velocity_m_per_s, 0.0)));
  }
  QCOMPARE(n, 63);
}

void TestHaeufleMtu::isometricLengthFindsInitialStateOfAuthors() {
  // §9.3: equilibrium at l_MTU = 0.264 m with Hatze q(gamma = 0) = q0
  const MtuParams p = haeufleExampleMuscle2014();
  int evaluations = 0;
  const auto q_of_l = hatzeSteadyState(p, 0.0);
  const double l = isometricFiberLength_m(p, 0.264, [&](double l_ce) {
    ++evaluations;
    return q_of_l(l_ce);
  });
  VERIFY_NEAR(l, 0.089536899628801389, 1e-12);
  qInfo("isometric solve: %d residual evaluations", evaluations);
  QVERIFY2(evaluations <= 40, qPrintable(QString::number(evaluations)));
  // the residual at the root is a tendon stiffness times ~1e-13 m at most
  for (double q : {0.001, 0.3, 1.0})
    for (double l_mtu : {0.18, 0.264, 0.30, 0.36}) {
      evaluations = 0;
      const double lc = isometricFiberLength_m(p, l_mtu, [&](double) {
        ++evaluations;
        return q;
      });
      const double r = serialElasticForce_N(p, l_mtu - lc) - parallelElasticForce_N(p, lc) -
                       p.max_isometric_force_N * q * isometricForceLengthFactor(p, lc);
      QVERIFY(lc > 0.0 && evaluations <= 40);
      VERIFY_NEAR(r, 0.0, 1e-6);
    }
}

void TestHaeufleMtu::isometricLengthIsNegativeForSlackTendon() {
  const MtuParams p = haeufleExampleMuscle2014();
  const auto q = hatzeSteadyState(p, 1.0);
  QVERIFY(isometricFiberLength_m(p, p.tendon_slack_length_m, q) < 0.0);
  QVERIFY(isometricFiberLength_m(p, 0.1, q) < 0.0);
  // 1 nm of tendon stretch carries ~1e-14 N, less than the CE force even at l_CE -> 0
  QVERIFY(isometricFiberLength_m(p, p.tendon_slack_length_m + 1e-9, q) < 0.0);
  QVERIFY(isometricFiberLength_m(p, p.tendon_slack_length_m + 1e-3, q) > 0.0);
}

void TestHaeufleMtu::flexorStaticRowsMatchArmModel_data() {
  // arm-model.md §12.3: EF, generic set, Hatze steady state gamma = u, signed tendon
  QTest::addColumn<double>("l_mtu");
  QTest::addColumn<double>("gamma");
  QTest::addColumn<double>("l_ce");
  QTest::addColumn<double>("l_rel");
  QTest::addColumn<double>("a");
  QTest::addColumn<double>("f_mtu");
  QTest::newRow("0.264 m, gamma 1") << 0.264 << 1.0 << 0.08049 << 0.8749 << 0.9952 << 1385.17;
  QTest::newRow("0.264 m, gamma 0.1") << 0.264 << 0.1 << 0.08622 << 0.9371 << 0.2232 << 316.56;
  QTest::newRow("0.264 m, gamma 0") << 0.264 << 0.0 << 0.09052 << 0.9839 << 0.0050 << 10.51;
  QTest::newRow("0.274 m, gamma 0") << 0.274 << 0.0 << 0.09853 << 1.0709 << 0.0050 << 88.52;
  QTest::newRow("0.254 m, gamma 1") << 0.254 << 1.0 << 0.07122 << 0.7742 << 0.9921 << 1243.23;
}

void TestHaeufleMtu::flexorStaticRowsMatchArmModel() {
  QFETCH(double, l_mtu);
  QFETCH(double, gamma);
  QFETCH(double, l_ce);
  QFETCH(double, l_rel);
  QFETCH(double, a);
  QFETCH(double, f_mtu);
  const MtuParams p = haeufleGenericMuscle2019(1422.0, 0.092, 0.172);
  const double l = isometricFiberLength_m(p, l_mtu, hatzeSteadyState(p, gamma));
  const double q = hatzeActivity(HatzeParams{}, gamma, l, p.optimal_fiber_length_m);
  const MtuResult m = evaluateMtu(p, l, l_mtu, 0.0, q, true);
  VERIFY_NEAR(l, l_ce, printed(1e-5));
  VERIFY_NEAR(l / p.optimal_fiber_length_m, l_rel, printed(1e-4));
  VERIFY_NEAR(q, a, printed(1e-4));
  VERIFY_NEAR(m.mtu_force_N, f_mtu, printed(1e-2));
  VERIFY_NEAR(m.fiber_velocity_m_per_s, 0.0, 1e-9);
}

void TestHaeufleMtu::flexorDynamicRowsMatchArmModel() {
  // arm-model.md §12.3, EF dynamics rows (signed tendon)
  const MtuParams p = haeufleGenericMuscle2019(1422.0, 0.092, 0.172);
  const HatzeParams h;
  struct Dyn {
    double l_ce, gamma, l_mtu, v_mtu, v_ce, f_mtu;
  };
  const Dyn dyn[] = {{0.092, 1.0, 0.2708, 0.0, -0.21418, 511.05},
                     {0.092, 1.0, 0.2708, -0.1, -0.22255, 494.87},
                     {0.092, 1.0, 0.2708, 0.1, -0.20565, 528.26},
                     {0.085, 0.2, 0.262, 0.05, -0.23491, 243.83}};
  for (const Dyn& d : dyn) {
    const double a = hatzeActivity(h, d.gamma, d.l_ce, p.optimal_fiber_length_m);
    const MtuResult m = evaluateMtu(p, d.l_ce, d.l_mtu, d.v_mtu, a, true);
    VERIFY_NEAR(m.fiber_velocity_m_per_s, d.v_ce, printed(1e-5));
    VERIFY_NEAR(m.mtu_force_N, d.f_mtu, printed(1e-2));
  }
  VERIFY_NEAR(serialElasticForce_N(p, 0.2708 - 0.092), 474.72, printed(1e-2));
  VERIFY_NEAR(hatzeActivity(h, 1.0, 0.092, 0.092), 0.9974, printed(1e-4));
  VERIFY_NEAR(hatzeActivity(h, 0.2, 0.085, 0.092), 0.6801, printed(1e-4));
}

void TestHaeufleMtu::isometricStepResponseMatchesReference() {
  // §9.3: mus01 + Hatze, l_MTU = 0.264 m fixed, u = 1 from gamma = 0; classical RK4, dt = 1e-5 s
  const test::ReferenceCsv csv =
      test::readReferenceCsv(QStringLiteral("haeufle_isometric_step.csv"));
  QVERIFY2(csv.error.isEmpty(), qPrintable(csv.error));
  QCOMPARE(csv.rows.size(), 501);
  const MtuParams p = haeufleExampleMuscle2014();
  const HatzeParams h;
  const double l_mtu = 0.264, u = 1.0, dt = 1e-5, l_opt = p.optimal_fiber_length_m;
  const int steps_per_row = 100;
  auto rhs = [&](double l, double g, double& dl, double& dg) {
    dl = evaluateMtu(p, l, l_mtu, 0.0, hatzeActivity(h, g, l, l_opt), false).fiber_velocity_m_per_s;
    dg = hatzeCalciumRate_per_s(h, u, g);
  };
  double l = isometricFiberLength_m(p, l_mtu, hatzeSteadyState(p, 0.0)), g = 0.0;
  test::DeviationStat st_l, st_g, st_q, st_f;
  QStringList failures;
  for (int row = 0; row < csv.rows.size(); ++row) {
    if (row > 0)
      for (int s = 0; s < steps_per_row; ++s) {
        double k1l, k1g, k2l, k2g, k3l, k3g, k4l, k4g;
        rhs(l, g, k1l, k1g);
        rhs(l + 0.5 * dt * k1l, g + 0.5 * dt * k1g, k2l, k2g);
        rhs(l + 0.5 * dt * k2l, g + 0.5 * dt * k2g, k3l, k3g);
        rhs(l + dt * k3l, g + dt * k3g, k4l, k4g);
        l += dt / 6.0 * (k1l + 2.0 * k2l + 2.0 * k3l + k4l);
        g += dt / 6.0 * (k1g + 2.0 * k2g + 2.0 * k3g + k4g);
      }
    const double q = hatzeActivity(h, g, l, l_opt);
    const double f = evaluateMtu(p, l, l_mtu, 0.0, q, false).mtu_force_N;
    const QString t = csv.text(row, csv.column("t"));
    // §9.4 step tolerances (absolute)
    if (!st_l.add(l, csv.number(row, csv.column("lCE")), 1e-8, 0.0, row))
      failures << "lCE at t=" + t;
    if (!st_g.add(g, csv.number(row, csv.column("gamma")), 1e-9, 0.0, row))
      failures << "gamma at t=" + t;
    if (!st_q.add(q, csv.number(row, csv.column("q")), 1e-7, 0.0, row)) failures << "q at t=" + t;
    if (!st_f.add(f, csv.number(row, csv.column("F_MTU")), 1e-2, 0.0, row))
      failures << "F_MTU at t=" + t;
    // gamma has the closed form 1 - e^(-m t) for u = 1 (§4)
    if (std::fabs(g - (1.0 - std::exp(-h.rate_per_s * csv.number(row, 0)))) > 1e-12)
      failures << "closed-form gamma at t=" + t;
  }
  qInfo("step worst |dev|: lCE %.3g m, gamma %.3g, q %.3g, F_MTU %.3g N", st_l.worst_abs,
        st_g.worst_abs, st_q.worst_abs, st_f.worst_abs);
  QVERIFY2(failures.isEmpty(), qPrintable(failures.mid(0, 10).join(QStringLiteral("; "))));
}

QTEST_GUILESS_MAIN(TestHaeufleMtu)
#include "test_haeufle_mtu.moc"
