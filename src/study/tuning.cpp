#include "cpmsim/study/tuning.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>
#include <fmt/format.h>
#include <nlopt.h>

#include "cpmsim/dynamics/dynamics.hpp"
#include "cpmsim/error.hpp"
#include "cpmsim/sim/simulation.hpp"
#include "cpmsim/study/paper.hpp"

namespace cpmsim {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// A gain cap as the searches use it: whole numbers (rounded down) when gains are rounded.
double usable_cap(double cap, bool round_gains) {
  return round_gains && std::isfinite(cap) && cap >= 1.0 ? std::floor(cap) : cap;
}

// Candidates for a bracket: 1, ratio, ratio^2, ... while <= max and below cap, then the cap
// (when it is <= max).
std::vector<double> bracket_candidates(double ratio, double max, double cap) {
  std::vector<double> c;
  for (double v = 1.0; v <= max && v < cap; v *= ratio) c.push_back(v);
  if (cap <= max) c.push_back(cap);
  return c;
}

// "Kd = 1000 is the sampled loop's stability cap: 50% of its limit 2 / T = 2000 1/s (...)".
std::string cap_sentence(const SampledLoopLimit& lim, ControllerType type, double kd) {
  const double pct = 100.0 * kSampledLoopGainFraction;
  if (type == ControllerType::computed_torque) {
    return fmt::format(
        "Kd = {} is the sampled loop's stability cap: {}% of its limit 2 / T = {:.6g} 1/s "
        "(control period T = {:.6g} s), a gain margin of 2 (6 dB)",
        kd, pct, lim.kd_limit, lim.period);
  }
  return fmt::format(
      "Kd = {} is the sampled loop's stability cap: {}% of its limit 2 m / T = {:.6g} N s/m (m = "
      "{:.6g} kg, the smallest eigenvalue of M along the path, at t = {:.6g} s; control period "
      "T = {:.6g} s), a gain margin of 2 (6 dB)",
      kd, pct, lim.kd_limit, lim.mass, lim.mass_time, lim.period);
}

// The scenario's run with other gains, as a batch job.
BatchJob job_for(const Scenario& sc, ControllerType type, double kp, double kd) {
  BatchJob j = job_from_scenario(sc);
  j.controller.type = type;
  j.controller.kp = Eigen::Vector3d::Constant(kp);
  j.controller.kd = Eigen::Vector3d::Constant(kd);
  j.options.stop_if_error_after_settle_exceeds.reset();
  j.options.stop_on_saturation = false;
  return j;
}

// Thrown inside a search (never through NLopt's C code) when the batch was cancelled; tune()
// turns it into a cancelled result.
struct Cancelled {};

// Evaluates a monotone predicate at several points in one batch.
class Prober {
 public:
  Prober(const Scenario& sc, ControllerType type, const TuneOptions& opt, int& simulations)
      : sc_(sc), type_(type), opt_(opt), simulations_(simulations) {}

  // pass[i] for gains (kp[i], kd[i]); early stops make failing runs short.
  template <class Pred>
  std::vector<bool> probe(const std::vector<std::pair<double, double>>& gains,
                          const SimulationOptions& early, Pred pass) {
    std::vector<BatchJob> jobs;
    for (const auto& [kp, kd] : gains) {
      BatchJob j = job_for(sc_, type_, kp, kd);
      j.options.stop_if_error_after_settle_exceeds = early.stop_if_error_after_settle_exceeds;
      j.options.stop_on_saturation = early.stop_on_saturation;
      jobs.push_back(std::move(j));
    }
    const std::vector<BatchOutcome> out = run_batch(jobs, opt_.batch);
    simulations_ += static_cast<int>(jobs.size());
    std::vector<bool> result;
    for (const BatchOutcome& o : out) {
      if (!o.ran) throw Cancelled{};
      result.push_back(pass(o));
    }
    return result;
  }

 private:
  const Scenario& sc_;
  ControllerType type_;
  const TuneOptions& opt_;
  int& simulations_;
};

// Narrows [lo, hi], with pass(lo) false and pass(hi) true for a predicate that is false below a
// threshold and true above it, by two probes a round. With integers, stops at hi - lo <= 1.
template <class Probe2>
std::pair<double, double> narrow(double lo, double hi, bool integers, double rel_tol,
                                 Probe2 probe2) {
  for (;;) {
    if (integers ? hi - lo <= 1.0 : hi - lo <= rel_tol * hi) return {lo, hi};
    double p1 = lo + (hi - lo) / 3.0;
    double p2 = lo + 2.0 * (hi - lo) / 3.0;
    if (integers) {
      p1 = std::max(std::floor(lo) + 1.0, std::round(p1));
      p2 = std::min(std::ceil(hi) - 1.0, std::max(p1 + 1.0, std::round(p2)));
      if (p2 <= p1) p2 = p1;
    }
    const std::vector<bool> r = probe2(p1, p2);
    if (r[0]) {
      hi = p1;
    } else if (r[1]) {
      lo = p1;
      hi = p2;
    } else {
      lo = p2;
    }
  }
}

bool completed(const BatchOutcome& o) { return o.status.ok(); }

void finish(TuneResult& r, const Scenario& sc, const TuneOptions& opt) {
  const std::vector<BatchOutcome> out =
      run_batch({job_for(sc, r.type, r.kp, r.kd)}, opt.batch);
  if (!out.front().ran) throw Cancelled{};
  r.outcome = out.front();
  ++r.simulations;
}

TuneResult tune_pd_family(const Scenario& sc, ControllerType type, const TuneOptions& opt) {
  TuneResult r;
  r.type = type;
  r.objective = TuneObjective::paper;
  r.spec = opt.spec ? opt.spec : paper_table3_row(type).error_spec;
  r.limit = sampled_loop_limit(sc, type);
  const SampledLoopLimit& lim = r.limit;
  const double fmax = sc.actuators.max_force;
  // Kd: the largest value whose force at t = 0 is within max_force (no simulation needed).
  const auto within = [&](double kd) { return force_at_start(sc, type, 0.0, kd) <= fmax; };
  if (!within(0.0)) {
    r.message = fmt::format(
        "infeasible: at t = 0 the {} law needs {:.4g} N > max_force = {} N even with Kd = 0",
        controller_name(type), force_at_start(sc, type, 0.0, 0.0), fmax);
    return r;
  }
  double kd;
  std::string kd_reason;
  if (within(opt.kd_max)) {
    // A gain of another kind of law has other units (computed torque's Kd is in 1/s): start
    // from the paper's gain for this law then.
    if (type == sc.controller.type) {
      kd = sc.controller.kd.maxCoeff();
      kd_reason = fmt::format("Kd = {} from the scenario", kd);
    } else {
      kd = paper_table3_row(type).kd;
      kd_reason = fmt::format("Kd = {} from the paper's Table 3 for {} (the scenario's controller "
                              "is {})",
                              kd, controller_name(type), controller_name(sc.controller.type));
    }
    kd_reason = "the force at t = 0 does not bound Kd (e_dot(0) = 0 or max_force unlimited): " +
                kd_reason;
  } else {
    double lo = 0.0, hi = 1.0;
    while (within(hi)) {
      lo = hi;
      hi *= 2.0;
    }
    // Bisection on an evaluation of the control law: cheap, so to full precision.
    for (int it = 0; it < 200 && hi - lo > 1e-12 * hi; ++it) {
      const double mid = 0.5 * (lo + hi);
      (within(mid) ? lo : hi) = mid;
    }
    kd = lo;
    if (opt.round_gains && kd >= 1.0) kd = std::floor(kd);
    kd_reason = fmt::format("Kd = {} keeps |F| at t = 0 within {} N", kd, fmax);
  }
  const double kd_cap = usable_cap(lim.kd_cap, opt.round_gains);
  if (kd > kd_cap) {
    r.capped = true;
    r.message = fmt::format("{}, but {}; ", kd_reason, cap_sentence(lim, type, kd_cap));
    kd = kd_cap;
  } else {
    r.message = kd_reason + "; ";
  }
  r.kd = kd;
  if (!r.spec) {
    r.message += "no error spec given for this controller";
    return r;
  }
  const double spec = *r.spec;
  if (!(spec > 0.0) || !std::isfinite(spec)) {
    throw InputError(fmt::format("--spec = {}: must be a finite number > 0 [m]", spec));
  }
  SimulationOptions early;
  early.stop_if_error_after_settle_exceeds = spec;
  Prober prober(sc, type, opt, r.simulations);
  const auto meets = [spec](const BatchOutcome& o) {
    return completed(o) && o.metrics.max_position_error_after_settle < spec;
  };
  const auto probe = [&](double a, double b) {
    return prober.probe({{a, kd}, {b, kd}}, early, meets);
  };
  // Bracket Kp by powers of 4, two probes a round, up to kp_max and the sampled loop's cap.
  const double kp_cap = usable_cap(lim.kp_cap(kd), opt.round_gains);
  const std::vector<double> kps = bracket_candidates(4.0, opt.kp_max, kp_cap);
  double lo = 0.0, hi = -1.0;
  for (std::size_t i = 0; i < kps.size() && hi < 0.0; i += 2) {
    const double a = kps[i];
    const bool two = i + 1 < kps.size();
    const std::vector<bool> p = two ? probe(a, kps[i + 1])
                                    : prober.probe({{a, kd}}, early, meets);
    if (p[0]) {
      hi = a;
    } else if (two && p[1]) {
      lo = a;
      hi = kps[i + 1];
    } else {
      lo = two ? kps[i + 1] : a;
    }
  }
  if (hi < 0.0) {
    const bool at_cap = kp_cap <= opt.kp_max;
    r.kp = at_cap ? kp_cap : opt.kp_max;
    r.capped = r.capped || at_cap;
    finish(r, sc, opt);
    r.message += fmt::format(
        "no Kp up to {} keeps |e| below {} m for t >= {} s (at Kp = {:.6g}: max |e| = {:.4g} "
        "m, status {})",
        at_cap ? fmt::format("the sampled loop's stability cap {:.6g} ({}% of its limit 2 Kd / T "
                             "= {:.6g} N/m)",
                             kp_cap, 100.0 * kSampledLoopGainFraction, lim.kp_limit(kd))
               : fmt::format("{:.3g}", opt.kp_max),
        spec, sc.simulation.settle_time, r.kp, r.outcome.metrics.max_position_error_after_settle,
        status_name(r.outcome.status.code));
    return r;
  }
  if (lo == 0.0 && prober.probe({{0.0, kd}}, early, meets)[0]) {
    // Kp = 1 passes, and so does Kp = 0 (a feedforward of the exact model tracks by itself):
    // no bracket to narrow.
    r.kp = 0.0;
    finish(r, sc, opt);
    r.ok = meets(r.outcome);
    r.message += fmt::format("Kp = 0 already keeps |e| < {} m for t >= {} s", spec,
                             sc.simulation.settle_time);
    return r;
  }
  const bool integers = opt.round_gains && hi >= 100.0;
  if (integers) lo = std::floor(lo);
  const auto [lo2, hi2] = narrow(lo, hi, integers, opt.rel_tol, probe);
  (void)lo2;
  r.kp = hi2;
  finish(r, sc, opt);
  r.ok = meets(r.outcome);
  r.message += fmt::format("Kp = {} is the smallest {}that keeps |e| < {} m for t >= {} s", r.kp,
                           integers ? "whole number " : "", spec, sc.simulation.settle_time);
  if (!r.ok) r.message += " (but the final run does not meet it: the criterion is not monotone)";
  return r;
}

TuneResult tune_computed_torque(const Scenario& sc, const TuneOptions& opt) {
  TuneResult r;
  r.type = ControllerType::computed_torque;
  r.objective = TuneObjective::paper;
  r.limit = sampled_loop_limit(sc, r.type);
  const double fmax = sc.actuators.max_force;
  SimulationOptions early;
  early.stop_on_saturation = true;
  Prober prober(sc, r.type, opt, r.simulations);
  // Scan Kd = 1, 2, 4, ... (up to kd_max and the sampled loop's cap, the cap included): a Kd too
  // small lets the platform drift off the path (and out of the workspace), one too large
  // saturates at the start; the answer is the top of the range in between.
  const double cap = usable_cap(r.limit.kd_cap, opt.round_gains);
  const std::vector<double> kds = bracket_candidates(2.0, opt.kd_max, cap);
  double lo = -1.0, hi = -1.0;
  for (std::size_t i = 0; i < kds.size() && hi < 0.0; i += 2) {
    std::vector<BatchJob> jobs;
    for (std::size_t k = i; k < std::min(i + 2, kds.size()); ++k) {
      jobs.push_back(job_for(sc, r.type, kds[k] * kds[k] / 4, kds[k]));
      jobs.back().options.stop_on_saturation = true;
    }
    r.simulations += static_cast<int>(jobs.size());
    const std::vector<BatchOutcome> o = run_batch(jobs, opt.batch);
    for (std::size_t k = 0; k < o.size() && hi < 0.0; ++k) {
      if (!o[k].ran) throw Cancelled{};
      const bool sat = o[k].saturated_evaluations > 0;
      const bool ok = completed(o[k]) && !sat;
      if (ok) lo = kds[i + k];
      else if (sat && lo > 0.0) hi = kds[i + k];
    }
  }
  if (lo < 0.0) {
    r.message = fmt::format(
        "infeasible: no Kd from {} to {:.6g} (Kp = Kd^2 / 4) runs to the end without an actuator "
        "beyond max_force = {} N",
        kds.empty() ? 1.0 : kds.front(), kds.empty() ? opt.kd_max : kds.back(), fmax);
    return r;
  }
  if (hi < 0.0) {
    r.kd = lo;
    r.kp = r.kd * r.kd / 4;
    finish(r, sc, opt);
    r.ok = completed(r.outcome) && r.outcome.saturated_evaluations == 0;
    if (lo == cap) {
      r.capped = true;
      r.message = fmt::format("{}; no actuator goes beyond {} N up to there; Kp = Kd^2 / 4 = {} "
                              "(critical damping)",
                              cap_sentence(r.limit, r.type, r.kd), fmax, r.kp);
    } else {
      r.message = fmt::format("no actuator saturates up to Kd = {:.3g}; Kd capped there", lo);
    }
    return r;
  }
  const auto probe = [&](double a, double b) {
    return prober.probe({{a * a / 4, a}, {b * b / 4, b}}, early,
                        [](const BatchOutcome& o) { return o.saturated_evaluations > 0; });
  };
  const bool integers = opt.round_gains && lo >= 1.0;
  const auto [lo2, hi2] = narrow(lo, hi, integers, opt.rel_tol, probe);
  (void)hi2;
  r.kd = integers ? std::floor(lo2) : lo2;
  r.kp = r.kd * r.kd / 4;
  finish(r, sc, opt);
  r.ok = completed(r.outcome) && r.outcome.saturated_evaluations == 0;
  r.message = fmt::format(
      "Kd = {} is the largest {}with no actuator beyond {} N over the run; Kp = Kd^2 / 4 = {} "
      "(critical damping)",
      r.kd, integers ? "whole number " : "", fmax, r.kp);
  return r;
}

struct RsmeProblem {
  const Scenario* sc = nullptr;
  ControllerType type = ControllerType::pd;
  const TuneOptions* opt = nullptr;
  int simulations = 0;
  nlopt_opt nlopt = nullptr;
  bool cancelled = false;  // the batch was cancelled: NLopt was asked to stop
  BatchOutcome last;
  double last_x[2] = {0, 0};
  double log_kp_over_kd_cap = kInf;  // log10 of the sampled loop's cap on Kp / Kd
};

BatchOutcome run_log_gains(RsmeProblem& p, const double* x) {
  if (p.simulations > 0 && x[0] == p.last_x[0] && x[1] == p.last_x[1]) return p.last;
  const std::vector<BatchOutcome> out = run_batch(
      {job_for(*p.sc, p.type, std::pow(10.0, x[0]), std::pow(10.0, x[1]))}, p.opt->batch);
  ++p.simulations;
  p.last = out.front();
  p.last_x[0] = x[0];
  p.last_x[1] = x[1];
  return p.last;
}

// NLopt's callbacks are called from C: nothing may be thrown through them. A cancelled batch
// asks NLopt to stop (nlopt_force_stop) and is reported after nlopt_optimize returns.
bool cancelled(RsmeProblem& p, const BatchOutcome& o) {
  if (o.ran) return false;
  p.cancelled = true;
  nlopt_force_stop(p.nlopt);
  return true;
}

double rsme_objective(unsigned, const double* x, double*, void* data) {
  auto& p = *static_cast<RsmeProblem*>(data);
  if (p.cancelled) return 1.0;
  const BatchOutcome o = run_log_gains(p, x);
  if (cancelled(p, o)) return 1.0;
  return o.status.ok() ? o.metrics.position_rsme : 1.0;  // 1 m: far worse than any completed run
}

double force_constraint(unsigned, const double* x, double*, void* data) {
  auto& p = *static_cast<RsmeProblem*>(data);
  if (p.cancelled) return 0.0;
  const BatchOutcome o = run_log_gains(p, x);
  if (cancelled(p, o)) return 0.0;
  return (o.peak_requested_force - p.sc->actuators.max_force) / p.sc->actuators.max_force;
}

// The sampled loop's cap on Kp for a Kd, in log10 gains: log10 Kp - log10 Kd <= log10(cap ratio).
double ratio_constraint(unsigned, const double* x, double*, void* data) {
  const auto& p = *static_cast<const RsmeProblem*>(data);
  return x[0] - x[1] - p.log_kp_over_kd_cap;
}

TuneResult tune_rsme(const Scenario& sc, ControllerType type, const TuneOptions& opt) {
  TuneResult r;
  r.type = type;
  r.objective = TuneObjective::rsme;
  r.limit = sampled_loop_limit(sc, type);
  RsmeProblem prob;
  prob.sc = &sc;
  prob.type = type;
  prob.opt = &opt;
  nlopt_opt o = nlopt_create(NLOPT_LN_COBYLA, 2);
  prob.nlopt = o;
  const double lb[2] = {0.0, -1.0};
  // The sampled loop's caps: Kd <= kd_cap, Kp <= kp_cap(Kd) (a ratio: linear in log10 gains).
  const double ub[2] = {std::log10(opt.kp_max),
                        std::max(lb[1], std::log10(std::min(opt.kd_max, r.limit.kd_cap)))};
  nlopt_set_lower_bounds(o, lb);
  nlopt_set_upper_bounds(o, ub);
  nlopt_set_min_objective(o, rsme_objective, &prob);
  nlopt_add_inequality_constraint(o, force_constraint, &prob, 1e-6);
  if (r.limit.sampled) {
    prob.log_kp_over_kd_cap = std::log10(r.limit.kp_cap(1.0));
    nlopt_add_inequality_constraint(o, ratio_constraint, &prob, 0.0);
  }
  nlopt_set_xtol_rel(o, opt.rel_tol);
  nlopt_set_maxeval(o, 300);
  const double step[2] = {0.25, 0.25};
  nlopt_set_initial_step(o, step);
  // Start from the scenario's gains (the paper's for its controller by default).
  const PaperTable3Row& row = paper_table3_row(type);
  const bool same = type == sc.controller.type;
  double x[2] = {std::log10(std::max(1.0, same ? sc.controller.kp.maxCoeff() : row.kp)),
                 std::log10(std::max(0.1, same ? sc.controller.kd.maxCoeff() : row.kd))};
  for (int i = 0; i < 2; ++i) x[i] = std::clamp(x[i], lb[i], ub[i]);
  x[0] = std::clamp(x[0], lb[0], std::max(lb[0], x[1] + prob.log_kp_over_kd_cap));
  double fmin = 0.0;
  const nlopt_result res = nlopt_optimize(o, x, &fmin);
  nlopt_destroy(o);
  r.simulations = prob.simulations;
  if (prob.cancelled) throw Cancelled{};
  r.kp = std::pow(10.0, x[0]);
  r.kd = std::pow(10.0, x[1]);
  // Within the sampled loop's caps despite COBYLA's tolerances.
  r.kd = std::min(r.kd, r.limit.kd_cap);
  r.kp = std::min(r.kp, r.limit.kp_cap(r.kd));
  finish(r, sc, opt);
  // COBYLA may end a hair outside the constraint: scale the gains back until it holds (the
  // forces grow with the gains).
  const double fmax = sc.actuators.max_force;
  for (int i = 0; i < 20 && r.outcome.peak_requested_force > fmax; ++i) {
    const double s = std::min(0.9999, fmax / r.outcome.peak_requested_force);
    r.kp *= s;
    r.kd *= s;
    finish(r, sc, opt);
  }
  r.ok = res > 0 && r.outcome.status.ok() && r.outcome.peak_requested_force <= fmax;
  const bool kd_capped = r.limit.sampled && r.kd >= r.limit.kd_cap * (1 - 1e-6);
  const bool kp_capped = r.limit.sampled && r.kp >= r.limit.kp_cap(r.kd) * (1 - 1e-6);
  r.capped = kd_capped || kp_capped;
  r.message = fmt::format(
      "COBYLA (NLopt) over log10 Kp in [{}, {:.3g}], log10 Kd in [{}, {:.3g}]{}: result code {}; "
      "position RSME {:.6g} m with peak requested force {:.6g} N (limit {} N){}{}",
      lb[0], ub[0], lb[1], ub[1],
      r.limit.sampled
          ? fmt::format(", Kp <= {}% of 2 Kd / T (T = {:.6g} s)", 100.0 * kSampledLoopGainFraction,
                        r.limit.period)
          : std::string(),
      static_cast<int>(res), r.outcome.metrics.position_rsme, r.outcome.peak_requested_force,
      sc.actuators.max_force,
      x[0] >= ub[0] - 1e-9 || x[1] >= ub[1] - 1e-9 ? "; at an upper bound of the search" : "",
      kd_capped   ? "; Kd at the sampled loop's stability cap (" +
                        cap_sentence(r.limit, type, r.kd) + ")"
      : kp_capped ? fmt::format("; Kp at the sampled loop's stability cap, {}% of its limit 2 Kd "
                                "/ T = {:.6g}",
                                100.0 * kSampledLoopGainFraction, r.limit.kp_limit(r.kd))
                  : "");
  return r;
}

}  // namespace

double force_at_start(const Scenario& sc, ControllerType type, double kp, double kd) {
  const Model model(sc.robot);
  ControllerParams p = sc.controller;
  p.type = type;
  p.kp = Eigen::Vector3d::Constant(kp);
  p.kd = Eigen::Vector3d::Constant(kd);
  Controller c(model, p);
  const TrajectoryPoint ref = sc.trajectory.at(0.0);
  Eigen::Vector3d requested;
  const ControlStatus status = c.compute(0.0, ref, sc.simulation.start_position(sc.trajectory),
                                         sc.simulation.start_velocity(), nullptr, requested);
  return status == ControlStatus::ok ? requested.cwiseAbs().maxCoeff()
                                     : std::numeric_limits<double>::infinity();
}

SampledLoopLimit sampled_loop_limit(const Scenario& sc, ControllerType type) {
  SampledLoopLimit lim;
  const SimulationPlan plan = plan_simulation(sc.simulation, sc.trajectory.duration());
  if (plan.steps_per_control == 0) return lim;
  lim.sampled = true;
  lim.period = static_cast<double>(plan.steps_per_control) * sc.simulation.dt;
  if (type != ControllerType::computed_torque) {
    // The smallest eigenvalue of M over the ticks of the path (and the start, if elsewhere).
    const Model model(sc.robot);
    DynamicsData data;
    double m = kInf;
    const auto consider = [&](double t, const Eigen::Vector3d& q) {
      if (compute_dynamics(model, q, Eigen::Vector3d::Zero(), data) != KinematicsStatus::ok) {
        return;  // the run stops there anyway
      }
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(data.terms.M,
                                                               Eigen::EigenvaluesOnly);
      if (eig.eigenvalues()(0) < m) {
        m = eig.eigenvalues()(0);
        lim.mass_time = t;
      }
    };
    consider(0.0, sc.simulation.start_position(sc.trajectory));
    for (std::int64_t k = 0; k <= plan.total_steps; k += plan.steps_per_control) {
      const double t = static_cast<double>(k) * sc.simulation.dt;
      consider(t, sc.trajectory.at(t).q);
    }
    lim.mass = std::isfinite(m) ? m : 2.0 * model.A();  // M >= 2A I everywhere (eq. 39)
  }
  lim.kd_limit = 2.0 * lim.mass / lim.period;
  lim.kd_cap = kSampledLoopGainFraction * lim.kd_limit;
  return lim;
}

TuneResult tune(const Scenario& scenario, ControllerType type, TuneObjective objective,
                const TuneOptions& options) {
  if (!(options.rel_tol > 0.0) || !(options.rel_tol < 1.0)) {
    throw InputError(fmt::format("--tolerance = {}: must be in (0, 1)", options.rel_tol));
  }
  if (options.spec && (!std::isfinite(*options.spec) || !(*options.spec > 0.0))) {
    throw InputError(fmt::format("--spec = {}: must be a finite number > 0 [m]", *options.spec));
  }
  try {
    if (objective == TuneObjective::rsme) return tune_rsme(scenario, type, options);
    if (type == ControllerType::computed_torque) return tune_computed_torque(scenario, options);
    return tune_pd_family(scenario, type, options);
  } catch (const Cancelled&) {
    TuneResult r;
    r.type = type;
    r.objective = objective;
    r.cancelled = true;
    r.message = "cancelled before the search ended";
    return r;
  }
}

}  // namespace cpmsim
