#include "cpmsim/io/uncertainty.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <fmt/format.h>

#include "cpmsim/error.hpp"
#include "cpmsim/io/overrides.hpp"
#include "cpmsim/numeric.hpp"
#include "uncertainty_reader.hpp"

namespace cpmsim {

namespace {

std::uint64_t mix(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

constexpr std::size_t kNone = static_cast<std::size_t>(-1);

// Standard normal from two uniforms (Box-Muller, cosine branch).
double standard_normal(std::uint64_t seed, std::uint64_t run, std::uint64_t entry, std::uint64_t n) {
  const double u1 = counter_uniform(seed, run, entry, 2 * n);
  const double u2 = counter_uniform(seed, run, entry, 2 * n + 1);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
}

// P(lo < X < hi) for X ~ N(mean, sd).
double normal_mass(double mean, double sd, double lo, double hi) {
  return normal_cdf((hi - mean) / sd) - normal_cdf((lo - mean) / sd);
}

}  // namespace

double normal_cdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

double normal_quantile(double p) {
  if (!(p > 0.0)) return -std::numeric_limits<double>::infinity();
  if (!(p < 1.0)) return std::numeric_limits<double>::infinity();
  // The upper half by symmetry (1 - p is exact for p >= 0.5), so that the lower tail, where
  // Phi is computed to full relative precision, is the one solved.
  if (p > 0.5) return -normal_quantile(1.0 - p);
  // Abramowitz & Stegun 26.2.23 (|error| < 4.5e-4), then Newton's steps on Phi(x) = p.
  const double t = std::sqrt(-2.0 * std::log(p));
  double x = -(t - (2.515517 + 0.802853 * t + 0.010328 * t * t) /
                       (1.0 + t * (1.432788 + t * (0.189269 + t * 0.001308))));
  for (int k = 0; k < 8; ++k) {
    const double density = std::exp(-0.5 * x * x) / std::sqrt(2.0 * kPi);
    if (!(density > 0.0)) break;
    const double step = (normal_cdf(x) - p) / density;
    x -= step;
    if (std::abs(step) <= 1e-15 * std::max(1.0, std::abs(x))) break;
  }
  return x;
}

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

std::size_t Distribution::parameter_count() const {
  return kind == DistributionKind::truncated_normal ? 4 : 2;
}

std::uint64_t Distribution::stream() const {
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : key) h = (h ^ c) * 1099511628211ULL;
  return h;
}

double Distribution::draw(std::uint64_t seed, std::uint64_t run, std::uint64_t stream) const {
  switch (kind) {
    case DistributionKind::normal: return p[0] + p[1] * standard_normal(seed, run, stream, 0);
    case DistributionKind::uniform:
      return p[0] + (p[1] - p[0]) * counter_uniform(seed, run, stream, 0);
    case DistributionKind::lognormal:
      return std::exp(p[0] + p[1] * standard_normal(seed, run, stream, 0));
    case DistributionKind::truncated_normal:
      // Rejection: read_uncertainty requires a mass >= 1e-3 inside [low, high], so 10^5 tries
      // all fail with a probability below e^-100.
      for (std::uint64_t n = 0; n < 100000; ++n) {
        const double x = p[0] + p[1] * standard_normal(seed, run, stream, n);
        if (x >= p[2] && x <= p[3]) return x;
      }
      return centre();
  }
  return p[0];
}

double Distribution::at_score(double z) const {
  switch (kind) {
    case DistributionKind::normal: return p[0] + p[1] * z;
    case DistributionKind::uniform: return p[0] + (p[1] - p[0]) * normal_cdf(z);
    case DistributionKind::lognormal: return std::exp(p[0] + p[1] * z);
    case DistributionKind::truncated_normal: {
      const double lo = normal_cdf((p[2] - p[0]) / p[1]);
      const double hi = normal_cdf((p[3] - p[0]) / p[1]);
      const double x = p[0] + p[1] * normal_quantile(lo + (hi - lo) * normal_cdf(z));
      return std::clamp(x, p[2], p[3]);
    }
  }
  return p[0];
}

void Uncertainty::resolve() {
  const std::size_t n = entries.size();
  const auto find = [&](const std::string& key) {
    std::vector<std::string> path;
    try {
      path = parse_key_path(key, key);
    } catch (const InputError&) {
      return kNone;  // no dotted key: no entry's (the caller says so, with the place)
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (parse_key_path(entries[i].key, entries[i].origin) == path) return i;
    }
    return kNone;
  };
  const auto keys = [&] {
    std::string s;
    for (const Distribution& d : entries) s += (s.empty() ? "" : ", ") + fmt::format("\"{}\"", d.key);
    return s;
  };
  reference.assign(n, kNone);
  for (std::size_t i = 0; i < n; ++i) {
    const Distribution& d = entries[i];
    if (d.relative_to.empty()) continue;
    const std::string name = fmt::format("uncertainty.\"{}\"", d.key);
    const std::size_t r = find(d.relative_to);
    if (r == kNone) {
      throw InputError(fmt::format("{}: {}: relative_to = \"{}\" is not an entry of [uncertainty] "
                                   "(its entries: {}); a key that is not drawn has one value, so "
                                   "scale the distribution's parameters by it instead",
                                   d.origin, name, d.relative_to, keys()),
                       name);
    }
    if (r == i) {
      throw InputError(fmt::format("{}: {}: relative_to names the entry itself", d.origin, name), name);
    }
    reference[i] = r;
  }
  // References first: depth-first, a cycle refused with its keys.
  order.clear();
  std::vector<int> mark(n, 0);  // 0 new, 1 on the path, 2 placed
  for (std::size_t start = 0; start < n; ++start) {
    std::vector<std::size_t> path;
    std::size_t i = start;
    while (i != kNone && mark[i] == 0) {
      mark[i] = 1;
      path.push_back(i);
      i = reference[i];
    }
    if (i != kNone && mark[i] == 1) {
      std::string cycle;
      for (auto it = std::find(path.begin(), path.end(), i); it != path.end(); ++it) {
        cycle += fmt::format("\"{}\" -> ", entries[*it].key);
      }
      cycle += fmt::format("\"{}\"", entries[i].key);
      const std::string name = fmt::format("uncertainty.\"{}\"", entries[i].key);
      throw InputError(fmt::format("{}: {}: relative_to makes a cycle ({}); one entry of it must "
                                   "be absolute",
                                   entries[i].origin, name, cycle),
                       name);
    }
    for (auto it = path.rbegin(); it != path.rend(); ++it) {
      mark[*it] = 2;
      order.push_back(*it);
    }
  }
  // The correlated entries, in the order of the entries, and their matrix.
  correlated.clear();
  std::vector<std::size_t> slot(n, kNone);
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  for (const Correlation& c : correlations) {
    const std::string name = "uncertainty.correlation";
    std::size_t idx[2] = {find(c.a), find(c.b)};
    for (int s = 0; s < 2; ++s) {
      if (idx[s] == kNone) {
        throw InputError(fmt::format("{}: {}: \"{}\" is not an entry of [uncertainty] (its "
                                     "entries: {})",
                                     c.origin, name, s == 0 ? c.a : c.b, keys()),
                         name);
      }
    }
    if (idx[0] == idx[1]) {
      throw InputError(fmt::format("{}: {}: a pair needs two different entries, not \"{}\" twice",
                                   c.origin, name, c.a),
                       name);
    }
    if (!(std::abs(c.rho) < 1.0)) {
      throw InputError(fmt::format("{}: {}: the correlation of \"{}\" and \"{}\" is {}; expected "
                                   "a number in (-1, 1)",
                                   c.origin, name, c.a, c.b, c.rho),
                       name);
    }
    const std::pair<std::size_t, std::size_t> pair(std::min(idx[0], idx[1]), std::max(idx[0], idx[1]));
    if (std::find(pairs.begin(), pairs.end(), pair) != pairs.end()) {
      throw InputError(fmt::format("{}: {}: the pair \"{}\", \"{}\" is given twice", c.origin,
                                   name, c.a, c.b),
                       name);
    }
    pairs.push_back(pair);
    for (std::size_t k : idx) slot[k] = 0;
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (slot[i] != kNone) {
      slot[i] = correlated.size();
      correlated.push_back(i);
    }
  }
  const std::size_t m = correlated.size();
  cholesky.clear();
  if (m == 0) return;
  Eigen::MatrixXd r = Eigen::MatrixXd::Identity(static_cast<Eigen::Index>(m), static_cast<Eigen::Index>(m));
  for (std::size_t k = 0; k < correlations.size(); ++k) {
    const auto a = static_cast<Eigen::Index>(slot[pairs[k].first]);
    const auto b = static_cast<Eigen::Index>(slot[pairs[k].second]);
    r(a, b) = r(b, a) = correlations[k].rho;
  }
  const double smallest =
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(r, Eigen::EigenvaluesOnly).eigenvalues().minCoeff();
  const Eigen::LLT<Eigen::MatrixXd> llt(r);
  if (llt.info() != Eigen::Success || !(smallest > 1e-9)) {
    throw InputError(fmt::format("{}: uncertainty.correlation: the correlations make a matrix "
                                 "that is not positive definite (smallest eigenvalue {:.3g}); no "
                                 "joint distribution has them: weaken the pairs",
                                 correlations.front().origin, smallest),
                     "uncertainty.correlation");
  }
  const Eigen::MatrixXd l = llt.matrixL();
  cholesky.resize(m * m);
  for (std::size_t i = 0; i < m; ++i) {
    for (std::size_t j = 0; j < m; ++j) {
      cholesky[i * m + j] = l(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j));
    }
  }
}

std::vector<double> Uncertainty::draw(std::uint64_t seed, std::uint64_t run) const {
  const std::size_t n = entries.size();
  std::vector<double> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = entries[i].draw(seed, run, entries[i].stream());
  const std::size_t m = correlated.size();
  if (m > 0) {
    // The correlated entries from their normal scores: z' = L z, each at its own quantile.
    std::vector<double> z(m);
    for (std::size_t k = 0; k < m; ++k) {
      z[k] = standard_normal(seed, run, entries[correlated[k]].stream(), 0);
    }
    for (std::size_t k = 0; k < m; ++k) {
      double s = 0.0;
      for (std::size_t j = 0; j <= k; ++j) s += cholesky[k * m + j] * z[j];
      v[correlated[k]] = entries[correlated[k]].at_score(s);
    }
  }
  if (!reference.empty()) {
    for (std::size_t i : order) {
      if (reference[i] != kNone) v[i] *= v[reference[i]];
    }
  }
  return v;
}

std::vector<double> Uncertainty::centres() const {
  std::vector<double> v;
  for (const Distribution& d : entries) v.push_back(d.centre());
  if (!reference.empty()) {
    for (std::size_t i : order) {
      if (reference[i] != kNone) v[i] *= v[reference[i]];
    }
  }
  return v;
}

namespace {

double toml_number(const toml::node& e, bool& ok) {
  ok = true;
  if (const auto* iv = e.as_integer()) return static_cast<double>(iv->get());
  if (const auto* fv = e.as_floating_point()) return fv->get();
  ok = false;
  return 0.0;
}

// `correlation = [["KEY_A", "KEY_B", rho], ...]`.
void read_correlations(const toml::node& v, const std::string& loc, Uncertainty& u,
                       const std::function<std::string(const toml::source_region&)>& where) {
  const std::string name = "uncertainty.correlation";
  const char* form = "an array of [\"KEY_A\", \"KEY_B\", rho] triples, e.g. correlation = "
                     "[[\"plant.m4\", \"plant.friction.coulomb\", 0.6]]";
  const toml::array* a = v.as_array();
  if (a == nullptr) throw InputError(fmt::format("{}: {}: expected {}", loc, name, form), name);
  for (const toml::node& e : *a) {
    const std::string at = where(e.source());
    const toml::array* t = e.as_array();
    bool ok = t != nullptr && t->size() == 3 && t->get(0)->is_string() && t->get(1)->is_string();
    double rho = 0.0;
    if (ok) rho = toml_number(*t->get(2), ok);
    if (!ok) throw InputError(fmt::format("{}: {}: expected {}", at, name, form), name);
    if (!std::isfinite(rho)) {
      throw InputError(fmt::format("{}: {}: rho must be a finite number in (-1, 1)", at, name), name);
    }
    Correlation c;
    c.a = t->get(0)->as_string()->get();
    c.b = t->get(1)->as_string()->get();
    c.rho = rho;
    c.origin = at;
    u.correlations.push_back(c);
  }
}

}  // namespace

Uncertainty read_uncertainty(const toml::table& section,
                             const std::function<std::string(const toml::source_region&)>& where) {
  Uncertainty u;
  for (auto&& [k, v] : section) {
    const std::string key(k.str());
    const std::string loc = where(k.source());
    if (key == "correlation") {
      read_correlations(v, loc, u, where);
      continue;
    }
    const std::string name = fmt::format("uncertainty.\"{}\"", key);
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
    const char* one = "expected one distribution, e.g. {normal = [mean, sd]}, {uniform = [low, high]}, "
                      "{lognormal = [mu, sigma]} or {truncated_normal = [mean, sd, low, high]}, and "
                      "optionally relative_to = \"KEY\"";
    if (t == nullptr) throw fail(one);
    const toml::node* dist_node = nullptr;
    std::string dist;
    for (auto&& [tk, tv] : *t) {
      const std::string field(tk.str());
      if (field == "relative_to") {
        const auto* s = tv.as_string();
        if (s == nullptr) throw fail("relative_to expects a key of [uncertainty] as a string, e.g. relative_to = \"plant.friction.coulomb\"");
        d.relative_to = s->get();
        parse_key_path(d.relative_to, loc + ": " + name + ".relative_to");
        continue;
      }
      if (dist_node != nullptr) throw fail(one);
      dist = field;
      dist_node = &tv;
    }
    if (dist_node == nullptr) throw fail(one);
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
                             "truncated_normal (and optionally relative_to)",
                             dist));
    }
    static const char* forms[] = {"[mean, sd]", "[low, high]", "[mu, sigma]", "[mean, sd, low, high]"};
    const char* form = forms[static_cast<int>(d.kind)];
    const toml::array* a = dist_node->as_array();
    if (a == nullptr || a->size() != count) {
      throw fail(fmt::format("{} expects an array of {} numbers {}", dist, count, form));
    }
    for (std::size_t i = 0; i < count; ++i) {
      bool ok = false;
      const double x = toml_number(*a->get(i), ok);
      if (!ok) throw fail(fmt::format("{} expects numbers {}", dist, form));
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
  u.resolve();
  return u;
}

}  // namespace cpmsim
