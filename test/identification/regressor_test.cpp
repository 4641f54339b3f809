// The regressor against the dynamics: Y theta equals inverse dynamics plus the plant's friction,
// and each column is the derivative of the inverse dynamics of a Model (built from masses and
// gravity that realise theta) with respect to that parameter, by central differences.
#include "cpmsim/identification/regressor.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "cpmsim/dynamics/dynamics.hpp"
#include "test_util.hpp"

namespace cpmsim {
namespace {

// Masses and gravity magnitude realising (A, B, C, E) for the geometry and gravity direction of
// `base`: g = E / 2A, m1 + m2 = 2C / (g L1), m1/6 + m2/4 = B / L1^2, m3 = m4 share the rest of
// 2A = m1 + 2 m2 + m3 + m4.
RobotParams params_from_theta(const RobotParams& base, const BaseParameters& theta) {
  RobotParams p = base;
  const double A = theta[kParamA], B = theta[kParamB], C = theta[kParamC], E = theta[kParamE];
  const double g = E / (2.0 * A);
  const double Q = 2.0 * C / (g * p.L1);  // m1 + m2
  const double P = B / (p.L1 * p.L1);     // m1/6 + m2/4
  // m1/6 + (Q - m1)/4 = P  ->  m1 (1/6 - 1/4) = P - Q/4
  p.m1 = (P - Q / 4.0) / (1.0 / 6.0 - 1.0 / 4.0);
  p.m2 = Q - p.m1;
  const double rest = 2.0 * A - p.m1 - 2.0 * p.m2;
  p.m3 = p.m4 = rest / 2.0;
  p.gravity = base.gravity.normalized() * g;
  return p;
}

// Inverse dynamics plus the plant's static friction, written through theta (the oracle).
Eigen::Vector3d id_plus_friction(const RobotParams& base, const BaseParameters& theta,
                                 const Eigen::Vector3d& q, const Eigen::Vector3d& qd,
                                 const Eigen::Vector3d& qdd) {
  const Model model(params_from_theta(base, theta));
  DynamicsData data;
  Eigen::Vector3d F;
  EXPECT_EQ(inverse_dynamics(model, q, qd, qdd, data, F), KinematicsStatus::ok);
  FrictionParams fr;
  fr.viscous = theta.segment<3>(kParamViscous);
  fr.coulomb = theta.segment<3>(kParamCoulomb);
  fr.breakaway = fr.coulomb;  // no Stribeck bump
  fr.breakaway_velocity.setConstant(1e-3);  // v_C = 1e-4 m/s: tanh(v/v_C) = sign(v) in double
  for (int i = 0; i < 3; ++i) F[i] += stribeck_force(fr, i, qd[i]);
  return F;
}

// Velocities with |v_i| in [0.05, 0.5] m/s and random signs (tanh(500) = 1 exactly).
Eigen::Vector3d random_velocity(std::mt19937& rng) {
  std::uniform_real_distribution<double> mag(0.05, 0.5);
  std::bernoulli_distribution neg(0.5);
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) v[i] = (neg(rng) ? -1.0 : 1.0) * mag(rng);
  return v;
}

// random_reachable_points, checked to have found what was asked (a sweep over nothing passes).
std::vector<Eigen::Vector3d> points(const Model& model, int n, unsigned seed) {
  std::vector<Eigen::Vector3d> out = test::random_reachable_points(model, n, seed);
  EXPECT_EQ(static_cast<int>(out.size()), n);
  return out;
}

struct Case {
  RobotParams params;
  FrictionParams friction;
};

std::vector<Case> cases() {
  std::vector<Case> out;
  const double masses[][4] = {{1.892994, 0.695528, 0.2, 0.3},  // Tables 1-2
                              {1.892994, 0.695528, 0.2, 1.6},  // a 1.3 kg tool
                              {0.5, 2.0, 1.0, 0.1},
                              {3.0, 0.2, 0.05, 4.0}};
  const Eigen::Vector3d gravities[] = {{0.0, 0.0, 9.81}, {0.0, 0.0, 9.81},
                                       {1.0, -2.0, 9.5}, {0.0, 9.81, 0.0}};
  for (int k = 0; k < 4; ++k) {
    Case c;
    c.params.m1 = masses[k][0];
    c.params.m2 = masses[k][1];
    c.params.m3 = masses[k][2];
    c.params.m4 = masses[k][3];
    c.params.gravity = gravities[k];
    c.params.posture = posture_from_index(k * 2 + 1);
    c.friction.viscous = Eigen::Vector3d(2.0 + k, 5.0, 0.5 * k);
    c.friction.coulomb = Eigen::Vector3d(3.0, 1.0 + k, 4.0);
    c.friction.breakaway = c.friction.coulomb;
    c.friction.breakaway_velocity.setConstant(1e-3);
    out.push_back(c);
  }
  return out;
}

TEST(Regressor, BaseParametersOfTheDefaultModelArePapers) {
  const Model model;
  const BaseParameters th = base_parameters(model, FrictionParams{});
  // PAPER-NOTES: A = 1.892025 kg, B = 0.12234525 kg m^2, C = 6.34835 N m, E = 37.1215 N.
  EXPECT_NEAR(th[kParamA], 1.892025, 1e-6);
  EXPECT_NEAR(th[kParamB], 0.12234525, 1e-8);
  EXPECT_NEAR(th[kParamC], model.paper_C(), 1e-12);
  EXPECT_NEAR(th[kParamE], model.paper_E(), 1e-12);
  EXPECT_NEAR(th[kParamC], 6.34835, 1e-5);
  EXPECT_NEAR(th[kParamE], 37.1215, 1e-4);
}

TEST(Regressor, ParamsFromThetaRoundTrip) {
  for (const Case& c : cases()) {
    const BaseParameters th = base_parameters(Model(c.params), c.friction);
    const BaseParameters back = base_parameters(Model(params_from_theta(c.params, th)), c.friction);
    EXPECT_LE((back - th).norm(), 1e-12 * th.norm());
  }
}

TEST(Regressor, YThetaIsInverseDynamicsPlusFriction) {
  std::mt19937 rng(13);
  for (const Case& c : cases()) {
    const Model model(c.params);
    const BaseParameters theta = base_parameters(model, c.friction);
    for (const Eigen::Vector3d& q : points(model, 40, 7)) {
      const Eigen::Vector3d qd = random_velocity(rng);
      const Eigen::Vector3d qdd = test::random_vector(rng, 5.0);
      KinematicsData kin;
      Regressor Y;
      ASSERT_EQ(compute_regressor(model, q, qd, qdd, kin, Y), KinematicsStatus::ok);
      DynamicsData data;
      Eigen::Vector3d F;
      ASSERT_EQ(inverse_dynamics(model, q, qd, qdd, data, F), KinematicsStatus::ok);
      for (int i = 0; i < 3; ++i) F[i] += stribeck_force(c.friction, i, qd[i]);
      const Eigen::Vector3d Yt = Y * theta;
      // Relative to the size of the terms summed.
      const double scale = (Y.cwiseAbs() * theta.cwiseAbs()).maxCoeff();
      EXPECT_LE((Yt - F).cwiseAbs().maxCoeff(), 1e-12 * scale) << q.transpose();
    }
  }
}

TEST(Regressor, ColumnsAreDerivativesOfInverseDynamics) {
  // ID is linear in theta, so a central difference is exact up to rounding: about eps |F| / h
  // for a step h; the tolerance is 1000 times that.
  std::mt19937 rng(5);
  for (const Case& c : cases()) {
    const BaseParameters theta = base_parameters(Model(c.params), c.friction);
    const Model model(c.params);
    for (const Eigen::Vector3d& q : points(model, 10, 3)) {
      const Eigen::Vector3d qd = random_velocity(rng);
      const Eigen::Vector3d qdd = test::random_vector(rng, 5.0);
      KinematicsData kin;
      Regressor Y;
      ASSERT_EQ(compute_regressor(model, q, qd, qdd, kin, Y), KinematicsStatus::ok);
      const double Fscale = id_plus_friction(c.params, theta, q, qd, qdd).norm() + 1.0;
      for (int j = 0; j < kNumBaseParameters; ++j) {
        const double h = 1e-4 * std::max(1.0, std::abs(theta[j]));
        BaseParameters tp = theta, tm = theta;
        tp[j] += h;
        tm[j] -= h;
        const Eigen::Vector3d col = (id_plus_friction(c.params, tp, q, qd, qdd) -
                                     id_plus_friction(c.params, tm, q, qd, qdd)) /
                                    (2.0 * h);
        EXPECT_LE((col - Y.col(j)).norm(), 1e3 * 2.2e-16 * Fscale / h)
            << base_parameter_name(j) << " at " << q.transpose();
      }
    }
  }
}

TEST(Regressor, GravityAlongZGivesThePapersColumns) {
  // K = -(0, 0, E) + C Gamma^T (-cos th_11, sin th_21, 0) (eq. 39).
  const Model model;
  for (const Eigen::Vector3d& q : points(model, 10, 11)) {
    KinematicsData kin;
    Regressor Y;
    ASSERT_EQ(compute_regressor(model, q, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), kin,
                                Y),
              KinematicsStatus::ok);
    const PassiveAngles a = passive_angles(kin);
    const Eigen::Vector3d w(-std::cos(a.theta1[0]), std::sin(a.theta1[1]), 0.0);
    EXPECT_LE((Y.col(kParamC) - kin.Gamma.transpose() * w).norm(), 1e-12 * kin.Gamma.norm());
    EXPECT_EQ(Y.col(kParamE), Eigen::Vector3d(0.0, 0.0, -1.0));
    // At rest only gravity: A, B and the friction columns vanish.
    EXPECT_EQ(Y.col(kParamA).norm(), 0.0);
    EXPECT_EQ(Y.col(kParamB).norm(), 0.0);
    EXPECT_EQ(Y.rightCols<6>().norm(), 0.0);
  }
}

TEST(Regressor, ZeroGravityHasNoGravityColumns) {
  RobotParams p;
  p.gravity.setZero();
  const Model model(p);
  const Eigen::Vector3d q = test::random_reachable_points(model, 1, 2).front();
  KinematicsData kin;
  Regressor Y;
  ASSERT_EQ(compute_regressor(model, q, Eigen::Vector3d(0.1, -0.2, 0.3),
                              Eigen::Vector3d(1.0, 2.0, 3.0), kin, Y),
            KinematicsStatus::ok);
  EXPECT_EQ(Y.col(kParamC).norm(), 0.0);
  EXPECT_EQ(Y.col(kParamE).norm(), 0.0);
  EXPECT_EQ(base_parameters(model, FrictionParams{})[kParamE], 0.0);
}

TEST(Regressor, SlotineLiIsMqrddPlusGqrdPlusK) {
  // Oracle: M, K from dynamics_terms and G(q, q') from coriolis_matrix.
  std::mt19937 rng(21);
  for (const Case& c : cases()) {
    const Model model(c.params);
    const BaseParameters theta = base_parameters(model, c.friction);
    for (const Eigen::Vector3d& q : points(model, 20, 9)) {
      const Eigen::Vector3d qd = random_velocity(rng);
      const Eigen::Vector3d qrd = test::random_vector(rng, 0.5);
      const Eigen::Vector3d qrdd = test::random_vector(rng, 5.0);
      DynamicsData data;
      ASSERT_EQ(compute_dynamics(model, q, qd, data), KinematicsStatus::ok);
      Regressor Y;
      slotine_li_regressor(model, data.kin, qd, qrd, qrdd, Y);
      Eigen::Vector3d F = data.terms.M * qrdd + coriolis_matrix(model, data.kin, qd) * qrd +
                          data.terms.K;
      for (int i = 0; i < 3; ++i) F[i] += stribeck_force(c.friction, i, qd[i]);
      const double scale = (Y.cwiseAbs() * theta.cwiseAbs()).maxCoeff();
      EXPECT_LE((Y * theta - F).cwiseAbs().maxCoeff(), 1e-12 * scale);
      // With q_r = q it is the regressor.
      Regressor Y0, Y1;
      slotine_li_regressor(model, data.kin, qd, qd, qrdd, Y0);
      regressor(model, data.kin, qd, qrdd, Y1);
      EXPECT_LE((Y0 - Y1).cwiseAbs().maxCoeff(), 1e-12 * Y1.cwiseAbs().maxCoeff());
    }
  }
}

TEST(Regressor, CoulombColumnIsSignWithZeroAtRest) {
  const Model model;
  const Eigen::Vector3d q = test::random_reachable_points(model, 1, 4).front();
  KinematicsData kin;
  Regressor Y;
  ASSERT_EQ(compute_regressor(model, q, Eigen::Vector3d(1e-9, 0.0, -3.0), Eigen::Vector3d::Zero(),
                              kin, Y),
            KinematicsStatus::ok);
  EXPECT_EQ(Y(0, kParamCoulomb + 0), 1.0);
  EXPECT_EQ(Y(1, kParamCoulomb + 1), 0.0);
  EXPECT_EQ(Y(2, kParamCoulomb + 2), -1.0);
  EXPECT_EQ(Y(2, kParamViscous + 2), -3.0);
  EXPECT_EQ(Y(0, kParamCoulomb + 1), 0.0);
}

// A model given by base parameters (as `identify --scenario-out` writes it) has exactly the
// identified theta as its own (base_parameters), and its inverse dynamics plus its friction
// equal those of a model built from masses that realise the same theta (params_from_theta), and
// Y theta. A, C and E are moved off the values the case's masses give (E is then not 2A |g|).
TEST(Regressor, BaseParameterModelHasTheDynamicsOfItsTheta) {
  std::mt19937 rng(17);
  for (const Case& c : cases()) {
    BaseParameters theta = base_parameters(Model(c.params), c.friction);
    // Off the masses' values, yet realisable by positive masses (params_from_theta): m1 + m2
    // moves with C A / E, by 1%.
    theta[kParamA] *= 1.03;
    theta[kParamC] *= 1.07;
    theta[kParamE] *= 1.09;
    RobotParams base = c.params;
    base.base = DynamicBaseParameters{theta[kParamA], theta[kParamB], theta[kParamC], theta[kParamE]};
    base.viscous = theta.segment<3>(kParamViscous);
    base.coulomb = theta.segment<3>(kParamCoulomb);
    const Model model(base);
    EXPECT_EQ(base_parameters(model), theta);
    for (const Eigen::Vector3d& q : points(model, 30, 19)) {
      const Eigen::Vector3d qd = random_velocity(rng);
      const Eigen::Vector3d qdd = test::random_vector(rng, 5.0);
      DynamicsData data;
      Eigen::Vector3d F;
      ASSERT_EQ(inverse_dynamics(model, q, qd, qdd, data, F), KinematicsStatus::ok);
      for (int i = 0; i < 3; ++i) {
        F[i] += model.viscous()[i] * qd[i] + model.coulomb()[i] * (qd[i] > 0 ? 1.0 : -1.0);
      }
      const Eigen::Vector3d oracle = id_plus_friction(c.params, theta, q, qd, qdd);
      KinematicsData kin;
      Regressor Y;
      ASSERT_EQ(compute_regressor(model, q, qd, qdd, kin, Y), KinematicsStatus::ok);
      const double scale = (Y.cwiseAbs() * theta.cwiseAbs()).maxCoeff();
      EXPECT_LE((F - oracle).cwiseAbs().maxCoeff(), 1e-12 * scale) << q.transpose();
      EXPECT_LE((Y * theta - F).cwiseAbs().maxCoeff(), 1e-12 * scale) << q.transpose();
    }
  }
}

}  // namespace
}  // namespace cpmsim
