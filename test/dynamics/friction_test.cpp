// Slider friction (dynamics/friction.hpp) against independent oracles: the closed forms of the
// Stribeck curve, LuGre's bristle equation integrated finely here, its published steady state
// (Canudas de Wit et al. 1995) reached by a slider of the plant in the loop, the energy balance of
// a coasting robot, and sticking: presliding below the breakaway force and stick-slip under a
// spring pulled at constant speed.
#include <cmath>
#include <functional>
#include <vector>

#include <Eigen/Core>
#include <gtest/gtest.h>

#include "cpmsim/dynamics/dynamics.hpp"
#include "cpmsim/error.hpp"
#include "cpmsim/kinematics/kinematics.hpp"
#include "cpmsim/plant/analytic_plant.hpp"
#include "cpmsim/dynamics/friction.hpp"
#include "cpmsim/sim/simulation.hpp"

namespace cpmsim {
namespace {

// A law from a function of (t, q, qd, model terms at q).
class FunctionLaw final : public ControlLaw {
 public:
  using Fn = std::function<Eigen::Vector3d(double, const Eigen::Vector3d&, const Eigen::Vector3d&,
                                           const DynamicsTerms&)>;
  FunctionLaw(const Model& model, Fn f) : model_(model), f_(std::move(f)) {}
  ControlStatus compute(double t, const TrajectoryPoint& /*ref*/, const Eigen::Vector3d& q,
                        const Eigen::Vector3d& qd, const DynamicsTerms* /*terms*/,
                        Eigen::Vector3d& requested) override {
    if (compute_dynamics(model_, q, qd, data_) != KinematicsStatus::ok) {
      return ControlStatus::model_unreachable;
    }
    requested = f_(t, q, qd, data_.terms);
    return ControlStatus::ok;
  }
  const Model* model() const override { return &model_; }

 private:
  Model model_;
  Fn f_;
  DynamicsData data_;
};

FrictionParams paper_like_friction() {
  FrictionParams f;
  f.coulomb = {3, 3, 4};
  f.breakaway = {4, 4, 5};
  f.viscous = {10, 10, 12};
  return f;
}

const Eigen::Vector3d kP1(0.6, 0.425, 0.3);

TEST(Stribeck, ClosedForms) {
  FrictionParams f = paper_like_friction();
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(stribeck_force(f, i, 0.0), 0.0);
    for (double v : {1e-4, 3e-3, 0.01, 0.2}) {
      EXPECT_DOUBLE_EQ(stribeck_force(f, i, -v), -stribeck_force(f, i, v));  // odd
    }
    // Far past the Stribeck velocity: Coulomb plus viscous.
    EXPECT_NEAR(stribeck_force(f, i, 1.0), f.coulomb[i] + f.viscous[i], 1e-12);
    // At v_brk: the Stribeck term's peak F_brk - F_C, tanh(10) of Coulomb, viscous.
    const double vb = f.breakaway_velocity[i];
    EXPECT_NEAR(stribeck_force(f, i, vb),
                f.breakaway[i] - f.coulomb[i] + f.coulomb[i] * std::tanh(10.0) + f.viscous[i] * vb,
                1e-12);
  }
  // Without viscous friction the peak of the curve is at v_brk (a grid of 1e-6 m/s).
  f.viscous.setZero();
  double best_v = 0.0, best = 0.0;
  for (int k = 1; k <= 30000; ++k) {
    const double v = k * 1e-6;
    if (stribeck_force(f, 0, v) > best) best = stribeck_force(f, 0, v), best_v = v;
  }
  EXPECT_NEAR(best_v, f.breakaway_velocity[0], 2e-4);  // tanh's last rise shifts it a little
  EXPECT_NEAR(best, f.breakaway[0], 1e-3);
}

TEST(Friction, Validation) {
  FrictionParams f = paper_like_friction();
  EXPECT_NO_THROW(validate(f));
  f.breakaway[2] = 3.0;  // below coulomb 4
  try {
    validate(f);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "plant.friction.breakaway[2]");
  }
  f = paper_like_friction();
  f.viscous[1] = -1.0;
  EXPECT_THROW(validate(f), InputError);
  f = paper_like_friction();
  f.breakaway_velocity[0] = 0.0;
  EXPECT_THROW(validate(f), InputError);
  f = paper_like_friction();
  f.model = FrictionModel::lugre;
  f.bristle_stiffness[0] = 0.0;
  EXPECT_THROW(validate(f), InputError);
}

// lugre_advance solves z' = v - sigma0 |v| z / g(v) exactly for v held: against RK4 with a step
// a thousandth of the bristle's time constant.
TEST(LuGre, BristleSolutionMatchesFineIntegration) {
  FrictionParams f = paper_like_friction();
  f.model = FrictionModel::lugre;
  for (double v : {-0.2, -0.01, -1e-4, 0.0, 2e-5, 0.003, 0.05, 0.3}) {
    for (double z0 : {-5e-5, 0.0, 3e-5}) {
      for (double s : {5e-5, 1e-4, 1e-3}) {
        const double g = lugre_g(f, 0, v);
        const double a = f.bristle_stiffness[0] * std::abs(v) / g;
        const auto rhs = [&](double z) { return v - a * z; };
        const int n = 20000;
        const double h = s / n;
        double z = z0;
        for (int k = 0; k < n; ++k) {
          const double k1 = rhs(z), k2 = rhs(z + 0.5 * h * k1), k3 = rhs(z + 0.5 * h * k2),
                       k4 = rhs(z + h * k3);
          z += h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
        }
        double zdot = 0.0;
        const double exact = lugre_advance(f, 0, z0, v, s, zdot);
        EXPECT_NEAR(exact, z, 1e-12 * (1.0 + std::abs(z) / 1e-5)) << v << " " << z0 << " " << s;
        EXPECT_NEAR(zdot, rhs(exact), 1e-15);
      }
    }
  }
}

// A slider of the LuGre plant driven at constant speed by a velocity servo (the other two held):
// its friction force reaches the published steady state g(v) sign(v) + f_v v, where g(v) is the
// Stribeck curve of the model.
TEST(LuGre, SteadyStateIsTheStribeckCurve) {
  for (double target : {0.004, 0.012, 0.03, -0.02, 0.08}) {
    FrictionParams f = paper_like_friction();
    f.model = FrictionModel::lugre;
    const Model model;
    AnalyticPlant plant(model, f);
    FunctionLaw law(model, [&](double, const Eigen::Vector3d& q, const Eigen::Vector3d& qd,
                               const DynamicsTerms& d) {
      // Velocity servo along x, stiff hold of y and z; computed torque without friction.
      Eigen::Vector3d a;
      a.x() = 2000.0 * (target - qd.x());
      a.y() = 2500.0 * (kP1.y() - q.y()) - 100.0 * qd.y();
      a.z() = 2500.0 * (kP1.z() - q.z()) - 100.0 * qd.z();
      return Eigen::Vector3d(d.M * a + d.Gqd + d.K);
    });
    SimulationOptions o;
    o.duration = 0.4;
    o.initial_position = kP1;
    ActuatorParams act;
    act.max_force = std::numeric_limits<double>::infinity();
    Simulator sim(plant, law, LineTrajectory{kP1, kP1 + Eigen::Vector3d(0.01, 0, 0), 1.0}, o, act);
    const SimulationResult& r = sim.run();
    ASSERT_TRUE(r.status.ok()) << r.status.message();
    const double v = r.trace.qd.back().x();
    EXPECT_NEAR(v, target, 0.2 * std::abs(target));  // the servo holds near the target
    const double expected = lugre_steady_force(f, 0, v);
    EXPECT_NEAR(r.trace.friction.back().x(), expected, 1e-6 * std::abs(expected)) << target;
  }
}

// Energy: with friction, no actuator force and no gravity, the kinetic energy lost equals the
// work of the friction force along the run (Simpson's rule over samples at every step).
TEST(Friction, EnergyLostEqualsFrictionWork) {
  for (bool with_stribeck : {false, true}) {
    RobotParams p;
    p.gravity.setZero();
    const Model model(p);
    FrictionParams f = paper_like_friction();
    if (!with_stribeck) f.breakaway = f.coulomb;
    AnalyticPlant plant(model, f);
    FunctionLaw law(model, [](double, const Eigen::Vector3d&, const Eigen::Vector3d&,
                              const DynamicsTerms&) { return Eigen::Vector3d::Zero().eval(); });
    SimulationOptions o;
    o.duration = 0.1;
    o.sample_rate = 1.0 / o.dt;
    o.initial_position = kP1;
    o.initial_velocity = Eigen::Vector3d(0.2, -0.15, 0.1);  // z stops within the run
    Simulator sim(plant, law, LineTrajectory{kP1, kP1 + Eigen::Vector3d(0.01, 0, 0), 1.0}, o);
    const SimulationResult& r = sim.run();
    ASSERT_TRUE(r.status.ok()) << r.status.message();
    const Trace& tr = r.trace;
    const std::size_t n = tr.size();
    ASSERT_EQ((n - 1) % 2, 0u);
    double work = 0.0;
    const double h = o.dt;
    for (std::size_t k = 0; k < n; ++k) {
      const double w = (k == 0 || k == n - 1) ? 1.0 : (k % 2 == 1 ? 4.0 : 2.0);
      work += w * tr.friction[k].dot(tr.qd[k]);
    }
    work *= h / 3.0;
    KinematicsData kin;
    const auto energy = [&](std::size_t k) {
      EXPECT_EQ(inverse_kinematics(model, tr.q[k], kin), KinematicsStatus::ok);
      return kinetic_energy(model, kin, tr.q[k], tr.qd[k]);
    };
    const double lost = energy(0) - energy(n - 1);
    EXPECT_GT(work, 0.01);
    EXPECT_NEAR(lost, work, 1e-6 * work) << "stribeck " << with_stribeck;
    // Slider z came to rest within the run (through the steep part of tanh at v = 0).
    EXPECT_GT(tr.qd.front().z(), 0.09);
    EXPECT_LT(std::abs(tr.qd.back().z()), 0.01);
  }
}

// Sticking. A constant force along x below the breakaway force (gravity compensated, y and z
// held): the LuGre slider deflects by about F / sigma0 and stops; the static (Stribeck) model,
// smooth at v = 0, creeps at about F v_C / F_C. Above breakaway both slide.
TEST(LuGre, PreslidingBelowBreakawaySlidingAbove) {
  const Model model;
  const auto run = [&](FrictionModel fm, double force, double duration) {
    FrictionParams f = paper_like_friction();
    f.viscous.setZero();
    f.model = fm;
    AnalyticPlant plant(model, f);
    FunctionLaw law(model, [&](double, const Eigen::Vector3d& q, const Eigen::Vector3d& qd,
                               const DynamicsTerms& d) {
      Eigen::Vector3d a(0.0, 2500.0 * (kP1.y() - q.y()) - 100.0 * qd.y(),
                        2500.0 * (kP1.z() - q.z()) - 100.0 * qd.z());
      Eigen::Vector3d F = d.M * a + d.Gqd + d.K;
      F.x() += force;
      return F;
    });
    SimulationOptions o;
    o.duration = duration;
    o.initial_position = kP1;
    Simulator sim(plant, law, LineTrajectory{kP1, kP1 + Eigen::Vector3d(0.01, 0, 0), 1.0}, o);
    const SimulationResult& r = sim.run();
    EXPECT_TRUE(r.status.ok()) << r.status.message();
    return r.trace.q.back().x() - kP1.x();
  };
  const double below = 1.5;  // N, half of Coulomb's 3 N
  const double sigma0 = FrictionParams{}.bristle_stiffness.x();
  const double lugre_below = run(FrictionModel::lugre, below, 1.0);
  EXPECT_GT(lugre_below, 0.0);
  EXPECT_LT(lugre_below, 2.0 * below / sigma0);  // presliding: of the order of F / sigma0
  const double stribeck_below = run(FrictionModel::stribeck, below, 1.0);
  // Creep of the static model: v ~ F v_C / F_C = 5e-4 m/s over 1 s, far beyond presliding.
  EXPECT_GT(stribeck_below, 0.3 * below * 0.001 / 3.0);
  EXPECT_GT(stribeck_below, 10.0 * lugre_below);
  // 6 N > breakaway 4 N: (6 - 3) N over about 3.8 kg for 0.2 s slides centimetres.
  EXPECT_GT(run(FrictionModel::lugre, 6.0, 0.2), 0.01);
  EXPECT_GT(run(FrictionModel::stribeck, 6.0, 0.2), 0.01);
}

// Stick-slip: slider x pulled through a spring whose end moves at constant speed. With LuGre it
// sticks (the spring's force rises to about the breakaway force), slips, and sticks again.
TEST(LuGre, StickSlipUnderASpringPulledAtConstantSpeed) {
  const Model model;
  FrictionParams f;
  f.model = FrictionModel::lugre;
  f.coulomb = Eigen::Vector3d::Constant(3.0);
  f.breakaway = Eigen::Vector3d::Constant(4.5);
  f.viscous = Eigen::Vector3d::Constant(0.4);
  f.breakaway_velocity = Eigen::Vector3d::Constant(0.001);
  const double k_spring = 2000.0;  // N/m
  const double v_pull = 0.004;     // m/s
  AnalyticPlant plant(model, f);
  FunctionLaw law(model, [&](double t, const Eigen::Vector3d& q, const Eigen::Vector3d& qd,
                             const DynamicsTerms& d) {
    Eigen::Vector3d a(0.0, 2500.0 * (kP1.y() - q.y()) - 100.0 * qd.y(),
                      2500.0 * (kP1.z() - q.z()) - 100.0 * qd.z());
    Eigen::Vector3d F = d.M * a + d.Gqd + d.K;
    F.x() += k_spring * (kP1.x() + v_pull * t - q.x());
    return F;
  });
  SimulationOptions o;
  o.duration = 3.0;
  o.initial_position = kP1;
  Simulator sim(plant, law, LineTrajectory{kP1, kP1 + Eigen::Vector3d(0.01, 0, 0), 1.0}, o);
  const SimulationResult& r = sim.run();
  ASSERT_TRUE(r.status.ok()) << r.status.message();
  const Trace& tr = r.trace;
  // Phases: stuck (|v| < v_pull / 20 for at least 20 ms), slipping (v > 2 v_pull).
  int slips = 0, sticks = 0;
  double stuck_for = 0.0;
  bool slipping = false;
  double max_spring = 0.0;
  for (std::size_t k = 0; k < tr.size(); ++k) {
    const double v = tr.qd[k].x();
    const double spring = k_spring * (kP1.x() + v_pull * tr.t[k] - tr.q[k].x());
    if (tr.t[k] > 0.5) max_spring = std::max(max_spring, spring);
    if (std::abs(v) < v_pull / 20.0) {
      stuck_for += 1e-3;
      if (stuck_for >= 0.02 && slipping) {
        slipping = false;
        ++sticks;
      }
    } else {
      stuck_for = 0.0;
    }
    if (v > 2.0 * v_pull && !slipping) {
      slipping = true;
      ++slips;
    }
  }
  EXPECT_GE(slips, 2);
  EXPECT_GE(sticks, 2);
  // The slider breaks away at about the breakaway force (LuGre's depends a little on the rate).
  EXPECT_GT(max_spring, f.coulomb.x());
  EXPECT_LT(max_spring, 1.1 * f.breakaway.x());
}

}  // namespace
}  // namespace cpmsim
