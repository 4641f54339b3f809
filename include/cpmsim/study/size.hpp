#pragma once
/// \file size.hpp
/// Actuator sizing: the smallest force limit with which a scenario still meets its error spec
/// with a healthy run (health.hpp), on its own robot or on a share of the robots its
/// [uncertainty] draws, and the speed its sliders reach there.
///
/// The limit is searched on a grid of `step` newtons (0.5 N by default): bracketed by doubling
/// from the scenario's max_force, then bisected, so that the result is a limit that meets the
/// criterion and one step lower that does not (both run). It assumes that more force does not
/// make a run worse: the result's run one step lower is reported so that a non-monotone case
/// shows.

#include <optional>
#include <string>
#include <vector>

#include "cpmsim/io/overrides.hpp"
#include "cpmsim/io/scenario.hpp"
#include "cpmsim/sim/simulation.hpp"
#include "cpmsim/study/batch.hpp"

namespace cpmsim {

struct SizeOptions {
  /// The error spec [m] on max |e| for t >= settle_time; default: the paper's spec of the
  /// scenario's controller (Section 5.4: 3e-3, 3e-4, 1e-5 m for the PD family), required for
  /// the others.
  std::optional<double> spec;
  double step = 0.5;  ///< resolution of the limit [N], > 0
  /// Monte Carlo: runs drawn from the scenario's [uncertainty] at each limit (0: the scenario's
  /// own robot alone), and the share of them that must meet the criterion.
  std::size_t runs = 0;
  double quantile = 0.95;
  std::uint64_t seed = 1;
  BatchOptions batch;
};

/// One limit tried.
struct SizeProbe {
  double max_force = 0.0;      ///< [N]
  bool meets = false;          ///< the criterion: the run (or the share of runs) meets it
  double share = 0.0;          ///< of the runs that meet it (1 or 0 without runs)
  std::size_t runs = 0;        ///< runs at this limit (1 without Monte Carlo)
  /// The run itself (without Monte Carlo): status, max |e| after settle_time, health.
  std::string status;
  double max_error = 0.0;                 ///< [m]
  std::string health;                     ///< Health::label()
  Metrics metrics;                        ///< of the run (without Monte Carlo)
  double peak_requested_force = 0.0;      ///< [N]
};

struct SizeResult {
  double spec = 0.0;                  ///< [m]
  std::string spec_origin;            ///< "--spec" or "the paper's spec of pd_gravity"
  double step = 0.0;                  ///< [N]
  std::size_t runs = 0;
  double quantile = 1.0;
  bool found = false;                 ///< some limit up to kMaxSizeForce meets the criterion
  /// The search was cancelled (SizeOptions::batch.cancel) before it ended: no answer (found is
  /// false), the limits tried so far in probes.
  bool cancelled = false;
  SizeProbe at;                       ///< the smallest limit found
  std::optional<SizeProbe> below;     ///< one step lower (unset when `at` is the lowest step)
  std::vector<SizeProbe> probes;      ///< every limit tried, in order
  /// The speed each slider reaches in the run at the limit found (its sizing figures), the
  /// max_speed the actuators need [m/s].
  Eigen::Vector3d needed_speed = Eigen::Vector3d::Zero();
};

/// The largest limit tried [N].
inline constexpr double kMaxSizeForce = 1e5;

/// The smallest max_force (on the `step` grid) at which `text`'s scenario (its source name
/// `source`, with `overrides` applied) meets the spec with a healthy run, or in a share
/// `quantile` of `runs` drawn robots. Throws InputError for a bad option or scenario.
SizeResult size_actuators(const std::string& text, const std::string& source,
                          const std::vector<Override>& overrides, const SizeOptions& options);

}  // namespace cpmsim
