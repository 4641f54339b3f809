#include "cpmsim/io/uncertainty.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "cpmsim/error.hpp"
#include "cpmsim/io/overrides.hpp"
#include "uncertainty_reader.hpp"

namespace cpmsim {

namespace {

std::uint64_t mix(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

constexpr double kPi = 3.14159265358979323846;

// Standard normal from two uniforms (Box-Muller, cosine branch).
double standard_normal(std::uint64_t seed, std::uint64_t run, std::uint64_t entry, std::uint64_t n) {
  const double u1 = counter_uniform(seed, run, entry, 2 * n);
  const double u2 = counter_uniform(seed, run, entry, 2 * n + 1);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
}

// P(lo < X < hi) for X ~ N(mean, sd).
double normal_mass(double mean, double sd, double lo, double hi) {
  const auto cdf = [&](double x) { return 0.5 * std::erfc(-(x - mean) / (sd * std::sqrt(2.0))); };
  return cdf(hi) - cdf(lo);
}

}  // namespace

const char* distribution_name(DistributionKind kind) {
  switch (kind) {
    case DistributionKind::normal: return "normal";
    case DistributionKind::uniform: return "uniform";
    case DistributionKind::lognormal: return "lognormal";
    case DistributionKind::truncated_normal: return "truncated_normal";
  }
  return "?";
}

double counter_uniform(std::uint64_t seed, std::uint64_t run, std::uint64_t stream, std::uint64_t n) {
  const std::uint64_t h = mix(mix(mix(mix(seed) ^ run) ^ stream) ^ n);
  return (static_cast<double>(h >> 11) + 0.5) * 0x1p-53;
}

double Distribution::centre() const {
  switch (kind) {
    case DistributionKind::normal: return p[0];
    case DistributionKind::uniform: return 0.5 * (p[0] + p[1]);
    case DistributionKind::lognormal: return std::exp(p[0]);
    case DistributionKind::truncated_normal: return std::clamp(p[0], p[2], p[3]);
  }
  return p[0];
}

double Distribution::draw(std::uint64_t seed, std::uint64_t run, std::uint64_t entry) const {
  switch (kind) {
    case DistributionKind::normal: return p[0] + p[1] * standard_normal(seed, run, entry, 0);
    case DistributionKind::uniform:
      return p[0] + (p[1] - p[0]) * counter_uniform(seed, run, entry, 0);
    case DistributionKind::lognormal:
      return std::exp(p[0] + p[1] * standard_normal(seed, run, entry, 0));
    case DistributionKind::truncated_normal:
      // Rejection: read_uncertainty requires a mass >= 1e-3 inside [low, high], so 10^5 tries
      // all fail with a probability below e^-100.
      for (std::uint64_t n = 0; n < 100000; ++n) {
        const double x = p[0] + p[1] * standard_normal(seed, run, entry, n);
        if (x >= p[2] && x <= p[3]) return x;
      }
      return centre();
  }
  return p[0];
}

Uncertainty read_uncertainty(const toml::table& section,
                             const std::function<std::string(const toml::source_region&)>& where) {
  Uncertainty u;
  for (auto&& [k, v] : section) {
    const std::string key(k.str());
    const std::string name = fmt::format("uncertainty.\"{}\"", key);
    const std::string loc = where(k.source());
    const auto fail = [&](const std::string& what) {
      return InputError(fmt::format("{}: {}: {}", loc, name, what), name);
    };
    Distribution d;
    d.key = key;
    d.origin = loc;
    parse_key_path(key, loc + ": " + name);
    if (key == "uncertainty" || key.rfind("uncertainty.", 0) == 0) {
      throw fail("the uncertainty section cannot draw its own keys");
    }
    const toml::table* t = v.as_table();
    if (t == nullptr || t->size() != 1) {
      throw fail("expected one distribution, e.g. {normal = [mean, sd]}, {uniform = [low, high]}, "
                 "{lognormal = [mu, sigma]} or {truncated_normal = [mean, sd, low, high]}");
    }
    const std::string dist(t->begin()->first.str());
    std::size_t count = 0;
    if (dist == "normal") {
      d.kind = DistributionKind::normal;
      count = 2;
    } else if (dist == "uniform") {
      d.kind = DistributionKind::uniform;
      count = 2;
    } else if (dist == "lognormal") {
      d.kind = DistributionKind::lognormal;
      count = 2;
    } else if (dist == "truncated_normal") {
      d.kind = DistributionKind::truncated_normal;
      count = 4;
    } else {
      throw fail(fmt::format("unknown distribution '{}'; expected normal, uniform, lognormal or "
                             "truncated_normal",
                             dist));
    }
    static const char* forms[] = {"[mean, sd]", "[low, high]", "[mu, sigma]", "[mean, sd, low, high]"};
    const char* form = forms[static_cast<int>(d.kind)];
    const toml::array* a = t->begin()->second.as_array();
    if (a == nullptr || a->size() != count) {
      throw fail(fmt::format("{} expects an array of {} numbers {}", dist, count, form));
    }
    for (std::size_t i = 0; i < count; ++i) {
      const toml::node& e = *a->get(i);
      double x = 0.0;
      if (const auto* iv = e.as_integer()) {
        x = static_cast<double>(iv->get());
      } else if (const auto* fv = e.as_floating_point()) {
        x = fv->get();
      } else {
        throw fail(fmt::format("{} expects numbers {}", dist, form));
      }
      if (!std::isfinite(x)) throw fail(fmt::format("{} expects finite numbers {}", dist, form));
      d.p[i] = x;
    }
    switch (d.kind) {
      case DistributionKind::normal:
      case DistributionKind::lognormal:
        if (d.p[1] < 0.0) throw fail(fmt::format("{} {}: the spread must be >= 0", dist, form));
        break;
      case DistributionKind::uniform:
        if (d.p[1] < d.p[0]) throw fail("uniform [low, high]: high must be >= low");
        break;
      case DistributionKind::truncated_normal:
        if (!(d.p[1] > 0.0) || !(d.p[3] > d.p[2])) {
          throw fail("truncated_normal [mean, sd, low, high]: sd must be > 0 and high > low");
        }
        if (normal_mass(d.p[0], d.p[1], d.p[2], d.p[3]) < 1e-3) {
          throw fail("truncated_normal [mean, sd, low, high]: [low, high] holds less than 0.1% of "
                     "the normal's probability; move the bounds towards the mean");
        }
        break;
    }
    u.entries.push_back(d);
  }
  return u;
}

}  // namespace cpmsim
