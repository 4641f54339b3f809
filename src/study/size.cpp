#include "cpmsim/study/size.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "cpmsim/error.hpp"
#include "cpmsim/study/health.hpp"
#include "cpmsim/study/paper.hpp"
#include "cpmsim/study/study.hpp"

namespace cpmsim {

namespace {

bool meets(const std::string& status, const std::string& health, double max_error, double spec) {
  return status == "ok" && health == "healthy" && max_error < spec;
}

}  // namespace

SizeResult size_actuators(const std::string& text, const std::string& source,
                          const std::vector<Override>& overrides, const SizeOptions& options) {
  if (!std::isfinite(options.step) || !(options.step >= 1e-3) ||
      !(options.step <= kMaxSizeForce / 2.0)) {
    throw InputError(fmt::format("--step = {}: must be in [0.001, {:g}] [N]", options.step,
                                 kMaxSizeForce / 2.0),
                     "step");
  }
  if (!(options.quantile > 0.0) || !(options.quantile <= 1.0)) {
    throw InputError(fmt::format("--quantile = {}: must be in (0, 1] (the share of the drawn "
                                 "robots that must meet the spec)",
                                 options.quantile),
                     "quantile");
  }
  const Scenario base = parse_scenario(text, source, overrides);
  SizeResult res;
  res.step = options.step;
  res.runs = options.runs;
  res.quantile = options.runs > 0 ? options.quantile : 1.0;
  if (options.spec) {
    if (!std::isfinite(*options.spec) || !(*options.spec > 0.0)) {
      throw InputError(fmt::format("--spec = {}: must be a finite number > 0 [m]", *options.spec),
                       "spec");
    }
    res.spec = *options.spec;
    res.spec_origin = "--spec";
  } else {
    const ControllerType t = base.controller.type;
    const bool paper = t == ControllerType::pd || t == ControllerType::pd_gravity ||
                       t == ControllerType::pd_feedforward;
    if (!paper) {
      throw InputError(fmt::format("controller.type = {}: the paper states no error spec for it; "
                                   "give one with --spec METRES",
                                   controller_name(t)),
                       "spec");
    }
    res.spec = *paper_table3_row(t).error_spec;
    res.spec_origin = fmt::format("the paper's spec of {}", controller_name(t));
  }
  if (options.runs > 0 && base.uncertainty.empty()) {
    throw InputError(fmt::format("{}: --runs {} draws robots from [uncertainty], which the "
                                 "scenario does not have",
                                 source, options.runs),
                     "runs");
  }

  // One limit: the scenario's own run, or the Monte Carlo's share. A cancel (batch.cancel) is
  // seen between limits and ends the search without an answer; a Monte Carlo cut short is no
  // share, so its probe is dropped.
  const auto cancel_requested = [&] {
    return options.batch.cancel != nullptr && options.batch.cancel->load();
  };
  const auto probe = [&](double force) {
    SizeProbe p;
    p.max_force = force;
    std::vector<Override> ov = overrides;
    ov.push_back(make_override("actuators.max_force", toml_float(force),
                               fmt::format("max_force = {} N (size)", force)));
    if (options.runs == 0) {
      const Scenario sc = parse_scenario(text, source, ov);
      SimulationResult r;
      try {
        r = simulate(job_from_scenario(sc), Recording::metrics);
      } catch (const InputError& e) {
        p.status = "error";
        p.health = e.what();
        res.probes.push_back(p);
        return p;
      }
      p.runs = 1;
      p.status = status_name(r.status.code);
      p.max_error = r.metrics.max_position_error_after_settle;
      p.health = assess_health(sc, r).label();
      p.metrics = r.metrics;
      p.peak_requested_force = r.peak_requested_force;
      p.meets = meets(p.status, p.health, p.max_error, res.spec);
      p.share = p.meets ? 1.0 : 0.0;
    } else {
      const StudyPlan plan = plan_study(text, source, ov, {}, options.runs, options.seed);
      std::vector<std::size_t> jobs(study_jobs(plan));
      for (std::size_t i = 0; i < jobs.size(); ++i) jobs[i] = i;
      std::vector<StudyOutcome> out;
      const std::size_t ran = run_study(plan, jobs, out, options.batch);
      if (ran < jobs.size()) {
        res.cancelled = true;
        return p;
      }
      std::size_t good = 0;
      for (const StudyOutcome& o : out) {
        if (meets(o.status, o.health, o.metrics.max_position_error_after_settle, res.spec)) ++good;
      }
      p.runs = out.size();
      p.share = out.empty() ? 0.0 : static_cast<double>(good) / static_cast<double>(out.size());
      // A share that holds to rounding: q of n runs, at least ceil(q n - 1e-9) of them.
      const double need = std::ceil(options.quantile * static_cast<double>(out.size()) - 1e-9);
      p.meets = static_cast<double>(good) >= need;
    }
    res.probes.push_back(p);
    return p;
  };

  // The grid k step, k >= 1: bracket from the scenario's limit, then bisect on k.
  const double step = options.step;
  const auto kmax = static_cast<long long>(std::floor(kMaxSizeForce / step));
  const double start = std::isfinite(base.actuators.max_force)
                           ? std::min(base.actuators.max_force, kMaxSizeForce)
                           : 120.0;
  long long hi = std::clamp(static_cast<long long>(std::ceil(start / step - 1e-9)), 1LL, kmax);
  // The largest failing k below hi (0: none tried; the limit 0 is never run).
  long long lo = 0;
  std::optional<SizeProbe> lo_probe;
  SizeProbe hi_probe = probe(static_cast<double>(hi) * step);
  const auto stop = [&] {
    if (cancel_requested()) res.cancelled = true;
    return res.cancelled;
  };
  if (stop()) return res;
  while (!hi_probe.meets) {
    if (hi == kmax) return res;  // found = false: not even kMaxSizeForce
    lo = hi;
    lo_probe = hi_probe;
    hi = std::min(kmax, hi * 2);
    hi_probe = probe(static_cast<double>(hi) * step);
    if (stop()) return res;
  }
  if (lo == 0) {
    // The scenario's own limit meets it: halve down until a limit fails.
    long long k = hi / 2;
    while (k >= 1) {
      SizeProbe p = probe(static_cast<double>(k) * step);
      if (stop()) return res;
      if (!p.meets) {
        lo = k;
        lo_probe = p;
        break;
      }
      hi = k;
      hi_probe = p;
      k /= 2;
    }
  }
  while (hi - lo > 1) {
    const long long mid = lo + (hi - lo) / 2;
    SizeProbe p = probe(static_cast<double>(mid) * step);
    if (stop()) return res;
    if (p.meets) {
      hi = mid;
      hi_probe = p;
    } else {
      lo = mid;
      lo_probe = p;
    }
  }
  res.found = true;
  res.at = hi_probe;
  if (lo >= 1) res.below = lo_probe;
  for (int i = 0; i < 3; ++i) {
    res.needed_speed[i] = res.at.metrics.actuators[static_cast<std::size_t>(i)].peak_speed;
  }
  return res;
}

}  // namespace cpmsim
