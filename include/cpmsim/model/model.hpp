#pragma once
/// \file model.hpp
/// Constant parameters of the 3-PRRR Cartesian Parallel Manipulator (geometry, masses, gravity,
/// posture), validated once. Defaults are the paper's Tables 1 and 2.

#include <array>
#include <limits>
#include <optional>

#include <Eigen/Core>

namespace cpmsim {

/// Elbow choice of the three limbs: sigma_i = +1 or -1 (PAPER-NOTES, "Posture").
using Posture = std::array<int, 3>;

/// The 8 postures in a fixed order: index bit i set means sigma_{i+1} = -1.
Posture posture_from_index(int index);
int posture_index(const Posture& posture);

/// The four base parameters of the rigid-body dynamics (identification/regressor.hpp): with
/// them, M = 2A I + 2B Gamma^T Gamma, G q' = 2B Gamma^T dGamma/dt q' and
/// K = -E g_hat + C Gamma^T w(q) (w_i = -g_hat . n_i1). From masses: A = (m1 + 2 m2 + m3 + m4) / 2,
/// B = (m1/6 + m2/4) L1^2, C = (m1 + m2) L1 |g| / 2, E = (m1 + 2 m2 + m3 + m4) |g|.
struct DynamicBaseParameters {
  double A = 0.0;  ///< translational inertia [kg], > 0
  double B = 0.0;  ///< rotational inertia of the links 1 about the sliders [kg m^2], > 0
  double C = 0.0;  ///< gravity moment of the links 1 [N m] (the paper's C for gravity along +z)
  double E = 0.0;  ///< weight carried by the sliders [N] (the paper's E for gravity along +z)
};

bool operator==(const DynamicBaseParameters& a, const DynamicBaseParameters& b);
inline bool operator!=(const DynamicBaseParameters& a, const DynamicBaseParameters& b) {
  return !(a == b);
}

/// User-facing description of a CPM. Lengths [m], masses [kg], gravity [m/s^2].
/// The dynamics come either from the masses m1-m4 (the paper's lumped model) or, when `base` is
/// set, from the base parameters A, B, C, E directly (an identified model); the masses are then
/// ignored. viscous and coulomb are the model's belief about the sliders' friction, used only by
/// a controller's friction compensation (ControllerParams::friction_compensation): the plant's
/// friction is its own (dynamics/friction.hpp).
struct RobotParams {
  double L = 0.105;   ///< half side of the moving platform [m] (Table 1)
  double L1 = 0.5;    ///< length of link 1 of each limb [m]
  double L2 = 0.373;  ///< length of link 2 of each limb [m]
  double D = 0.9144;  ///< offset of limb 3's guide along y [m]
  double m1 = 1.892994;  ///< link 1 of each limb, a uniform rod [kg] (Table 2)
  double m2 = 0.695528;  ///< link 2 of each limb, lumped half at M_i and half at B_i [kg]
  double m3 = 0.2;       ///< each slider [kg]
  double m4 = 0.3;       ///< tool / moving platform [kg]
  /// Gravitational acceleration in the base frame [m/s^2]. The paper's potential V = -m g z puts it
  /// along +z: (0, 0, 9.81). With `base` set only its direction g_hat = g / |g| is used (C and E
  /// carry the magnitude); zero gravity then requires C = E = 0.
  Eigen::Vector3d gravity{0.0, 0.0, 9.81};
  Posture posture{+1, -1, -1};  ///< default: the posture closest to Table 3 (PAPER-NOTES)
  /// Base parameters given instead of the masses (unset: derived from m1-m4).
  std::optional<DynamicBaseParameters> base;
  /// The model's viscous friction of each slider, f_v [N s/m], >= 0 (default 0).
  Eigen::Vector3d viscous = Eigen::Vector3d::Zero();
  /// The model's Coulomb friction of each slider, F_C [N], >= 0 (default 0).
  Eigen::Vector3d coulomb = Eigen::Vector3d::Zero();
  /// Design limits ([robot] stroke): slider i's travel, stroke_min_i <= d_i = q_i <= stroke_max_i
  /// [m] (default unbounded, -inf and +inf). Trajectory checks, excite and the usable workspace
  /// keep to them; the dynamics ignore them.
  Eigen::Vector3d stroke_min = Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity());
  Eigen::Vector3d stroke_max = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  /// The least singularity measure |sin(th_i1 - th_i2)| a design asks of each limb, in [0, 1)
  /// ([robot] design_margin; unset: the simulation's singularity margin). Read by the usable
  /// workspace (study/workspace.hpp).
  std::optional<double> design_margin;
};

/// Whether any slider's stroke is bounded (RobotParams::stroke_min, stroke_max).
bool has_stroke(const RobotParams& params);

/// 0-based index of the first slider whose displacement q_i is outside its stroke, -1 if none
/// (NaN counts as outside). Never throws or allocates.
inline int slider_outside_stroke(const RobotParams& params, const Eigen::Vector3d& q) {
  for (int i = 0; i < 3; ++i) {
    if (!(q[i] >= params.stroke_min[i] && q[i] <= params.stroke_max[i])) return i;
  }
  return -1;
}

/// A, B, C, E of a robot: `base` when set, else from its masses, L1 and |gravity| (formulas of
/// DynamicBaseParameters). Does not validate.
DynamicBaseParameters base_parameters_of(const RobotParams& params);

/// Exact equality of every field that defines the model: lengths, gravity, posture, the base
/// parameters when set (else the masses), the model's friction and the design limits.
bool operator==(const RobotParams& a, const RobotParams& b);
inline bool operator!=(const RobotParams& a, const RobotParams& b) { return !(a == b); }

/// Validated, immutable model with the derived constants used by kinematics and dynamics.
/// Construction throws InputError naming the first invalid field.
class Model {
 public:
  Model() : Model(RobotParams{}) {}
  explicit Model(const RobotParams& params);

  const RobotParams& params() const { return params_; }
  const Posture& posture() const { return params_.posture; }
  double L() const { return params_.L; }
  double L1() const { return params_.L1; }
  double L2() const { return params_.L2; }
  double D() const { return params_.D; }
  const Eigen::Vector3d& gravity() const { return params_.gravity; }

  /// Whether the model was given by its base parameters A, B, C, E (RobotParams::base) rather
  /// than by masses.
  bool from_base_parameters() const { return params_.base.has_value(); }

  /// A = (m1 + 2 m2 + m3 + m4) / 2 [kg] (eq. 20): M = 2A I + 2B Gamma^T Gamma.
  double A() const { return A_; }
  /// B = (m1/6 + m2/4) L1^2 [kg m^2] (eq. 20).
  double B() const { return B_; }
  /// C = (m1 + m2) L1 |g| / 2 [N m], or the given one: K's link term is C Gamma^T w(q).
  double C() const { return C_; }
  /// E = (m1 + 2 m2 + m3 + m4) |g| [N], or the given one: K's constant part is -E g_hat.
  double E() const { return E_; }
  /// First moment of link 1 plus the lumped mass at M_i about A_i: (m1 + m2) L1 / 2 [kg m].
  /// The paper's C is this times g (eq. 20). From base parameters: C / |g| (0 without gravity).
  double link_moment() const { return link_moment_; }
  /// Mass carried along each slider's axis only: slider, link 1, half of link 2 [kg].
  /// NaN for a model given by base parameters (the split of 2A is unknown).
  double axis_mass() const { return axis_mass_; }
  /// Mass moving with the platform: the tool and the three halves of link 2 at B_i [kg].
  /// NaN for a model given by base parameters.
  double platform_mass() const { return platform_mass_; }
  /// Effective mass along each axis, m1 + 2 m2 + m3 + m4 = axis_mass + platform_mass = 2A [kg].
  double translational_mass() const { return 2.0 * A_; }

  /// Constants of the hot path, derived once: 1/L1, 1/L2, L1^2, L1^2 - L2^2 [1/m, m^2], the
  /// posture as +-1.0, and the part of K(q) that does not depend on q,
  /// -(axis_mass + platform_mass) g [N] (-E g_hat from base parameters).
  double inv_L1() const { return inv_L1_; }
  double inv_L2() const { return inv_L2_; }
  double L1_squared() const { return L1_squared_; }
  double L1sq_minus_L2sq() const { return L1sq_minus_L2sq_; }
  double sigma(int limb) const { return sigma_[static_cast<std::size_t>(limb)]; }
  const Eigen::Vector3d& constant_gravity_force() const { return K0_; }

  /// The paper's constants C = (m1 + m2) g L1 / 2 and E = (m1 + 2 m2 + m3 + m4) g, with g the
  /// z component of gravity (eq. 20 and PAPER-NOTES); from base parameters C g_hat_z, E g_hat_z.
  double paper_C() const { return link_moment_ * params_.gravity.z(); }
  double paper_E() const {
    return params_.base ? -K0_.z() : translational_mass() * params_.gravity.z();
  }

  /// The model's slider friction (RobotParams::viscous, coulomb) [N s/m], [N].
  const Eigen::Vector3d& viscous() const { return params_.viscous; }
  const Eigen::Vector3d& coulomb() const { return params_.coulomb; }

 private:
  RobotParams params_;
  double A_ = 0.0;
  double B_ = 0.0;
  double C_ = 0.0;
  double E_ = 0.0;
  double link_moment_ = 0.0;
  double axis_mass_ = 0.0;
  double platform_mass_ = 0.0;
  double inv_L1_ = 0.0;
  double inv_L2_ = 0.0;
  double L1_squared_ = 0.0;
  double L1sq_minus_L2sq_ = 0.0;
  std::array<double, 3> sigma_{1.0, 1.0, 1.0};
  Eigen::Vector3d K0_ = Eigen::Vector3d::Zero();
};

}  // namespace cpmsim
