#pragma once
/// \file regressor.hpp
/// The CPM's dynamics with slider friction are linear in ten base parameters:
///   F = M(q) q'' + G(q, q') q' + K(q) + f_v q' + F_C sign(q') = Y(q, q', q'') theta   (3 x 10)
/// with theta = (A, B, C, E, f_v,x, f_v,y, f_v,z, F_C,x, F_C,y, F_C,z) and (dynamics.hpp)
///   M = 2A I + 2B Gamma^T Gamma,  G q' = 2B Gamma^T (dGamma/dt) q',
///   K = -E g_hat + C Gamma^T w(q),  w_i = -g_hat . n_i1,
/// where g_hat = g / |g| is the direction of gravity and n_i1 the in-plane normal of link 1 of
/// limb i (the direction in which the elbow M_i moves as th_i1 grows), mapped into the base frame.
/// Columns: Y_A = 2 q'', Y_B = 2 Gamma^T (Gamma q'' + dGamma/dt q'), Y_C = Gamma^T w(q),
/// Y_E = -g_hat, Y_fv,i = q'_i e_i, Y_FC,i = sign(q'_i) e_i (sign(0) = 0).
///
/// Gravity: C = (m1 + m2) L1 |g| / 2 and E = (m1 + 2 m2 + m3 + m4) |g|. For gravity along +z
/// (the paper's case, g_hat = e_z) these are the paper's C and E (Model::paper_C, paper_E), and
/// w = (-cos th_11, sin th_21, 0). For any other direction the same formulas hold with the model's
/// g_hat (the columns C and E depend on the direction of gravity, the parameters on its magnitude).
/// With zero gravity Y_C = Y_E = 0: C and E are then not identifiable (and not needed).
///
/// Friction: the plant's sliders feel f_v v + F_C tanh(v / v_C) + a Stribeck term
/// (dynamics/friction.hpp); the regressor models viscous + Coulomb with sign(v), which equals the
/// plant's Coulomb term for |v| >> v_C = v_brk / 10 and ignores the Stribeck bump (zero when
/// breakaway = coulomb).
///
/// Identifiability (which motions separate which parameters):
/// - E: the constant column -g_hat needs no motion at all, but it is collinear with Coulomb z
///   (sign(z') constant) unless z' reverses, and with C unless Gamma^T w varies (moving in y, z).
/// - C: gravity on the links 1 changes with the posture of the limbs: positions spread over the
///   workspace, static or slow, suffice (and keep C apart from E).
/// - A and B: accelerations, in directions and at places where 2 q'' and 2 Gamma^T Gamma q''
///   differ (Gamma^T Gamma is not proportional to I and varies with q): an acceleration along
///   one axis at one place only determines a combination of A and B. Motion along all three axes
///   over the workspace separates them.
/// - f_v,i: velocity along axis i that is not proportional to the acceleration (a sinusoid is).
/// - F_C,i: velocity reversals on axis i (sign(q'_i) taking both signs); an axis that does not
///   move at all leaves f_v,i and F_C,i unidentifiable (zero columns).
/// Every function here is allocation- and exception-free.

#include <Eigen/Core>

#include "cpmsim/kinematics/kinematics.hpp"
#include "cpmsim/model/model.hpp"
#include "cpmsim/dynamics/friction.hpp"

namespace cpmsim {

/// Number of base parameters of theta.
inline constexpr int kNumBaseParameters = 10;

/// The regressor Y (3 x 10) [columns in N per unit of the parameter].
using Regressor = Eigen::Matrix<double, 3, kNumBaseParameters>;
/// theta = (A [kg], B [kg m^2], C [N m], E [N], f_v [N s/m] x3, F_C [N] x3).
using BaseParameters = Eigen::Matrix<double, kNumBaseParameters, 1>;

/// Indices into theta.
enum BaseParameter : int {
  kParamA = 0,
  kParamB = 1,
  kParamC = 2,
  kParamE = 3,
  kParamViscous = 4,  ///< kParamViscous + i: f_v of slider i (0 = x)
  kParamCoulomb = 7,  ///< kParamCoulomb + i: F_C of slider i
};

/// "A", "B", "C", "E", "viscous_x", ..., "coulomb_z" for index j in [0, 10).
const char* base_parameter_name(int j);

/// theta of a model and slider friction: A, B, C, E of the model (Model::C, E: from masses
/// C = link_moment |g|, E = 2A |g|; or the base parameters it was given), viscous, coulomb.
/// (Breakaway above coulomb and LuGre's bristles are outside the regressor's model.)
BaseParameters base_parameters(const Model& model, const FrictionParams& friction);

/// theta of a model with its own belief about the sliders' friction (Model::viscous, coulomb).
BaseParameters base_parameters(const Model& model);

/// Y(q, q', q'') from kinematics already solved at q: Y theta is inverse dynamics plus viscous
/// and Coulomb (sign) friction.
void regressor(const Model& model, const KinematicsData& kin, const Eigen::Vector3d& qd,
               const Eigen::Vector3d& qdd, Regressor& Y);

/// Slotine-Li's regressor Y(q, q', q_r', q_r'') with Y theta = M(q) q_r'' + G(q, q') q_r' + K(q)
/// + f_v q' + F_C sign(q'): the friction columns use the measured velocity q'. With q_r = q it
/// equals regressor(). From kinematics solved at q.
void slotine_li_regressor(const Model& model, const KinematicsData& kin,
                          const Eigen::Vector3d& qd, const Eigen::Vector3d& qr_d,
                          const Eigen::Vector3d& qr_dd, Regressor& Y);

/// Inverse kinematics at q, then regressor(). Y is valid only when the status is ok.
KinematicsStatus compute_regressor(const Model& model, const Eigen::Vector3d& q,
                                   const Eigen::Vector3d& qd, const Eigen::Vector3d& qdd,
                                   KinematicsData& kin, Regressor& Y);

}  // namespace cpmsim
