// Dynamics against independent oracles: the Euler-Lagrange equations applied numerically to the
// body-by-body energies, the paper's K (eq. 39), physical identities and round trips.
#include "cpmsim/dynamics/dynamics.hpp"

#include <cmath>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "cpmsim/error.hpp"
#include "test_util.hpp"

namespace cpmsim {
namespace {

struct Energies {
  const Model& model;
  double T(const Eigen::Vector3d& q, const Eigen::Vector3d& qd) const {
    KinematicsData kin;
    inverse_kinematics(model, q, kin);
    return kinetic_energy(model, kin, q, qd);
  }
  double V(const Eigen::Vector3d& q) const {
    KinematicsData kin;
    inverse_kinematics(model, q, kin);
    return potential_energy(model, kin, q);
  }
  // dT/dq_dot: T is quadratic in q_dot, so a central difference of any step is exact up to
  // rounding.
  Eigen::Vector3d dT_dqd(const Eigen::Vector3d& q, const Eigen::Vector3d& qd) const {
    Eigen::Vector3d g;
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector3d s = Eigen::Vector3d::Unit(j);
      g[j] = (T(q, qd + s) - T(q, qd - s)) / 2.0;
    }
    return g;
  }
};

TEST(Dynamics, KineticEnergyIsHalfQdMQd) {
  std::mt19937 rng(1);
  for (int k = 0; k < 8; ++k) {
    const Model model = test::model_with_posture(k);
    for (const Eigen::Vector3d& q : test::random_reachable_points(model, 30, 10 + k, 0.02)) {
      const Eigen::Vector3d qd = test::random_vector(rng, 1.0);
      DynamicsData d;
      ASSERT_EQ(compute_dynamics(model, q, qd, d), KinematicsStatus::ok);
      const double T = kinetic_energy(model, d.kin, q, qd);
      EXPECT_NEAR(T, 0.5 * qd.dot(d.terms.M * qd), 1e-12 * T);
      // The paper's eq. 18: A |q_dot|^2 + B |th_dot_1|^2.
      const Eigen::Vector3d th1d = d.kin.Gamma * qd;
      EXPECT_NEAR(T, model.A() * qd.squaredNorm() + model.B() * th1d.squaredNorm(), 1e-12 * T);
    }
  }
}

TEST(Dynamics, InertiaSymmetricPositiveDefiniteOverWorkspace) {
  for (int k = 0; k < 8; ++k) {
    const Model model = test::model_with_posture(k);
    const auto points = test::random_reachable_points(model, 200, 20 + k, 0.0);
    ASSERT_GE(points.size(), 100u);
    for (const Eigen::Vector3d& q : points) {
      DynamicsData d;
      ASSERT_EQ(compute_dynamics(model, q, Eigen::Vector3d::Zero(), d), KinematicsStatus::ok);
      const Eigen::Matrix3d& M = d.terms.M;
      EXPECT_LT((M - M.transpose()).norm(), 1e-12 * M.norm());
      const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(M).eigenvalues();
      // M = 2A I + (PSD): every eigenvalue is at least 2A = m1 + 2 m2 + m3 + m4.
      EXPECT_GE(ev.minCoeff(), (1.892994 + 2 * 0.695528 + 0.2 + 0.3) * (1 - 1e-12));
    }
  }
}

// K = dV/dq: central differences of the body-by-body potential, h = 1e-6 m, for the paper's
// gravity and for an arbitrary direction.
TEST(Dynamics, GravityIsGradientOfPotential) {
  const double h = 1e-6;
  for (const Eigen::Vector3d& g : {Eigen::Vector3d(0, 0, 9.81), Eigen::Vector3d(1.5, -4.0, 8.0),
                                  Eigen::Vector3d(0, 0, -9.81)}) {
    for (int k = 0; k < 8; ++k) {
      RobotParams p;
      p.gravity = g;
      const Model model = test::model_with_posture(k, p);
      const Energies en{model};
      for (const Eigen::Vector3d& q : test::random_reachable_points(model, 20, 30 + k, 0.05)) {
        KinematicsData kin;
        inverse_kinematics(model, q, kin);
        const Eigen::Vector3d K = gravity_terms(model, kin);
        Eigen::Vector3d fd;
        for (int j = 0; j < 3; ++j) {
          const Eigen::Vector3d dq = h * Eigen::Vector3d::Unit(j);
          fd[j] = (en.V(q + dq) - en.V(q - dq)) / (2 * h);
        }
        EXPECT_LT((K - fd).norm(), 1e-6 * (1.0 + K.norm()));
      }
    }
  }
}

// The paper's K(q) = -(0, 0, E) + C Gamma^T (-cos th_11, sin th_21, 0), constants from Table 2.
TEST(Dynamics, GravityEqualsThePapersK) {
  const double m1 = 1.892994, m2 = 0.695528, m3 = 0.2, m4 = 0.3, g = 9.81, L1 = 0.5;
  const double C = (m1 + m2) * g * L1 / 2, E = (m1 + 2 * m2 + m3 + m4) * g;
  for (int k = 0; k < 8; ++k) {
    const Model model = test::model_with_posture(k);
    EXPECT_NEAR(model.paper_C(), C, 1e-12);
    EXPECT_NEAR(model.paper_E(), E, 1e-12);
    for (const Eigen::Vector3d& q : test::random_reachable_points(model, 20, 40 + k, 0.02)) {
      KinematicsData kin;
      inverse_kinematics(model, q, kin);
      const PassiveAngles a = passive_angles(kin);
      const Eigen::Vector3d expected =
          -Eigen::Vector3d(0, 0, E) +
          C * kin.Gamma.transpose() * Eigen::Vector3d(-std::cos(a.theta1[0]), std::sin(a.theta1[1]), 0);
      EXPECT_LT((gravity_terms(model, kin) - expected).norm(), 1e-11 * expected.norm());
    }
  }
}

// Five-point central difference of f at 0, error O(h^4).
template <class F>
auto diff5(F f, double h) {
  using R = std::decay_t<decltype(f(0.0))>;  // evaluate now: no Eigen expression of temporaries
  const R r = ((f(-2 * h) - f(2 * h)) + 8.0 * (f(h) - f(-h))) / (12.0 * h);
  return r;
}

// The whole of eq. 39 against Euler-Lagrange on L = T - V, with T and V summed body by body:
// F = d/dt(dT/dq_dot) - dT/dq + dV/dq along q(t) = q0 + v t + a t^2 / 2 at t = 0. Five-point
// differences (ht = 1e-4 s, hq = 1e-5 m) keep truncation below 1e-8 of F even where Gamma is
// steep; rounding stays near eps |T| / hq. Points keep |sin(th_i1 - th_i2)| >= 0.3: closer to a
// singularity the forces vary on sub-millimetre scales and the differences, not the model,
// lose accuracy (the other finite-difference tests go down to 0.05).
TEST(Dynamics, EquationOfMotionMatchesEulerLagrange) {
  std::mt19937 rng(2);
  const double ht = 1e-4, hq = 1e-5;
  for (int k = 0; k < 8; ++k) {
    RobotParams p;
    p.gravity = Eigen::Vector3d(0.7, -1.3, 9.81);
    const Model model = test::model_with_posture(k, p);
    const Energies en{model};
    for (const Eigen::Vector3d& q : test::random_reachable_points(model, 15, 50 + k, 0.3)) {
      const Eigen::Vector3d v = test::random_vector(rng, 0.6);
      const Eigen::Vector3d a = test::random_vector(rng, 3.0);
      const Eigen::Vector3d ddt = diff5(
          [&](double t) {
            return Eigen::Vector3d(en.dT_dqd(q + v * t + 0.5 * a * t * t, v + a * t));
          },
          ht);
      Eigen::Vector3d dTdq, dVdq;
      for (int j = 0; j < 3; ++j) {
        const Eigen::Vector3d e = Eigen::Vector3d::Unit(j);
        dTdq[j] = diff5([&](double s) { return en.T(q + s * e, v); }, hq);
        dVdq[j] = diff5([&](double s) { return en.V(q + s * e); }, hq);
      }
      const Eigen::Vector3d expected = ddt - dTdq + dVdq;
      DynamicsData d;
      Eigen::Vector3d F;
      ASSERT_EQ(inverse_dynamics(model, q, v, a, d, F), KinematicsStatus::ok);
      EXPECT_LT((F - expected).norm(), 1e-7 * (1.0 + expected.norm()))
          << "posture " << k << " q = " << q.transpose();
    }
  }
}

// M_dot - 2G is skew-symmetric (Lewis et al.), with M_dot from central differences of M along
// q_dot and G the analytic matrix.
TEST(Dynamics, MdotMinusTwoGIsSkewSymmetric) {
  std::mt19937 rng(3);
  const double h = 1e-6;
  for (int k = 0; k < 8; ++k) {
    const Model model = test::model_with_posture(k);
    for (const Eigen::Vector3d& q : test::random_reachable_points(model, 30, 60 + k, 0.05)) {
      const Eigen::Vector3d qd = test::random_vector(rng, 0.8);
      DynamicsData d, dp, dm;
      compute_dynamics(model, q, qd, d);
      compute_dynamics(model, q + h * qd, qd, dp);
      compute_dynamics(model, q - h * qd, qd, dm);
      const Eigen::Matrix3d Mdot = (dp.terms.M - dm.terms.M) / (2 * h);
      const Eigen::Matrix3d G = coriolis_matrix(model, d.kin, qd);
      const Eigen::Matrix3d W = Mdot - 2 * G;
      EXPECT_LT((W + W.transpose()).norm(), 1e-6 * (1.0 + Mdot.norm() + G.norm()));
      EXPECT_LT((G * qd - d.terms.Gqd).norm(), 1e-12 * (1.0 + d.terms.Gqd.norm()));
    }
  }
}

TEST(Dynamics, ForwardThenInverseRoundTrip) {
  std::mt19937 rng(4);
  for (int k = 0; k < 8; ++k) {
    const Model model = test::model_with_posture(k);
    for (const Eigen::Vector3d& q : test::random_reachable_points(model, 30, 70 + k, 0.02)) {
      const Eigen::Vector3d qd = test::random_vector(rng, 0.8);
      const Eigen::Vector3d F = test::random_vector(rng, 120.0);
      DynamicsData d;
      Eigen::Vector3d qdd, F2;
      ASSERT_EQ(forward_dynamics(model, q, qd, F, d, qdd), KinematicsStatus::ok);
      ASSERT_EQ(inverse_dynamics(model, q, qd, qdd, d, F2), KinematicsStatus::ok);
      EXPECT_LT((F2 - F).norm(), 1e-9 * F.norm());
    }
  }
}

TEST(Dynamics, UnreachableStateIsReportedNotThrown) {
  const Model model;
  DynamicsData d;
  Eigen::Vector3d qdd;
  EXPECT_EQ(forward_dynamics(model, {5, 5, 5}, {0, 0, 0}, {0, 0, 0}, d, qdd),
            KinematicsStatus::unreachable);
}

// The closed-form solve (adjugate of M) against Eigen's pivoting LU on the model's own M, at
// random states across the workspace and 8 postures, down to the singularity margin.
TEST(Dynamics, ForwardSolveMatchesPivotingLu) {
  for (int posture = 0; posture < 8; ++posture) {
    RobotParams p;
    p.posture = posture_from_index(posture);
    const Model model(p);
    int k = 0;
    for (const Eigen::Vector3d& q : test::random_reachable_points(model, 40, 100 + posture, 0.01)) {
      const Eigen::Vector3d qd(0.3 * std::sin(k), -0.2 * std::cos(2.0 * k), 0.25);
      const Eigen::Vector3d force(40.0 * std::cos(k), -15.0, 60.0 * std::sin(3.0 * k));
      ++k;
      DynamicsData d;
      ASSERT_EQ(compute_dynamics(model, q, qd, d), KinematicsStatus::ok);
      Eigen::Vector3d qdd;
      ASSERT_TRUE(forward_dynamics_from_terms(d.terms, force, qdd));
      const Eigen::Vector3d rhs = force - d.terms.Gqd - d.terms.K;
      const Eigen::Vector3d lu = d.terms.M.fullPivLu().solve(rhs);
      // Both backward stable: they agree to the condition number times the rounding unit.
      const double cond = d.terms.M.norm() * d.terms.M.inverse().norm();
      EXPECT_LE((qdd - lu).norm(), 1e-14 * cond * lu.norm() + 1e-14) << q.transpose();
      EXPECT_LE((d.terms.M * qdd - rhs).norm(), 1e-12 * (d.terms.M.norm() * qdd.norm() + rhs.norm()));
    }
  }
}

TEST(Dynamics, ForwardSolveRefusesAnIndefiniteOrNonFiniteM) {
  DynamicsTerms t;
  Eigen::Vector3d qdd(7.0, 8.0, 9.0);
  const Eigen::Vector3d f(1.0, 2.0, 3.0);
  t.M = Eigen::Vector3d(1.0, -1.0, 1.0).asDiagonal();  // indefinite, det < 0
  EXPECT_FALSE(forward_dynamics_from_terms(t, f, qdd));
  t.M = Eigen::Vector3d(-1.0, -1.0, 1.0).asDiagonal();  // det > 0 but not positive definite
  EXPECT_FALSE(forward_dynamics_from_terms(t, f, qdd));
  t.M = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();  // det > 0, m00 > 0, 2x2 minor < 0
  EXPECT_FALSE(forward_dynamics_from_terms(t, f, qdd));
  t.M.setIdentity();
  t.M(1, 1) = std::nan("");
  EXPECT_FALSE(forward_dynamics_from_terms(t, f, qdd));
  EXPECT_EQ(qdd, Eigen::Vector3d(7.0, 8.0, 9.0));  // untouched on failure
  t.M = Eigen::Vector3d(2.0, 4.0, 8.0).asDiagonal();
  ASSERT_TRUE(forward_dynamics_from_terms(t, f, qdd));
  EXPECT_EQ(qdd, Eigen::Vector3d(0.5, 0.5, 0.375));
}

// Gamma's structure, used by the sparse products: limb i's row is zero in column i, and the
// products over the six entries equal the dense ones.
TEST(Dynamics, SparseTermsEqualDenseProducts) {
  const Model model;
  for (const Eigen::Vector3d& q : test::random_reachable_points(model, 30, 77, 0.01)) {
    const Eigen::Vector3d qd(0.1, -0.3, 0.2);
    DynamicsData d;
    ASSERT_EQ(compute_dynamics(model, q, qd, d), KinematicsStatus::ok);
    const Eigen::Matrix3d& G = d.kin.Gamma;
    EXPECT_EQ(G(0, 0), 0.0);
    EXPECT_EQ(G(1, 1), 0.0);
    EXPECT_EQ(G(2, 2), 0.0);
    const Eigen::Matrix3d M = 2.0 * model.A() * Eigen::Matrix3d::Identity() +
                              2.0 * model.B() * G.transpose() * G;
    EXPECT_LE((d.terms.M - M).norm(), 1e-13 * M.norm());
    const Eigen::Vector3d Gqd = 2.0 * model.B() * G.transpose() * gamma_dot_times_qd(model, d.kin, qd);
    EXPECT_LE((d.terms.Gqd - Gqd).norm(), 1e-13 * (Gqd.norm() + 1.0));
  }
}

// A model given by base parameters (RobotParams::base) with the values its masses imply is the
// masses' model: the same M, G q_dot and K at every state, every posture, any gravity.
TEST(BaseParameterModel, EqualsTheModelOfTheMassesItComesFrom) {
  std::mt19937 rng(5);
  RobotParams heavy;
  heavy.m4 = 1.3;
  RobotParams odd;
  odd.m1 = 2.5;
  odd.m2 = 0.4;
  odd.m3 = 0.7;
  for (RobotParams masses : {RobotParams{}, heavy, odd}) {
    for (const Eigen::Vector3d& g : {Eigen::Vector3d(0, 0, 9.81), Eigen::Vector3d(1.5, -4.0, 8.0),
                                    Eigen::Vector3d(0, -9.81, 0)}) {
      for (int k : {0, 3, 6}) {
        masses.gravity = g;
        const Model from_masses = test::model_with_posture(k, masses);
        RobotParams base = masses;
        // The formulas of PAPER-NOTES, written out (not base_parameters_of).
        const double m1 = masses.m1, m2 = masses.m2, m3 = masses.m3, m4 = masses.m4;
        base.base = DynamicBaseParameters{(m1 + 2 * m2 + m3 + m4) / 2, (m1 / 6 + m2 / 4) * 0.25,
                                          (m1 + m2) * g.norm() * 0.5 / 2,
                                          (m1 + 2 * m2 + m3 + m4) * g.norm()};
        base.m1 = base.m2 = base.m3 = base.m4 = 123.0;  // ignored with base parameters
        const Model from_base = test::model_with_posture(k, base);
        EXPECT_TRUE(from_base.from_base_parameters());
        EXPECT_NEAR(from_base.C(), from_masses.C(), 1e-14 * from_masses.C());
        EXPECT_NEAR(from_base.E(), from_masses.E(), 1e-14 * from_masses.E());
        EXPECT_NEAR(from_base.paper_E(), from_masses.paper_E(), 1e-13 * from_masses.E());
        for (const Eigen::Vector3d& q : test::random_reachable_points(from_masses, 20, 50 + k, 0.02)) {
          const Eigen::Vector3d qd = test::random_vector(rng, 1.0);
          DynamicsData a, b;
          ASSERT_EQ(compute_dynamics(from_masses, q, qd, a), KinematicsStatus::ok);
          ASSERT_EQ(compute_dynamics(from_base, q, qd, b), KinematicsStatus::ok);
          EXPECT_LE((a.terms.M - b.terms.M).norm(), 1e-13 * a.terms.M.norm());
          EXPECT_LE((a.terms.Gqd - b.terms.Gqd).norm(), 1e-13 * (a.terms.Gqd.norm() + 1.0));
          EXPECT_LE((a.terms.K - b.terms.K).norm(), 1e-13 * a.terms.K.norm());
          EXPECT_NEAR(kinetic_energy(from_base, b.kin, q, qd), kinetic_energy(from_masses, a.kin, q, qd),
                      1e-12 * (1.0 + kinetic_energy(from_masses, a.kin, q, qd)));
        }
      }
    }
  }
}

// Independent base parameters (E is not 2A |g|, nor C the masses' moment): K is the gradient of
// the base model's potential, by central differences (h = 1e-6 m, truncation O(h^2)), and only
// the direction of gravity counts.
TEST(BaseParameterModel, GravityIsGradientOfItsPotentialAndUsesOnlyTheDirection) {
  const double h = 1e-6;
  for (const Eigen::Vector3d& g : {Eigen::Vector3d(0, 0, 1.0), Eigen::Vector3d(3.0, -8.0, 16.0),
                                  Eigen::Vector3d(0, 0, -9.81)}) {
    RobotParams p;
    p.gravity = g;
    p.base = DynamicBaseParameters{2.1, 0.09, 7.5, 61.0};
    RobotParams scaled = p;
    scaled.gravity = 9.81 * g;  // same direction, another magnitude
    for (int k = 0; k < 8; ++k) {
      const Model model = test::model_with_posture(k, p);
      const Model model_scaled = test::model_with_posture(k, scaled);
      const Energies en{model};
      for (const Eigen::Vector3d& q : test::random_reachable_points(model, 15, 60 + k, 0.05)) {
        KinematicsData kin;
        inverse_kinematics(model, q, kin);
        const Eigen::Vector3d K = gravity_terms(model, kin);
        Eigen::Vector3d fd;
        for (int j = 0; j < 3; ++j) {
          const Eigen::Vector3d dq = h * Eigen::Vector3d::Unit(j);
          fd[j] = (en.V(q + dq) - en.V(q - dq)) / (2 * h);
        }
        EXPECT_LT((K - fd).norm(), 1e-6 * (1.0 + K.norm()));
        EXPECT_LT((gravity_terms(model_scaled, kin) - K).norm(), 1e-13 * K.norm());
        // The constant part is -E g_hat.
        EXPECT_LT((model.constant_gravity_force() + 61.0 * g.normalized()).norm(), 1e-13 * 61.0);
      }
    }
  }
}

TEST(BaseParameterModel, BadBaseParametersNameTheKey) {
  const auto key_of = [](const RobotParams& p) -> std::string {
    try {
      const Model m(p);
    } catch (const InputError& e) {
      return e.key();
    }
    return "<no throw>";
  };
  const auto with = [](double A, double B, double C, double E) {
    RobotParams p;
    p.base = DynamicBaseParameters{A, B, C, E};
    return p;
  };
  EXPECT_EQ(key_of(with(0.0, 0.1, 1, 1)), "robot.A");
  EXPECT_EQ(key_of(with(-1.0, 0.1, 1, 1)), "robot.A");
  EXPECT_EQ(key_of(with(1.0, std::nan(""), 1, 1)), "robot.B");
  EXPECT_EQ(key_of(with(1.0, 0.0, 1, 1)), "robot.B");
  EXPECT_EQ(key_of(with(1.0, 0.1, INFINITY, 1)), "robot.C");
  EXPECT_EQ(key_of(with(1.0, 0.1, 1, std::nan(""))), "robot.E");
  EXPECT_EQ(key_of(with(1e308, 0.1, 1, 1)), "robot.A");  // 2A overflows
  RobotParams zero_g = with(1.0, 0.1, 1.0, 0.0);
  zero_g.gravity.setZero();
  EXPECT_EQ(key_of(zero_g), "robot.gravity");
  zero_g.base->C = 0.0;
  EXPECT_EQ(key_of(zero_g), "<no throw>");  // no weight at all: K = 0
  const Model weightless(zero_g);
  KinematicsData kin;
  ASSERT_EQ(inverse_kinematics(weightless, {0.6, 0.425, 0.3}, kin), KinematicsStatus::ok);
  EXPECT_EQ(gravity_terms(weightless, kin), Eigen::Vector3d::Zero());
  RobotParams fr;
  fr.viscous = {1, -1, 1};
  EXPECT_EQ(key_of(fr), "robot.viscous[1]");
  fr.viscous.setZero();
  fr.coulomb = {0, 0, std::nan("")};
  EXPECT_EQ(key_of(fr), "robot.coulomb[2]");
  try {
    const Model m(with(-1.0, 0.1, 1, 1));
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("robot.A = -1: must be a finite number > 0 [kg]"),
              std::string::npos)
        << e.what();
  }
}

// The loop's "same model" test: base parameters compared, the masses they replace not.
TEST(BaseParameterModel, EqualityComparesBaseParametersNotTheMassesTheyReplace) {
  RobotParams a;
  a.base = DynamicBaseParameters{2.0, 0.1, 7.0, 40.0};
  RobotParams b = a;
  b.m4 = 5.0;
  EXPECT_EQ(a, b);
  b.base->E = 41.0;
  EXPECT_NE(a, b);
  EXPECT_NE(a, RobotParams{});  // base parameters against masses
  RobotParams c;
  c.coulomb = {3, 3, 4};
  EXPECT_NE(c, RobotParams{});  // the model's friction is part of it
  EXPECT_EQ(RobotParams{}, RobotParams{});
}

}  // namespace
}  // namespace cpmsim
