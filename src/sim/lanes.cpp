#include "cpmsim/sim/lanes.hpp"

#include <algorithm>

#include <cmath>
#include <cstring>
#include <stdexcept>

#include <fmt/format.h>

#include "cpmsim/control/adaptive.hpp"
#include "cpmsim/control/anfis.hpp"
#include "cpmsim/control/sliding_mode.hpp"
#include "cpmsim/error.hpp"
#include "cpmsim/identification/regressor.hpp"
#include "cpmsim/sim/moves.hpp"
#include "lane_block.hpp"

namespace cpmsim {

namespace lanes {

// The ANFIS law of each lane (AnfisPdLaw, whose feedforward is the scalar code's) and the last
// feedforward of each: a reference with the same bits as the last one's (RK4's stages 2 and 3
// share t + h/2, stage 4 and the next step's first t + h) gives the same output, and so does a
// lane whose networks are an earlier lane's (first[l], the lane computing them).
struct AnfisLanes {
  std::unique_ptr<AnfisPdLaw> law[kMaxWidth];
  int first[kMaxWidth];
  bool valid = false;
  Ref last;
  double ff[3][kMaxWidth];
};

}  // namespace lanes

namespace {

using lanes::Block;
using lanes::kMaxWidth;
using lanes::Vec;

// The plant's friction lane by lane, as AnalyticPlant::friction_force computes it.
void lane_friction(const Block& b, const Vec& qd, double s, Vec& ff) {
  for (int l = 0; l < b.width; ++l) {
    if (b.has_friction.v[l] == 0.0) {
      for (int i = 0; i < 3; ++i) ff.c[i].v[l] = 0.0;
      continue;
    }
    const FrictionParams& p = b.friction[l];
    if (p.model == FrictionModel::stribeck) {
      for (int i = 0; i < 3; ++i) ff.c[i].v[l] = stribeck_force(p, i, qd.c[i].v[l]);
    } else {
      for (int i = 0; i < 3; ++i) {
        double zdot = 0.0;
        const double z = lugre_advance(p, i, b.z.c[i].v[l], qd.c[i].v[l], s, zdot);
        ff.c[i].v[l] = lugre_force(p, i, z, zdot, qd.c[i].v[l]);
      }
    }
  }
}

// tanh(v_i / v_eps) of Controller::add_friction, lane by lane.
void lane_compensation_tanh(const Block& b, const Vec& v, Vec& out) {
  for (int l = 0; l < b.width; ++l) {
    for (int i = 0; i < 3; ++i) out.c[i].v[l] = std::tanh(v.c[i].v[l] / b.smoothing.v[l]);
  }
}

// The Stribeck friction's exp and tanh for the scalar kernel, as stribeck_force takes them
// (friction_exp4, friction_tanh4), four lanes a call (the kernel stores only its width's).
template <void (*F)(const double*, double*)>
void lane_fn4(const lanes::Row& x, int width, lanes::Row& out) {
  for (int l = 0; l < width; l += 4) {
    const int n = std::min(4, width - l);
    alignas(32) double in[4] = {0.0, 0.0, 0.0, 0.0};
    alignas(32) double y[4];
    std::copy(x.v + l, x.v + l + n, in);
    F(in, y);
    std::copy(y, y + n, out.v + l);
  }
}

void lane_exp(const lanes::Row& x, unsigned /*lanes*/, int width, lanes::Row& out) {
  lane_fn4<&friction_exp4>(x, width, out);
}

void lane_tanh(const lanes::Row& x, unsigned /*lanes*/, int width, lanes::Row& out) {
  lane_fn4<&friction_tanh4>(x, width, out);
}

// AnfisPdLaw::feedforward of each lane at the shared reference.
void lane_anfis_feedforward(Block& b, const lanes::Ref& ref, Vec& ff) {
  lanes::AnfisLanes& a = *static_cast<lanes::AnfisLanes*>(b.anfis);
  if (!a.valid || std::memcmp(&ref, &a.last, sizeof ref) != 0) {
    TrajectoryPoint p;
    for (int i = 0; i < 3; ++i) {
      p.q[i] = ref.q[i];
      p.qd[i] = ref.qd[i];
      p.qdd[i] = ref.qdd[i];
    }
    for (int l = 0; l < b.width; ++l) {
      const int f = a.first[l];
      if (f == l) {
        const Eigen::Vector3d y = a.law[l]->feedforward(p);
        for (int i = 0; i < 3; ++i) a.ff[i][l] = y[i];
      } else {
        for (int i = 0; i < 3; ++i) a.ff[i][l] = a.ff[i][f];
      }
    }
    a.last = ref;
    a.valid = true;
  }
  for (int l = 0; l < b.width; ++l) {
    for (int i = 0; i < 3; ++i) ff.c[i].v[l] = a.ff[i][l];
  }
}

// The end of AnalyticPlant::advance_with for LuGre: the bristles over the step.
void lane_lugre_end(Block& b, const Vec& dq, double h) {
  for (int l = 0; l < b.width; ++l) {
    if (b.live.v[l] == 0.0 || b.has_friction.v[l] == 0.0) continue;
    const FrictionParams& p = b.friction[l];
    if (p.model != FrictionModel::lugre) continue;
    for (int i = 0; i < 3; ++i) {
      double zdot = 0.0;
      b.z.c[i].v[l] = lugre_advance(p, i, b.z.c[i].v[l], dq.c[i].v[l] / h, h, zdot);
    }
  }
}

void set_model(lanes::ModelRows& r, int l, const Model& m) {
  r.L.v[l] = m.L();
  r.D_minus_L.v[l] = m.D() - m.L();
  r.L1.v[l] = m.L1();
  r.L2.v[l] = m.L2();
  r.inv_L1.v[l] = m.inv_L1();
  r.inv_L2.v[l] = m.inv_L2();
  r.L1sq.v[l] = m.L1_squared();
  r.c.v[l] = m.L1sq_minus_L2sq();
  r.inv_L1L2.v[l] = m.inv_L1() * m.inv_L2();
  r.L1L2.v[l] = m.L1() * m.L2();
  r.minus_L2.v[l] = -m.L2();
  r.twoA.v[l] = 2.0 * m.A();
  r.twoB.v[l] = 2.0 * m.B();
  r.minus_moment.v[l] = -m.link_moment();
  for (int i = 0; i < 3; ++i) {
    r.sigma.c[i].v[l] = m.sigma(i);
    r.gravity.c[i].v[l] = m.gravity()[i];
    r.K0.c[i].v[l] = m.constant_gravity_force()[i];
  }
}

void set3(Vec& v, int l, const Eigen::Vector3d& x) {
  for (int i = 0; i < 3; ++i) v.c[i].v[l] = x[i];
}
Eigen::Vector3d get3(const Vec& v, int l) { return {v.c[0].v[l], v.c[1].v[l], v.c[2].v[l]}; }

lanes::Ref to_ref(const TrajectoryPoint& p) {
  lanes::Ref r;
  for (int i = 0; i < 3; ++i) {
    r.q[i] = p.q[i];
    r.qd[i] = p.qd[i];
    r.qdd[i] = p.qdd[i];
  }
  return r;
}

const lanes::Kernel* kernel_for(int width) {
  switch (width) {
    case 1:
      return lanes::kernel_scalar();
#if defined(CPMSIM_LANES_X86)
    case 4:
      // AVX2 with FMA: the friction's SLEEF functions need it (dynamics/friction.hpp).
      return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") ? lanes::kernel_avx2()
                                                                             : nullptr;
    case 8:
      return __builtin_cpu_supports("avx512f") ? lanes::kernel_avx512() : nullptr;
#endif
    default:
      return nullptr;
  }
}

}  // namespace

std::string lanes_unsupported(const LaneRun& run, const SimulationOptions& options) {
  (void)run;  // every law runs in lanes
  if (options.stop_if_error_after_settle_exceeds || options.stop_on_saturation) {
    return "a search's stop condition: the lanes run whole runs";
  }
  return {};
}

std::string lanes_incompatible(const LaneRun& a, const LaneRun& b) {
  if (a.controller.type != b.controller.type) return "different laws (controller.type)";
  if (a.actuators.dynamic() != b.actuators.dynamic()) {
    // With continuous control the law is evaluated at RK4's stages only without them.
    return "actuator lag or delay in some runs only (plant.actuators)";
  }
  // The laws of Slotine and Li take no compensation; their settings (the boundary layer or
  // sign(s), the adaptive gains, box and dead zone) differ lane by lane in the kernel.
  if (!is_paper_controller(a.controller.type)) return {};
  if (a.controller.friction_compensation != b.controller.friction_compensation) {
    return "friction compensation in some runs only (controller.friction_compensation)";
  }
  if (a.controller.friction_compensation &&
      a.controller.friction_velocity != b.controller.friction_velocity) {
    return "different compensated velocities (controller.friction_velocity)";
  }
  return {};
}

int lane_width_available() {
  if (kernel_for(8) != nullptr) return 8;
  if (kernel_for(4) != nullptr) return 4;
  return 1;
}

bool lane_width_supported(int width) { return kernel_for(width) != nullptr; }

LaneSimulator::LaneSimulator(Trajectory trajectory, const SimulationOptions& options, int width)
    : trajectory_(std::move(trajectory)),
      options_(options),
      plan_(plan_simulation(options_, trajectory_.duration())),
      block_(std::make_unique<Block>()) {
  width_ = width == 0 ? lane_width_available() : width;
  kernel_ = kernel_for(width_);
  if (kernel_ == nullptr) {
    throw std::invalid_argument(
        fmt::format("lane width {}: not one this machine runs (1, 4 with AVX2, 8 with AVX-512F)",
                    width));
  }
  period_ = repeat_period(trajectory_);
  if (const auto* circle = std::get_if<CircleTrajectory>(&trajectory_.variant())) {
    circle_ = true;
    circle_back_ = CircleHalfStepBack(*circle, options_.dt);
  }
  friction_.resize(kMaxWidth);
  rng_.resize(kMaxWidth);
  normal_.resize(kMaxWidth);
  actuators_.resize(kMaxWidth);
  delay_lines_.resize(kMaxWidth);
  results_.resize(static_cast<std::size_t>(width_));
  metrics_.resize(static_cast<std::size_t>(width_));
  finished_.assign(static_cast<std::size_t>(width_), true);
}

LaneSimulator::~LaneSimulator() = default;

void LaneSimulator::start(const LaneRun* runs, int count) {
  if (count < 1 || count > width_) {
    throw std::invalid_argument(
        fmt::format("LaneSimulator::start: {} runs for {} lanes", count, width_));
  }
  for (int i = 0; i < count; ++i) {
    if (const std::string why = lanes_unsupported(runs[i], options_); !why.empty()) {
      throw InputError(fmt::format("run {} cannot run in lanes: {}", i, why));
    }
    if (const std::string why = lanes_incompatible(runs[0], runs[i]); !why.empty()) {
      throw std::invalid_argument(
          fmt::format("runs 0 and {} cannot share lanes: {}", i, why));
    }
  }
  Block& b = *block_;
  std::memset(static_cast<void*>(&b), 0, sizeof(Block));
  b.width = width_;
  b.margin = options_.singularity_margin;
  const ControllerParams& c0 = runs[0].controller;
  switch (c0.type) {
    case ControllerType::pd:
      b.law = lanes::kPd;
      break;
    case ControllerType::pd_gravity:
      b.law = lanes::kPdGravity;
      break;
    case ControllerType::pd_feedforward:
      b.law = lanes::kPdFeedforward;
      break;
    case ControllerType::sliding_mode:
      b.law = lanes::kSlidingMode;
      break;
    case ControllerType::adaptive:
      b.law = lanes::kAdaptive;
      break;
    case ControllerType::anfis_pd:
      b.law = lanes::kAnfisPd;
      break;
    default:
      b.law = lanes::kComputedTorque;
      break;
  }
  // The laws of Slotine and Li ignore friction_compensation (it is the paper laws' key).
  b.compensate = is_paper_controller(c0.type) && c0.friction_compensation;
  b.measured_velocity = c0.friction_velocity == FrictionVelocity::measured;
  b.cb = {&lane_friction,   &lane_compensation_tanh, &lane_lugre_end,
          &lane_exp,        &lane_tanh,              &lane_anfis_feedforward};
  if (!anfis_) anfis_ = std::make_unique<lanes::AnfisLanes>();
  lanes::AnfisLanes& anfis = *anfis_;
  anfis.valid = false;
  b.anfis = anfis_.get();
  b.all_share = true;
  const Eigen::Vector3d q0 = options_.start_position(trajectory_);
  const Eigen::Vector3d qd0 = options_.start_velocity();
  // The sensors, as the Simulator's (validated by plan_simulation): sensing other than exact
  // comes with sampled control, and gives the law its own terms at the sensed state.
  const SensorParams& sp = options_.sensors;
  b.sensing = !sp.exact();
  if (b.sensing) {
    const Sensors sensors(sp, 1.0 / options_.control_rate);
    b.sense_noise = sp.position_noise > 0.0;
    b.sense_quantise = sp.position_resolution > 0.0;
    b.sense_difference = sp.velocity == VelocitySensing::difference;
    b.sense_filter = sp.velocity_cutoff > 0.0;
    b.sense_first = true;
    b.noise_sigma = sp.position_noise;
    b.resolution = sp.position_resolution;
    b.sense_period = sensors.period();
    b.sense_alpha = sensors.filter_gain();
    for (int i = 0; i < 3; ++i) b.qd0[i] = qd0[i];
    b.all_share = false;
  }
  b.dynamic = runs[0].actuators.dynamic();
  // The adaptive law's integration as the Simulator's (init): RK4 with the plant's stages when
  // the law runs at them (continuous control, no lag or delay), else Euler over each hold.
  b.law_rk4 = plan_.steps_per_control == 0 && !b.dynamic;
  b.law_stage = 0;
  b.law_pending = false;
  b.dt = options_.dt;
  for (int l = 0; l < width_; ++l) {
    // Lanes past count run a copy of run 0, masked from the start.
    const LaneRun& run = runs[l < count ? l : 0];
    // As the Simulator's set-up: the actuators, the controller (validated by its constructor)
    // and the plant of the run's robot in the model's posture, with its friction.
    validate(run.actuators);
    if (b.dynamic) {
      // The lane's lag and delay line (ActuatorDynamics::configure: throws InputError for a
      // delay that is not a whole number of steps).
      ActuatorDynamics& a = actuators_[static_cast<std::size_t>(l)];
      a.configure(run.actuators, options_.dt);
      b.lag.v[l] = run.actuators.time_constant > 0.0 ? 1.0 : 0.0;
      b.e_half.v[l] = a.decay_half();
      b.e_full.v[l] = a.decay_step();
      std::vector<double>& line = delay_lines_[static_cast<std::size_t>(l)];
      line.assign(3 * a.delay_length(), 0.0);
      b.delay_line[l] = line.data();
      b.delay_length[l] = static_cast<std::int64_t>(a.delay_length());
      b.delay_next[l] = 0;
      if (a.delay_length() > 0) b.any_delay = true;
    }
    if (b.sensing) {
      rng_[static_cast<std::size_t>(l)].seed(sp.seed);  // Sensors::reset
      normal_[static_cast<std::size_t>(l)].reset();
    }
    const Model model(run.model);
    // The law as the Simulator builds it (make_control_law validates it: throws InputError);
    // the laws of Slotine and Li give their settings with the defaults filled in.
    std::unique_ptr<ControlLaw> law = make_control_law(model, run.controller);
    if (const auto* sm = dynamic_cast<const SlidingModeController*>(law.get())) {
      const SlidingModeSettings& p = sm->settings();
      const BaseParameters theta = base_parameters(model);
      for (int j = 0; j < lanes::kParams; ++j) b.theta[j].v[l] = theta[j];
      set3(b.lambda, l, p.lambda);
      set3(b.sm_k, l, p.rho + p.eta);  // as the controller's k_
      set3(b.sm_phi, l, p.phi);
    } else if (run.controller.type == ControllerType::anfis_pd) {
      // The lane's own law (its evaluators' work arrays); the networks of an earlier lane's
      // model are evaluated once for both.
      anfis.law[l].reset(static_cast<AnfisPdLaw*>(law.release()));
      anfis.first[l] = l;
      for (int m = 0; m < l; ++m) {
        const LaneRun& other = runs[m < count ? m : 0];
        if (other.controller.anfis == run.controller.anfis) {
          anfis.first[l] = anfis.first[m];
          break;
        }
      }
    } else if (const auto* ad = dynamic_cast<const AdaptiveController*>(law.get())) {
      const AdaptiveSettings& p = ad->settings();
      for (int j = 0; j < lanes::kParams; ++j) {
        b.theta[j].v[l] = p.initial[j];  // reset()
        b.gain[j].v[l] = p.gain[j];
        b.lower[j].v[l] = p.lower[j];
        b.upper[j].v[l] = p.upper[j];
      }
      set3(b.lambda, l, p.lambda);
      b.dead_zone.v[l] = p.dead_zone;
    }
    if (!is_paper_controller(run.controller.type)) {
      // regressor.cpp's gravity_direction of the controller's model.
      const double n = model.gravity().norm();
      set3(b.g_hat, l, n > 0.0 ? Eigen::Vector3d(model.gravity() / n) : Eigen::Vector3d::Zero());
    }
    RobotParams plant_params = run.plant;
    plant_params.posture = run.model.posture;
    const Model plant(plant_params);
    validate(run.friction);
    friction_[static_cast<std::size_t>(l)] = run.friction;
    set_model(b.plant, l, plant);
    set_model(b.ctrl, l, model);
    set3(b.kp, l, run.controller.kp);
    set3(b.kd, l, run.controller.kd);
    set3(b.fv, l, model.viscous());
    set3(b.fc, l, model.coulomb());
    b.fmax.v[l] = run.actuators.max_force;
    b.smoothing.v[l] = run.controller.friction_smoothing;
    for (int i = 0; i < 3; ++i) {
      // As stribeck_force computes them.
      const FrictionParams& p = run.friction;
      b.st_peak.c[i].v[l] = 2.3316439815971242 * (p.breakaway[i] - p.coulomb[i]);
      b.st_fc.c[i].v[l] = p.coulomb[i];
      b.st_fv.c[i].v[l] = p.viscous[i];
      b.st_vst.c[i].v[l] = 1.4142135623730951 * p.breakaway_velocity[i];
      b.st_vc.c[i].v[l] = 0.1 * p.breakaway_velocity[i];
    }
    const bool friction = run.friction.any();
    b.has_friction.v[l] = friction ? 1.0 : 0.0;
    if (friction) b.any_friction = true;
    if (friction && run.friction.model == FrictionModel::lugre) b.lugre = true;
    const bool share = !b.sensing && plant.params() == model.params();
    b.share.v[l] = share ? 1.0 : 0.0;
    if (!share) b.all_share = false;
    set3(b.q, l, q0);
    set3(b.qd, l, qd0);
    set3(b.sensed_q, l, q0);
    set3(b.sensed_qd, l, qd0);
    b.live.v[l] = l < count ? 1.0 : 0.0;
    b.stop_limb[l] = -1;
  }
  b.friction = friction_.data();
  count_ = count;
  for (int l = 0; l < width_; ++l) {
    SimulationResult& r = results_[static_cast<std::size_t>(l)];
    r.status = SimulationStatus{};
    r.trace.clear();
    r.trace.state_names.clear();
    if (b.law == lanes::kAdaptive && l < count) {
      for (int j = 0; j < lanes::kParams; ++j) r.trace.state_names.emplace_back(estimate_name(j));
    }
    // A trace's storage from an earlier start() goes.
    if (recording_ == Recording::metrics) r.trace.release_samples();
    r.trace.reserve(l < count && recording_ == Recording::trace ? plan_.samples : 0);
    r.last_state.assign(b.law == lanes::kAdaptive && l < count ? lanes::kParams : 0, 0.0);
    metrics_[static_cast<std::size_t>(l)] = MetricsAccumulator(options_.settle_time, period_);
    r.metrics = Metrics{};
    r.steps = 0;
    r.controller_evaluations = 0;
    r.saturated_evaluations = 0;
    r.peak_requested_force = 0.0;
    finished_[static_cast<std::size_t>(l)] = l >= count;
  }
  step_ = 0;
  stops_finished_ = 0;
  running_ = true;
  ref_ = trajectory_.at(0.0);
}

void LaneSimulator::record(std::int64_t /*k*/, double t) {
  const Block& b = *block_;
  for (int l = 0; l < count_; ++l) {
    if (b.live.v[l] == 0.0) continue;
    SimulationResult& r = results_[static_cast<std::size_t>(l)];
    const Eigen::Vector3d q = get3(b.q, l);
    const Eigen::Vector3d qd = get3(b.qd, l);
    const std::array<bool, 3> saturated = {b.saturated.c[0].v[l] != 0.0,
                                           b.saturated.c[1].v[l] != 0.0,
                                           b.saturated.c[2].v[l] != 0.0};
    const Eigen::Vector3d force = get3(b.force, l);
    const Eigen::Vector3d requested = get3(b.requested, l);
    if (recording_ == Recording::metrics) {
      metrics_[static_cast<std::size_t>(l)].add(t, ref_.q - q, ref_.qd - qd, force, requested,
                                                qd, saturated);
      if (b.law == lanes::kAdaptive) {  // the law's state, theta_hat
        for (int j = 0; j < lanes::kParams; ++j) {
          r.last_state[static_cast<std::size_t>(j)] = b.theta[j].v[l];
        }
      }
      continue;
    }
    Trace& tr = r.trace;
    tr.t.push_back(t);
    tr.q.push_back(q);
    tr.qd.push_back(qd);
    tr.q_des.push_back(ref_.q);
    tr.qd_des.push_back(ref_.qd);
    tr.qdd_des.push_back(ref_.qdd);
    tr.e.push_back(ref_.q - q);
    tr.edot.push_back(ref_.qd - qd);
    tr.force.push_back(force);
    tr.requested.push_back(requested);
    tr.friction.push_back(get3(b.ff, l));
    tr.q_sensed.push_back(get3(b.sensed_q, l));
    tr.qd_sensed.push_back(get3(b.sensed_qd, l));
    PassiveAngles a;  // passive_angles()
    for (int i = 0; i < 3; ++i) {
      a.theta1[i] = std::atan2(b.e1y.c[i].v[l], b.e1x.c[i].v[l]);
      a.theta2[i] = std::atan2(b.e2y.c[i].v[l], b.e2x.c[i].v[l]);
    }
    tr.angles.push_back(a);
    tr.saturated.push_back(saturated);
    if (b.law == lanes::kAdaptive) {  // the law's state, theta_hat
      for (int j = 0; j < lanes::kParams; ++j) tr.state.push_back(b.theta[j].v[l]);
    }
  }
}

void LaneSimulator::finish_lane(int l) {
  const Block& b = *block_;
  SimulationResult& r = results_[static_cast<std::size_t>(l)];
  SimulationStatus& s = r.status;
  switch (b.stop_code[l]) {
    case lanes::kNonFinite:
      s.code = SimulationStatusCode::non_finite;
      break;
    case lanes::kSingular:
      s.code = SimulationStatusCode::singular;
      break;
    case lanes::kLeftWorkspace:
      s.code = SimulationStatusCode::left_workspace;
      break;
    default:
      s.code = SimulationStatusCode::ok;
      break;
  }
  if (!s.ok()) {
    s.time = b.stop_time[l];
    s.limb = b.stop_limb[l];
    s.position = {b.stop_position[0][l], b.stop_position[1][l], b.stop_position[2][l]};
    s.singularity_measure = b.stop_measure[l];
  }
  r.steps = static_cast<std::int64_t>(b.steps.v[l]);
  r.controller_evaluations = static_cast<std::int64_t>(b.evaluations.v[l]);
  r.saturated_evaluations = static_cast<std::int64_t>(b.saturated_evaluations.v[l]);
  r.peak_requested_force = b.peak_requested.v[l];
  r.trace.complete = s.ok();
  if (recording_ == Recording::metrics) {
    r.metrics = metrics_[static_cast<std::size_t>(l)].metrics();
  } else {
    r.metrics = compute_metrics(r.trace, options_.settle_time, period_);
    r.trace.last_state(r.last_state);
  }
  finished_[static_cast<std::size_t>(l)] = true;
}

void LaneSimulator::finish_stopped() {
  if (block_->stops == stops_finished_) return;  // the common case: no lane stopped
  stops_finished_ = block_->stops;
  for (int l = 0; l < count_; ++l) {
    if (!finished_[static_cast<std::size_t>(l)] && block_->live.v[l] == 0.0) finish_lane(l);
  }
}

bool LaneSimulator::step() {
  if (!running_) return false;
  Block& b = *block_;
  const std::int64_t k = step_;
  const double h = options_.dt;
  const double t = static_cast<double>(k) * h;
  const bool tick = plan_.steps_per_control == 0 || k % plan_.steps_per_control == 0;
  if (tick && b.sense_noise) {
    // The tick's noise, from each lane's own generator in Sensors::measure's order (x, y, z).
    // A lane that stops at this step's observation draws too: its generator is not read again.
    for (int l = 0; l < count_; ++l) {
      if (b.live.v[l] == 0.0) continue;
      std::mt19937_64& rng = rng_[static_cast<std::size_t>(l)];
      std::normal_distribution<double>& normal = normal_[static_cast<std::size_t>(l)];
      for (int i = 0; i < 3; ++i) b.noise.c[i].v[l] = normal(rng);
    }
  }
  b.law_step = k;
  const bool any = kernel_->begin_step(b, t, tick, to_ref(ref_));
  finish_stopped();
  if (!any) {
    running_ = false;
    return false;
  }
  if (k % plan_.steps_per_sample == 0) record(k, t);
  if (k == plan_.total_steps) {
    for (int l = 0; l < count_; ++l) {
      if (!finished_[static_cast<std::size_t>(l)]) finish_lane(l);
    }
    running_ = false;
    return false;
  }
  // The references of the step's stages, as Simulator::step_with computes them.
  const double t_mid = (static_cast<double>(k) + 0.5) * h;
  const double t_end = static_cast<double>(k + 1) * h;
  ref_ = trajectory_.at(t_end);
  // With a lag or a delay the command is held over the step (Simulator::init).
  const bool stages = plan_.steps_per_control == 0 && !b.dynamic;
  if (stages) {
    if (circle_) {
      ref_mid_ = circle_back_(ref_);  // as Simulator::step_with
    } else {
      ref_mid_ = trajectory_.at(t_mid);
    }
  }
  kernel_->advance(b, k, h, stages, to_ref(ref_mid_), to_ref(ref_));
  finish_stopped();
  if (b.stops >= count_) {  // every lane has stopped (the lanes past count_ never ran)
    running_ = false;
    return false;
  }
  step_ = k + 1;
  return true;
}

void LaneSimulator::run() {
  while (step()) {
  }
}

std::vector<SimulationResult> simulate_lanes(const Trajectory& trajectory,
                                             const SimulationOptions& options,
                                             const std::vector<LaneRun>& runs, int width,
                                             Recording recording) {
  std::vector<SimulationResult> out;
  out.reserve(runs.size());
  if (runs.empty()) return out;
  LaneSimulator sim(trajectory, options, width);
  sim.set_recording(recording);
  const int w = sim.width();
  for (std::size_t first = 0; first < runs.size(); first += static_cast<std::size_t>(w)) {
    const int count = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(w),
                                                             runs.size() - first));
    sim.start(runs.data() + first, count);
    sim.run();
    for (int l = 0; l < count; ++l) out.push_back(sim.release_result(l));
  }
  return out;
}

}  // namespace cpmsim
