#include "cpmsim/dynamics/friction.hpp"

#include <fmt/format.h>

#include "cpmsim/error.hpp"

namespace cpmsim {

#if defined(__x86_64__)
// friction_math_fma.cpp, compiled with -mavx2 -mfma.
void friction_tanh4_fma(const double x[4], double y[4]);
void friction_exp4_fma(const double x[4], double y[4]);
double friction_tanh1_fma(double x);
double friction_exp1_fma(double x);
#endif

namespace {

// Without FMA: libm's, value by value (no lane kernel of width 4 or 8 runs there; the scalar
// kernel takes these same functions).
void tanh4_libm(const double x[4], double y[4]) {
  for (int k = 0; k < 4; ++k) y[k] = std::tanh(x[k]);
}
void exp4_libm(const double x[4], double y[4]) {
  for (int k = 0; k < 4; ++k) y[k] = std::exp(x[k]);
}
double tanh1_libm(double x) { return std::tanh(x); }
double exp1_libm(double x) { return std::exp(x); }

using Fn4 = void (*)(const double*, double*);
using Fn1 = double (*)(double);
// Four values a call, and one (SLEEF's scalar form of the same function: the same bits, at
// about libm's cost where a single value is wanted).
struct Functions {
  Fn4 tanh4;
  Fn4 exp4;
  Fn1 tanh1;
  Fn1 exp1;
};

// Chosen once (C++ static initialisation of a local is thread-safe).
const Functions& functions() {
  static const Functions f = [] {
#if defined(__x86_64__)
    if (friction_math_uses_sleef()) {
      return Functions{&friction_tanh4_fma, &friction_exp4_fma, &friction_tanh1_fma,
                       &friction_exp1_fma};
    }
#endif
    return Functions{&tanh4_libm, &exp4_libm, &tanh1_libm, &exp1_libm};
  }();
  return f;
}

constexpr double kSqrt2e = 2.3316439815971242;  // sqrt(2 e)

}  // namespace

bool friction_math_uses_sleef() {
#if defined(__x86_64__)
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#else
  return false;
#endif
}

void friction_tanh4(const double x[4], double y[4]) { functions().tanh4(x, y); }
void friction_exp4(const double x[4], double y[4]) { functions().exp4(x, y); }

double stribeck_force(const FrictionParams& p, int i, double v) {
  const Functions& fn = functions();
  const double fc = p.coulomb[i];
  const double vbrk = p.breakaway_velocity[i];
  const double x = v / (1.4142135623730951 * vbrk);  // v / v_St, v_St = sqrt(2) v_brk
  const double y = v / (0.1 * vbrk);                 // v / v_C
  const double peak = kSqrt2e * (p.breakaway[i] - fc);
  const double stribeck = std::abs(x) < 8.5 ? peak * (peak != 0.0 ? fn.exp1(-x * x) : 1.0) * x : 0.0;
  const double coulomb = std::abs(y) < 19.5 ? fc * fn.tanh1(y) : (y > 0.0 ? fc : -fc);
  return stribeck + coulomb + p.viscous[i] * v;
}

void stribeck_forces(const FrictionParams& p, const Eigen::Vector3d& v, Eigen::Vector3d& f) {
  const Functions& fn = functions();
  alignas(32) double x[4] = {0.0, 0.0, 0.0, 0.0};
  alignas(32) double y[4] = {0.0, 0.0, 0.0, 0.0};
  alignas(32) double arg[4] = {0.0, 0.0, 0.0, 0.0};
  alignas(32) double e[4] = {1.0, 1.0, 1.0, 1.0};
  alignas(32) double th[4] = {0.0, 0.0, 0.0, 0.0};
  double peak[3];
  bool with_exp[3], with_tanh[3];
  int exps = 0, tanhs = 0;
  for (int i = 0; i < 3; ++i) {
    const double vbrk = p.breakaway_velocity[i];
    x[i] = v[i] / (1.4142135623730951 * vbrk);
    y[i] = v[i] / (0.1 * vbrk);
    peak[i] = kSqrt2e * (p.breakaway[i] - p.coulomb[i]);
    with_exp[i] = std::abs(x[i]) < 8.5;
    with_tanh[i] = std::abs(y[i]) < 19.5;
    exps += with_exp[i] && peak[i] != 0.0 ? 1 : 0;
    tanhs += with_tanh[i] ? 1 : 0;
  }
  // One value wanted: the scalar form; more: the three at once (the same bits either way).
  if (exps > 1) {
    for (int i = 0; i < 3; ++i) arg[i] = -x[i] * x[i];
    fn.exp4(arg, e);
  } else if (exps == 1) {
    for (int i = 0; i < 3; ++i) {
      if (with_exp[i] && peak[i] != 0.0) e[i] = fn.exp1(-x[i] * x[i]);
    }
  }
  if (tanhs > 1) {
    fn.tanh4(y, th);
  } else if (tanhs == 1) {
    for (int i = 0; i < 3; ++i) {
      if (with_tanh[i]) th[i] = fn.tanh1(y[i]);
    }
  }
  for (int i = 0; i < 3; ++i) {
    const double fc = p.coulomb[i];
    const double stribeck = with_exp[i] ? peak[i] * (peak[i] != 0.0 ? e[i] : 1.0) * x[i] : 0.0;
    const double coulomb = with_tanh[i] ? fc * th[i] : (y[i] > 0.0 ? fc : -fc);
    f[i] = stribeck + coulomb + p.viscous[i] * v[i];
  }
}

const char* friction_model_name(FrictionModel model) {
  switch (model) {
    case FrictionModel::stribeck:
      return "stribeck";
    case FrictionModel::lugre:
      return "lugre";
  }
  return "unknown";
}

bool operator==(const FrictionParams& a, const FrictionParams& b) {
  return a.model == b.model && a.coulomb == b.coulomb && a.breakaway == b.breakaway &&
         a.viscous == b.viscous && a.breakaway_velocity == b.breakaway_velocity &&
         a.bristle_stiffness == b.bristle_stiffness && a.bristle_damping == b.bristle_damping;
}

void validate(const FrictionParams& p) {
  const auto check = [](const Eigen::Vector3d& v, const char* name, bool strict,
                        const char* unit) {
    for (int i = 0; i < 3; ++i) {
      const bool ok = std::isfinite(v[i]) && (strict ? v[i] > 0.0 : v[i] >= 0.0);
      if (!ok) {
        const std::string key = fmt::format("plant.friction.{}[{}]", name, i);
        throw InputError(fmt::format("{} = {}: must be a finite number {} 0 {}", key, v[i],
                                     strict ? ">" : ">=", unit),
                         key);
      }
    }
  };
  check(p.coulomb, "coulomb", false, "[N]");
  check(p.breakaway, "breakaway", false, "[N]");
  check(p.viscous, "viscous", false, "[N s/m]");
  check(p.breakaway_velocity, "breakaway_velocity", true, "[m/s]");
  for (int i = 0; i < 3; ++i) {
    if (p.breakaway[i] < p.coulomb[i]) {
      const std::string key = fmt::format("plant.friction.breakaway[{}]", i);
      throw InputError(fmt::format("{} = {} N: must be >= plant.friction.coulomb[{}] = {} N (the "
                                   "breakaway force is the peak, Coulomb the level it falls to; "
                                   "equal: no Stribeck peak)",
                                   key, p.breakaway[i], i, p.coulomb[i]),
                       key);
    }
  }
  if (p.model == FrictionModel::lugre) {
    check(p.bristle_stiffness, "bristle_stiffness", true, "[N/m]");
    check(p.bristle_damping, "bristle_damping", false, "[N s/m]");
  }
}

}  // namespace cpmsim
