// Draws of [uncertainty]: deterministic by (seed, run, key), the moments and bounds of each
// distribution against their definitions (seeded, 20000 draws; tolerances ~4 standard errors).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "cpmsim/io/uncertainty.hpp"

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

}  // namespace
}  // namespace cpmsim
