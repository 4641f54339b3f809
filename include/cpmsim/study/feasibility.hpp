#pragma once
/// \file feasibility.hpp
/// Feasibility of a trajectory under the actuator limit, from inverse dynamics along it, and the
/// comparison of the 8 postures.
///
/// Time scaling: running the same path s times faster, q_s(t) = q(s t), scales velocities by s
/// and accelerations by s^2, and since G(q, q_dot) q_dot is quadratic in q_dot,
///   F_s(t) = s^2 [M q_ddot + G q_dot](s t) + K(q(s t)).
/// Each actuator and time bounds s^2 to an interval; their intersection gives the fastest
/// uniform scaling that stays within max_force, exactly for the times examined.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "cpmsim/io/scenario.hpp"
#include "cpmsim/study/tuning.hpp"

namespace cpmsim {

/// Which robot a force output uses.
enum class ForceRobot {
  plant,  ///< the robot simulated: [plant]'s keys over [robot]'s, with [plant.friction]
  model,  ///< the controller's model: [robot], with its own friction (robot.viscous, coulomb)
};
/// "plant" or "model".
const char* force_robot_name(ForceRobot robot);

struct FeasibilityReport {
  std::size_t times = 0;       ///< times examined (every RK4 step of the run)
  double max_force = 0.0;      ///< [N]
  Eigen::Vector3d peak_force = Eigen::Vector3d::Zero();  ///< max |F_i| over the trajectory [N]
  Eigen::Vector3d peak_time = Eigen::Vector3d::Zero();   ///< when it occurs [s]
  bool feasible = false;       ///< every |F_i| <= max_force at the nominal speed
  double margin = 0.0;         ///< the headroom asked (FeasibilityOptions::margin)
  /// 1 - max_i peak_force_i / max_force: the headroom at the nominal speed (< 0: infeasible).
  double headroom = 0.0;
  /// feasible with at least `margin` of headroom: every |F_i| <= max_force x (1 - margin).
  bool feasible_with_margin = false;
  ForceRobot robot = ForceRobot::plant;  ///< the robot the forces are of
  bool with_friction = false;            ///< whether its friction is in them
  /// Largest uniform speed factor s that keeps every |F_i| <= max_force x (1 - margin), friction
  /// included (> 1: the path can be run faster; < 1: it must be slowed down by 1/s). +inf if no
  /// speed up to 1e6 is limiting, 0 if no speed factor from 1e-6 up is feasible.
  double max_speed_factor = 0.0;
  /// Slowest speed factor that is feasible (usually 0); > 0 when gravity alone exceeds the
  /// limit and only motion can bring the force back within it (friction left out of this one).
  double min_speed_factor = 0.0;
  /// 0-based index of the actuator that sets max_speed_factor, -1 if none; the paper's
  /// actuator (and limb) number, used in JSON, is index + 1.
  int limiting_actuator = -1;
  double limiting_time = 0.0;   ///< [s] at nominal speed
  double min_singularity_measure = 1.0;  ///< smallest |sin(th_i1 - th_i2)| along the path
  /// 0-based index of the limb of min_singularity_measure; the paper's limb number (in JSON)
  /// is index + 1.
  int min_singularity_limb = -1;
  double min_singularity_time = 0.0;
  Eigen::Vector3d min_singularity_point = Eigen::Vector3d::Zero();
  /// Largest 2-norm condition number of the model's M(q) (eq. 39), lambda_max / lambda_min,
  /// along the path, and when it occurs [s]. Unlike the singularity measure it depends on the
  /// posture: flipping an elbow moves link 1, whose inertia M holds.
  double max_mass_condition = 0.0;
  double max_mass_condition_time = 0.0;
};

/// The sliders' friction of `robot` at slider velocity v [N]: the plant's ([plant.friction]: the
/// static Stribeck curve, LuGre's steady state) or the controller's model's (robot.viscous and
/// coulomb, f_v v + F_C tanh(v / controller.friction_smoothing)).
Eigen::Vector3d robot_friction(const Scenario& scenario, ForceRobot robot, const Eigen::Vector3d& v);
/// Whether that friction is not zero.
bool has_friction(const Scenario& scenario, ForceRobot robot);
/// The robot's parameters: the plant's ([plant] over [robot]) or the model's ([robot]).
RobotParams force_robot_params(const Scenario& scenario, ForceRobot robot);
/// "plant" or "model" into a ForceRobot; throws InputError naming `option` otherwise.
ForceRobot force_robot_from_name(const std::string& name, const std::string& option);

struct FeasibilityOptions {
  /// Headroom asked of the actuators: the path is feasible with headroom when every |F_i| <=
  /// max_force x (1 - margin); the speed factor keeps it too. In [0, 1).
  double margin = 0.1;
  ForceRobot robot = ForceRobot::plant;
};

/// Inverse dynamics along the scenario's trajectory at every RK4 step time, of `options.robot`:
/// the plant (its own robot, ours or MuJoCo's on the open tree for a MuJoCo plant, with the
/// sliders' friction: the static curve, LuGre's steady state) or the controller's model (with
/// its friction, F_C tanh(v / friction_smoothing) + f_v v). The peaks include the friction at
/// the nominal speed, and so does the speed factor: at s times the speed the force is
/// s^2 (F - K - F_f(v)) + K + F_f(s v), so the largest s is found by bisection (to 1e-9) on the
/// same function that gives the peaks (at s = 1), and no verdict contradicts its factor. The
/// scenario must be valid (validate_scenario).
FeasibilityReport analyse_feasibility(const Scenario& scenario, const FeasibilityOptions& options);
inline FeasibilityReport analyse_feasibility(const Scenario& scenario) {
  return analyse_feasibility(scenario, FeasibilityOptions{});
}

/// One posture's results.
struct PostureResult {
  Posture posture{1, 1, 1};
  bool tuned = false;
  Eigen::Vector3d kp = Eigen::Vector3d::Zero();
  Eigen::Vector3d kd = Eigen::Vector3d::Zero();
  BatchOutcome outcome;                  ///< the run with those gains
  /// Along the desired path. The same for all 8 postures: flipping an elbow mirrors the
  /// triangle A_i M_i B_i about A_i B_i, which changes the sign of th_i1 - th_i2, not |sin|.
  double min_singularity_measure = 0.0;
  double max_mass_condition = 0.0;  ///< max cond(M) along the desired path (FeasibilityReport)
  double peak_inverse_dynamics_force = 0.0;  ///< [N], largest |F_i| the path needs
  std::string tune_message;
};

struct PostureStudy {
  std::array<PostureResult, 8> rows;  ///< in posture_from_index order
  int best = -1;                      ///< index into rows, -1 if no posture qualifies
  std::string criterion;              ///< how best was chosen
  bool cancelled = false;             ///< the batch was cancelled: some rows did not run
};

/// The best of the rows: among those whose run ran and completed (status ok) and whose path
/// needs at most max_force [N], the lowest position RSME; equal RSMEs go to the lower
/// max_mass_condition, then to the lower index. -1 if no row qualifies.
int best_posture(const std::array<PostureResult, 8>& rows, double max_force);

/// The scenario's controller on each of the 8 postures, with the scenario's gains or, with
/// tune_options, gains tuned per posture by the paper's procedure; best by best_posture.
PostureStudy study_postures(const Scenario& scenario,
                            const std::optional<TuneOptions>& tune_options,
                            const BatchOptions& batch = {});

}  // namespace cpmsim
