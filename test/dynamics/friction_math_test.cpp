// The Stribeck friction's tanh and exp (friction_tanh4, friction_exp4 of dynamics/friction.hpp):
// with AVX2 and FMA, SLEEF's deterministic functions, the same bits in every vector width, which
// is what lets the lane engine compute the scalar loop's friction exactly. Checked here on 10^6
// inputs against SLEEF's scalar form of the same functions (purecfma; the 8-wide form is held
// to the scalar loop by sim/lanes_test, whole runs at width 8), and against libm within SLEEF's
// stated accuracy (1 ulp from the exact value each, so 2 ulp apart at most); and
// stribeck_forces against stribeck_force bit for bit, and stribeck_force against the closed
// form with libm.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <sleef.h>

#include "cpmsim/dynamics/friction.hpp"

namespace cpmsim::friction_math_test {  // names of its own in unit_tests' unity sources
namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// The distance in units in the last place between two finite doubles of the same sign.
double ulps(double a, double b) {
  if (a == b) return 0.0;
  return std::abs(a - b) / std::abs(std::nextafter(a, b) - a);
}

// Inputs where friction takes its functions: tanh of v / v_C below 19.5 in size, exp of
// -(v / v_St)^2 above -72.25, densely near 0, plus the signed zeros and values near the ends.
std::vector<double> inputs(double lo, double hi) {
  std::mt19937_64 rng(20261225);
  std::uniform_real_distribution<double> wide(lo, hi);
  std::uniform_real_distribution<double> exponent(-300.0, 0.0);
  std::vector<double> x = {0.0, -0.0, lo, hi, std::nextafter(hi, 0.0), 1e-300, -1e-300,
                           std::numeric_limits<double>::denorm_min()};
  while (x.size() < 1000000) {
    x.push_back(wide(rng));
    const double tiny = std::pow(10.0, exponent(rng));
    x.push_back(x.size() % 2 == 0 ? tiny : -tiny);
  }
  return x;
}

using Fn4 = void (*)(const double*, double*);
using Fn1 = double (*)(double);

// fn4 (four at a time, as the plant calls it) against ref1 on every input: the same bits.
void expect_same_bits(Fn4 fn4, Fn1 ref1, const std::vector<double>& x, const char* what) {
  std::size_t differ = 0;
  for (std::size_t k = 0; k + 4 <= x.size(); k += 4) {
    alignas(32) double in[4] = {x[k], x[k + 1], x[k + 2], x[k + 3]};
    alignas(32) double out[4];
    fn4(in, out);
    for (int j = 0; j < 4; ++j) differ += same_bits(out[j], ref1(in[j])) ? 0 : 1;
  }
  EXPECT_EQ(differ, 0u) << what;
}

}  // namespace
}  // namespace cpmsim::friction_math_test

// SLEEF's scalar FMA forms, which sleef.h declares only to a file compiled with FMA; this file
// is compiled for any x86-64 and calls them only where the CPU has FMA.
extern "C" double Sleef_finz_tanhd1_u10purecfma(double);
extern "C" double Sleef_finz_expd1_u10purecfma(double);

namespace cpmsim::friction_math_test {
namespace {

double tanh_fma(double x) { return Sleef_finz_tanhd1_u10purecfma(x); }
double exp_fma(double x) { return Sleef_finz_expd1_u10purecfma(x); }

TEST(FrictionMath, TheSameBitsAsSleefsScalarForm) {
  if (!friction_math_uses_sleef()) GTEST_SKIP() << "no AVX2 and FMA here: libm's functions";
  expect_same_bits(&friction_tanh4, &tanh_fma, inputs(-19.5, 19.5), "tanh");
  expect_same_bits(&friction_exp4, &exp_fma, inputs(-72.25, 0.0), "exp");
}

TEST(FrictionMath, WithinTwoUlpOfLibm) {
  for (const bool is_tanh : {true, false}) {
    const std::vector<double> x = is_tanh ? inputs(-19.5, 19.5) : inputs(-72.25, 0.0);
    double worst = 0.0;
    for (std::size_t k = 0; k + 4 <= x.size(); k += 4) {
      alignas(32) double out[4];
      (is_tanh ? friction_tanh4 : friction_exp4)(&x[k], out);
      for (int j = 0; j < 4; ++j) {
        const double ref = is_tanh ? std::tanh(x[k + j]) : std::exp(x[k + j]);
        // Both vanish or are exact near 0 (tanh x = x there); elsewhere same sign.
        worst = std::max(worst, ulps(ref, out[j]));
      }
    }
    EXPECT_LE(worst, 2.0) << (is_tanh ? "tanh" : "exp");
  }
}

TEST(FrictionMath, StribeckForcesAreStribeckForceBitForBit) {
  FrictionParams p;
  p.coulomb = {2.0, 0.0, 4.5};
  p.breakaway = {3.0, 0.0, 4.5};  // a Stribeck peak on x only
  p.viscous = {5.0, 1.0, 0.0};
  p.breakaway_velocity = {0.01, 0.02, 0.004};
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> v(-0.5, 0.5);
  std::size_t differ = 0;
  for (int n = 0; n < 200000; ++n) {
    // Speeds across both cut-offs (|v/v_St| = 8.5, |v/v_C| = 19.5) and the signed zeros.
    const double scale = n % 4 == 0 ? 1.0 : (n % 4 == 1 ? 0.01 : (n % 4 == 2 ? 1e-3 : 0.0));
    const Eigen::Vector3d qd(v(rng) * scale, v(rng) * scale, n % 8 == 3 ? -0.0 : v(rng) * scale);
    Eigen::Vector3d f;
    stribeck_forces(p, qd, f);
    for (int i = 0; i < 3; ++i) differ += same_bits(f[i], stribeck_force(p, i, qd[i])) ? 0 : 1;
  }
  EXPECT_EQ(differ, 0u);
}

TEST(FrictionMath, StribeckForceIsTheClosedFormWithLibm) {
  FrictionParams p;
  p.coulomb = {2.0, 2.0, 2.0};
  p.breakaway = {3.0, 3.0, 3.0};
  p.viscous = {5.0, 5.0, 5.0};
  for (double v = -0.3; v <= 0.3; v += 1e-4) {
    const double vb = 0.01;
    const double x = v / (std::sqrt(2.0) * vb);
    const double closed = std::sqrt(2.0 * std::exp(1.0)) * (3.0 - 2.0) * std::exp(-x * x) * x +
                          2.0 * std::tanh(v / (0.1 * vb)) + 5.0 * v;
    EXPECT_NEAR(stribeck_force(p, 0, v), closed, 1e-14 * (1.0 + std::abs(closed))) << v;
  }
}

}  // namespace
}  // namespace cpmsim::friction_math_test
