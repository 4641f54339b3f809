#include "cpmsim/study/workspace.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include <fmt/format.h>

#include "cpmsim/dynamics/dynamics.hpp"
#include "cpmsim/error.hpp"
#include "cpmsim/kinematics/kinematics.hpp"
#include "cpmsim/numeric.hpp"
#include "cpmsim/sim/simulation.hpp"
#include "cpmsim/study/batch.hpp"
#include "cpmsim/study/feasibility.hpp"

namespace cpmsim {

namespace {

constexpr double kMaxCells = 2e9;

// What the classification needs: the lengths, the annulus r^2 in [r2_lo, r2_hi] of every limb
// at the margin, and the strokes.
struct UsableSet {
  double L = 0.0;
  double D = 0.0;
  double r2_lo = 0.0;
  double r2_hi = 0.0;
  Eigen::Vector3d stroke_min = Eigen::Vector3d::Zero();
  Eigen::Vector3d stroke_max = Eigen::Vector3d::Zero();
};

UsableSet usable_set(const RobotParams& r, double margin) {
  UsableSet s;
  s.L = r.L;
  s.D = r.D;
  const double c = std::sqrt(std::max(0.0, 1.0 - margin * margin));  // the largest |cos(th_i2 - th_i1)|
  const double sum = r.L1 * r.L1 + r.L2 * r.L2;
  s.r2_lo = sum - 2.0 * r.L1 * r.L2 * c;
  s.r2_hi = sum + 2.0 * r.L1 * r.L2 * c;
  s.stroke_min = r.stroke_min;
  s.stroke_max = r.stroke_max;
  return s;
}

enum class CellClass { outside, inside, boundary };

// The range of t^2 over [a, b].
inline void square_range(double a, double b, double& lo, double& hi) {
  lo = a > 0.0 ? a * a : (b < 0.0 ? b * b : 0.0);
  hi = std::max(a * a, b * b);
}

// Exact class of the box [lo, hi] (a point when lo == hi: inside or outside). Per limb, r^2 over
// the box ranges over [nearest^2, farthest^2] of the rectangle of its plane (u, v) the box maps
// onto: limb 1 (y - L, z), limb 2 (z, x - L), limb 3 (x, D - L - y).
inline CellClass classify(const UsableSet& s, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  bool inside = true;
  for (int i = 0; i < 3; ++i) {
    if (hi[i] < s.stroke_min[i] || lo[i] > s.stroke_max[i]) return CellClass::outside;
    if (lo[i] < s.stroke_min[i] || hi[i] > s.stroke_max[i]) inside = false;
  }
  const double u0[3] = {lo.y() - s.L, lo.z(), lo.x()};
  const double u1[3] = {hi.y() - s.L, hi.z(), hi.x()};
  const double v0[3] = {lo.z(), lo.x() - s.L, s.D - s.L - hi.y()};
  const double v1[3] = {hi.z(), hi.x() - s.L, s.D - s.L - lo.y()};
  for (int i = 0; i < 3; ++i) {
    double ul, uh, vl, vh;
    square_range(u0[i], u1[i], ul, uh);
    square_range(v0[i], v1[i], vl, vh);
    const double near2 = ul + vl;
    const double far2 = uh + vh;
    if (far2 < s.r2_lo || near2 > s.r2_hi) return CellClass::outside;
    if (near2 < s.r2_lo || far2 > s.r2_hi) inside = false;
  }
  return inside ? CellClass::inside : CellClass::boundary;
}

inline bool contains(const UsableSet& s, const Eigen::Vector3d& q) {
  return classify(s, q, q) == CellClass::inside;
}

// Volume counts in units of the finest cube, (h / 2^refine)^3.
struct VolumeUnits {
  std::int64_t inside = 0;     // wholly usable cubes (any level)
  std::int64_t leaves = 0;     // boundary cubes at the finest level
  std::int64_t leaf_units = 0;
  std::int64_t estimate = 0;   // boundary leaves whose centre is usable
};

// Bisects the boundary cube [lo, lo + size] into 8, `levels` more times; `units` is its volume.
void refine_cube(const UsableSet& s, const Eigen::Vector3d& lo, double size, int levels,
                 std::int64_t units, VolumeUnits& v) {
  const double half = 0.5 * size;
  const std::int64_t child_units = units / 8;
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d clo(lo.x() + ((c & 1) ? half : 0.0), lo.y() + ((c & 2) ? half : 0.0),
                              lo.z() + ((c & 4) ? half : 0.0));
    const Eigen::Vector3d chi = clo + Eigen::Vector3d::Constant(half);
    switch (classify(s, clo, chi)) {
      case CellClass::outside:
        break;
      case CellClass::inside:
        v.inside += child_units;
        break;
      case CellClass::boundary:
        if (levels > 1) {
          refine_cube(s, clo, half, levels - 1, child_units, v);
        } else {
          ++v.leaves;
          v.leaf_units += child_units;
          if (contains(s, clo + Eigen::Vector3d::Constant(0.5 * half))) v.estimate += child_units;
        }
        break;
    }
  }
}

struct PointRecord {
  Eigen::Vector3d q;
  double min_measure;
  int min_limb;
  double mass_condition;
  Eigen::Vector3d holding_force;
  double force_capability;
};

struct Extremes {
  WorkspaceExtreme min_measure{kInf, Eigen::Vector3d::Zero()};
  WorkspaceExtreme max_mass_condition{-kInf, Eigen::Vector3d::Zero()};
  WorkspaceExtreme max_holding_force{-kInf, Eigen::Vector3d::Zero()};
  WorkspaceExtreme min_force_capability{kInf, Eigen::Vector3d::Zero()};
  Eigen::Vector3d usable_min = Eigen::Vector3d::Constant(kInf);
  Eigen::Vector3d usable_max = Eigen::Vector3d::Constant(-kInf);

  void add(const PointRecord& p) {
    if (p.min_measure < min_measure.value) min_measure = {p.min_measure, p.q};
    if (p.mass_condition > max_mass_condition.value) max_mass_condition = {p.mass_condition, p.q};
    const double k = p.holding_force.cwiseAbs().maxCoeff();
    if (k > max_holding_force.value) max_holding_force = {k, p.q};
    if (p.force_capability < min_force_capability.value) {
      min_force_capability = {p.force_capability, p.q};
    }
    usable_min = usable_min.cwiseMin(p.q);
    usable_max = usable_max.cwiseMax(p.q);
  }
  void merge(const Extremes& o) {
    if (o.min_measure.value < min_measure.value) min_measure = o.min_measure;
    if (o.max_mass_condition.value > max_mass_condition.value) max_mass_condition = o.max_mass_condition;
    if (o.max_holding_force.value > max_holding_force.value) max_holding_force = o.max_holding_force;
    if (o.min_force_capability.value < min_force_capability.value) {
      min_force_capability = o.min_force_capability;
    }
    usable_min = usable_min.cwiseMin(o.usable_min);
    usable_max = usable_max.cwiseMax(o.usable_max);
  }
};

// One layer z = const of the grid: its counts, extremes and usable points.
struct LayerResult {
  std::int64_t inside_cells = 0;
  std::int64_t boundary_cells = 0;
  VolumeUnits units;
  Extremes extremes;
  std::vector<PointRecord> points;
  std::int64_t usable = 0;
};

// The measures at q, a usable point by the annulus form; false if the inverse kinematics (or
// its measures, by rounding at the margin) disagree.
bool measure_point(const Model& model, double margin, double max_force, const Eigen::Vector3d& q,
                   DynamicsData& data, PointRecord& p) {
  if (inverse_kinematics(model, q, data.kin) != KinematicsStatus::ok) return false;
  p.q = q;
  p.min_measure = kInf;
  p.min_limb = -1;
  for (int i = 0; i < 3; ++i) {
    const double m = singularity_measure(data.kin, i);
    if (m < p.min_measure) {
      p.min_measure = m;
      p.min_limb = i;
    }
  }
  if (!(p.min_measure >= margin)) return false;
  dynamics_terms(model, data.kin, Eigen::Vector3d::Zero(), data.terms);
  p.mass_condition = mass_condition(data.terms.M);
  p.holding_force = data.terms.K;
  // The ball |a| <= alpha maps to M a + K within |F_i| <= max_force iff
  // |K_i| + alpha |M_i| <= max_force for every row i.
  p.force_capability = kInf;
  if (std::isfinite(max_force)) {
    for (int i = 0; i < 3; ++i) {
      const double a = (max_force - std::abs(p.holding_force[i])) / data.terms.M.row(i).norm();
      p.force_capability = std::min(p.force_capability, a);
    }
  }
  return true;
}

}  // namespace

void workspace_bounding_box(const RobotParams& r, Eigen::Vector3d& box_min, Eigen::Vector3d& box_max) {
  const double R = r.L1 + r.L2;
  box_min = Eigen::Vector3d(r.L - R, std::max(r.L, r.D - r.L) - R, -R);
  box_max = Eigen::Vector3d(R, std::min(r.L, r.D - r.L) + R, R);
  box_min = box_min.cwiseMax(r.stroke_min);
  box_max = box_max.cwiseMin(r.stroke_max);
}

bool workspace_contains(const RobotParams& robot, double margin, const Eigen::Vector3d& q) {
  return contains(usable_set(robot, margin), q);
}

WorkspaceResult compute_workspace(const RobotParams& robot, double max_force,
                                  const WorkspaceOptions& options) {
  const Model model(robot);
  const double h = options.resolution;
  if (!(h > 0.0) || !std::isfinite(h)) {
    throw InputError(fmt::format("--resolution = {} m: must be a finite number > 0 [m]", h),
                     "resolution");
  }
  const double margin = options.margin.value_or(0.0);
  if (!(margin >= 0.0 && margin < 1.0)) {
    throw InputError(fmt::format("--margin = {}: must be in [0, 1): |sin(th_i1 - th_i2)| never "
                                 "exceeds 1",
                                 margin),
                     "margin");
  }
  if (options.refine < 0 || options.refine > 6) {
    throw InputError(fmt::format("--refine = {}: must be an integer from 0 to 6", options.refine),
                     "refine");
  }
  if (std::isnan(max_force) || !(max_force > 0.0)) {
    throw InputError(fmt::format("actuators.max_force = {}: must be > 0 [N]", max_force),
                     "actuators.max_force");
  }
  WorkspaceResult r;
  r.resolution = h;
  r.margin = margin;
  r.refine = options.refine;
  r.max_force = max_force;
  workspace_bounding_box(robot, r.box_min, r.box_max);
  double cells = 1.0;
  for (int i = 0; i < 3; ++i) {
    const double extent = r.box_max[i] - r.box_min[i];
    const double n = extent > 0.0 ? std::ceil(extent / h) : 0.0;
    cells *= n;
    if (!(cells <= kMaxCells)) {
      throw InputError(fmt::format("--resolution = {} m: the grid would have more than {:.0e} "
                                   "cubes over the bounding box [{:.4g}, {:.4g}] x [{:.4g}, {:.4g}] "
                                   "x [{:.4g}, {:.4g}] m; use a coarser resolution",
                                   h, kMaxCells, r.box_min.x(), r.box_max.x(), r.box_min.y(),
                                   r.box_max.y(), r.box_min.z(), r.box_max.z()),
                       "resolution");
    }
    r.cells[static_cast<std::size_t>(i)] = static_cast<std::int64_t>(n);
  }
  r.box_volume = 1.0;
  for (int i = 0; i < 3; ++i) r.box_volume *= std::max(0.0, r.box_max[i] - r.box_min[i]);
  const std::int64_t nx = r.cells[0], ny = r.cells[1], nz = r.cells[2];
  r.grid_points = nx * ny * nz;

  const UsableSet set = usable_set(robot, margin);
  const std::int64_t cube_units = std::int64_t{1} << (3 * options.refine);
  std::vector<LayerResult> layers(static_cast<std::size_t>(nz));
  const auto layer_job = [&](std::size_t k) {
    LayerResult& out = layers[k];
    DynamicsData data;
    PointRecord p{};
    if (options.keep_points) out.points.reserve(static_cast<std::size_t>(nx * ny));
    for (std::int64_t j = 0; j < ny; ++j) {
      for (std::int64_t i = 0; i < nx; ++i) {
        const Eigen::Vector3d lo = r.box_min + h * Eigen::Vector3d(static_cast<double>(i),
                                                                   static_cast<double>(j),
                                                                   static_cast<double>(k));
        const Eigen::Vector3d hi = lo + Eigen::Vector3d::Constant(h);
        const Eigen::Vector3d centre = lo + Eigen::Vector3d::Constant(0.5 * h);
        const CellClass c = classify(set, lo, hi);
        bool usable = false;
        if (c == CellClass::inside) {
          ++out.inside_cells;
          out.units.inside += cube_units;
          usable = true;
        } else if (c == CellClass::boundary) {
          ++out.boundary_cells;
          usable = contains(set, centre);
          if (options.refine > 0) {
            refine_cube(set, lo, h, options.refine, cube_units, out.units);
          } else {
            ++out.units.leaves;
            out.units.leaf_units += cube_units;
            if (usable) out.units.estimate += cube_units;
          }
        }
        if (!usable) continue;
        if (!options.measures) {
          ++out.usable;
          continue;
        }
        if (!measure_point(model, margin, max_force, centre, data, p)) continue;
        ++out.usable;
        out.extremes.add(p);
        if (options.keep_points) out.points.push_back(p);
      }
    }
    out.points.shrink_to_fit();
  };
  BatchOptions batch;
  batch.threads = options.threads;
  batch.cancel = options.cancel;
  const std::size_t ran = parallel_for(layers.size(), layer_job, batch);
  r.cancelled = ran < layers.size();

  VolumeUnits total;
  Extremes extremes;
  std::size_t kept = 0;
  for (const LayerResult& l : layers) {
    r.inside_cells += l.inside_cells;
    r.boundary_cells += l.boundary_cells;
    r.usable_points += l.usable;
    total.inside += l.units.inside;
    total.leaves += l.units.leaves;
    total.leaf_units += l.units.leaf_units;
    total.estimate += l.units.estimate;
    extremes.merge(l.extremes);
    kept += l.points.size();
  }
  r.boundary_leaves = total.leaves;
  const double unit = std::pow(h / static_cast<double>(std::int64_t{1} << options.refine), 3);
  r.volume_lower = static_cast<double>(total.inside) * unit;
  r.volume_upper = static_cast<double>(total.inside + total.leaf_units) * unit;
  r.volume = static_cast<double>(total.inside + total.estimate) * unit;
  r.volume_error_bound = std::max(r.volume - r.volume_lower, r.volume_upper - r.volume);
  if (r.usable_points > 0 && options.measures) {
    r.usable_min = extremes.usable_min;
    r.usable_max = extremes.usable_max;
    r.min_measure = extremes.min_measure;
    r.max_mass_condition = extremes.max_mass_condition;
    r.max_holding_force = extremes.max_holding_force;
    r.min_force_capability = extremes.min_force_capability;
  } else {
    r.usable_min = r.box_min;
    r.usable_max = r.box_max;
  }
  if (options.keep_points) {
    WorkspacePoints& pts = r.points;
    pts.q.reserve(kept);
    pts.min_measure.reserve(kept);
    pts.min_limb.reserve(kept);
    pts.mass_condition.reserve(kept);
    pts.holding_force.reserve(kept);
    pts.force_capability.reserve(kept);
    for (LayerResult& l : layers) {
      for (const PointRecord& p : l.points) {
        pts.q.push_back(p.q);
        pts.min_measure.push_back(p.min_measure);
        pts.min_limb.push_back(p.min_limb);
        pts.mass_condition.push_back(p.mass_condition);
        pts.holding_force.push_back(p.holding_force);
        pts.force_capability.push_back(p.force_capability);
      }
      std::vector<PointRecord>().swap(l.points);
    }
  }
  return r;
}

double workspace_margin(const Scenario& sc, const std::optional<double>& margin) {
  if (margin) return *margin;
  if (sc.robot.design_margin) return *sc.robot.design_margin;
  return sc.simulation.singularity_margin;
}

WorkspaceResult analyse_workspace(const Scenario& sc, const WorkspaceOptions& options,
                                  ForceRobot robot) {
  WorkspaceOptions o = options;
  o.margin = workspace_margin(sc, options.margin);
  return compute_workspace(force_robot_params(sc, robot), sc.actuators.max_force, o);
}

WorkspacePathCheck check_workspace_path(const Scenario& sc, double margin,
                                        std::size_t path_samples, ForceRobot robot) {
  WorkspacePathCheck c;
  FeasibilityOptions fo;
  fo.robot = robot;
  const FeasibilityReport f = analyse_feasibility(sc, fo);
  c.min_singularity_measure = f.min_singularity_measure;
  c.min_singularity_limb = f.min_singularity_limb;
  c.min_singularity_time = f.min_singularity_time;
  c.min_singularity_point = f.min_singularity_point;
  const SimulationPlan plan = plan_simulation(sc.simulation, sc.trajectory.duration());
  const UsableSet set = usable_set(force_robot_params(sc, robot), margin);
  c.inside = true;
  for (std::int64_t k = 0; k <= plan.total_steps; ++k) {
    const double t = static_cast<double>(k) * sc.simulation.dt;
    const Eigen::Vector3d q = sc.trajectory.at(t).q;
    if (!contains(set, q)) {
      c.inside = false;
      c.first_outside_time = t;
      c.first_outside_point = q;
      break;
    }
  }
  c.samples.reserve(path_samples);
  for (std::size_t k = 0; k < path_samples; ++k) {
    const double t = path_samples > 1 ? plan.duration * static_cast<double>(k) /
                                            static_cast<double>(path_samples - 1)
                                      : 0.0;
    c.samples.push_back(sc.trajectory.at(t).q);
  }
  return c;
}

}  // namespace cpmsim
