#include "cpmsim/sim/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>

#include <fmt/format.h>

#include "cpmsim/error.hpp"
#include "cpmsim/sim/moves.hpp"

namespace cpmsim {

namespace {

// Upper bound on trace length: about 310 bytes a sample, so 3.1 GB at most.
constexpr std::int64_t kMaxSamples = 10'000'000;
constexpr std::int64_t kMaxSteps = 4'000'000'000;

}  // namespace

const char* status_name(SimulationStatusCode code) {
  switch (code) {
    case SimulationStatusCode::ok:
      return "ok";
    case SimulationStatusCode::non_finite:
      return "non_finite";
    case SimulationStatusCode::singular:
      return "singular";
    case SimulationStatusCode::left_workspace:
      return "left_workspace";
    case SimulationStatusCode::stopped_early:
      return "stopped_early";
  }
  return "unknown";
}

std::string SimulationStatus::message() const {
  const std::string where =
      fmt::format("at t = {:.6g} s, platform at ({:.6g}, {:.6g}, {:.6g}) m", time, position.x(),
                  position.y(), position.z());
  switch (code) {
    case SimulationStatusCode::ok:
      return "completed";
    case SimulationStatusCode::non_finite:
      if (detail[0] != '\0') {
        return fmt::format("stopped: the plant failed {}: {}", where, detail.data());
      }
      return fmt::format("stopped: non-finite state, force or acceleration {}", where);
    case SimulationStatusCode::singular:
      return fmt::format(
          "stopped: limb {} is singular {} (|sin(th{}1 - th{}2)| = {:.3g}, below the margin)",
          limb + 1, where, limb + 1, limb + 1, singularity_measure);
    case SimulationStatusCode::left_workspace:
      return fmt::format("stopped: limb {} cannot reach the platform {} (outside the workspace)",
                         limb + 1, where);
    case SimulationStatusCode::stopped_early:
      return fmt::format("stopped early {}: a stop condition of the search was met", where);
  }
  return "unknown status";
}

void Trace::reserve(std::size_t n) {
  t.reserve(n);
  q.reserve(n);
  qd.reserve(n);
  q_des.reserve(n);
  qd_des.reserve(n);
  qdd_des.reserve(n);
  e.reserve(n);
  edot.reserve(n);
  force.reserve(n);
  requested.reserve(n);
  friction.reserve(n);
  q_sensed.reserve(n);
  qd_sensed.reserve(n);
  angles.reserve(n);
  saturated.reserve(n);
  state.reserve(n * state_names.size());
}

void Trace::clear() {
  t.clear();
  q.clear();
  qd.clear();
  q_des.clear();
  qd_des.clear();
  qdd_des.clear();
  e.clear();
  edot.clear();
  force.clear();
  requested.clear();
  friction.clear();
  q_sensed.clear();
  qd_sensed.clear();
  angles.clear();
  saturated.clear();
  state.clear();
  complete = true;
}

void Trace::release_samples() {
  Trace empty;
  empty.state_names = std::move(state_names);
  *this = std::move(empty);
}

void Trace::last_state(std::vector<double>& out) const {
  if (size() == 0) return;
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = state_at(size() - 1, i);
}

void MetricsAccumulator::add(double t, const Eigen::Vector3d& e, const Eigen::Vector3d& edot,
                             const Eigen::Vector3d& force, const Eigen::Vector3d& requested,
                             const Eigen::Vector3d& qd, const std::array<bool, 3>& saturated) {
  const bool first = samples_ == 0;
  // The sizing figures (ActuatorSizing), the per-period works over [0, periods x period] when
  // period > 0 and a sample lies at such an end.
  const Eigen::Vector3d& F = force;
  const Eigen::Vector3d p = F.cwiseProduct(qd);
  sum_f2_ += F.cwiseAbs2();
  sum_r2_ += requested.cwiseAbs2();
  peak_f_ = peak_f_.cwiseMax(F.cwiseAbs());
  peak_r_ = peak_r_.cwiseMax(requested.cwiseAbs());
  peak_v_ = peak_v_.cwiseMax(qd.cwiseAbs());
  peak_p_ = peak_p_.cwiseMax(p.cwiseAbs());
  if (!first) {
    const double h = t - t_prev_;
    net_ += 0.5 * h * (p_prev_ + p);
    positive_ += 0.5 * h * (p_prev_.cwiseMax(0.0) + p.cwiseMax(0.0));
  }
  p_prev_ = p;
  if (period_ > 0.0 && !first) {
    // The last whole period ending at a sample: its count, then the works up to that sample.
    const double r = t / period_;
    const double whole = std::round(r);
    if (whole >= 1.0 && std::abs(r - whole) <= 1e-9 * whole) {
      periods_ = static_cast<std::size_t>(whole);
      net_at_period_ = net_;
      positive_at_period_ = positive_;
    }
  }
  // The errors.
  const double e2 = e.squaredNorm();
  sum_e2_ += e2;
  sum_v2_ += edot.squaredNorm();
  const bool sat = saturated[0] || saturated[1] || saturated[2];
  if (t >= settle_ - 1e-12) {
    ++after_;
    max_error_after_ = std::max(max_error_after_, std::sqrt(e2));
    if (sat) ++saturated_after_;
    if (!first && t_prev_ >= settle_ - 1e-12) {
      // Once one sample is settled every later one is: the steps run from the sample before
      // the first counted one to the last.
      if (steps_ == 0) t_steps_from_ = t_prev_;
      step_sum_ += (F - f_prev_).cwiseAbs();
      ++steps_;
    }
  }
  peak_force_ = std::max(peak_force_, F.cwiseAbs().maxCoeff());
  if (sat) ++saturated_;
  f_prev_ = F;
  t_prev_ = t;
  ++samples_;
}

Metrics MetricsAccumulator::metrics() const {
  Metrics m;
  m.samples = samples_;
  if (m.samples == 0) return m;
  const double count = static_cast<double>(samples_);
  for (int i = 0; i < 3; ++i) {
    ActuatorSizing& a = m.actuators[static_cast<std::size_t>(i)];
    a.peak_force = peak_f_[i];
    a.rms_force = std::sqrt(sum_f2_[i] / count);
    a.peak_requested_force = peak_r_[i];
    a.rms_requested_force = std::sqrt(sum_r2_[i] / count);
    a.peak_speed = peak_v_[i];
    a.peak_power = peak_p_[i];
    a.positive_work = positive_[i];
    a.net_work = net_[i];
    if (periods_ > 0) {
      a.positive_work_per_period = positive_at_period_[i] / static_cast<double>(periods_);
      a.net_work_per_period = net_at_period_[i] / static_cast<double>(periods_);
    }
  }
  m.period = period_ > 0.0 ? period_ : 0.0;
  m.periods = periods_;
  m.samples_after_settle = after_;
  m.max_position_error_after_settle = max_error_after_;
  m.peak_force = peak_force_;
  const double n = count;
  m.position_rsme = std::sqrt(sum_e2_ / n);
  m.velocity_rsme = std::sqrt(sum_v2_ / n);
  m.saturated_fraction = static_cast<double>(saturated_) / n;
  if (m.samples_after_settle > 0) {
    m.saturated_fraction_after_settle =
        static_cast<double>(saturated_after_) / static_cast<double>(m.samples_after_settle);
  }
  if (steps_ > 0) {
    m.force_step_after_settle = step_sum_.maxCoeff() / static_cast<double>(steps_);
    // The steps run from the first sample after settle_time to the last (chattering.hpp).
    const double span = t_prev_ - t_steps_from_;
    m.chattering = (step_sum_ / span).sum();
  }
  return m;
}

Metrics compute_metrics(const Trace& trace, double settle_time, double period) {
  MetricsAccumulator acc(settle_time, period);
  for (std::size_t k = 0; k < trace.size(); ++k) {
    acc.add(trace.t[k], trace.e[k], trace.edot[k], trace.force[k], trace.requested[k],
            trace.qd[k], trace.saturated[k]);
  }
  return acc.metrics();
}

SimulationPlan plan_simulation(const SimulationOptions& o, double trajectory_duration) {
  SimulationPlan plan;
  if (!std::isfinite(o.dt) || !(o.dt > 0.0)) {
    throw InputError(fmt::format("simulation.dt = {}: must be a finite number > 0 [s]", o.dt), "simulation.dt");
  }
  if (!std::isfinite(o.sample_rate) || !(o.sample_rate > 0.0)) {
    throw InputError(fmt::format("simulation.sample_rate = {}: must be a finite number > 0 [Hz]",
                                 o.sample_rate), "simulation.sample_rate");
  }
  if (!std::isfinite(o.settle_time) || o.settle_time < 0.0) {
    throw InputError(fmt::format("simulation.settle_time = {}: must be a finite number >= 0 [s]",
                                 o.settle_time), "simulation.settle_time");
  }
  if (!std::isfinite(o.settle_band) || !(o.settle_band > 0.0)) {
    throw InputError(fmt::format("simulation.settle_band = {}: must be a finite number > 0 [m]",
                                 o.settle_band), "simulation.settle_band");
  }
  if (!std::isfinite(o.control_rate) || o.control_rate < 0.0) {
    throw InputError(fmt::format(
        "simulation.control_rate = {}: must be a finite number >= 0 [Hz] (0 = continuous)",
        o.control_rate), "simulation.control_rate");
  }
  if (!std::isfinite(o.singularity_margin) || o.singularity_margin < 0.0 ||
      o.singularity_margin >= 1.0) {
    throw InputError(fmt::format("simulation.singularity_margin = {}: must be in [0, 1)",
                                 o.singularity_margin), "simulation.singularity_margin");
  }
  plan.duration = o.duration ? *o.duration : trajectory_duration;
  // The run lasts simulation.duration if set, else the trajectory's duration.
  const char* duration_key = o.duration ? "simulation.duration" : "trajectory.duration";
  if (!std::isfinite(plan.duration) || !(plan.duration > 0.0)) {
    throw InputError(fmt::format("{} = {}: must be a finite number > 0 [s]", duration_key,
                                 plan.duration),
                     duration_key);
  }
  const double sample_period = 1.0 / o.sample_rate;
  if (sample_period < o.dt * (1.0 - 1e-9)) {
    throw InputError(fmt::format(
        "simulation.dt = {} s is larger than the sample period 1/sample_rate = {} s", o.dt,
        sample_period), "simulation.dt");
  }
  const auto sps = integer_ratio(sample_period, o.dt);
  if (!sps) {
    throw InputError(fmt::format(
        "simulation.sample_rate = {} Hz: the sample period {} s must be a whole multiple of "
        "dt = {} s",
        o.sample_rate, sample_period, o.dt), "simulation.sample_rate");
  }
  plan.steps_per_sample = *sps;
  // A run too long for any trace (simulation.duration = 1e300 s) says so, not "not a whole
  // multiple" (the ratio is beyond the exact integers of a double).
  if (!(plan.duration / sample_period <= 9.0e15)) {
    throw InputError(fmt::format(
        "{} = {} s: {:.6g} samples at sample_rate = {} Hz exceed the limit of {} samples; "
        "lower sample_rate or the duration",
        duration_key, plan.duration, plan.duration / sample_period, o.sample_rate, kMaxSamples),
        duration_key);
  }
  const auto samples = integer_ratio(plan.duration, sample_period);
  if (!samples) {
    throw InputError(fmt::format(
        "{} = {} s: the run must last a whole multiple of the sample period {} s (sample_rate "
        "= {} Hz)",
        duration_key, plan.duration, sample_period, o.sample_rate), duration_key);
  }
  // samples * steps_per_sample can exceed the int64 range (dt = 1e-15 s): compare by division.
  if (*samples + 1 > kMaxSamples || *samples > kMaxSteps / plan.steps_per_sample) {
    throw InputError(fmt::format(
        "{} = {} s: {} samples and {:.6g} RK4 steps exceed the limits of {} samples and {} "
        "steps; lower sample_rate or the duration, or raise dt",
        duration_key, plan.duration, *samples + 1,
        static_cast<double>(*samples) * static_cast<double>(plan.steps_per_sample), kMaxSamples,
        kMaxSteps), duration_key);
  }
  plan.total_steps = *samples * plan.steps_per_sample;
  if (o.control_rate > 0.0) {
    const double control_period = 1.0 / o.control_rate;
    const auto spc = integer_ratio(control_period, o.dt);
    if (!spc) {
      throw InputError(fmt::format(
          "simulation.control_rate = {} Hz: the control period {} s must be a whole multiple of "
          "dt = {} s",
          o.control_rate, control_period, o.dt), "simulation.control_rate");
    }
    plan.steps_per_control = *spc;
  }
  for (const auto* v : {&o.initial_position, &o.initial_velocity}) {
    if (*v && !(*v)->allFinite()) {
      throw InputError(fmt::format("simulation.{}: must be finite",
                                   v == &o.initial_position ? "initial_position"
                                                            : "initial_velocity"), v == &o.initial_position ? "simulation.initial_position" : "simulation.initial_velocity");
    }
  }
  validate(o.sensors, o.control_rate);
  plan.samples = static_cast<std::size_t>(*samples + 1);
  return plan;
}

Simulator::Simulator(Plant& plant, ControlLaw& law, Trajectory trajectory,
                     const SimulationOptions& options, const ActuatorParams& actuators)
    : plant_(&plant),
      law_(&law),
      trajectory_(std::move(trajectory)),
      options_(options),
      actuator_params_(actuators),
      plan_(plan_simulation(options_, trajectory_.duration())) {
  init();
}

Simulator::Simulator(const Model& model, Trajectory trajectory, const ControllerParams& controller,
                     const SimulationOptions& options, const ActuatorParams& actuators)
    : owned_plant_(std::make_unique<AnalyticPlant>(model)),
      owned_law_(make_control_law(model, controller)),
      plant_(owned_plant_.get()),
      law_(owned_law_.get()),
      trajectory_(std::move(trajectory)),
      options_(options),
      actuator_params_(actuators),
      plan_(plan_simulation(options_, trajectory_.duration())) {
  init();
}

Simulator::~Simulator() = default;

void Simulator::init() {
  validate(actuator_params_);
  analytic_ = dynamic_cast<AnalyticPlant*>(plant_);
  builtin_ = dynamic_cast<Controller*>(law_);
  const Model* pm = plant_->model();
  const Model* lm = law_->model();
  // Sensors other than exact give the law another state than the plant's: its own terms then.
  sensing_ = !options_.sensors.exact();
  // Exact sensing at every step of the analytic plant (whose state apply() leaves as observed):
  // what the law read at a sample's step is the plant's state there.
  sensed_is_state_ = !sensing_ && plan_.steps_per_control == 0 && analytic_ != nullptr;
  share_terms_ =
      !sensing_ && pm != nullptr && lm != nullptr && pm->params() == lm->params();
  dynamic_ = actuator_params_.dynamic();
  if (dynamic_) actuators_.configure(actuator_params_, options_.dt);
  sensors_ = Sensors(options_.sensors, plan_.steps_per_control > 0 ? 1.0 / options_.control_rate
                                                                   : 0.0);
  // With a lag or a delay the command is held over each step (actuators.hpp).
  stages_ = plan_.steps_per_control == 0 && plant_->evaluates_stages() && !dynamic_;
  law_states_ = law_->state_size();
  if (law_states_ < 0 || law_states_ > kMaxLawState) {
    throw InputError(fmt::format("the control law's state_size() = {}: must be in [0, {}]",
                                 law_states_, kMaxLawState));
  }
  // The analytic plant's RK4 calls the stages in a known order (t + h/2 twice, then t + h).
  law_rk4_ = law_states_ > 0 && stages_ && analytic_ != nullptr;
  for (int i = 0; i < law_states_; ++i) result_.trace.state_names.emplace_back(law_->state_name(i));
  plant_->set_singularity_margin(options_.singularity_margin);
  q0_ = options_.start_position(trajectory_);
  qd0_ = options_.start_velocity();
  if (!plant_->reset(q0_, qd0_)) {
    throw InputError(fmt::format("simulation.initial_position = ({:.6g}, {:.6g}, {:.6g}) m: the "
                                 "plant cannot be placed there (outside its workspace)",
                                 q0_.x(), q0_.y(), q0_.z()),
                     "simulation.initial_position");
  }
  result_.trace.reserve(plan_.samples);
  period_ = repeat_period(trajectory_);
  if (const auto* circle = std::get_if<CircleTrajectory>(&trajectory_.variant())) {
    circle_ = true;
    circle_back_ = CircleHalfStepBack(*circle, options_.dt);
  }
}

void Simulator::stop(SimulationStatusCode code, double t, const Eigen::Vector3d& q, int limb,
                     double measure, const char* detail) {
  SimulationStatus& s = result_.status;
  s.code = code;
  s.time = t;
  s.limb = limb;
  s.position = q;
  s.singularity_measure = measure;
  set_detail(s.detail, detail);
}

bool Simulator::plant_stopped(const Plant& plant) {
  const PlantEvent& e = plant.event();
  switch (e.code) {
    case PlantEventCode::none:
    case PlantEventCode::interrupted:  // the loop has recorded why
      break;
    case PlantEventCode::non_finite:
      stop(SimulationStatusCode::non_finite, e.time, e.position, e.limb, e.measure,
           e.detail.data());
      break;
    case PlantEventCode::singular:
      stop(SimulationStatusCode::singular, e.time, e.position, e.limb, e.measure);
      break;
    case PlantEventCode::left_workspace:
      stop(SimulationStatusCode::left_workspace, e.time, e.position, e.limb, e.measure);
      break;
  }
  return finish();
}

// The control law at a state, then the actuators; false (status set) to stop.
template <class L>
bool Simulator::control(L& law, double t, const TrajectoryPoint& ref, const Eigen::Vector3d& q,
                        const Eigen::Vector3d& qd, const DynamicsTerms* plant_terms) {
  const ControlStatus status =
      law.compute(t, ref, q, qd, share_terms_ ? plant_terms : nullptr, out_.requested);
  if (status != ControlStatus::ok) return control_failed(status, t, q);
  // saturate(actuator_params_, out_), its results kept in registers: the counts below read the
  // flags, and the command is stored twice from them (not stored, then read back: a vector load
  // of scalar stores just made waits for them).
  // The request of a law that succeeded is finite, and for a finite f saturate()'s
  // sat ? sign(f) fmax : f is f clamped to [-fmax, fmax], to the bit (-0 and +-fmax included),
  // without branches.
  const double fmax = actuator_params_.max_force;
  const Eigen::Vector3d& r = out_.requested;
  const auto over = [fmax](double f) { return (f > fmax) | (f < -fmax); };
  const auto clamp = [fmax](double f) { return std::min(std::max(f, -fmax), fmax); };
  const bool s0 = over(r[0]);
  const bool s1 = over(r[1]);
  const bool s2 = over(r[2]);
  const Eigen::Vector3d command(clamp(r[0]), clamp(r[1]), clamp(r[2]));
  out_.saturated = {s0, s1, s2};
  out_.commanded = command;
  out_.force = command;
  const bool any = s0 | s1 | s2;
  ++result_.controller_evaluations;
  if (any) ++result_.saturated_evaluations;
  // requested.cwiseAbs().maxCoeff(): the largest of three finite values, in any order.
  const double peak = std::max(std::max(std::abs(r[0]), std::abs(r[1])), std::abs(r[2]));
  if (peak > result_.peak_requested_force) result_.peak_requested_force = peak;
  if (any && options_.stop_on_saturation) {
    stop(SimulationStatusCode::stopped_early, t, q, -1, 0.0);
    return false;
  }
  return true;
}

// control()'s end when the law fails: the safe command (no force), counted as an evaluation,
// and the stop. Out of the loop's way.
bool Simulator::control_failed(ControlStatus status, double t, const Eigen::Vector3d& q) {
  out_.requested.setZero();
  out_.force.setZero();
  out_.saturated = {false, false, false};
  ++result_.controller_evaluations;
  stop(status == ControlStatus::model_unreachable ? SimulationStatusCode::left_workspace
                                                  : SimulationStatusCode::non_finite,
       t, q, -1, 0.0);
  return false;
}

inline const TrajectoryPoint& Simulator::reference_at(double t) {
  // The plant's stages come at the times the loop prepared (RK4: t + h/2 and t + h, computed
  // the same way); any other integrator's stage gets the trajectory at its own time.
  if (t == t_end_) return ref_;
  if (t == t_mid_) return ref_mid_;
  ref_other_ = trajectory_.at(t);
  return ref_other_;
}

// The law's internal state before an evaluation at step k: at RK4 stage j (2-4) the state of
// that stage, x0 + c_j h k_{j-1} (c = 1/2, 1/2, 1); at a control tick the Euler update over the
// hold just ended, x += (steps since the last tick) h x'.
template <class L>
void Simulator::law_state_before(L& law, std::int64_t k) {
  if (law_rk4_) {
    if (law_stage_ >= 1 && law_stage_ <= 3) {
      const double c = law_stage_ == 3 ? options_.dt : 0.5 * options_.dt;
      law_tmp_ = law_x0_ + c * law_k_;
      law.set_state(law_tmp_);
    }
    return;
  }
  if (law_pending_) {
    law.get_state(law_tmp_);
    law_tmp_ += (static_cast<double>(k - law_tick_step_) * options_.dt) * law_k_;
    law.set_state(law_tmp_);
    law_pending_ = false;
  }
}

// ... and after it: x' of the stage, RK4's weights, and at stage 4 the step's new state,
// x0 + h/6 (k1 + 2 k2 + 2 k3 + k4); or x' of the tick for the next Euler update.
template <class L>
void Simulator::law_state_after(L& law, std::int64_t k) {
  law.state_derivative(law_k_);
  if (!law_rk4_) {
    law_tick_step_ = k;
    law_pending_ = true;
    return;
  }
  if (law_stage_ == 0) {  // stage 1, at the step's start
    law.get_state(law_x0_);
    law_sum_ = law_k_;
    law_stage_ = 1;
  } else if (law_stage_ <= 3) {
    law_sum_ += (law_stage_ == 3 ? 1.0 : 2.0) * law_k_;
    if (law_stage_ == 3) {
      law_tmp_ = law_x0_ + (options_.dt / 6.0) * law_sum_;
      law.set_state(law_tmp_);
      law_stage_ = 0;
    } else {
      ++law_stage_;
    }
  }
}

template <class L>
bool Simulator::stage_control(L& law, double t, const Eigen::Vector3d& q,
                              const Eigen::Vector3d& qd, const DynamicsTerms* plant_terms,
                              Eigen::Vector3d& force) {
  if constexpr (!std::is_same_v<L, Controller>) {
    if (law_rk4_) law_state_before(law, step_);
  }
  if (!control(law, t, reference_at(t), q, qd, plant_terms)) return false;
  if constexpr (!std::is_same_v<L, Controller>) {
    if (law_rk4_) law_state_after(law, step_);
  }
  force = out_.force;
  return true;
}

// The stages of a known law type, so that the plant's calls to it are direct.
template <class L>
struct Simulator::Stages final : StageForce {
  Simulator* sim;
  L* law;
  Stages(Simulator* s, L* l) : sim(s), law(l) {}
  bool stage_force(double t, const Eigen::Vector3d& q, const Eigen::Vector3d& qd,
                   const DynamicsTerms* plant_terms, Eigen::Vector3d& force) override {
    return sim->stage_control(*law, t, q, qd, plant_terms, force);
  }
};

bool Simulator::stage_force(double t, const Eigen::Vector3d& q, const Eigen::Vector3d& qd,
                            const DynamicsTerms* plant_terms, Eigen::Vector3d& force) {
  return stage_control(*law_, t, q, qd, plant_terms, force);
}

// The stages of a step with actuator dynamics: the lag's response to the command held, at the
// stage's time.
struct Simulator::LagStages final : StageForce {
  const Simulator* sim;
  explicit LagStages(const Simulator* s) : sim(s) {}
  bool stage_force(double t, const Eigen::Vector3d& /*q*/, const Eigen::Vector3d& /*qd*/,
                   const DynamicsTerms* /*plant_terms*/, Eigen::Vector3d& force) override {
    const ActuatorDynamics& a = sim->actuators_;
    if (t == sim->t_mid_) {
      force = a.force_half();
    } else if (t == sim->t_end_) {
      force = a.force_end();
    } else {
      force = a.force_at(t - sim->time());
    }
    return true;
  }
};

void Simulator::record(double t, const Plant& plant) {
  // Valid right after the step's observation and control: the plant's state and angles, ref_
  // and the actuators' output belong to time t.
  const Eigen::Vector3d& q = plant.position();
  const Eigen::Vector3d& qd = plant.velocity();
  if (law_states_ > 0) law_->get_state(law_tmp_);
  if (recording_ == Recording::metrics) {
    // The metrics as they go (finish() computes a trace's from it: one pass, vectorised).
    metrics_.add(t, ref_.q - q, ref_.qd - qd, out_.force, out_.requested, qd, out_.saturated);
    for (int i = 0; i < law_states_; ++i) result_.last_state[static_cast<std::size_t>(i)] = law_tmp_[i];
    return;
  }
  Trace& tr = result_.trace;
  tr.t.push_back(t);
  tr.q.push_back(q);
  tr.qd.push_back(qd);
  tr.q_des.push_back(ref_.q);
  tr.qd_des.push_back(ref_.qd);
  tr.qdd_des.push_back(ref_.qdd);
  tr.e.push_back(ref_.q - q);
  tr.edot.push_back(ref_.qd - qd);
  tr.force.push_back(out_.force);
  tr.requested.push_back(out_.requested);
  tr.friction.push_back(plant.friction());
  tr.q_sensed.push_back(sensed_is_state_ ? q : sensed_q_);
  tr.qd_sensed.push_back(sensed_is_state_ ? qd : sensed_qd_);
  tr.angles.push_back(plant.angles());
  tr.saturated.push_back(out_.saturated);
  for (int i = 0; i < law_states_; ++i) tr.state.push_back(law_tmp_[i]);
}

void Simulator::reset() {
  result_.status = SimulationStatus{};
  result_.trace.clear();
  if (static_cast<int>(result_.trace.state_names.size()) != law_states_) {  // after release_result()
    for (int i = 0; i < law_states_; ++i) {
      result_.trace.state_names.emplace_back(law_->state_name(i));
    }
  }
  // Allocates only after release_result() (or for a longer recording).
  result_.trace.reserve(recording_ == Recording::trace ? plan_.samples : 0);
  result_.last_state.assign(static_cast<std::size_t>(law_states_), 0.0);
  metrics_ = MetricsAccumulator(options_.settle_time, period_);
  result_.metrics = Metrics{};
  result_.steps = 0;
  result_.controller_evaluations = 0;
  result_.saturated_evaluations = 0;
  result_.peak_requested_force = 0.0;
  step_ = 0;
  finished_ = false;
  out_ = ActuatorOutput{};
  law_->reset();
  law_pending_ = false;
  law_stage_ = 0;
  plant_->reset(q0_, qd0_);  // succeeded once in the constructor
  actuators_.reset();
  sensors_.reset(qd0_);
  sensed_q_ = q0_;
  sensed_qd_ = qd0_;
  ref_ = trajectory_.at(0.0);
}

bool Simulator::step() {
  // The analytic plant with the paper's controller: the same loop without virtual calls.
  if (analytic_ != nullptr && builtin_ != nullptr) return step_with(*analytic_, *builtin_);
  return step_with(*plant_, *law_);
}

template <class P, class L>
bool Simulator::step_with(P& plant, L& law) {
  if (finished_) return false;
  const std::int64_t k = step_;
  const double h = options_.dt;
  const double t = static_cast<double>(k) * h;
  // ref_ holds q_d(t): from reset(), or the end of the previous step.
  if (!plant.observe(t)) return plant_stopped(plant);
  const bool tick = plan_.steps_per_control == 0 || k % plan_.steps_per_control == 0;
  if (tick) {
    const Eigen::Vector3d* q = &plant.position();
    const Eigen::Vector3d* qd = &plant.velocity();
    if (sensing_) {
      sensors_.measure(*q, *qd);
      q = &sensors_.position();
      qd = &sensors_.velocity();
    }
    // What the law read, for the trace; when it reads the plant's state at every step, record()
    // takes that state itself.
    if (!sensed_is_state_) {
      sensed_q_ = *q;
      sensed_qd_ = *qd;
    }
    if constexpr (!std::is_same_v<L, Controller>) {
      if (law_states_ > 0) {
        law_stage_ = 0;
        law_state_before(law, k);
      }
    }
    if (!control(law, t, ref_, *q, *qd, plant.terms())) return finish();
    if constexpr (!std::is_same_v<L, Controller>) {
      if (law_states_ > 0) law_state_after(law, k);
    }
  }
  if (dynamic_) {
    out_.force = actuators_.begin(out_.commanded);
    // A plant that holds one force over the step gets the lag's mean (the step's impulse).
    held_ = plant.evaluates_stages() ? out_.force : actuators_.mean_force();
    if (!plant.apply(t, held_)) return plant_stopped(plant);
  } else if (!plant.apply(t, out_.force)) {
    return plant_stopped(plant);
  }
  if (k % plan_.steps_per_sample == 0) {
    record(t, plant);
    if (options_.stop_if_error_after_settle_exceeds && t >= options_.settle_time - 1e-12 &&
        (ref_.q - plant.position()).norm() >= *options_.stop_if_error_after_settle_exceeds) {
      stop(SimulationStatusCode::stopped_early, t, plant.position(), -1, 0.0);
      return finish();
    }
  }
  if (k == plan_.total_steps) return finish();
  // The reference once per distinct stage time: t + h/2 serves stages 2 and 3 of RK4, t + h
  // stage 4 and the next step's start. (The step's start is done with ref_: it now takes
  // q_d(t + h).)
  t_mid_ = (static_cast<double>(k) + 0.5) * h;
  t_end_ = static_cast<double>(k + 1) * h;
  ref_ = trajectory_.at(t_end_);
  bool advanced;
  if (stages_) {
    if (circle_) {
      // On a circle q_d(t + h/2) is q_d(t + h) turned back by omega h / 2 (no second sine
      // and cosine).
      ref_mid_ = circle_back_(ref_);
    } else {
      ref_mid_ = trajectory_.at(t_mid_);
    }
    if constexpr (std::is_same_v<P, AnalyticPlant> && std::is_same_v<L, Controller>) {
      Stages<Controller> stages(this, &law);
      advanced = plant.advance_with(k, h, &stages);
    } else {
      advanced = plant.advance(k, h, this);
    }
  } else if (dynamic_ && plant.evaluates_stages()) {
    LagStages lag(this);
    if constexpr (std::is_same_v<P, AnalyticPlant>) {
      advanced = plant.advance_with(k, h, &lag);
    } else {
      advanced = plant.advance(k, h, &lag);
    }
  } else {
    // Held: the plant keeps the applied force over the step.
    advanced = plant.advance(k, h, nullptr);
  }
  if (dynamic_) actuators_.end();
  if (!advanced) return plant_stopped(plant);
  ++result_.steps;
  step_ = k + 1;
  return true;
}

bool Simulator::finish() {
  finished_ = true;
  result_.trace.complete = result_.status.ok();
  if (recording_ == Recording::metrics) {
    result_.metrics = metrics_.metrics();
  } else {
    result_.metrics = compute_metrics(result_.trace, options_.settle_time, period_);
    result_.trace.last_state(result_.last_state);
  }
  return false;
}

void Simulator::set_recording(Recording recording) {
  recording_ = recording;
  // The samples' storage that the constructor reserved goes (the columns' names stay).
  if (recording == Recording::metrics) result_.trace.release_samples();
}

SimulationResult Simulator::release_result() {
  finished_ = true;
  return std::move(result_);
}

const SimulationResult& Simulator::run() {
  reset();
  while (step()) {
  }
  return result_;
}

std::int64_t check_trajectory(const Model& model, const Trajectory& trajectory,
                              const SimulationOptions& options, const Model* plant_model,
                              std::int64_t max_checks) {
  const SimulationPlan plan = plan_simulation(options, trajectory.duration());
  KinematicsData kin;
  // t < 0 marks the initial position; messages are built only on failure.
  const auto check_on = [&](const Model& m, const Eigen::Vector3d& q, double t) {
    const char* key = t < 0.0 ? "simulation.initial_position" : "trajectory";
    const auto what = [&] {
      return fmt::format("{}{}", t < 0.0 ? std::string("simulation.initial_position")
                                         : fmt::format("trajectory: q_d(t = {:.6g} s)", t),
                         &m == plant_model ? " on the plant's robot" : "");
    };
    if (!q.allFinite()) {
      throw InputError(fmt::format("{} is not finite", what()), key);
    }
    if (inverse_kinematics(m, q, kin) != KinematicsStatus::ok) {
      throw InputError(
          fmt::format("{} = {}", what(), workspace_exit_message(m, q, kin.failed_limb)), key);
    }
    for (int i = 0; i < 3; ++i) {
      const double measure = singularity_measure(kin, i);
      if (measure < options.singularity_margin) {
        throw InputError(
            fmt::format("{} = ({:.6g}, {:.6g}, {:.6g}) m is too close to a singularity of limb "
                        "{}: |sin(th{}1 - th{}2)| = {:.3g} < simulation.singularity_margin = {}",
                        what(), q.x(), q.y(), q.z(), i + 1, i + 1, i + 1, measure,
                        options.singularity_margin),
            key);
      }
    }
    if (const int s = slider_outside_stroke(m.params(), q); s >= 0) {
      throw InputError(
          fmt::format("{} = ({:.6g}, {:.6g}, {:.6g}) m puts slider {} ({}) at {:.6g} m, outside its "
                      "stroke robot.stroke[{}] = [{}, {}] m",
                      what(), q.x(), q.y(), q.z(), s + 1, "xyz"[s], q[s], s,
                      m.params().stroke_min[s], m.params().stroke_max[s]),
          "robot.stroke");
    }
  };
  const auto check = [&](const Eigen::Vector3d& q, double t) {
    check_on(model, q, t);
    if (plant_model != nullptr) check_on(*plant_model, q, t);
  };
  if (options.initial_position) {
    check(*options.initial_position, -1.0);
  }
  // The controllers also read q_d_dot and q_d_ddot: a reference that overflows (a circle at
  // omega = 1e200 rad/s has r omega^2 = inf) is bad input, not a run-time stop.
  std::int64_t evaluated = 0;
  const auto check_point = [&](double t) {
    const TrajectoryPoint p = trajectory.at(t);
    ++evaluated;
    check(p.q, t);
    for (const auto& [v, name] : {std::pair<const Eigen::Vector3d*, const char*>{&p.qd, "q_d_dot"},
                                  {&p.qdd, "q_d_ddot"}}) {
      if (!v->allFinite()) {
        throw InputError(
            fmt::format("trajectory: {}(t = {:.6g} s) = ({:.6g}, {:.6g}, {:.6g}) is not finite: "
                        "the motion is too fast to represent (check its speed: omega, durations)",
                        name, t, v->x(), v->y(), v->z()),
            "trajectory");
      }
    }
  };
  // Every RK4 step time (the plant visits them all) up to the end, or up to the end of the first
  // period of a periodic motion (the later ones repeat it), thinned to at most
  // max_checks / (evaluation_weight x models) + 1 evenly spaced ones (the stride rounds up),
  // which bounds the cost of a validation; then the end.
  std::int64_t last = plan.total_steps;
  if (const double period = trajectory.period(); period > 0.0 && period < plan.duration) {
    // The step at or just after the period's end (a ratio within rounding of a whole number is it).
    last = std::min(last, static_cast<std::int64_t>(std::ceil(period / options.dt - 1e-9)));
  }
  const std::int64_t budget = std::max<std::int64_t>(
      1, max_checks / (trajectory.evaluation_weight() * (plant_model != nullptr ? 2 : 1)));
  const std::int64_t stride = (last + budget - 1) / budget;
  for (std::int64_t k = 0; k <= last; k += std::max<std::int64_t>(1, stride)) {
    check_point(static_cast<double>(k) * options.dt);
  }
  check_point(plan.duration);
  return evaluated;
}

SimulationResult simulate(const Model& model, const Trajectory& trajectory,
                          const ControllerParams& controller, const SimulationOptions& options,
                          const ActuatorParams& actuators, Recording recording) {
  Simulator sim(model, trajectory, controller, options, actuators);
  sim.set_recording(recording);
  sim.run();
  return sim.release_result();
}

SimulationResult simulate(Plant& plant, ControlLaw& law, const Trajectory& trajectory,
                          const SimulationOptions& options, const ActuatorParams& actuators,
                          Recording recording) {
  Simulator sim(plant, law, trajectory, options, actuators);
  sim.set_recording(recording);
  sim.run();
  return sim.release_result();
}

}  // namespace cpmsim
