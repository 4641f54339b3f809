// A control law's internal state integrated by the loop (ControlLaw::state_size): with the
// analytic plant's RK4 stages when the control is continuous, by forward Euler over each hold
// when it is sampled. The oracles are closed forms of the integrators applied to two known
// equations, x0' = cos(t) and x1' = -a x1, evaluated independently here: RK4 on x1' = -a x1 is
// multiplication by R(-a h) = 1 - ah + (ah)^2/2 - (ah)^3/6 + (ah)^4/24 per step, and on
// x0' = cos(t) it is Simpson's rule; Euler over a hold T is (1 - aT) and the left Riemann sum.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "cpmsim/control/controller.hpp"
#include "cpmsim/io/output.hpp"
#include "cpmsim/plant/analytic_plant.hpp"
#include "cpmsim/sim/simulation.hpp"
#include "cpmsim/study/paper.hpp"

namespace cpmsim {
namespace {

constexpr double kRate = 500.0;  // a [1/s] of x1' = -a x1

// Computed torque for the force (so that the plant follows the circle), and a state of two
// entries whose derivative depends on the time and on the state the loop set.
class StateLaw final : public ControlLaw {
 public:
  explicit StateLaw(const Model& model) : inner_(model, paper_scenario().controller) { reset(); }
  ControlStatus compute(double t, const TrajectoryPoint& ref, const Eigen::Vector3d& q,
                        const Eigen::Vector3d& qd, const DynamicsTerms* terms,
                        Eigen::Vector3d& requested) override {
    xdot_[0] = std::cos(t);
    xdot_[1] = -kRate * x_[1];
    ++evaluations_;
    return inner_.compute(t, ref, q, qd, terms, requested);
  }
  const Model* model() const override { return inner_.model(); }
  void reset() override {
    inner_.reset();
    x_.setZero();
    x_[1] = 1.0;
    xdot_.setZero();
  }
  int state_size() const override { return 2; }
  const char* state_name(int i) const override { return i == 0 ? "x0" : "x1"; }
  void get_state(LawState& x) const override { x.head<2>() = x_; }
  void set_state(const LawState& x) override { x_ = x.head<2>(); }
  void state_derivative(LawState& xdot) const override { xdot.head<2>() = xdot_; }
  long evaluations() const { return evaluations_; }

 private:
  Controller inner_;
  Eigen::Vector2d x_;
  Eigen::Vector2d xdot_;
  long evaluations_ = 0;
};

SimulationResult run(double dt, double control_rate, double duration, long* evaluations = nullptr) {
  const Model model;
  AnalyticPlant plant(model);
  StateLaw law(model);
  SimulationOptions o;
  o.dt = dt;
  o.control_rate = control_rate;
  o.duration = duration;
  SimulationResult r = simulate(plant, law, CircleTrajectory{}, o);
  if (evaluations != nullptr) *evaluations = law.evaluations();
  return r;
}

TEST(LawState, ContinuousControlIntegratesTheStateWithTheRk4Stages) {
  const double h = 1e-4;
  const double T = 0.02;
  long evaluations = 0;
  const SimulationResult r = run(h, 0.0, T, &evaluations);
  ASSERT_TRUE(r.status.ok());
  const std::size_t n = static_cast<std::size_t>(std::llround(T / h));
  // Four evaluations a step: the step's start (stage 1) and the three inner stages, plus the
  // evaluation at the last sample.
  EXPECT_EQ(evaluations, static_cast<long>(4 * n + 1));
  ASSERT_EQ(r.trace.state_names.size(), 2u);
  EXPECT_EQ(r.trace.state_names[0], "x0");
  EXPECT_EQ(r.trace.state_names[1], "x1");
  ASSERT_EQ(r.trace.state.size(), 2 * r.trace.size());
  // RK4's factor on x1' = -a x1 and Simpson's rule on x0' = cos t, step by step.
  const double z = -kRate * h;
  const double R = 1.0 + z + z * z / 2.0 + z * z * z / 6.0 + z * z * z * z / 24.0;
  double x0 = 0.0;
  double x1 = 1.0;
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * h;
    x0 += h / 6.0 * (std::cos(t) + 4.0 * std::cos(t + h / 2.0) + std::cos(t + h));
    x1 *= R;
  }
  const std::size_t last = r.trace.size() - 1;
  EXPECT_DOUBLE_EQ(r.trace.t[last], T);
  EXPECT_NEAR(r.trace.state_at(last, 0), x0, 1e-15);
  EXPECT_NEAR(r.trace.state_at(last, 1), x1, 1e-13 * x1);
  // And both close to the exact solutions (RK4's own error: T a^5 h^4 / 120 relative for x1).
  EXPECT_NEAR(r.trace.state_at(last, 0), std::sin(T), 1e-15);
  EXPECT_NEAR(r.trace.state_at(last, 1) / std::exp(-kRate * T), 1.0,
              2.0 * T * std::pow(kRate, 5) * std::pow(h, 4) / 120.0);
  // The first sample is the initial state.
  EXPECT_EQ(r.trace.state_at(0, 0), 0.0);
  EXPECT_EQ(r.trace.state_at(0, 1), 1.0);
}

TEST(LawState, ContinuousIntegrationConvergesAtFourthOrder) {
  // x1's error against exp(-a T) falls 16 times (+-15%) when dt halves.
  const double T = 0.02;
  const double exact = std::exp(-kRate * T);
  const auto error = [&](double h) {
    const SimulationResult r = run(h, 0.0, T);
    return std::abs(r.trace.state_at(r.trace.size() - 1, 1) - exact);
  };
  const double ratio = error(2e-4) / error(1e-4);
  EXPECT_NEAR(ratio, 16.0, 16.0 * 0.15);
}

TEST(LawState, SampledControlUpdatesTheStateByEulerOverEachHold) {
  const double h = 1e-4;
  const double rate = 1000.0;
  const double T = 0.05;
  long evaluations = 0;
  const SimulationResult r = run(h, rate, T, &evaluations);
  ASSERT_TRUE(r.status.ok());
  const double hold = 1.0 / rate;
  const int ticks = static_cast<int>(std::lround(T * rate));
  EXPECT_EQ(evaluations, ticks + 1);
  // x(t_k+1) = x(t_k) + T x'(t_k): the state sampled at 1 kHz is the recursion itself.
  double x0 = 0.0;
  double x1 = 1.0;
  for (int k = 0; k <= ticks; ++k) {
    const std::size_t sample = static_cast<std::size_t>(k);  // 1 kHz samples, one a tick
    ASSERT_LT(sample, r.trace.size());
    EXPECT_NEAR(r.trace.state_at(sample, 0), x0, 1e-14) << k;
    EXPECT_NEAR(r.trace.state_at(sample, 1), x1, 1e-14) << k;
    const double t = static_cast<double>(k) * hold;
    x0 += hold * std::cos(t);
    x1 *= 1.0 - kRate * hold;
  }
}

TEST(LawState, ResetRestartsTheStateAndTheCsvHasItsColumns) {
  const Model model;
  AnalyticPlant plant(model);
  StateLaw law(model);
  SimulationOptions o;
  o.duration = 0.01;
  Simulator sim(plant, law, CircleTrajectory{}, o);
  const SimulationResult first = sim.run();
  const SimulationResult second = sim.run();
  ASSERT_EQ(first.trace.state, second.trace.state);
  const std::string csv = trace_to_csv(second.trace);
  const std::string header = csv.substr(0, csv.find('\n'));
  EXPECT_EQ(header.substr(header.size() - 15), "vy_s,vz_s,x0,x1");
  // A released result keeps its names; the next run names its columns again.
  const SimulationResult released = sim.release_result();
  EXPECT_EQ(released.trace.state_names.size(), 2u);
  sim.run();
  EXPECT_EQ(sim.result().trace.state_names.size(), 2u);
  EXPECT_EQ(sim.result().trace.state, first.trace.state);
}

TEST(LawState, AStatelessLawHasNoStateColumns) {
  const SimulationResult r = simulate(Model(), CircleTrajectory{}, ControllerParams{},
                                      SimulationOptions{});
  EXPECT_TRUE(r.trace.state_names.empty());
  EXPECT_TRUE(r.trace.state.empty());
  const std::string csv = trace_to_csv(r.trace);
  EXPECT_EQ(csv.substr(0, csv.find('\n')).substr(csv.find('\n') - 4), "vz_s");
}

}  // namespace
}  // namespace cpmsim
