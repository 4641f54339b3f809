#pragma once
/// \file uncertainty.hpp
/// The [uncertainty] section of a scenario: a distribution for any scenario key, e.g.
///   [uncertainty]
///   "robot.m4" = {normal = [0.3, 0.05]}          # mean, standard deviation
///   "plant.friction.coulomb" = {uniform = [0, 5]} # low, high
///   "robot.m3" = {lognormal = [-1.6, 0.1]}        # mu, sigma of ln(x)
///   "robot.m4" = {truncated_normal = [0.3, 0.1, 0.1, 0.6]}  # mean, sd, low, high
///   "plant.friction.breakaway" = {relative_to = "plant.friction.coulomb", uniform = [1.1, 1.5]}
///   correlation = [["plant.m4", "plant.friction.coulomb", 0.6]]
/// and the draws of a Monte Carlo study from it. Draws come from a counter-based generator keyed
/// by (seed, run, key), so that run k of a study has the same values whatever the thread,
/// shard or rank that runs it, whatever runs before it and whatever other keys are drawn.
///
/// An entry with `relative_to = "KEY"` draws a factor from its distribution; its value is the
/// factor times the value KEY draws in the same run (KEY another entry; chains allowed, cycles
/// refused). `correlation` lists pairs of entries with the correlation of their normal scores
/// (a Gaussian copula): each entry keeps its own distribution (of the factor, for a relative
/// one), and the pair's rank correlation is (6 / pi) asin(rho / 2). Entries in no pair draw as
/// they would without the list.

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
  /// The entry whose value multiplies this one's draw ("" for an absolute entry).
  std::string relative_to;

  /// A typical value (the mean, the midpoint, exp(mu), the mean clamped to [low, high]) of the
  /// distribution: for a relative entry, of its factor.
  double centre() const;
  /// The distribution's draw for run `run` of stream `stream` (independent of other entries).
  double draw(std::uint64_t seed, std::uint64_t run, std::uint64_t stream) const;
  /// The distribution's value at standard normal score z: its quantile at Phi(z).
  double at_score(double z) const;
  /// The draw stream of the key: FNV-1a of its name, so that adding an entry to [uncertainty]
  /// leaves the draws of the others.
  std::uint64_t stream() const;
  /// The number of parameters of the kind (2 or 4).
  std::size_t parameter_count() const;
};

/// A correlation between the normal scores of two entries.
struct Correlation {
  std::string a, b;    ///< the two keys
  double rho = 0.0;    ///< in (-1, 1)
  std::string origin;  ///< where it is written
};

/// The entries of [uncertainty], in the order of their keys, with their correlations.
struct Uncertainty {
  std::vector<Distribution> entries;
  std::vector<Correlation> correlations;

  // Set by resolve(): the entries in some correlation, the lower Cholesky factor of their
  // correlation matrix (row-major, correlated.size() squared), each entry's reference (index
  // into entries, or npos) and an order of the entries in which references come first.
  std::vector<std::size_t> correlated;
  std::vector<double> cholesky;
  std::vector<std::size_t> reference;
  std::vector<std::size_t> order;

  bool empty() const { return entries.empty(); }
  /// Resolves the references and factors the correlations (read_uncertainty calls it). Throws
  /// InputError naming the entry for a reference or a correlation key that is not an entry, a
  /// cycle of references, a pair given twice, |rho| >= 1 or a correlation matrix that is not
  /// positive definite.
  void resolve();
  /// The values of run `run`, by entry (see the file's comment).
  std::vector<double> draw(std::uint64_t seed, std::uint64_t run) const;
  /// The entries' typical values: each centre(), times its reference's for a relative entry.
  std::vector<double> centres() const;
};

/// Uniform double in (0, 1) from the counter (seed, run, stream, n): SplitMix64's finaliser
/// applied in turn to each word; 53 random bits.
double counter_uniform(std::uint64_t seed, std::uint64_t run, std::uint64_t stream, std::uint64_t n);

/// The standard normal distribution function Phi(x) and its inverse (p in (0, 1); to a few
/// units in the last place).
double normal_cdf(double x);
double normal_quantile(double p);

}  // namespace cpmsim
