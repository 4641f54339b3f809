// Draws of [uncertainty]: deterministic by (seed, run, key), the moments and bounds of each
// distribution against their definitions (seeded, 20000 draws; tolerances ~4 standard errors);
// the normal quantile against Phi and tabulated values; relative entries against their
// reference's draw; correlated pairs against the Gaussian copula's rank correlation
// (6 / pi) asin(rho / 2) and their marginals against the distributions' own.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "cpmsim/error.hpp"
#include "cpmsim/io/uncertainty.hpp"
#include "cpmsim/study/study.hpp"

namespace cpmsim {
namespace {

struct Moments {
  double mean = 0.0, sd = 0.0, lo = 1e300, hi = -1e300;
};
Moments moments(const Distribution& d, int n) {
  Moments m;
  std::vector<double> v;
  for (int k = 0; k < n; ++k) v.push_back(d.draw(42, static_cast<std::uint64_t>(k), 7));
  for (double x : v) m.mean += x / n;
  for (double x : v) m.sd += (x - m.mean) * (x - m.mean) / (n - 1);
  m.sd = std::sqrt(m.sd);
  for (double x : v) m.lo = std::min(m.lo, x), m.hi = std::max(m.hi, x);
  return m;
}

TEST(Uncertainty, DrawsDependOnTheCounterOnly) {
  Distribution d;
  d.kind = DistributionKind::normal;
  d.p = {1.0, 0.2, 0, 0};
  EXPECT_EQ(d.draw(1, 5, 3), d.draw(1, 5, 3));
  EXPECT_NE(d.draw(1, 5, 3), d.draw(2, 5, 3));
  EXPECT_NE(d.draw(1, 5, 3), d.draw(1, 6, 3));
  EXPECT_NE(d.draw(1, 5, 3), d.draw(1, 5, 4));
  for (int k = 0; k < 1000; ++k) {
    const double u = counter_uniform(9, static_cast<std::uint64_t>(k), 0, 0);
    EXPECT_GT(u, 0.0);
    EXPECT_LT(u, 1.0);
  }
}

TEST(Uncertainty, MomentsOfEachDistribution) {
  const int n = 20000;
  Distribution d;
  d.kind = DistributionKind::normal;
  d.p = {1.0, 0.2, 0, 0};
  Moments m = moments(d, n);
  EXPECT_NEAR(m.mean, 1.0, 4 * 0.2 / std::sqrt(n));
  EXPECT_NEAR(m.sd, 0.2, 0.2 * 4 / std::sqrt(2.0 * n));
  d.kind = DistributionKind::uniform;
  d.p = {2.0, 5.0, 0, 0};
  m = moments(d, n);
  EXPECT_NEAR(m.mean, 3.5, 4 * 3 / std::sqrt(12.0 * n));
  EXPECT_NEAR(m.sd, 3 / std::sqrt(12.0), 0.02);
  EXPECT_GE(m.lo, 2.0);
  EXPECT_LE(m.hi, 5.0);
  d.kind = DistributionKind::lognormal;
  d.p = {0.0, 0.1, 0, 0};
  m = moments(d, n);
  EXPECT_NEAR(m.mean, std::exp(0.005), 4 * 0.1 / std::sqrt(n));
  EXPECT_GT(m.lo, 0.0);
  d.kind = DistributionKind::truncated_normal;
  d.p = {0.0, 1.0, 0.0, 10.0};  // a half-normal: mean sqrt(2/pi)
  m = moments(d, n);
  EXPECT_NEAR(m.mean, std::sqrt(2.0 / M_PI), 4 * 0.6 / std::sqrt(n));
  EXPECT_GE(m.lo, 0.0);
}


TEST(Uncertainty, NormalQuantileInvertsPhi) {
  // Tabulated quantiles (Abramowitz & Stegun, Table 26.5) and Phi(quantile(p)) = p across the
  // range, to a few units in the last place of p.
  EXPECT_NEAR(normal_quantile(0.5), 0.0, 1e-16);
  EXPECT_NEAR(normal_quantile(0.975), 1.959963984540054, 1e-14);
  EXPECT_NEAR(normal_quantile(0.999), 3.090232306167814, 1e-13);
  EXPECT_NEAR(normal_quantile(0.001), -3.090232306167814, 1e-13);
  EXPECT_NEAR(normal_quantile(0.8413447460685429), 1.0, 1e-14);
  for (double e = -300; e < 0; e += 0.7) {
    const double p = std::pow(10.0, e) * 0.5;
    const double x = normal_quantile(p);
    // A few units in the last place of x move Phi(x) by |x| phi(x) / Phi(x) ~ x^2 of them.
    EXPECT_NEAR(normal_cdf(x) / p, 1.0, 4e-15 * (1.0 + x * x)) << p;
    // The upper tail by symmetry: q = 1 - p rounds, and 1 - q is the tail it stands for.
    const double q = 1.0 - p;
    if (q < 1.0) {
      const double xq = normal_quantile(1.0 - q);
      EXPECT_NEAR(normal_quantile(q), -xq, 1e-12 * std::max(1.0, std::abs(xq))) << p;
    }
  }
  EXPECT_TRUE(std::isinf(normal_quantile(0.0)));
  EXPECT_TRUE(std::isinf(normal_quantile(1.0)));
}

Distribution entry(const char* key, DistributionKind kind, std::array<double, 4> p,
                   const char* relative_to = "") {
  Distribution d;
  d.key = key;
  d.origin = "test";
  d.kind = kind;
  d.p = p;
  d.relative_to = relative_to;
  return d;
}

TEST(Uncertainty, ARelativeEntryIsItsFactorTimesItsReference) {
  Uncertainty u;
  u.entries = {entry("plant.friction.breakaway", DistributionKind::uniform, {1.1, 1.5, 0, 0},
                     "plant.friction.coulomb"),
               entry("plant.friction.coulomb", DistributionKind::uniform, {1.0, 4.0, 0, 0}),
               entry("plant.m4", DistributionKind::normal, {0.3, 0.05, 0, 0}, "plant.m3"),
               entry("plant.m3", DistributionKind::normal, {0.2, 0.01, 0, 0})};
  u.resolve();
  for (std::uint64_t run = 0; run < 200; ++run) {
    const std::vector<double> v = u.draw(11, run);
    ASSERT_EQ(v.size(), 4u);
    // Each entry's own draw, on its own stream, times the reference's value.
    const double coulomb = u.entries[1].draw(11, run, u.entries[1].stream());
    const double factor = u.entries[0].draw(11, run, u.entries[0].stream());
    EXPECT_EQ(v[1], coulomb);
    EXPECT_EQ(v[0], factor * coulomb);
    EXPECT_GE(v[0] / v[1], 1.1 - 1e-15);
    EXPECT_LE(v[0] / v[1], 1.5 + 1e-15);
    EXPECT_EQ(v[2], u.entries[2].draw(11, run, u.entries[2].stream()) * v[3]);
  }
  const std::vector<double> c = u.centres();
  EXPECT_DOUBLE_EQ(c[1], 2.5);
  EXPECT_DOUBLE_EQ(c[0], 1.3 * 2.5);
  // A chain: the reference of a reference.
  u.entries[1].relative_to = "plant.m4";
  u.resolve();
  const std::vector<double> v = u.draw(11, 3);
  EXPECT_EQ(v[1], u.entries[1].draw(11, 3, u.entries[1].stream()) * v[2]);
  EXPECT_EQ(v[0], u.entries[0].draw(11, 3, u.entries[0].stream()) * v[1]);
}

TEST(Uncertainty, RefusesBadReferencesAndCorrelations) {
  const auto refused = [](Uncertainty u, const char* what) {
    try {
      u.resolve();
    } catch (const InputError& e) {
      return std::string(e.what()).find(what) != std::string::npos;
    }
    return false;
  };
  Uncertainty u;
  u.entries = {entry("robot.m4", DistributionKind::normal, {0.3, 0.05, 0, 0}, "robot.m3")};
  EXPECT_TRUE(refused(u, "is not an entry of [uncertainty]"));
  u.entries = {entry("robot.m4", DistributionKind::normal, {0.3, 0.05, 0, 0}, "robot.m3"),
               entry("robot.m3", DistributionKind::normal, {0.3, 0.05, 0, 0}, "robot.m2"),
               entry("robot.m2", DistributionKind::normal, {0.3, 0.05, 0, 0}, "robot.m4")};
  EXPECT_TRUE(refused(u, "makes a cycle"));
  u.entries = {entry("robot.m4", DistributionKind::normal, {0.3, 0.05, 0, 0}, "robot.m4")};
  EXPECT_TRUE(refused(u, "names the entry itself"));
  u.entries = {entry("robot.m1", DistributionKind::normal, {1, 0.1, 0, 0}),
               entry("robot.m2", DistributionKind::normal, {1, 0.1, 0, 0}),
               entry("robot.m3", DistributionKind::normal, {1, 0.1, 0, 0})};
  u.correlations = {{"robot.m1", "robot.m5", 0.5, "test"}};
  EXPECT_TRUE(refused(u, "\"robot.m5\" is not an entry"));
  u.correlations = {{"robot.m1", "robot.m1", 0.5, "test"}};
  EXPECT_TRUE(refused(u, "two different entries"));
  u.correlations = {{"robot.m1", "robot.m2", 1.0, "test"}};
  EXPECT_TRUE(refused(u, "expected a number in (-1, 1)"));
  u.correlations = {{"robot.m1", "robot.m2", 0.5, "test"}, {"robot.m2", "robot.m1", 0.4, "test"}};
  EXPECT_TRUE(refused(u, "given twice"));
  // m1 ~ m2 and m2 ~ m3 strongly, m1 against m3: no joint distribution has them.
  u.correlations = {{"robot.m1", "robot.m2", 0.9, "test"}, {"robot.m2", "robot.m3", 0.9, "test"},
                    {"robot.m1", "robot.m3", -0.9, "test"}};
  EXPECT_TRUE(refused(u, "not positive definite"));
  u.correlations = {{"robot.m1", "robot.m2", 0.9, "test"}, {"robot.m2", "robot.m3", 0.9, "test"},
                    {"robot.m1", "robot.m3", 0.7, "test"}};
  EXPECT_NO_THROW(u.resolve());
}

TEST(Uncertainty, CorrelatedPairsHaveTheCopulasRankCorrelationAndKeepTheirMarginals) {
  Uncertainty u;
  u.entries = {entry("a.normal", DistributionKind::normal, {1.0, 0.2, 0, 0}),
               entry("b.uniform", DistributionKind::uniform, {2.0, 5.0, 0, 0}),
               entry("c.truncated", DistributionKind::truncated_normal, {0.0, 1.0, 0.0, 10.0}),
               entry("d.lognormal", DistributionKind::lognormal, {0.0, 0.1, 0, 0}),
               entry("e.alone", DistributionKind::uniform, {0.0, 1.0, 0, 0})};
  const double r_ab = 0.6, r_bc = -0.4, r_ad = 0.3;
  u.correlations = {{"a.normal", "b.uniform", r_ab, "test"},
                    {"c.truncated", "b.uniform", r_bc, "test"},
                    {"a.normal", "d.lognormal", r_ad, "test"}};
  u.resolve();
  const int n = 20000;
  std::vector<std::vector<double>> v(5);
  for (int k = 0; k < n; ++k) {
    const std::vector<double> x = u.draw(5, static_cast<std::uint64_t>(k));
    for (int i = 0; i < 5; ++i) v[static_cast<std::size_t>(i)].push_back(x[static_cast<std::size_t>(i)]);
    // An entry in no pair draws as without the list, bit for bit.
    EXPECT_EQ(x[4], u.entries[4].draw(5, static_cast<std::uint64_t>(k), u.entries[4].stream()));
  }
  const auto copula = [](double rho) { return 6.0 / M_PI * std::asin(rho / 2.0); };
  // Spearman's standard error is about 1 / sqrt(n) = 0.007: 4 of them.
  const double tol = 4.0 / std::sqrt(static_cast<double>(n));
  EXPECT_NEAR(rank_correlation(v[0], v[1]), copula(r_ab), tol);
  EXPECT_NEAR(rank_correlation(v[2], v[1]), copula(r_bc), tol);
  EXPECT_NEAR(rank_correlation(v[0], v[3]), copula(r_ad), tol);
  // (a, c) has no pair of its own: through b, rho_ac = 0 in the matrix, so no rank correlation.
  EXPECT_NEAR(rank_correlation(v[0], v[2]), 0.0, tol);
  EXPECT_NEAR(rank_correlation(v[0], v[4]), 0.0, tol);
  // The marginals: normal mean and sd, uniform mean and bounds, the half-normal's mean.
  const auto mean = [&](const std::vector<double>& x) {
    double m = 0.0;
    for (double e : x) m += e / n;
    return m;
  };
  const auto sd = [&](const std::vector<double>& x) {
    const double m = mean(x);
    double s = 0.0;
    for (double e : x) s += (e - m) * (e - m) / (n - 1);
    return std::sqrt(s);
  };
  EXPECT_NEAR(mean(v[0]), 1.0, 4 * 0.2 / std::sqrt(n));
  EXPECT_NEAR(sd(v[0]), 0.2, 0.2 * 4 / std::sqrt(2.0 * n));
  EXPECT_NEAR(mean(v[1]), 3.5, 4 * 3 / std::sqrt(12.0 * n));
  EXPECT_NEAR(sd(v[1]), 3 / std::sqrt(12.0), 0.02);
  EXPECT_GE(*std::min_element(v[1].begin(), v[1].end()), 2.0);
  EXPECT_LE(*std::max_element(v[1].begin(), v[1].end()), 5.0);
  EXPECT_NEAR(mean(v[2]), std::sqrt(2.0 / M_PI), 4 * 0.6 / std::sqrt(n));
  EXPECT_GE(*std::min_element(v[2].begin(), v[2].end()), 0.0);
  EXPECT_NEAR(mean(v[3]), std::exp(0.005), 4 * 0.1 / std::sqrt(n));
}

TEST(RankCorrelation, AgainstAHandComputedCaseAndItsLimits) {
  // x = 1..5, y = 5 6 7 8 7: y's ranks 1 2 3.5 5 3.5, so sum dx dy = 8, sum dx^2 = 10,
  // sum dy^2 = 9.5 and rho = 8 / sqrt(95).
  EXPECT_NEAR(rank_correlation({1, 2, 3, 4, 5}, {5, 6, 7, 8, 7}), 8.0 / std::sqrt(95.0), 1e-15);
  EXPECT_DOUBLE_EQ(rank_correlation({0.1, 0.5, 0.2, 9}, {std::exp(0.1), std::exp(0.5), std::exp(0.2), std::exp(9.0)}), 1.0);
  EXPECT_DOUBLE_EQ(rank_correlation({1, 2, 3}, {3, 2, 1}), -1.0);
  EXPECT_TRUE(std::isnan(rank_correlation({1, 2}, {1, 2})));
  EXPECT_TRUE(std::isnan(rank_correlation({1, 2, 3}, {4, 4, 4})));
}

}  // namespace
}  // namespace cpmsim
