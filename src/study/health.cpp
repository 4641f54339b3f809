#include "cpmsim/study/health.hpp"

#include <cmath>

#include <fmt/format.h>

#include "cpmsim/control/adaptive.hpp"
#include "cpmsim/study/stability.hpp"

namespace cpmsim {

std::string Health::label() const {
  if (violations.empty()) return "healthy";
  std::string s;
  for (const std::string& v : violations) s += (s.empty() ? "" : "+") + v;
  return s;
}

std::vector<std::string> stability_violations(const Scenario& sc, std::string* detail) {
  StabilityProblem p = stability_problem(sc);
  StabilityOptions o;
  o.points = kHealthPoints;
  o.margins = false;
  const StabilityReport own = analyze_stability(p, o);
  if (!own.stable) {
    if (detail != nullptr) {
      *detail = fmt::format("the linear analysis finds the loop unstable (worst at t = {:.4g} s; "
                            "cpmsim stability)",
                            own.results[own.worst].time);
    }
    return {"unstable"};
  }
  p.controller = scale_gains(sc.controller, kHealthGainMargin);
  const StabilityReport more = analyze_stability(p, o);
  if (!more.stable) {
    if (detail != nullptr) {
      *detail = fmt::format("the gain margin is below {}: the loop with every gain x{} is unstable "
                            "(at t = {:.4g} s; cpmsim stability)",
                            kHealthGainMargin, kHealthGainMargin, more.results[more.worst].time);
    }
    return {"low_margin"};
  }
  return {};
}

Health assess_health(const Scenario& sc, const SimulationStatus& status, const Metrics& m,
                     const std::vector<double>& final_state,
                     const std::vector<std::string>* stability,
                     const std::string* stability_detail) {
  Health h;
  const auto add = [&](const char* name, std::string detail) {
    h.violations.emplace_back(name);
    h.details.push_back(std::move(detail));
  };
  if (!status.ok()) add("stopped", fmt::format("the run did not reach its end ({})", status_name(status.code)));
  if (m.saturated_fraction_after_settle > kHealthSaturatedShare) {
    add("saturation", fmt::format("{:.3g}% of the samples after settle_time = {} s have an "
                                  "actuator at max_force (more than {}%): lower the gains, or "
                                  "slow the path (cpmsim tune, cpmsim feasibility)",
                                  100.0 * m.saturated_fraction_after_settle,
                                  sc.simulation.settle_time, 100.0 * kHealthSaturatedShare));
  }
  const double scale = std::isfinite(sc.actuators.max_force) ? sc.actuators.max_force : m.peak_force;
  if (scale > 0.0 && m.force_step_after_settle > kHealthForceStepShare * scale) {
    add("limit_cycle",
        fmt::format("the applied force jumps by {:.3g} N on average from one sample to the next "
                    "after settle_time (more than {}% of {} {:.4g} N): the loop oscillates",
                    m.force_step_after_settle, 100.0 * kHealthForceStepShare,
                    std::isfinite(sc.actuators.max_force) ? "max_force" : "the peak force", scale));
  }
  if (sc.controller.type == ControllerType::adaptive &&
      final_state.size() >= static_cast<std::size_t>(kNumBaseParameters)) {
    try {
      const AdaptiveSettings a = adaptive_settings(Model(sc.robot), sc.controller);
      std::string at;
      for (int j = 0; j < kNumBaseParameters; ++j) {
        const double x = final_state[static_cast<std::size_t>(j)];
        const double tol = 1e-9 * std::max(1.0, std::abs(a.upper[j]) + std::abs(a.lower[j]));
        // A friction estimate held at 0 is physical (an axis that does not move cannot learn
        // it), not a sign of trouble: only a bound other than 0 counts.
        const bool at_lower = a.lower[j] != 0.0 && x <= a.lower[j] + tol;
        if (a.gain[j] > 0.0 && (at_lower || x >= a.upper[j] - tol)) {
          at += fmt::format("{}{} = {:.4g} (box [{:.4g}, {:.4g}])", at.empty() ? "" : ", ",
                            estimate_name(j), x, a.lower[j], a.upper[j]);
        }
      }
      if (!at.empty()) {
        add("estimates_at_bound",
            fmt::format("the adaptive law ends with estimates on their projection bounds: {}", at));
      }
    } catch (...) {
    }
  }
  if (stability != nullptr && !stability->empty()) {
    add(stability->front() == "unstable" ? "unstable" : "low_margin",
        stability_detail != nullptr ? *stability_detail : std::string());
  }
  return h;
}

Health assess_health(const Scenario& sc, const SimulationResult& r) {
  // The law's state at the last sample, whatever the run recorded (none without a sample).
  const std::vector<double> state =
      r.metrics.samples > 0 ? r.last_state : std::vector<double>();
  std::vector<std::string> stab;
  std::string detail;
  try {
    stab = stability_violations(sc, &detail);
  } catch (...) {
  }
  return assess_health(sc, r.status, r.metrics, state, &stab, &detail);
}

}  // namespace cpmsim
