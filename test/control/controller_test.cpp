// Controllers: the laws of eq. 40-43 written out here from the paper, the actuators'
// saturation, the linearisation identity of computed torque (eq. 44), and safe commands on bad
// measurements.
#include "cpmsim/control/controller.hpp"

#include "cpmsim/plant/actuators.hpp"

#include <array>
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "cpmsim/error.hpp"
#include "test_util.hpp"

namespace cpmsim {
namespace {

struct Case {
  TrajectoryPoint ref;
  Eigen::Vector3d q, qd;
};

Case sample_case() {
  Case c;
  c.ref.q = {0.6, 0.425, 0.3};
  c.ref.qd = {0.0, 0.2749, 0.0};
  c.ref.qdd = {-0.43, 0.0, 0.0};
  c.q = {0.599, 0.4262, 0.3005};
  c.qd = {0.01, 0.25, -0.02};
  return c;
}

ControllerParams params(ControllerType type, double kp, double kd) {
  ControllerParams p;
  p.type = type;
  p.kp = Eigen::Vector3d::Constant(kp);
  p.kd = Eigen::Vector3d::Constant(kd);
  return p;
}

// One evaluation as the closed loop makes it: the law, then the actuators (limit fmax); a
// status other than ok gives the safe command (no force).
struct Eval {
  ControlStatus status = ControlStatus::ok;
  ActuatorOutput act;
  const Eigen::Vector3d& force() const { return act.force; }
};

Eval eval(Controller& c, const TrajectoryPoint& ref, const Eigen::Vector3d& q,
          const Eigen::Vector3d& qd, double fmax = 1e9, const DynamicsTerms* terms = nullptr) {
  Eval e;
  e.status = c.compute(0.0, ref, q, qd, terms, e.act.requested);
  if (e.status == ControlStatus::ok) {
    saturate(ActuatorParams{fmax}, e.act);
  } else {
    e.act = ActuatorOutput{};
  }
  return e;
}

TEST(Controller, Names) {
  for (ControllerType t : kAllControllers) EXPECT_EQ(controller_from_name(controller_name(t)), t);
  EXPECT_FALSE(controller_from_name("pid"));
}

TEST(Controller, PdLaw) {
  const Model model;
  const Case c = sample_case();
  ControllerParams p = params(ControllerType::pd, 0, 0);
  p.kp = {100, 200, 300};
  p.kd = {10, 20, 30};
  Controller ctl(model, p);
  const Eval out = eval(ctl, c.ref, c.q, c.qd);
  ASSERT_EQ(out.status, ControlStatus::ok);
  const Eigen::Vector3d e = c.ref.q - c.q, ed = c.ref.qd - c.qd;
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(out.force()[i], p.kp[i] * e[i] + p.kd[i] * ed[i], 1e-12);
}

TEST(Controller, GravityAndFeedforwardTermsAreTheModelsAtTheReference) {
  const Model model;
  const Case c = sample_case();
  DynamicsData at_ref;
  ASSERT_EQ(compute_dynamics(model, c.ref.q, c.ref.qd, at_ref), KinematicsStatus::ok);
  const Eigen::Vector3d pd = 50.0 * (c.ref.q - c.q) + 5.0 * (c.ref.qd - c.qd);
  Controller g(model, params(ControllerType::pd_gravity, 50, 5));
  EXPECT_LT((eval(g, c.ref, c.q, c.qd).force() - (pd + at_ref.terms.K)).norm(), 1e-12);
  Controller ff(model, params(ControllerType::pd_feedforward, 50, 5));
  Eigen::Vector3d F_ref;
  inverse_dynamics(model, c.ref.q, c.ref.qd, c.ref.qdd, at_ref, F_ref);
  EXPECT_LT((eval(ff, c.ref, c.q, c.qd).force() - (pd + F_ref)).norm(), 1e-12);
}

// Eq. 44: computed torque applied to the same model gives e_ddot + Kd e_dot + Kp e = 0.
TEST(Controller, ComputedTorqueLinearisesTheModel) {
  std::mt19937 rng(8);
  for (int k = 0; k < 8; ++k) {
    const Model model = test::model_with_posture(k);
    Controller ct(model, params(ControllerType::computed_torque, 2550.25, 101.0));
    for (const Eigen::Vector3d& q : test::random_reachable_points(model, 20, 80 + k, 0.05)) {
      TrajectoryPoint ref;
      ref.q = q + test::random_vector(rng, 0.002);
      ref.qd = test::random_vector(rng, 0.3);
      ref.qdd = test::random_vector(rng, 2.0);
      const Eigen::Vector3d qd = test::random_vector(rng, 0.3);
      const Eval out = eval(ct, ref, q, qd);
      ASSERT_EQ(out.status, ControlStatus::ok);
      DynamicsData d;
      Eigen::Vector3d qdd;
      forward_dynamics(model, q, qd, out.force(), d, qdd);
      const Eigen::Vector3d e = ref.q - q, ed = ref.qd - qd, edd = ref.qdd - qdd;
      const Eigen::Vector3d residual = edd + 101.0 * ed + 2550.25 * e;
      EXPECT_LT(residual.norm(), 1e-9 * (1 + ref.qdd.norm() + 101.0 * ed.norm()));
      // Passing the model terms at the state gives the same command.
      DynamicsData at_state;
      compute_dynamics(model, q, qd, at_state);
      const Eigen::Vector3d again = eval(ct, ref, q, qd, 1e9, &at_state.terms).force();
      EXPECT_LT((again - out.force()).norm(), 1e-12 * (1 + out.force().norm()));
    }
  }
}

TEST(Controller, SaturatesEachActuatorAfterTheLaw) {
  const Model model;
  const Case c = sample_case();
  ControllerParams p = params(ControllerType::pd, 0.0, 436.0);
  p.kp = {1e5, 1e6, 1e3};  // x below the limit, y far above, z below
  Controller pd(model, p);
  const ActuatorOutput out = eval(pd, c.ref, c.q, c.qd, 120.0).act;
  const Eigen::Vector3d raw = p.kp.cwiseProduct(c.ref.q - c.q) + 436.0 * (c.ref.qd - c.qd);
  EXPECT_FALSE(out.saturated[0]);
  EXPECT_TRUE(out.saturated[1]);
  EXPECT_FALSE(out.saturated[2]);
  EXPECT_LT((out.requested - raw).norm(), 1e-9);
  for (int i = 0; i < 3; ++i) {
    const bool expect_sat = std::abs(raw[i]) > 120.0;
    EXPECT_EQ(out.saturated[i], expect_sat) << i;
    EXPECT_NEAR(out.force[i], expect_sat ? std::copysign(120.0, raw[i]) : raw[i], 1e-12);
  }
  EXPECT_TRUE(out.any_saturated());
  // The paper's Kd = 436 keeps the force at t = 0 (e = 0, e_dot = (0, 0.2749, 0)) within 120 N;
  // Kd = 437 does not (PAPER-NOTES).
  TrajectoryPoint ref0;
  ref0.q = {0.6, 0.425, 0.3};
  ref0.qd = {0.0, 0.175 * 3.14159265358979323846 / 2, 0.0};
  Controller k436(model, params(ControllerType::pd, 12691, 436.0));
  Controller k437(model, params(ControllerType::pd, 12691, 437.0));
  EXPECT_FALSE(eval(k436, ref0, ref0.q, Eigen::Vector3d::Zero(), 120.0).act.any_saturated());
  EXPECT_TRUE(eval(k437, ref0, ref0.q, Eigen::Vector3d::Zero(), 120.0).act.any_saturated());
}

TEST(Controller, NonFiniteMeasurementGivesSafeCommand) {
  const Model model;
  const Case c = sample_case();
  for (ControllerType t : kAllControllers) {
    Controller ctl(model, params(t, 100, 10));
    Eigen::Vector3d q = c.q;
    q.y() = std::numeric_limits<double>::quiet_NaN();
    const Eval out = eval(ctl, c.ref, q, c.qd, 120.0);
    EXPECT_EQ(out.status, ControlStatus::non_finite_input);
    EXPECT_TRUE(out.force().allFinite());
    EXPECT_EQ(out.force(), Eigen::Vector3d::Zero());
    Eigen::Vector3d qd = c.qd;
    qd.x() = std::numeric_limits<double>::infinity();
    EXPECT_EQ(eval(ctl, c.ref, c.q, qd, 120.0).status, ControlStatus::non_finite_input);
  }
  // A measurement outside the workspace: model-based laws cannot be evaluated.
  Controller ct(model, params(ControllerType::computed_torque, 100, 10));
  const Eval out = eval(ct, c.ref, Eigen::Vector3d(5, 5, 5), c.qd, 120.0);
  EXPECT_EQ(out.status, ControlStatus::model_unreachable);
  EXPECT_EQ(out.force(), Eigen::Vector3d::Zero());
}

TEST(Controller, RejectsBadParameters) {
  const Model model;
  EXPECT_THROW(Controller(model, params(ControllerType::pd, -1, 10)), InputError);
  EXPECT_THROW(Controller(model, params(ControllerType::pd, 1, -10)), InputError);
  EXPECT_THROW(Controller(model, params(ControllerType::pd, std::nan(""), 10)), InputError);
  EXPECT_THROW(validate(ActuatorParams{0.0}), InputError);
  EXPECT_THROW(validate(ActuatorParams{-5.0}), InputError);
  EXPECT_THROW(validate(ActuatorParams{std::nan("")}), InputError);
  try {
    Controller(model, params(ControllerType::pd, -1, 10));
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("controller.kp[0] = -1"), std::string::npos) << e.what();
  }
  // +inf disables the limit.
  EXPECT_NO_THROW(validate(ActuatorParams{std::numeric_limits<double>::infinity()}));
}

// The controller keeps the model at the last reference: a repeated reference gives the output a
// fresh controller gives, and a changed one (position, or velocity for the feedforward) is
// evaluated anew.
TEST(Controller, ReferenceCacheGivesTheSameOutputsAsAFreshController) {
  const Model model;
  const Case c = sample_case();
  TrajectoryPoint other = c.ref;
  other.q.x() += 1e-3;
  TrajectoryPoint other_velocity = c.ref;
  other_velocity.qd.y() += 0.05;
  for (ControllerType type : {ControllerType::pd_gravity, ControllerType::pd_feedforward}) {
    Controller cached(model, params(type, 5000.0, 300.0));
    const auto fresh = [&](const TrajectoryPoint& ref) {
      Controller f(model, params(type, 5000.0, 300.0));
      return eval(f, ref, c.q, c.qd).force();
    };
    const std::array<const TrajectoryPoint*, 7> sequence{
        &c.ref, &c.ref, &other, &c.ref, &other_velocity, &other_velocity, &c.ref};
    for (const TrajectoryPoint* ref : sequence) {
      EXPECT_EQ(eval(cached, *ref, c.q, c.qd).force(), fresh(*ref)) << controller_name(type);
    }
  }
  // The feedforward term does change with the reference velocity (so the cache must see it).
  Controller a(model, params(ControllerType::pd_feedforward, 0.0, 0.0));
  const Eigen::Vector3d f0 = eval(a, c.ref, c.ref.q, c.ref.qd).force();
  const Eigen::Vector3d f1 = eval(a, other_velocity, other_velocity.q, other_velocity.qd).force();
  EXPECT_GT((f1 - f0).norm(), 1e-6);
}

// friction_compensation adds f_v v + F_C tanh(v / v_eps) per slider, with v the desired or the
// measured velocity, to each of the four laws (written out here from the header's formula),
// and nothing when the model has no friction.
TEST(FrictionCompensation, AddsTheModelsFrictionAtTheChosenVelocity) {
  RobotParams rp;
  rp.viscous = {10, 10, 12};
  rp.coulomb = {3, 3, 4};
  const Model model(rp);
  const Model frictionless;
  Case c = sample_case();
  c.ref.qd = {-0.002, 0.2749, 0.0004};  // one slider reversing, one at speed, one near rest
  c.qd = {0.01, 0.25, -0.0003};
  for (ControllerType type : kAllControllers) {
    for (FrictionVelocity fv : {FrictionVelocity::desired, FrictionVelocity::measured}) {
      for (double eps : {1e-3, 0.05}) {
        ControllerParams p = params(type, 5000.0, 300.0);
        Controller plain(model, p);
        p.friction_compensation = true;
        p.friction_velocity = fv;
        p.friction_smoothing = eps;
        Controller comp(model, p);
        const Eigen::Vector3d base = eval(plain, c.ref, c.q, c.qd).force();
        const Eigen::Vector3d with = eval(comp, c.ref, c.q, c.qd).force();
        const Eigen::Vector3d& v = fv == FrictionVelocity::measured ? c.qd : c.ref.qd;
        for (int i = 0; i < 3; ++i) {
          const double expected = rp.viscous[i] * v[i] + rp.coulomb[i] * std::tanh(v[i] / eps);
          EXPECT_NEAR(with[i] - base[i], expected, 1e-12 * (1.0 + std::abs(base[i])))
              << controller_name(type) << " " << friction_velocity_name(fv) << " " << eps << " " << i;
        }
        // The model's friction is the controller's; without it compensation adds nothing.
        Controller none(frictionless, p);
        Controller none_plain(frictionless, params(type, 5000.0, 300.0));
        EXPECT_EQ(eval(none, c.ref, c.q, c.qd).force(), eval(none_plain, c.ref, c.q, c.qd).force());
      }
    }
  }
  // Off (the default): the model's friction is not used.
  Controller off(model, params(ControllerType::pd, 5000.0, 300.0));
  Controller bare(frictionless, params(ControllerType::pd, 5000.0, 300.0));
  EXPECT_EQ(eval(off, c.ref, c.q, c.qd).force(), eval(bare, c.ref, c.q, c.qd).force());
}

TEST(FrictionCompensation, RejectsABadSmoothingVelocity) {
  const Model model;
  for (double eps : {0.0, -1e-3, std::nan(""), std::numeric_limits<double>::infinity()}) {
    ControllerParams p;
    p.friction_smoothing = eps;
    try {
      Controller ctl(model, p);
      ADD_FAILURE() << "accepted friction_smoothing = " << eps;
    } catch (const InputError& e) {
      EXPECT_EQ(e.key(), "controller.friction_smoothing");
      EXPECT_NE(std::string(e.what()).find("must be a finite number > 0 [m/s]"), std::string::npos)
          << e.what();
    }
  }
  EXPECT_EQ(friction_velocity_from_name("measured"), FrictionVelocity::measured);
  EXPECT_EQ(friction_velocity_from_name("desired"), FrictionVelocity::desired);
  EXPECT_FALSE(friction_velocity_from_name("actual"));
}

}  // namespace
}  // namespace cpmsim
