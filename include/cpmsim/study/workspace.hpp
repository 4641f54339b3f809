#pragma once
/// \file workspace.hpp
/// The usable workspace of a robot in its posture: the platform positions q where every limb
/// reaches (|L1 - L2| <= r_i <= L1 + L2), every limb's singularity measure |sin(th_i1 - th_i2)|
/// is at least a margin m, and every slider is within its stroke (RobotParams::stroke_min,
/// stroke_max). With c_i = cos(th_i2 - th_i1) = (r_i^2 - L1^2 - L2^2) / (2 L1 L2), the measure is
/// sqrt(1 - c_i^2), so limb i's condition is an annulus of its plane,
///   L1^2 + L2^2 - 2 L1 L2 sqrt(1 - m^2) <= r_i^2 <= L1^2 + L2^2 + 2 L1 L2 sqrt(1 - m^2),
/// extruded along its slider: the usable set is the intersection of three such tubes and the
/// strokes' box, the same for the 8 postures (which change the measures M and K, not |sin|).
///
/// The grid: cubes of side h tiling the bounding box the geometry implies (limb 1 bounds y and
/// z, limb 2 z and x, limb 3 x and y: |u|, |v| <= L1 + L2 in each limb's plane), cut by the
/// strokes. Each cube is classified exactly by the range of r_i over it (the nearest and the
/// farthest point of a rectangle of the limb's plane from A_i): inside (every point usable),
/// outside (some condition fails everywhere) or boundary; a boundary cube is bisected into 8,
/// `refine` times. The volume V lies in [lower, upper] = [inside cubes, inside + boundary
/// leaves]; the estimate counts the boundary leaves whose centre is usable, so it lies in that
/// interval too and |estimate - V| <= max(estimate - lower, upper - estimate), the error bound
/// reported (rigorous up to rounding at the boundary itself).
///
/// The grid points are the centres of the cubes of side h. At each usable one: the smallest
/// singularity measure and its limb, cond(M(q)) of the model, the force K(q) that holds the
/// platform at rest, and the force capability: the largest acceleration a the actuators can give
/// in every direction at rest within |F_i| <= max_force, a = min_i (max_force - |K_i|) / |M_i|
/// (M_i row i of M(q): F = M a + K, and the ball |a| <= alpha maps into the box exactly then);
/// < 0 where the actuators cannot hold the platform.

#include <array>
#include <atomic>
#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "cpmsim/io/scenario.hpp"
#include "cpmsim/model/model.hpp"
#include "cpmsim/study/feasibility.hpp"

namespace cpmsim {

struct WorkspaceOptions {
  double resolution = 0.02;  ///< h, the grid's spacing [m], > 0
  /// The least singularity measure of every limb, in [0, 1); unset: the scenario's
  /// robot.design_margin, else its simulation.singularity_margin (compute_workspace: 0).
  std::optional<double> margin;
  int refine = 3;            ///< bisections of the boundary cubes for the volume, 0 to 6
  bool keep_points = true;   ///< keep the measures of every usable grid point
  /// Compute the measures at the usable grid points (false: the volume and the counts alone,
  /// the extremes and points left empty; a design search needs no more).
  bool measures = true;
  unsigned threads = 0;      ///< 0: one per hardware thread; the result does not depend on it
  /// Stops the computation when it becomes true (the result is then marked cancelled).
  const std::atomic<bool>* cancel = nullptr;
};

/// The usable grid points and their measures, in grid order (x fastest, then y, then z).
struct WorkspacePoints {
  std::vector<Eigen::Vector3d> q;               ///< position [m]
  std::vector<double> min_measure;              ///< smallest |sin(th_i1 - th_i2)|
  std::vector<int> min_limb;                    ///< its limb, 0-based (the paper's: + 1)
  std::vector<double> mass_condition;           ///< cond(M(q)), lambda_max / lambda_min
  std::vector<Eigen::Vector3d> holding_force;   ///< K(q) [N]
  std::vector<double> force_capability;         ///< [m/s^2] (inf without a force limit)
  std::size_t size() const { return q.size(); }
};

/// The extreme of a measure over the usable grid points, and where.
struct WorkspaceExtreme {
  double value = 0.0;
  Eigen::Vector3d q = Eigen::Vector3d::Zero();
};

struct WorkspaceResult {
  double resolution = 0.0;  ///< [m]
  double margin = 0.0;      ///< the singularity measure asked of every limb
  int refine = 0;
  double max_force = 0.0;   ///< [N] of the force capability
  Eigen::Vector3d box_min = Eigen::Vector3d::Zero();  ///< the bounding box [m]
  Eigen::Vector3d box_max = Eigen::Vector3d::Zero();
  std::array<std::int64_t, 3> cells{0, 0, 0};  ///< cubes of side h along x, y, z
  std::int64_t grid_points = 0;      ///< nx ny nz
  std::int64_t usable_points = 0;    ///< grid points (cube centres) that are usable
  std::int64_t inside_cells = 0;     ///< cubes of side h wholly usable
  std::int64_t boundary_cells = 0;   ///< cubes of side h partly usable
  std::int64_t boundary_leaves = 0;  ///< boundary cubes after refinement
  double volume = 0.0;               ///< the estimate [m^3]
  double volume_lower = 0.0;         ///< [m^3]: V >= this
  double volume_upper = 0.0;         ///< [m^3]: V <= this
  double volume_error_bound = 0.0;   ///< |volume - V| <= this [m^3]
  double box_volume = 0.0;           ///< of the bounding box [m^3]
  /// The extent of the usable grid points (box_min, box_max when there are none) [m].
  Eigen::Vector3d usable_min = Eigen::Vector3d::Zero();
  Eigen::Vector3d usable_max = Eigen::Vector3d::Zero();
  WorkspaceExtreme min_measure;          ///< the smallest singularity measure
  WorkspaceExtreme max_mass_condition;   ///< the largest cond(M)
  WorkspaceExtreme max_holding_force;    ///< the largest |K_i| [N]
  WorkspaceExtreme min_force_capability; ///< the smallest force capability [m/s^2]
  WorkspacePoints points;  ///< empty unless WorkspaceOptions::keep_points
  bool cancelled = false;  ///< WorkspaceOptions::cancel stopped it: the figures are partial
};

/// The bounding box of the usable workspace the lengths and strokes imply [m]: x in
/// [L - (L1 + L2), L1 + L2], y in [max(L, D - L) - (L1 + L2), min(L, D - L) + L1 + L2], z in
/// [-(L1 + L2), L1 + L2], each cut by its slider's stroke. Empty (min >= max) when they miss.
void workspace_bounding_box(const RobotParams& robot, Eigen::Vector3d& box_min,
                            Eigen::Vector3d& box_max);

/// Whether q is usable for limb lengths and strokes of `robot` at margin `margin` by the
/// annulus form of the file comment (no inverse kinematics). Never throws or allocates.
bool workspace_contains(const RobotParams& robot, double margin, const Eigen::Vector3d& q);

/// The usable workspace of `robot` with the actuators' force limit max_force [N] (inf: none).
/// Throws InputError (key "resolution", "margin", "refine") for bad options or a grid of more
/// than 2e9 cubes.
WorkspaceResult compute_workspace(const RobotParams& robot, double max_force,
                                  const WorkspaceOptions& options);

/// How the scenario's task path lies in the usable workspace.
struct WorkspacePathCheck {
  double min_singularity_measure = 0.0;  ///< along the path (analyse_feasibility's)
  int min_singularity_limb = -1;         ///< 0-based
  double min_singularity_time = 0.0;     ///< [s]
  Eigen::Vector3d min_singularity_point = Eigen::Vector3d::Zero();
  bool inside = false;  ///< every point of the path is usable at the margin
  /// The first time [s] and point of the path that is not usable (when !inside).
  double first_outside_time = 0.0;
  Eigen::Vector3d first_outside_point = Eigen::Vector3d::Zero();
  /// The path at `path_samples` evenly spaced times over the run, for drawing [m].
  std::vector<Eigen::Vector3d> samples;
};

/// The margin a scenario's workspace uses: `margin` when set, else robot.design_margin, else
/// simulation.singularity_margin.
double workspace_margin(const Scenario& scenario, const std::optional<double>& margin);

/// compute_workspace of one of the scenario's robots (force_robot_params: the plant's, the robot
/// built, by default; or the controller's model, [robot]) with actuators.max_force, at the margin
/// workspace_margin(scenario, options.margin). The strokes are [robot]'s either way (the plant
/// inherits them).
WorkspaceResult analyse_workspace(const Scenario& scenario, const WorkspaceOptions& options,
                                  ForceRobot robot = ForceRobot::plant);

/// The scenario's task path against the usable workspace of the same robot at `margin`: the
/// path's smallest singularity measure (analyse_feasibility's, at every RK4 step time) and
/// whether every step's q_d is usable (workspace_contains).
WorkspacePathCheck check_workspace_path(const Scenario& scenario, double margin,
                                        std::size_t path_samples = 400,
                                        ForceRobot robot = ForceRobot::plant);

}  // namespace cpmsim
