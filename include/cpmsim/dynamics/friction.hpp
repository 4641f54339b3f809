#pragma once
/// \file friction.hpp
/// Friction of the three sliders of the plant (the robot simulated), each opposing the motion of
/// its own slider. Along slider i the platform coordinate q_i moves with the slider (the CPM's
/// Jacobian is the identity), so the plant obeys
///   M(q) q'' + G(q, q') q' + K(q) = F_applied - F_f(q')          (component by component)
///
/// Two models:
/// - **stribeck** (static; the form of Simscape's Translational Friction block):
///     F_f(v) = sqrt(2e) (F_brk - F_C) exp(-(v/v_St)^2) (v/v_St) + F_C tanh(v/v_C) + f_v v,
///   v_St = sqrt(2) v_brk, v_C = v_brk / 10. At v = v_brk the Stribeck term peaks at
///   F_brk - F_C and the total is F_brk - F_C (1 - tanh 10) + f_v v_brk; the force is smooth at
///   v = 0 (no sticking: a force below breakaway creeps, at v ~ F v_C / F_C).
/// - **lugre** (dynamic; Canudas de Wit, Olsson, Astrom, Lischinsky, IEEE TAC 40(3), 1995): a
///   bristle deflection z per slider,
///     z' = v - sigma0 |v| z / g(v),   g(v) = F_C + (F_brk - F_C) exp(-(v/v_St)^2),
///     F_f = sigma0 z + sigma1 z' + f_v v,
///   whose steady state at constant v is F_ss(v) = g(v) sign(v) + f_v v, and which sticks:
///   below F_brk a slider deflects by about F / sigma0 and stops (presliding).
///   The bristle equation is stiff (its rate sigma0 |v| / g reaches 1e4 1/s at 0.1 m/s with the
///   defaults), so cpmsim integrates it exactly for the velocity held: over a time s,
///   z(s) = z0 e^{-a s} + v s phi(a s), a = sigma0 |v| / g(v), phi(x) = (1 - e^{-x}) / x,
///   which is unconditionally stable. Inside an RK4 step each stage uses z from the step's start
///   advanced to the stage's time with the stage's velocity; at the step's end z advances over
///   the whole step with the step's mean velocity (q(t + h) - q(t)) / h, so that the bristle
///   follows the slider's displacement exactly. First order in dt in z; at dt = 1e-4 s its
///   steady state matches F_ss to 1e-9 relative (test/dynamics/friction_test.cpp).
///
/// Everything here is allocation- and exception-free but validate().

#include <cmath>

#include <Eigen/Core>

namespace cpmsim {

enum class FrictionModel {
  stribeck,  ///< static Stribeck + Coulomb + viscous (the default)
  lugre,     ///< LuGre, with a bristle state per slider
};

/// "stribeck" or "lugre".
const char* friction_model_name(FrictionModel model);

/// Friction of the sliders, per slider (x, y, z). All zero: no friction.
struct FrictionParams {
  FrictionModel model = FrictionModel::stribeck;
  Eigen::Vector3d coulomb = Eigen::Vector3d::Zero();    ///< F_C [N]
  Eigen::Vector3d breakaway = Eigen::Vector3d::Zero();  ///< F_brk >= F_C [N]
  Eigen::Vector3d viscous = Eigen::Vector3d::Zero();    ///< f_v [N s/m]
  Eigen::Vector3d breakaway_velocity = Eigen::Vector3d::Constant(0.01);  ///< v_brk > 0 [m/s]
  /// LuGre only: bristle stiffness sigma0 [N/m] and damping sigma1 [N s/m] (defaults: the
  /// values of Canudas de Wit et al. 1995, 1e5 N/m and sqrt(1e5) N s/m).
  Eigen::Vector3d bristle_stiffness = Eigen::Vector3d::Constant(1e5);
  Eigen::Vector3d bristle_damping = Eigen::Vector3d::Constant(316.22776601683796);

  /// Whether any slider has friction (coulomb, breakaway or viscous non-zero).
  bool any() const {
    return (coulomb.array() != 0.0).any() || (breakaway.array() != 0.0).any() ||
           (viscous.array() != 0.0).any();
  }
};

/// Exact equality of every field.
bool operator==(const FrictionParams& a, const FrictionParams& b);
inline bool operator!=(const FrictionParams& a, const FrictionParams& b) { return !(a == b); }

/// Throws InputError naming the key (plant.friction.coulomb[i], ...) unless every value is
/// finite, coulomb, viscous >= 0, breakaway >= coulomb, breakaway_velocity > 0 and, for LuGre,
/// bristle_stiffness > 0 and bristle_damping >= 0.
void validate(const FrictionParams& params);

/// tanh and exp of four values at once as the Stribeck model takes them. Where the CPU has AVX2
/// and FMA (friction_math_uses_sleef): SLEEF's deterministic functions (Sleef_finz_tanhd4_u10avx2,
/// Sleef_finz_expd4_u10avx2: at most 1 ulp from the exact value, and the same bits from every
/// vector extension with FMA), which the lane engine's AVX2 and AVX-512 kernels take over 4 and
/// 8 lanes, so that a lane's friction is this code's to the last bit; elsewhere libm's, value by
/// value (no vector kernel runs there). test/dynamics/friction_math_test.cpp compares the forms.
bool friction_math_uses_sleef();
void friction_tanh4(const double x[4], double y[4]);
void friction_exp4(const double x[4], double y[4]);

/// The static (Stribeck) friction force of slider i at velocity v [N]. Past |v/v_St| = 8.5 the
/// Stribeck term is below 1e-29 (F_brk - F_C) and past |v/v_C| = 19.5 tanh is 1 in double
/// precision: both are then skipped, which leaves the result's bits as they are and saves an
/// exponential and a tanh at the speeds of a motion; so is the exponential without a Stribeck
/// peak (F_brk = F_C: the term is (+0 e) x, whatever e's bits).
double stribeck_force(const FrictionParams& p, int i, double v);
/// stribeck_force of the three sliders at velocities v, with one call of each function for the
/// three: the same bits as three calls of stribeck_force.
void stribeck_forces(const FrictionParams& p, const Eigen::Vector3d& v, Eigen::Vector3d& f);

/// LuGre's g(v) = F_C + (F_brk - F_C) exp(-(v/v_St)^2) of slider i [N] (the exponential skipped
/// past |v/v_St| = 8.5, where it is below 1e-31).
inline double lugre_g(const FrictionParams& p, int i, double v) {
  const double x = v / (1.4142135623730951 * p.breakaway_velocity[i]);
  if (!(std::abs(x) < 8.5)) return p.coulomb[i];
  return p.coulomb[i] + (p.breakaway[i] - p.coulomb[i]) * std::exp(-x * x);
}

/// LuGre's steady-state force at constant velocity v: g(v) sign(v) + f_v v [N].
inline double lugre_steady_force(const FrictionParams& p, int i, double v) {
  const double s = v > 0.0 ? 1.0 : (v < 0.0 ? -1.0 : 0.0);
  return lugre_g(p, i, v) * s + p.viscous[i] * v;
}

/// The bristle deflection z after a time s [s] at velocity v held, from z0 (exact solution of
/// z' = v - a z, a = sigma0 |v| / g(v)); z' there in zdot. With g = 0 (no Coulomb friction on
/// that slider) the bristle carries no force and stays at 0.
inline double lugre_advance(const FrictionParams& p, int i, double z0, double v, double s,
                            double& zdot) {
  const double g = lugre_g(p, i, v);
  if (!(g > 0.0)) {
    zdot = 0.0;
    return 0.0;
  }
  const double a = p.bristle_stiffness[i] * std::abs(v) / g;
  const double x = a * s;
  // phi(x) = (1 - e^{-x}) / x, 1 at x = 0.
  const double phi = x > 1e-12 ? -std::expm1(-x) / x : 1.0 - 0.5 * x;
  const double z = z0 * std::exp(-x) + v * s * phi;
  zdot = v - a * z;
  return z;
}

/// The LuGre force of slider i with bristle deflection z and its rate zdot at velocity v [N].
inline double lugre_force(const FrictionParams& p, int i, double z, double zdot, double v) {
  return p.bristle_stiffness[i] * z + p.bristle_damping[i] * zdot + p.viscous[i] * v;
}

}  // namespace cpmsim
