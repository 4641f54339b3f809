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
#include "cpmsim/numeric.hpp"
#include "cpmsim/sim/simulation.hpp"
#include "cpmsim/study/paper.hpp"
#include "cpmsim/study/health.hpp"
#include "cpmsim/study/stability.hpp"

namespace cpmsim {

namespace {


// Candidates for a bracket: 1, ratio, ratio^2, ... while <= max and below cap, then the cap
// (when it is <= max).
std::vector<double> bracket_candidates(double ratio, double max, double cap) {
  std::vector<double> c;
  for (double v = 1.0; v <= max && v < cap; v *= ratio) c.push_back(v);
  if (cap <= max) c.push_back(cap);
  return c;
}

bool is_s_law(ControllerType type) {
  return type == ControllerType::adaptive || type == ControllerType::sliding_mode;
}

// "gain x2 and 2 control periods (0.002 s) of delay".
std::string margins_text(const MarginChecker& m) {
  const MarginRequirement& r = m.requirement();
  return fmt::format("gain x{:.3g} and {:.3g} {} ({:.3g} s) of added delay still stable at {} "
                     "points", r.gain, r.delay_periods,
                     m.period() > 0.0 ? "control periods" : "steps", r.delay_periods * m.period(),
                     r.points);
}

// The scenario's run with other gains, as a batch job.
BatchJob job_for(const Scenario& sc, ControllerType type, double kp, double kd,
                 double lambda = 0.0) {
  BatchJob j = job_from_scenario(sc);
  j.controller = with_gains(sc, type, kp, kd, lambda);
  j.options.stop_if_error_after_settle_exceeds.reset();
  j.options.stop_on_saturation = false;
  return j;
}

// The largest x in [lo, hi] (lo passing, hi failing) of a predicate true below a threshold,
// by bisection to a relative width rel (whole numbers when integers).
template <class Pred>
double largest_passing(double lo, double hi, bool integers, double rel, Pred pass) {
  for (int it = 0; it < 200; ++it) {
    if (integers ? hi - lo <= 1.0 : hi - lo <= rel * hi) break;
    double mid = integers ? std::floor(0.5 * (lo + hi)) : 0.5 * (lo + hi);
    if (integers && (mid <= lo || mid >= hi)) break;
    (pass(mid) ? lo : hi) = mid;
  }
  return lo;
}

// The first of 1, ratio, ratio^2, ... (up to max) with pass(), or std::nullopt: low gains can be
// outside the margins too (gravity's gradient destabilises a PD whose Kp is below it).
template <class Pred>
std::optional<double> first_passing(double ratio, double max, Pred pass) {
  for (double v = 1.0; v <= max; v *= ratio) {
    if (pass(v)) return v;
  }
  return std::nullopt;
}

// The largest gain g >= from (up to max) with pass(g), from doubling then bisection; `from`
// itself when it fails too (the caller says so), +inf when max passes.
template <class Pred>
double margin_cap(double from, double max, bool integers, double rel, Pred pass) {
  if (!pass(from)) return from;
  double lo = from, hi = from * 2.0;
  while (hi <= max && pass(hi)) {
    lo = hi;
    hi *= 2.0;
  }
  if (hi > max) {
    if (pass(max)) return kInf;
    hi = max;
  }
  return largest_passing(lo, hi, integers, rel, pass);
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
      run_batch({job_for(sc, r.type, r.kp, r.kd, r.lambda)}, opt.batch);
  if (!out.front().ran) throw Cancelled{};
  r.outcome = out.front();
  ++r.simulations;
}

// The final verdict: the gains' margins at 50 points, the spec and the force limit; ok only
// when the search's own criterion held (ok on entry) and these do too.
void judge(TuneResult& r, const Scenario& sc, const TuneOptions& opt, double period,
           bool spec_searched) {
  Scenario s = sc;
  s.controller = with_gains(sc, r.type, r.kp, r.kd, r.lambda);
  const StabilityReport rep = analyze_stability(s);
  r.gain_margin = rep.gain_margin;
  r.delay_margin = std::isfinite(rep.delay_margin) ? std::optional<double>(rep.delay_margin)
                                                   : std::nullopt;
  const MarginRequirement& req = opt.margins;
  // The search kept kMarginSlack above the requirement, more than the analysis's bisections
  // lose: the margins read at least the requirement.
  const bool gain_ok = !rep.gain_margin || *rep.gain_margin >= req.gain;
  const double need = req.delay_periods * period;
  const bool delay_ok = !std::isfinite(rep.delay_margin) || rep.delay_margin >= need * (1 - 1e-12);
  r.margins_ok = rep.stable && gain_ok && delay_ok;
  if (!r.margins_ok) {
    r.ok = false;
    r.message += fmt::format(
        "; NOT within the margins at 50 points: {}gain margin {}, delay margin {}",
        rep.stable ? "" : "the loop is UNSTABLE, ",
        rep.gain_margin ? fmt::format("{:.4g}", *rep.gain_margin) : std::string("> 1e6"),
        std::isfinite(rep.delay_margin) ? fmt::format("{:.4g} s", rep.delay_margin)
                                        : std::string("unbounded"));
  }
  // The final run must be healthy (health.hpp; its stability is the margins' above).
  const Health health = assess_health(s, r.outcome.status, r.outcome.metrics, {});
  if (!health.healthy()) {
    r.ok = false;
    r.message += "; the run is NOT healthy: " + health.details.front();
    for (std::size_t i = 1; i < health.details.size(); ++i) r.message += "; " + health.details[i];
  }
  const Metrics& m = r.outcome.metrics;
  if (r.spec && !spec_searched &&
      !(r.outcome.status.ok() && m.max_position_error_after_settle < *r.spec)) {
    // Searches that do not target the spec (computed torque, rsme) are held to it here.
    r.ok = false;
    r.message += fmt::format(
        "; the spec is NOT met: max |e| = {:.4g} m for t >= {} s, spec {} m (no gains within the "
        "force limit and the margins found meet it)",
        m.max_position_error_after_settle, sc.simulation.settle_time, *r.spec);
  }
}

// Kp of the PD family at critical damping for a Kd: Kd^2 / (4 m), m the largest eigenvalue of
// M at the start (the slowest mode).
double critical_kp(const Scenario& sc, double kd) {
  const Model model(sc.robot);
  DynamicsData data;
  double m = 2.0 * model.A();
  if (compute_dynamics(model, sc.simulation.start_position(sc.trajectory), Eigen::Vector3d::Zero(),
                       data) == KinematicsStatus::ok) {
    m = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(data.terms.M, Eigen::EigenvaluesOnly)
            .eigenvalues()(2);
  }
  return kd * kd / (4.0 * m);
}

TuneResult tune_pd_family(const Scenario& sc, ControllerType type, const TuneOptions& opt,
                          const MarginChecker& margins) {
  TuneResult r;
  r.type = type;
  r.objective = TuneObjective::paper;
  r.spec = opt.spec ? opt.spec : paper_table3_row(type).error_spec;
  const double fmax = sc.actuators.max_force;
  const auto within_margins = [&](double kp, double kd) {
    return margins.met(with_gains(sc, type, kp, kd));
  };
  // At critical damping, the pair the Kp search will come near.
  const auto kd_within_margins = [&](double kd) {
    return within_margins(critical_kp(sc, kd), kd);
  };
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
    // The force at t = 0 does not bound Kd (a rest-to-rest path: e_dot(0) = 0): the largest Kd
    // within the margins at critical damping.
    const std::optional<double> start = first_passing(2.0, opt.kd_max, kd_within_margins);
    if (!start) {
      r.message = fmt::format("infeasible: no Kd up to {:.3g} (Kp = Kd^2 / 4m) is within the "
                              "margins ({})",
                              opt.kd_max, margins_text(margins));
      return r;
    }
    const double cap =
        margin_cap(*start, opt.kd_max, opt.round_gains, opt.rel_tol, kd_within_margins);
    kd = std::isinf(cap) ? opt.kd_max : cap;
    kd_reason = fmt::format(
        "the force at t = 0 does not bound Kd (e_dot(0) = 0 or max_force unlimited): Kd = {} is "
        "the largest{} within the margins at critical damping (Kp = Kd^2 / 4m; {})",
        kd, opt.round_gains ? " whole number" : "", margins_text(margins));
    r.capped = !std::isinf(cap);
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
    if (!kd_within_margins(kd)) {
      const std::optional<double> start = first_passing(2.0, kd, kd_within_margins);
      if (!start) {
        r.message = fmt::format("{}, but no Kd up to it is within the margins at critical "
                                "damping ({})",
                                kd_reason, margins_text(margins));
        return r;
      }
      const double cap = largest_passing(*start, kd, opt.round_gains, opt.rel_tol,
                                         kd_within_margins);
      kd_reason += fmt::format(", but Kd = {} is the largest within the margins at critical "
                               "damping ({})",
                               cap, margins_text(margins));
      kd = cap;
      r.capped = true;
    }
  }
  r.message = kd_reason + "; ";
  r.kd = kd;
  if (!r.spec) {
    r.message += "no error spec given for this controller";
    return r;
  }
  const double spec = *r.spec;
  SimulationOptions early;
  early.stop_if_error_after_settle_exceeds = spec;
  Prober prober(sc, type, opt, r.simulations);
  const auto meets = [spec](const BatchOutcome& o) {
    return completed(o) && o.metrics.max_position_error_after_settle < spec;
  };
  const auto probe = [&](double a, double b) {
    return prober.probe({{a, kd}, {b, kd}}, early, meets);
  };
  // The margins bound Kp for this Kd (from above: below the first Kp within them, the runs fail
  // the spec anyway).
  const auto kp_within = [&](double kp) { return within_margins(kp, kd); };
  const std::optional<double> kp_start = first_passing(4.0, opt.kp_max, kp_within);
  if (!kp_start) {
    r.message += fmt::format("no Kp up to {:.3g} is within the margins ({}) with this Kd",
                             opt.kp_max, margins_text(margins));
    return r;
  }
  const double kp_cap = margin_cap(*kp_start, opt.kp_max, opt.round_gains, opt.rel_tol, kp_within);
  // Bracket Kp by powers of 4, two probes a round, up to kp_max and the margins' cap.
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
        at_cap ? fmt::format("{:.6g}, the largest within the margins ({})", kp_cap,
                             margins_text(margins))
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

TuneResult tune_computed_torque(const Scenario& sc, const TuneOptions& opt,
                                const MarginChecker& margins) {
  TuneResult r;
  r.type = ControllerType::computed_torque;
  r.objective = TuneObjective::paper;
  r.spec = opt.spec;
  const double fmax = sc.actuators.max_force;
  SimulationOptions early;
  early.stop_on_saturation = true;
  Prober prober(sc, r.type, opt, r.simulations);
  // The margins bound Kd (Kp = Kd^2 / 4).
  const auto kd_within_margins = [&](double kd) {
    return margins.met(with_gains(sc, r.type, kd * kd / 4, kd));
  };
  const std::optional<double> start = first_passing(2.0, opt.kd_max, kd_within_margins);
  if (!start) {
    r.message = fmt::format("infeasible: no Kd up to {:.3g} (Kp = Kd^2 / 4) is within the margins "
                            "({})",
                            opt.kd_max, margins_text(margins));
    return r;
  }
  const double cap =
      margin_cap(*start, opt.kd_max, opt.round_gains, opt.rel_tol, kd_within_margins);
  // Scan Kd = 1, 2, 4, ... (up to kd_max and the margins' cap, the cap included): a Kd too
  // small lets the platform drift off the path (and out of the workspace), one too large
  // saturates at the start; the answer is the top of the range in between.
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
      r.message = fmt::format("Kd = {} is the largest{} within the margins ({}); no actuator goes "
                              "beyond {} N up to there; Kp = Kd^2 / 4 = {} (critical damping)",
                              r.kd, opt.round_gains ? " whole number" : "", margins_text(margins),
                              fmax, r.kp);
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
  const MarginChecker* margins = nullptr;
  int simulations = 0;
  nlopt_opt nlopt = nullptr;
  bool cancelled = false;  // the batch was cancelled: NLopt was asked to stop
  BatchOutcome last;
  double last_x[2] = {0, 0};
};

// The gains of a point of the search: x = (log10 Kp, log10 Kd), or (log10 lambda, log10 kd) for
// the adaptive and sliding-mode laws.
struct Gains {
  double kp = 0.0, kd = 0.0, lambda = 0.0;
};
Gains gains_at(ControllerType type, const double* x) {
  Gains g;
  g.kd = std::pow(10.0, x[1]);
  if (is_s_law(type)) {
    g.lambda = std::pow(10.0, x[0]);
    g.kp = g.lambda * g.kd;
  } else {
    g.kp = std::pow(10.0, x[0]);
  }
  return g;
}

BatchOutcome run_log_gains(RsmeProblem& p, const double* x) {
  if (p.simulations > 0 && x[0] == p.last_x[0] && x[1] == p.last_x[1]) return p.last;
  const Gains g = gains_at(p.type, x);
  const std::vector<BatchOutcome> out =
      run_batch({job_for(*p.sc, p.type, g.kp, g.kd, g.lambda)}, p.opt->batch);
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

// The margins: the loop with the gains doubled, and with the extra delay, still stable.
double margin_constraint(unsigned, const double* x, double*, void* data) {
  const auto& p = *static_cast<const RsmeProblem*>(data);
  const Gains g = gains_at(p.type, x);
  try {
    return p.margins->violation(with_gains(*p.sc, p.type, g.kp, g.kd, g.lambda));
  } catch (...) {
    return 1.0;  // a law that cannot be evaluated there: outside the feasible set
  }
}

// What an NLopt result means, in words.
std::string nlopt_outcome(nlopt_result res) {
  switch (res) {
    case NLOPT_SUCCESS:
    case NLOPT_FTOL_REACHED:
    case NLOPT_STOPVAL_REACHED:
      return "converged";
    case NLOPT_XTOL_REACHED:
      return "converged (the gains moved by less than the tolerance)";
    case NLOPT_MAXEVAL_REACHED:
      return "stopped at its limit of 300 evaluations (the best point so far)";
    case NLOPT_MAXTIME_REACHED:
      return "stopped at its time limit";
    case NLOPT_ROUNDOFF_LIMITED:
      return "stopped by rounding errors (the best point so far)";
    case NLOPT_FORCED_STOP:
      return "stopped";
    default:
      return "failed (no feasible point found)";
  }
}

TuneResult tune_rsme(const Scenario& sc, ControllerType type, const TuneOptions& opt,
                     const MarginChecker& margins) {
  TuneResult r;
  r.type = type;
  r.objective = TuneObjective::rsme;
  r.spec = opt.spec;
  RsmeProblem prob;
  prob.sc = &sc;
  prob.type = type;
  prob.opt = &opt;
  prob.margins = &margins;
  nlopt_opt o = nlopt_create(NLOPT_LN_COBYLA, 2);
  prob.nlopt = o;
  const bool s_law = is_s_law(type);
  // log10 of Kp (or lambda) and Kd.
  const double lb[2] = {s_law ? -1.0 : 0.0, -1.0};
  const double ub[2] = {s_law ? 4.0 : std::log10(opt.kp_max), std::log10(opt.kd_max)};
  nlopt_set_lower_bounds(o, lb);
  nlopt_set_upper_bounds(o, ub);
  nlopt_set_min_objective(o, rsme_objective, &prob);
  nlopt_add_inequality_constraint(o, force_constraint, &prob, 1e-6);
  nlopt_add_inequality_constraint(o, margin_constraint, &prob, 0.0);
  nlopt_set_xtol_rel(o, opt.rel_tol);
  nlopt_set_maxeval(o, 300);
  const double step[2] = {0.25, 0.25};
  nlopt_set_initial_step(o, step);
  // Start from the scenario's gains (the paper's, or the law's defaults, for another law).
  const bool same = type == sc.controller.type;
  double x[2];
  if (s_law) {
    const double lambda0 = same ? sc.controller.lambda.maxCoeff() : 25.0;
    const double kd0 = same ? sc.controller.kd.maxCoeff()
                            : (type == ControllerType::adaptive ? 250.0 : 100.0);
    x[0] = std::log10(lambda0);
    x[1] = std::log10(kd0);
  } else {
    const PaperTable3Row& row = paper_table3_row(type);
    x[0] = std::log10(std::max(1.0, same ? sc.controller.kp.maxCoeff() : row.kp));
    x[1] = std::log10(std::max(0.1, same ? sc.controller.kd.maxCoeff() : row.kd));
  }
  for (int i = 0; i < 2; ++i) x[i] = std::clamp(x[i], lb[i], ub[i]);
  // A start outside the margins: scale the gains down until it is inside (COBYLA starts
  // better from a feasible point).
  for (int i = 0; i < 40 && margin_constraint(2, x, nullptr, &prob) > 0.0; ++i) {
    x[0] = std::max(lb[0], x[0] - 0.1);
    x[1] = std::max(lb[1], x[1] - 0.1);
  }
  double fmin = 0.0;
  const nlopt_result res = nlopt_optimize(o, x, &fmin);
  nlopt_destroy(o);
  r.simulations = prob.simulations;
  if (prob.cancelled) throw Cancelled{};
  Gains g = gains_at(type, x);
  // COBYLA may end a hair outside a constraint: scale the gains back until both hold (the
  // forces grow with the gains; the margins shrink with them).
  const auto set = [&](const Gains& v) {
    r.kp = v.kp;
    r.kd = v.kd;
    r.lambda = v.lambda;
  };
  set(g);
  for (int i = 0; i < 50 && !margins.met(with_gains(sc, type, r.kp, r.kd, r.lambda)); ++i) {
    x[0] -= 0.002;
    x[1] -= 0.002;
    g = gains_at(type, x);
    set(g);
  }
  finish(r, sc, opt);
  const double fmax = sc.actuators.max_force;
  for (int i = 0; i < 20 && r.outcome.peak_requested_force > fmax * (1.0 + kForceTolerance); ++i) {
    const double f = std::min(0.9999, fmax / r.outcome.peak_requested_force);
    if (s_law) {
      r.kd *= f;
      r.kp = r.lambda * r.kd;
    } else {
      r.kp *= f;
      r.kd *= f;
    }
    finish(r, sc, opt);
  }
  const bool force_ok = r.outcome.peak_requested_force <= fmax * (1.0 + kForceTolerance);
  r.ok = r.outcome.status.ok() && force_ok;
  const char* p_name = s_law ? "lambda" : "Kp";
  r.message = fmt::format(
      "COBYLA (NLopt) over log10 {} in [{}, {:.3g}], log10 Kd in [{}, {:.3g}], within the margins "
      "({}) and the force limit (peak requested force <= max_force x (1 + {:g})): {}; {} = "
      "{:.6g}, Kd = {:.6g}: position RSME {:.6g} m with peak requested force {:.6g} N (limit {} "
      "N{}){}",
      p_name, lb[0], ub[0], lb[1], ub[1], margins_text(margins), kForceTolerance,
      nlopt_outcome(res), p_name, s_law ? r.lambda : r.kp, r.kd, r.outcome.metrics.position_rsme,
      r.outcome.peak_requested_force, fmax, force_ok ? "" : ": NOT within it",
      x[0] >= ub[0] - 1e-9 || x[1] >= ub[1] - 1e-9 ? "; at an upper bound of the search" : "");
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

ControllerParams with_gains(const Scenario& sc, ControllerType type, double kp, double kd,
                            double lambda) {
  ControllerParams c = sc.controller;
  if (c.type != type) {
    // Another law: its own settings at their defaults, not the scenario's law's.
    c.adaptive = AdaptiveParams{};
    c.sliding_mode = SlidingModeParams{};
  }
  c.type = type;
  c.kd = Eigen::Vector3d::Constant(kd);
  if (is_s_law(type)) {
    c.lambda = Eigen::Vector3d::Constant(lambda);
    c.kp = Eigen::Vector3d::Constant(lambda * kd);
  } else {
    c.kp = Eigen::Vector3d::Constant(kp);
  }
  return c;
}

MarginChecker::MarginChecker(const Scenario& sc, const MarginRequirement& req)
    : requirement_(req), model_(sc.robot), trajectory_(sc.trajectory) {
  if (!(req.gain >= 1.0) || !std::isfinite(req.gain)) {
    throw InputError(fmt::format("--min-gain-margin = {}: must be a finite number >= 1", req.gain),
                     "min-gain-margin");
  }
  if (!(req.delay_periods >= 0.0) || !std::isfinite(req.delay_periods)) {
    throw InputError(fmt::format("--min-delay-margin = {}: must be a finite number >= 0 (control "
                                 "periods)",
                                 req.delay_periods),
                     "min-delay-margin");
  }
  const StabilityProblem problem = stability_problem(sc);
  timing_ = loop_timing(sc.simulation, sc.actuators);
  period_ = timing_.kind == LoopTimingKind::sampled ? timing_.period : sc.simulation.dt;
  delayed_ = timing_;
  if (delayed_.kind == LoopTimingKind::continuous) {
    delayed_.kind = LoopTimingKind::held;  // the simulator holds a delayed continuous law
    delayed_.period = sc.simulation.dt;
  }
  delayed_.delay += (1.0 + kMarginSlack) * req.delay_periods * period_;
  const double duration = plan_simulation(sc.simulation, sc.trajectory.duration()).duration;
  const int n = std::max(1, req.points);
  for (int i = 0; i < n; ++i) {
    const double t = n == 1 ? 0.0 : duration * i / (n - 1);
    times_.push_back(t);
    plants_.push_back(linearize_plant(problem, t));
  }
}

double MarginChecker::violation(const ControllerParams& controller) const {
  double worst = -kInf;
  for (std::size_t i = 0; i < times_.size(); ++i) {
    LinearLoop l = plants_[i];
    linearize_law(model_, controller, trajectory_, times_[i],
                  (1.0 + kMarginSlack) * requirement_.gain, l.L_q, l.L_v);
    worst = std::max(worst, instability(analyze_loop(l, timing_), timing_));
    if (requirement_.delay_periods > 0.0) {
      linearize_law(model_, controller, trajectory_, times_[i], 1.0, l.L_q, l.L_v);
      worst = std::max(worst, instability(analyze_loop(l, delayed_), delayed_));
    }
  }
  return worst;
}

TuneResult tune(const Scenario& scenario, ControllerType type, TuneObjective objective,
                const TuneOptions& options) {
  if (!(options.rel_tol > 0.0) || !(options.rel_tol < 1.0)) {
    throw InputError(fmt::format("--tolerance = {}: must be in (0, 1)", options.rel_tol));
  }
  if (options.spec && (!std::isfinite(*options.spec) || !(*options.spec > 0.0))) {
    throw InputError(fmt::format("--spec = {}: must be a finite number > 0 [m]", *options.spec));
  }
  if (type == ControllerType::anfis_pd) {
    throw InputError("--controller anfis_pd: its feedforward is trained, not tuned here; tune pd "
                     "and use its gains (docs/anfis.md)",
                     "controller");
  }
  const MarginChecker margins(scenario, options.margins);
  try {
    TuneResult r;
    bool spec_searched = false;
    if (objective == TuneObjective::rsme || is_s_law(type)) {
      r = tune_rsme(scenario, type, options, margins);
      if (objective != TuneObjective::rsme) {
        r.message = fmt::format("the paper's procedure tunes its four laws; {} is tuned by the "
                                "rsme objective: ",
                                controller_name(type)) +
                    r.message;
      }
    } else if (type == ControllerType::computed_torque) {
      r = tune_computed_torque(scenario, options, margins);
    } else {
      r = tune_pd_family(scenario, type, options, margins);
      spec_searched = true;
    }
    if (r.simulations > 0 && r.outcome.ran) judge(r, scenario, options, margins.period(), spec_searched);
    return r;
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
