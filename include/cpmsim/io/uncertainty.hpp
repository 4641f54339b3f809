#pragma once
/// \file uncertainty.hpp
/// The [uncertainty] section of a scenario: a distribution for any scenario key, e.g.
///   [uncertainty]
///   "robot.m4" = {normal = [0.3, 0.05]}          # mean, standard deviation
///   "plant.friction.coulomb" = {uniform = [0, 5]} # low, high
///   "robot.m3" = {lognormal = [-1.6, 0.1]}        # mu, sigma of ln(x)
///   "robot.m4" = {truncated_normal = [0.3, 0.1, 0.1, 0.6]}  # mean, sd, low, high
/// and the draws of a Monte Carlo study from it. Draws come from a counter-based generator keyed
/// by (seed, run, entry), so that run k of a study has the same values whatever the thread,
/// shard or rank that runs it, and whatever runs before it.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace cpmsim {

enum class DistributionKind { normal, uniform, lognormal, truncated_normal };

/// "normal", "uniform", "lognormal", "truncated_normal".
const char* distribution_name(DistributionKind kind);

/// One uncertain key and its distribution.
struct Distribution {
  std::string key;     ///< the scenario key it draws ("robot.m4")
  std::string origin;  ///< where it is written ("sc.toml:12:1"), for messages
  DistributionKind kind = DistributionKind::normal;
  /// normal: mean, sd; uniform: low, high; lognormal: mu, sigma (of ln x);
  /// truncated_normal: mean, sd, low, high.
  std::array<double, 4> p{};

  /// A typical value (the mean, the midpoint, exp(mu), the mean clamped to [low, high]): the
  /// value the scenario is checked with when it is read.
  double centre() const;
  /// The value of run `run` for entry number `entry` of the section, for `seed`.
  double draw(std::uint64_t seed, std::uint64_t run, std::uint64_t entry) const;
};

/// The entries of [uncertainty], in the order of their keys.
struct Uncertainty {
  std::vector<Distribution> entries;
  bool empty() const { return entries.empty(); }
};

/// Uniform double in (0, 1) from the counter (seed, run, stream, n): SplitMix64's finaliser
/// applied in turn to each word; 53 random bits.
double counter_uniform(std::uint64_t seed, std::uint64_t run, std::uint64_t stream, std::uint64_t n);

}  // namespace cpmsim
