#include "cpmsim/study/retime.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "cpmsim/dynamics/dynamics.hpp"
#include "cpmsim/error.hpp"
#include "cpmsim/numeric.hpp"

namespace cpmsim {

const char* retime_bound_name(RetimeBound bound) {
  switch (bound) {
    case RetimeBound::actuator_x: return "x";
    case RetimeBound::actuator_y: return "y";
    case RetimeBound::actuator_z: return "z";
    case RetimeBound::speed: return "speed";
    case RetimeBound::envelope: return "envelope";
    case RetimeBound::rest: return "rest";
  }
  return "?";
}

namespace {

// A force within this share of the limit is at the limit (the bound that binds).
constexpr double kBindingTolerance = 1e-6;
// The friction's fixed point: stop when no grid point's friction moves by more than this [N].
constexpr double kFrictionTolerance = 1e-9;
constexpr int kMaxFrictionIterations = 30;
// In the tightening rounds, which start from the last solution's friction.
constexpr int kRoundFrictionIterations = 3;
// Speeds at which the friction is sampled about each grid point.
constexpr int kFrictionSamples = 16;
constexpr int kUndampedIterations = 10;
// The time over which a move's acceleration rises from rest, and falls back to it, at most [s]
// (at most half the first or last cell).
constexpr double kRampTime = 1e-3;
// Points of the check a cell of the grid.
constexpr int kCheckPerCell = 10;
// Golden-section steps of the search for a force peak between two check points.
constexpr int kPeakSearchSteps = 10;

// One grid point's terms: F = a u + b x + c (+ friction, in c), and the speed bound on x.
struct GridTerms {
  double s = 0.0;
  Eigen::Vector3d q_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  Eigen::Vector3d k = Eigen::Vector3d::Zero();         // gravity
  // The friction's range over the speeds about the point at the last solution (its speed and
  // its neighbours'): each side of a limit is held with the friction's worst case for it.
  Eigen::Vector3d friction = Eigen::Vector3d::Zero();     // the largest (most positive)
  Eigen::Vector3d friction_lo = Eigen::Vector3d::Zero();  // the smallest
  double x_max = kInf;                                 // from max_speed
};

struct Interval {
  double lo = 0.0;
  double hi = kInf;
  bool empty() const { return !(lo <= hi); }
};

// A cell's constraints as rows -limit <= a u + b x + c <= limit (c in [c_lo, c_hi] with the
// friction's range), over the cell's (x, u) = (x_i, u_i): the point's own (a_i, b_i, c_i), and
// with `next` those of the cell's other end in the same variables, since x_{i+1} = x_i + 2 ds u_i
// there: (a_{i+1} + 2 ds b_{i+1}) u + b_{i+1} x + c_{i+1}. Holding both ends ("interpolation"
// discretisation, Pham & Pham 2018) keeps the force between grid points within the limit to
// second order in ds, instead of first with the point's own alone.
struct Rows {
  double a[6], b[6], c_lo[6], c_hi[6], limit[6];
  int n = 0;
};

Rows cell_rows(const GridTerms& g, double limit, const GridTerms* next, double next_limit,
               double ds) {
  Rows r;
  for (int j = 0; j < 3; ++j) {
    r.a[r.n] = g.a[j];
    r.b[r.n] = g.b[j];
    r.c_lo[r.n] = g.k[j] + g.friction_lo[j];
    r.c_hi[r.n] = g.k[j] + g.friction[j];
    r.limit[r.n] = limit;
    ++r.n;
  }
  if (next != nullptr) {
    for (int j = 0; j < 3; ++j) {
      r.a[r.n] = next->a[j] + 2.0 * ds * next->b[j];
      r.b[r.n] = next->b[j];
      r.c_lo[r.n] = next->k[j] + next->friction_lo[j];
      r.c_hi[r.n] = next->k[j] + next->friction[j];
      r.limit[r.n] = next_limit;
      ++r.n;
    }
  }
  return r;
}

// The interval of u allowed at x by the rows and by reaching [next.lo, next.hi] after a cell of
// length ds; empty when none.
Interval u_interval(const Rows& r, double x, double ds, const Interval* next) {
  Interval u{-kInf, kInf};
  for (int j = 0; j < r.n; ++j) {
    // -limit - c_lo <= a u + b x and a u + b x <= limit - c_hi.
    const double top = r.limit[j] - r.c_hi[j] - r.b[j] * x;
    const double bottom = -r.limit[j] - r.c_lo[j] - r.b[j] * x;
    const double a = r.a[j];
    if (a == 0.0) {
      if (top < 0.0 || bottom > 0.0) return {1.0, -1.0};
      continue;
    }
    double lo = bottom / a;
    double hi = top / a;
    if (a < 0.0) std::swap(lo, hi);
    u.lo = std::max(u.lo, lo);
    u.hi = std::min(u.hi, hi);
  }
  if (next != nullptr) {
    u.lo = std::max(u.lo, (next->lo - x) / (2.0 * ds));
    u.hi = std::min(u.hi, (next->hi - x) / (2.0 * ds));
  }
  return u;
}

// The x in [0, x_max] at which some u satisfies the rows and reaches `next` (the controllable
// interval of the point before it): every pair of a lower and an upper bound of u, each affine
// in x, gives one linear inequality in x.
Interval controllable(const Rows& r, double x_max, double ds, const Interval& next) {
  // u >= l0 + l1 x and u <= h0 + h1 x.
  double l0[7], l1[7], h0[7], h1[7];
  int n = 0;
  Interval x{0.0, x_max};
  const auto restrict = [&x](double coef, double rhs) {  // coef x <= rhs
    if (coef > 0.0) {
      x.hi = std::min(x.hi, rhs / coef);
    } else if (coef < 0.0) {
      x.lo = std::max(x.lo, rhs / coef);
    } else if (rhs < 0.0) {
      x = {1.0, -1.0};
    }
  };
  for (int j = 0; j < r.n; ++j) {
    const double a = r.a[j];
    if (a == 0.0) {
      // -limit <= b x + c_lo and b x + c_hi <= limit
      restrict(r.b[j], r.limit[j] - r.c_hi[j]);
      restrict(-r.b[j], r.limit[j] + r.c_lo[j]);
      continue;
    }
    // (-limit - c_lo - b x) / a <= u <= (limit - c_hi - b x) / a, swapped for a < 0.
    double lo0 = (-r.limit[j] - r.c_lo[j]) / a, hi0 = (r.limit[j] - r.c_hi[j]) / a;
    const double slope = -r.b[j] / a;
    if (a < 0.0) std::swap(lo0, hi0);
    l0[n] = lo0;
    l1[n] = slope;
    h0[n] = hi0;
    h1[n] = slope;
    ++n;
  }
  // (next.lo - x) / 2ds <= u <= (next.hi - x) / 2ds
  l0[n] = next.lo / (2.0 * ds);
  l1[n] = -1.0 / (2.0 * ds);
  h0[n] = next.hi / (2.0 * ds);
  h1[n] = -1.0 / (2.0 * ds);
  ++n;
  for (int p = 0; p < n; ++p) {
    for (int q = 0; q < n; ++q) restrict(l1[p] - h1[q], h0[q] - l0[p]);
  }
  return x;
}

// The path's moves: [s0, s1] parameter ranges to retime at rest at both ends, or dwells kept
// with their duration.
struct Move {
  double s0 = 0.0, s1 = 0.0;
  double dwell = 0.0;  // > 0: a dwell (the path does not move), kept for this long [s]
  double length = 0.0;  // [m]
  int cells = 0;
};

std::vector<Move> path_moves(const Trajectory& path) {
  std::vector<Move> moves;
  if (const auto* w = std::get_if<WaypointTrajectory>(&path.variant())) {
    const auto& pts = w->points();
    for (std::size_t k = 0; k + 1 < pts.size(); ++k) {
      Move m;
      m.s0 = static_cast<double>(k);
      m.s1 = m.s0 + 1.0;
      m.length = (pts[k + 1] - pts[k]).norm();
      if (m.length == 0.0) m.dwell = w->durations()[k];
      moves.push_back(m);
    }
    return moves;
  }
  Move m;
  m.s1 = path_end(path);
  // The length by the chord of 1000 pieces: only the grid's share depends on it.
  constexpr int kPieces = 1000;
  Eigen::Vector3d prev = path_point(path, 0.0).q;
  for (int i = 1; i <= kPieces; ++i) {
    const Eigen::Vector3d q = path_point(path, m.s1 * i / kPieces).q;
    m.length += (q - prev).norm();
    prev = q;
  }
  moves.push_back(m);
  return moves;
}

}  // namespace

Scenario with_trajectory(const Scenario& scenario, const Trajectory& trajectory) {
  for (const Distribution& e : scenario.uncertainty.entries) {
    if (e.key.rfind("trajectory", 0) == 0) {
      throw InputError(fmt::format("[uncertainty] draws {}, a key of the trajectory the retimed "
                                   "one replaces (its keys are trajectory.path.* and "
                                   "trajectory.timing.*); retime a scenario that does not draw it",
                                   e.key),
                       "uncertainty");
    }
  }
  Scenario out = scenario;
  if (out.simulation.duration) {
    // The rest after the motion is kept, to a whole number of sample periods (the run must
    // last one).
    const SimulationPlan plan = plan_simulation(scenario.simulation, scenario.trajectory.duration());
    const double period = static_cast<double>(plan.steps_per_sample) * scenario.simulation.dt;
    const double tail = std::max(0.0, *out.simulation.duration - scenario.trajectory.duration());
    out.simulation.duration =
        trajectory.duration() + period * std::ceil(tail / period - 1e-9);
  }
  out.trajectory = trajectory;
  return out;
}

RetimeResult retime(const Scenario& sc, const RetimeOptions& options) {
  if (!(options.margin >= 0.0) || !(options.margin < 1.0)) {
    throw InputError(
        fmt::format("--margin = {}: must be in [0, 1) (a share of max_force)", options.margin),
        "margin");
  }
  if (options.grid < 10 || options.grid > 100000) {
    throw InputError(fmt::format("--grid = {}: must be a whole number in [10, 100000] (cells "
                                 "along the path)",
                                 options.grid),
                     "grid");
  }
  const Trajectory& path = std::holds_alternative<RetimedTrajectory>(sc.trajectory.variant())
                               ? std::get<RetimedTrajectory>(sc.trajectory.variant()).path()
                               : sc.trajectory;
  const double limit = sc.actuators.max_force * (1.0 - options.margin);
  const Eigen::Vector3d& vmax = sc.actuators.max_speed;
  if (!std::isfinite(limit) && !vmax.allFinite()) {
    throw InputError(fmt::format("actuators.max_force = {} and no actuators.max_speed: nothing "
                                 "limits the speed, so no time is optimal; set a finite "
                                 "max_force or a max_speed [m/s]",
                                 sc.actuators.max_force),
                     "actuators.max_force");
  }
  const Model model(force_robot_params(sc, options.robot));
  const bool with_friction = has_friction(sc, options.robot);
  RetimeResult res;
  res.limit = limit;
  res.max_speed = vmax;
  res.margin = options.margin;
  res.robot = options.robot;
  res.with_friction = with_friction;
  res.original_duration = sc.trajectory.duration();
  // At rest to rounding (a spline's end is, to 1e-17 m/s).
  const auto at_rest = [&](double t) {
    return sc.trajectory.at(t).qd.cwiseAbs().maxCoeff() <= 1e-9;
  };
  res.original_at_rest = at_rest(0.0) && at_rest(res.original_duration);

  // The grid: cells shared among the moves by their length (at least 10 each).
  std::vector<Move> moves = path_moves(path);
  double total_length = 0.0;
  for (const Move& m : moves) total_length += m.dwell > 0.0 ? 0.0 : m.length;
  if (!(total_length > 0.0)) {
    throw InputError("trajectory: the path does not move (every point is the same), so there is "
                     "nothing to retime",
                     "trajectory");
  }
  for (Move& m : moves) {
    if (m.dwell > 0.0) continue;
    m.cells = std::max(10, static_cast<int>(std::lround(options.grid * m.length / total_length)));
  }

  DynamicsData data;
  const auto* waypoints = std::get_if<WaypointTrajectory>(&path.variant());
  // At the end of a waypoint move (a corner), its own segment's direction, not the next's.
  const auto terms_at = [&](double s, GridTerms& g, bool move_end) {
    PathPoint p = path_point(path, s);
    if (move_end && waypoints != nullptr && s > 0.0) {
      const auto k = static_cast<std::size_t>(std::lround(s)) - 1;
      p.q_s = waypoints->points()[k + 1] - waypoints->points()[k];
      p.q_ss.setZero();
    }
    g.s = s;
    g.q_s = p.q_s;
    if (compute_dynamics(model, p.q, p.q_s, data) != KinematicsStatus::ok) {
      throw InputError(fmt::format("trajectory: the path point ({:.6g}, {:.6g}, {:.6g}) m is out of "
                                   "the {}'s reach or singular",
                                   p.q.x(), p.q.y(), p.q.z(), force_robot_name(options.robot)),
                       "trajectory");
    }
    g.a = data.terms.M * p.q_s;
    g.b = data.terms.M * p.q_ss + data.terms.Gqd;  // G(q, q_s) q_s
    g.k = data.terms.K;
    g.x_max = kInf;
    for (int j = 0; j < 3; ++j) {
      if (std::isfinite(vmax[j]) && p.q_s[j] != 0.0) {
        g.x_max = std::min(g.x_max, (vmax[j] / p.q_s[j]) * (vmax[j] / p.q_s[j]));
      }
    }
    if (!std::isfinite(limit) && !std::isfinite(g.x_max)) {
      throw InputError(
          fmt::format("actuators.max_force = {}: at ({:.6g}, {:.6g}, {:.6g}) m the path stands "
                      "still (or moves no slider with a max_speed), so nothing bounds its timing "
                      "there; set a finite max_force",
                      sc.actuators.max_force, p.q.x(), p.q.y(), p.q.z()),
          "actuators.max_force");
    }
  };
  // Every move's grid, and per point a factor on its limits (1 at first; lowered where the
  // smooth timing's check finds a force or speed above the limit inside a cell next to it).
  struct MoveGrid {
    std::vector<GridTerms> g;
    std::vector<double> x, u;
    std::vector<double> force_limit, speed_scale;  // per point: its force limit [N], and a
                                                   // factor on its speed limit
    double ds = 0.0;
  };
  std::vector<MoveGrid> grids(moves.size());
  for (std::size_t mi = 0; mi < moves.size(); ++mi) {
    const Move& m = moves[mi];
    if (m.dwell > 0.0) continue;
    MoveGrid& mg = grids[mi];
    const int n = m.cells;
    mg.ds = (m.s1 - m.s0) / n;
    mg.g.resize(static_cast<std::size_t>(n) + 1);
    for (int i = 0; i <= n; ++i) {
      terms_at(i == n ? m.s1 : m.s0 + mg.ds * i, mg.g[static_cast<std::size_t>(i)], i == n);
    }
    mg.x.assign(mg.g.size(), 0.0);
    mg.u.assign(mg.g.size(), 0.0);
    mg.force_limit.assign(mg.g.size(), limit);
    mg.speed_scale.assign(mg.g.size(), 1.0);
  }

  // The time-optimal solution of one move with the limits scaled per point, the friction
  // iterated to its fixed point.
  const auto solve = [&](MoveGrid& mg, bool first) {
    const std::size_t n = mg.g.size() - 1;
    std::vector<Interval> reach(mg.g.size());
    std::vector<GridTerms> gs = mg.g;
    std::vector<double> point_limit(mg.g.size(), limit);
    int iterations = 0;
    double change = 0.0;
    while (true) {
      for (std::size_t k = 0; k <= n; ++k) {
        gs[k].friction = mg.g[k].friction;
        gs[k].friction_lo = mg.g[k].friction_lo;
        // A lowered limit stays above what holding the point needs with the friction as it
        // now is (the tightening's floor), and never above the limit itself.
        const double need = std::max((gs[k].k + gs[k].friction).cwiseAbs().maxCoeff(),
                                     (gs[k].k + gs[k].friction_lo).cwiseAbs().maxCoeff());
        point_limit[k] = std::min(limit, std::max(mg.force_limit[k], need + 1e-6 * limit));
        gs[k].x_max = mg.g[k].x_max * mg.speed_scale[k] * mg.speed_scale[k];
      }
      reach[n] = {0.0, 0.0};
      for (std::size_t k = n; k-- > 0;) {
        reach[k] = controllable(cell_rows(gs[k], point_limit[k], &gs[k + 1], point_limit[k + 1], mg.ds),
                                gs[k].x_max, mg.ds, reach[k + 1]);
        if (reach[k].empty() || (k == 0 && reach[k].lo > 0.0)) {
          const PathPoint p = path_point(path, gs[k].s);
          throw InputError(
              fmt::format("actuators.max_force = {} N (with a margin of {}: {:.6g} N): the path "
                          "cannot be run within it at ({:.6g}, {:.6g}, {:.6g}) m, not even slowly "
                          "(gravity and friction need more)",
                          sc.actuators.max_force, options.margin, limit, p.q.x(), p.q.y(),
                          p.q.z()),
              "actuators.max_force");
        }
      }
      mg.x[0] = 0.0;
      for (std::size_t k = 0; k < n; ++k) {
        const Interval ui =
            u_interval(cell_rows(gs[k], point_limit[k], &gs[k + 1], point_limit[k + 1], mg.ds),
                       mg.x[k], mg.ds, &reach[k + 1]);
        // Rounding can leave x a hair outside its interval: then the largest u that lands in
        // the next one.
        const double uk = ui.empty() ? (reach[k + 1].hi - mg.x[k]) / (2.0 * mg.ds) : ui.hi;
        mg.x[k + 1] = std::clamp(mg.x[k] + 2.0 * mg.ds * uk, reach[k + 1].lo, reach[k + 1].hi);
        mg.u[k] = (mg.x[k + 1] - mg.x[k]) / (2.0 * mg.ds);
      }
      mg.x[n] = 0.0;
      mg.u[n] = 0.0;
      ++iterations;
      if (!with_friction) break;
      change = 0.0;
      for (std::size_t k = 0; k <= n; ++k) {
        // The largest friction over the speeds the motion passes through next to the point
        // (from the slowest to the fastest of it and its neighbours), so that a Stribeck peak
        // between grid points (the breakaway force, just above rest) is not missed.
        const std::size_t k0 = k > 0 ? k - 1 : k, k1 = std::min(n, k + 1);
        double v_lo = kInf, v_hi = 0.0;
        for (std::size_t q = k0; q <= k1; ++q) {
          v_lo = std::min(v_lo, std::sqrt(mg.x[q]));
          v_hi = std::max(v_hi, std::sqrt(mg.x[q]));
        }
        Eigen::Vector3d f_hi = Eigen::Vector3d::Constant(-kInf);
        Eigen::Vector3d f_lo = Eigen::Vector3d::Constant(kInf);
        for (int j = 0; j <= kFrictionSamples; ++j) {
          // Geometric below the fastest, so that speeds near rest are sampled finely; the
          // slowest is just above rest (the breakaway force when starting from it).
          const double v = j == 0 ? v_lo
                                  : v_lo + (v_hi - v_lo) * std::pow(2.0, j - kFrictionSamples);
          const Eigen::Vector3d fj =
              robot_friction(sc, options.robot, mg.g[k].q_s * std::max(v, 1e-9 * (1.0 + v_hi)));
          f_hi = f_hi.cwiseMax(fj);
          f_lo = f_lo.cwiseMin(fj);
        }
        // Damped after the first rounds: each point's range depends on its neighbours' speeds,
        // which can make the plain iteration alternate.
        if (iterations > kUndampedIterations) {
          f_hi = 0.5 * (f_hi + mg.g[k].friction);
          f_lo = 0.5 * (f_lo + mg.g[k].friction_lo);
        }
        change = std::max({change, (f_hi - mg.g[k].friction).cwiseAbs().maxCoeff(),
                           (f_lo - mg.g[k].friction_lo).cwiseAbs().maxCoeff()});
        mg.g[k].friction = f_hi;
        mg.g[k].friction_lo = f_lo;
      }
      if (change <= kFrictionTolerance || iterations >= (first ? kMaxFrictionIterations : kRoundFrictionIterations)) break;
    }
    if (first) {
      res.iterations = std::max(res.iterations, iterations);
      res.friction_change = std::max(res.friction_change, change);
    }
  };

  // The knots of the smooth timing: at every grid point (t_i, s_i, sqrt(x_i)) and the mean of
  // the accelerations of the cells on either side; at rest (ends, corners) s'' = 0, so that the
  // motion is twice differentiable across them too. Returns the duration.
  // The knots of the smooth timing: at every grid point (t_i, s_i, sqrt(x_i)) and the mean of
  // the accelerations of the cells on either side; a move starts from rest with its first
  // cell's acceleration reached over a ramp of at most kRampTime (a jerk-limited start, which
  // delays it by half the ramp) and stops the same way, so that every rest (the ends, corners,
  // dwells) is at zero acceleration. Returns the duration.
  // An interior knot's acceleration: the mean of its two cells', within what the limits allow
  // at its own speed.
  const auto knot_accel = [&](const MoveGrid& mg, std::size_t k) {
    const double mean = 0.5 * (mg.u[k - 1] + mg.u[k]);
    const Interval allowed =
        u_interval(cell_rows(mg.g[k], mg.force_limit[k], nullptr, 0.0, mg.ds), mg.x[k], mg.ds, nullptr);
    return allowed.empty() ? mean : std::clamp(mean, allowed.lo, allowed.hi);
  };
  const auto knots = [&](RetimedTrajectory::Timing& timing, std::vector<double>* cell_start) {
    timing = {};
    double t = 0.0;
    const auto push = [&](double s, double sd, double sdd) {
      timing.time.push_back(t);
      timing.s.push_back(s);
      timing.s_dot.push_back(sd);
      timing.s_ddot.push_back(sdd);
    };
    push(0.0, 0.0, 0.0);
    for (std::size_t mi = 0; mi < moves.size(); ++mi) {
      const Move& m = moves[mi];
      if (m.dwell > 0.0) {
        t += m.dwell;
        push(m.s1, 0.0, 0.0);
        continue;
      }
      const MoveGrid& mg = grids[mi];
      const std::size_t n = mg.g.size() - 1;
      // From rest, the acceleration rises linearly to u_0 over a ramp h_r (s = u_0 t^3 / (6 h_r)),
      // then stays at u_0 until the first grid point; the mirror image at the end.
      const double h0 = 2.0 * mg.ds / std::sqrt(mg.x[1]);
      const double hn = 2.0 * mg.ds / std::sqrt(mg.x[n - 1]);
      const double r0 = std::min(kRampTime, 0.5 * h0), rn = std::min(kRampTime, 0.5 * hn);
      const double u0 = mg.u[0], un = mg.u[n - 1];
      if (!(u0 > 0.0) || !(un < 0.0)) {
        throw InputError("trajectory: the retimed path stalls (no acceleration from rest)",
                         "trajectory");
      }
      const double s_r0 = u0 * r0 * r0 / 6.0, v_r0 = 0.5 * u0 * r0;
      t += r0;
      push(m.s0 + s_r0, v_r0, u0);
      if (cell_start != nullptr) cell_start->push_back(static_cast<double>(timing.time.size() - 1));
      for (std::size_t k = 0; k < n; ++k) {
        if (k == 0) {
          // From the ramp's end to the first grid point at its own speed sqrt(x_1), at the
          // constant acceleration that joins the two (u_0 but for the ramp's share).
          const double gap = mg.g[1].s - m.s0 - s_r0;
          const double v1 = std::sqrt(mg.x[1]);
          const double a = (v1 * v1 - v_r0 * v_r0) / (2.0 * gap);
          if (!(gap > 0.0) || !(a > 0.0)) {
            throw InputError("trajectory: the retimed path stalls (no acceleration from rest)",
                             "trajectory");
          }
          t += (v1 - v_r0) / a;
          push(mg.g[1].s, v1, knot_accel(mg, 1));
          continue;
        }
        if (k + 1 == n) {
          // The mirror image: from the last grid point at the constant deceleration that
          // reaches the final ramp's start (its speed -u_n r_n / 2, r_n from rest at the end:
          // s = s1 + u_n r_n^2 / 6), which brings it to rest at the end.
          const double s_rn = -un * rn * rn / 6.0, v_rn = -0.5 * un * rn;
          const double v = std::sqrt(mg.x[k]);
          const double gap = m.s1 - s_rn - mg.g[k].s;
          const double a = (v_rn * v_rn - v * v) / (2.0 * gap);
          if (!(gap > 0.0) || !(a < 0.0)) {
            throw InputError("trajectory: the retimed path stalls (no braking to rest)",
                             "trajectory");
          }
          t += (v_rn - v) / a;
          push(m.s1 - s_rn, v_rn, un);
          t += rn;
          push(m.s1, 0.0, 0.0);
          break;
        }
        const double h = 2.0 * mg.ds / (std::sqrt(mg.x[k]) + std::sqrt(mg.x[k + 1]));
        if (!std::isfinite(h) || !(h > 0.0)) {
          throw InputError("trajectory: the retimed path stalls (zero speed inside a move)",
                           "trajectory");
        }
        t += h;
        push(mg.g[k + 1].s, std::sqrt(mg.x[k + 1]), knot_accel(mg, k + 1));
      }
    }
    return t;
  };

  for (MoveGrid& mg : grids) {
    if (!mg.g.empty()) solve(mg, true);
  }
  // The time-optimal solution: its grid points, bounds and shares.
  {
    double t = 0.0;
    for (std::size_t mi = 0; mi < moves.size(); ++mi) {
      const Move& m = moves[mi];
      if (m.dwell > 0.0) {
        t += m.dwell;
        RetimeGridPoint gp;
        gp.s = m.s1;
        gp.t = t;
        gp.bound = RetimeBound::rest;
        res.grid.push_back(gp);
        continue;
      }
      const MoveGrid& mg = grids[mi];
      const std::size_t n = mg.g.size() - 1;
      for (std::size_t k = 0; k <= n; ++k) {
        const GridTerms& g = mg.g[k];
        RetimeGridPoint gp;
        gp.s = g.s;
        gp.t = t;
        gp.s_dot = std::sqrt(mg.x[k]);
        gp.s_ddot = mg.u[k];
        const double uk = k < n ? mg.u[k] : mg.u[k - 1];
        // Each axis at the side of its limit nearer to binding: with the friction's largest or
        // smallest value (the same without friction).
        // For a cell, whichever of its two ends is nearer (the cell holds the limits at both
        // with its one acceleration).
        const auto worst_side = [](const Eigen::Vector3d& base, const GridTerms& t, int a) {
          const double hi = base[a] + t.friction[a], lo = base[a] + t.friction_lo[a];
          return std::abs(hi) >= std::abs(lo) ? hi : lo;
        };
        const Eigen::Vector3d own = g.a * uk + g.b * mg.x[k] + g.k;
        for (int a = 0; a < 3; ++a) gp.force[a] = worst_side(own, g, a);
        if (k < n) {
          const GridTerms& g1 = mg.g[k + 1];
          const Eigen::Vector3d other = g1.a * uk + g1.b * mg.x[k + 1] + g1.k;
          for (int a = 0; a < 3; ++a) {
            const double f1 = worst_side(other, g1, a);
            if (std::abs(f1) > std::abs(gp.force[a])) gp.force[a] = f1;
          }
        }
        if (k == n) {
          gp.bound = RetimeBound::rest;
        } else {
          int j = 0;
          const double peak = gp.force.cwiseAbs().maxCoeff(&j);
          if (std::isfinite(limit) && peak >= limit * (1.0 - kBindingTolerance)) {
            gp.bound = static_cast<RetimeBound>(j);
          } else if (std::isfinite(g.x_max) && mg.x[k] >= g.x_max * (1.0 - kBindingTolerance)) {
            gp.bound = RetimeBound::speed;
          } else {
            gp.bound = RetimeBound::envelope;
          }
          const double h = 2.0 * mg.ds / (std::sqrt(mg.x[k]) + std::sqrt(mg.x[k + 1]));
          if (gp.bound <= RetimeBound::actuator_z) {
            res.actuator_share[static_cast<int>(gp.bound)] += h;
          } else if (gp.bound == RetimeBound::speed) {
            res.speed_share += h;
          }
          t += h;
        }
        res.grid.push_back(gp);
      }
    }
    res.optimal_duration = t;
    res.actuator_share /= t;
    res.speed_share /= t;
    if (res.actuator_share.maxCoeff() > 0.0) res.actuator_share.maxCoeff(&res.limiting_actuator);
  }

  // The smooth timing, checked at 10 points a cell with the robot's inverse dynamics and
  // friction; where a cell exceeds a limit, the limits at its two ends are lowered by the excess
  // and the moves solved again (a few rounds), then any excess left is removed by slowing the
  // whole timing down uniformly.
  struct CellExcess {
    double force = 0.0;  // max_j |F_j| - limit [N], when > 0
    double speed = 0.0;  // max_j |v_j| / max_speed_j
  };
  // The forces and speeds at time t of `rt` slowed down by `slow`: max_j |F_j| / limit (inf if
  // the point is out of reach) and max_j |v_j| / max_speed_j, and max_j |F_j| - limit [N].
  struct Sample {
    double force_ratio = 0.0, speed_ratio = 0.0, excess = 0.0;
  };
  Eigen::Vector3d f;
  const auto sample = [&](const RetimedTrajectory& rt, double slow, double t) {
    Sample out;
    TrajectoryPoint p = rt.at(t);
    p.qd /= slow;
    p.qdd /= slow * slow;
    if (inverse_dynamics(model, p.q, p.qd, p.qdd, data, f) != KinematicsStatus::ok) {
      out.force_ratio = out.excess = kInf;
      return out;
    }
    f += robot_friction(sc, options.robot, p.qd);
    const double peak = f.cwiseAbs().maxCoeff();
    if (std::isfinite(limit)) {
      out.force_ratio = peak / limit;
      out.excess = peak - limit;
    }
    for (int a = 0; a < 3; ++a) {
      if (std::isfinite(vmax[a])) out.speed_ratio = std::max(out.speed_ratio, std::abs(p.qd[a]) / vmax[a]);
    }
    return out;
  };
  // The check: kCheckPerCell + 1 points a cell (its ends included), and where the largest of
  // them is within 1% of the limit, the force's peak between its neighbours by golden-section
  // search (a narrow peak, where the smooth timing brakes to rest, falls between the points).
  const auto check = [&](const RetimedTrajectory& rt, double slow, std::vector<CellExcess>* cells,
                         double* worst_time, double* speed_ratio, std::size_t* points,
                         double* force_ratio = nullptr) {
    const RetimedTrajectory::Timing& tm = rt.timing();
    double worst = 0.0, worst_v = 0.0;
    std::size_t count = 0;
    for (std::size_t c = 0; c + 1 < tm.time.size(); ++c) {
      CellExcess cell;
      const double t0 = tm.time[c], h = (tm.time[c + 1] - tm.time[c]) / kCheckPerCell;
      int best_j = 0;
      double best = -1.0;
      const auto note = [&](const Sample& smp, double t) {
        ++count;
        cell.force = std::max(cell.force, smp.excess);
        cell.speed = std::max(cell.speed, smp.speed_ratio);
        worst_v = std::max(worst_v, smp.speed_ratio);
        if (smp.force_ratio > worst) {
          worst = smp.force_ratio;
          if (worst_time != nullptr) *worst_time = t * slow;
        }
      };
      for (int j = 0; j <= kCheckPerCell; ++j) {
        const double t = t0 + h * j;
        const Sample smp = sample(rt, slow, t);
        note(smp, t);
        if (smp.force_ratio > best) {
          best = smp.force_ratio;
          best_j = j;
        }
      }
      if (best > 0.99 && std::isfinite(best)) {
        double a = t0 + h * std::max(0, best_j - 1), b = t0 + h * std::min(kCheckPerCell, best_j + 1);
        constexpr double kGolden = 0.6180339887498949;
        double x1 = b - kGolden * (b - a), x2 = a + kGolden * (b - a);
        Sample s1 = sample(rt, slow, x1), s2 = sample(rt, slow, x2);
        note(s1, x1);
        note(s2, x2);
        for (int it = 0; it < kPeakSearchSteps; ++it) {
          if (s1.force_ratio >= s2.force_ratio) {
            b = x2;
            x2 = x1;
            s2 = s1;
            x1 = b - kGolden * (b - a);
            s1 = sample(rt, slow, x1);
            note(s1, x1);
          } else {
            a = x1;
            x1 = x2;
            s1 = s2;
            x2 = a + kGolden * (b - a);
            s2 = sample(rt, slow, x2);
            note(s2, x2);
          }
        }
      }
      if (cells != nullptr) cells->push_back(cell);
    }
    if (speed_ratio != nullptr) *speed_ratio = worst_v;
    if (points != nullptr) *points = count;
    if (force_ratio != nullptr) *force_ratio = worst;
    return std::max(worst, worst_v);
  };
  constexpr int kTighteningRounds = 12;
  RetimedTrajectory::Timing timing;
  RetimedTrajectory written;
  for (int round = 0;; ++round) {
    std::vector<double> starts;
    knots(timing, &starts);
    written = RetimedTrajectory(path, timing);
    std::vector<CellExcess> cells;
    const double worst = check(written, 1.0, &cells, nullptr, nullptr, nullptr);
    res.tightening_rounds = round;
    if (worst <= 1.0 || round == kTighteningRounds) break;
    // Map the knots' cells back to the moves' grid points and lower their limits: the force
    // limit by the excess (not below what holding the point at rest needs), the speed limit by
    // its ratio.
    bool lowered = false;
    for (std::size_t mi = 0, si = 0; mi < moves.size(); ++mi) {
      if (moves[mi].dwell > 0.0) continue;
      MoveGrid& mg = grids[mi];
      const auto first = static_cast<std::size_t>(starts[si++]);
      for (std::size_t k = 0; k + 1 < mg.g.size(); ++k) {
        const CellExcess& e = cells[first + k];
        // Its two ends by the excess, their outer neighbours by a quarter of it (the overshoot of a
        // smooth timing spreads over the cells next to a switch).
        const std::size_t last = mg.g.size() - 1;
        const std::array<std::pair<std::size_t, double>, 4> ends = {
            {{k, 1.0}, {k + 1, 1.0}, {k > 0 ? k - 1 : k, k > 0 ? 0.25 : 0.0},
             {std::min(last, k + 2), k + 2 <= last ? 0.25 : 0.0}}};
        for (const auto& [end, share] : ends) {
          if (share == 0.0) continue;
          if (e.force > 0.0 && std::isfinite(e.force)) {
            const double floor =
                std::max((mg.g[end].k + mg.g[end].friction).cwiseAbs().maxCoeff(),
                         (mg.g[end].k + mg.g[end].friction_lo).cwiseAbs().maxCoeff()) +
                1e-6 * limit;
            const double lowered_limit =
                std::max(floor, mg.force_limit[end] - share * 1.001 * e.force - 1e-9 * limit);
            if (lowered_limit < mg.force_limit[end]) {
              mg.force_limit[end] = lowered_limit;
              lowered = true;
            }
          }
          if (e.speed > 1.0 && share == 1.0) {
            mg.speed_scale[end] /= e.speed * (1.0 + 1e-4);
            lowered = true;
          }
        }
      }
    }
    if (!lowered) break;
    for (MoveGrid& mg : grids) {
      if (!mg.g.empty()) solve(mg, false);
    }
  }
  // Any excess left: slow down uniformly (bisection on the factor, to 1e-6); then to a whole
  // number of the run's sample and control periods (plan_simulation requires it), the next one
  // up that passes the check.
  double slow = 1.0;
  if (check(written, 1.0, nullptr, nullptr, nullptr, nullptr) > 1.0) {
    double lo = 1.0, hi = 2.0;
    while (check(written, hi, nullptr, nullptr, nullptr, nullptr) > 1.0) {
      lo = hi;
      hi *= 2.0;
      if (hi > 1e6) {
        throw InputError("trajectory: no slowdown of the retimed path stays within the limits",
                         "trajectory");
      }
    }
    while (hi - lo > 1e-6 * lo) {
      const double mid = 0.5 * (lo + hi);
      (check(written, mid, nullptr, nullptr, nullptr, nullptr) > 1.0 ? lo : hi) = mid;
    }
    slow = hi;
  }
  const SimulationPlan plan0 = plan_simulation(sc.simulation, sc.trajectory.duration());
  const double quantum = static_cast<double>(plan0.steps_per_sample) * sc.simulation.dt;
  // Dwells keep their duration: only the moves are slowed down. A dwell's cell is the one at
  // rest with no acceleration at both ends.
  const RetimedTrajectory::Timing base = timing;
  const std::size_t cells_n = base.time.size() - 1;
  std::vector<bool> dwell(cells_n, false);
  double dwell_time = 0.0;
  for (std::size_t c = 0; c < cells_n; ++c) {
    dwell[c] = base.s_dot[c] == 0.0 && base.s_dot[c + 1] == 0.0 && base.s_ddot[c] == 0.0 &&
               base.s_ddot[c + 1] == 0.0 && base.s[c + 1] > base.s[c];
    if (dwell[c]) dwell_time += base.time[c + 1] - base.time[c];
  }
  const double moving = base.time.back() - dwell_time;
  double periods = std::ceil((moving * slow + dwell_time) / quantum - 1e-9);
  for (int attempt = 0;; ++attempt, periods += 1.0) {
    const double target = periods * quantum;
    const double k = (target - dwell_time) / moving;
    timing = base;
    for (std::size_t c = 0; c < cells_n; ++c) {
      const double h = base.time[c + 1] - base.time[c];
      timing.time[c + 1] = timing.time[c] + (dwell[c] ? h : k * h);
    }
    for (std::size_t i = 0; i < timing.time.size(); ++i) {
      timing.s_dot[i] /= k;
      timing.s_ddot[i] /= k * k;
    }
    timing.time.back() = target;
    written = RetimedTrajectory(path, timing);
    slow = k;
    if (check(written, 1.0, nullptr, nullptr, nullptr, nullptr) <= 1.0) break;
    if (attempt == 1000) {
      throw InputError("trajectory: no whole number of sample periods of the retimed path stays "
                       "within the limits",
                       "trajectory");
    }
  }
  res.slowdown = slow;
  {
    double speed_ratio = 0.0;
    check(written, 1.0, nullptr, &res.worst_force_time, &speed_ratio, &res.checked_points,
          &res.worst_force_ratio);
    res.worst_speed_ratio = speed_ratio;
  }
  res.written_duration = written.duration();
  res.trajectory = written;

  // The scenario's own timing scaled uniformly: the largest factor k (bisection to 1e-9) such
  // that, at 20 evenly spaced times a grid cell, k^2 (F - K - F_f(v)) + K + F_f(k v) stays
  // within the same limit (the same robot, margin and friction) and k |v| within max_speed
  // (feasibility.hpp's time scaling, on the check's resolution rather than every RK4 step).
  double factor = 0.0;
  {
    const int samples = 20 * options.grid;
    const double T0 = sc.trajectory.duration();
    std::vector<Eigen::Vector3d> D, K, V;
    D.reserve(static_cast<std::size_t>(samples) + 1);
    K.reserve(D.capacity());
    V.reserve(D.capacity());
    for (int i = 0; i <= samples; ++i) {
      const TrajectoryPoint p = sc.trajectory.at(T0 * i / samples);
      Eigen::Vector3d F;
      if (inverse_dynamics(model, p.q, p.qd, p.qdd, data, F) != KinematicsStatus::ok) continue;
      D.push_back(F - data.terms.K);
      K.push_back(data.terms.K);
      V.push_back(p.qd);
    }
    const auto feasible = [&](double k) {
      for (std::size_t i = 0; i < D.size(); ++i) {
        const Eigen::Vector3d v = k * V[i];
        if (std::isfinite(limit)) {
          const Eigen::Vector3d F = k * k * D[i] + K[i] + robot_friction(sc, options.robot, v);
          if (F.cwiseAbs().maxCoeff() > limit) return false;
        }
        for (int a = 0; a < 3; ++a) {
          if (std::abs(v[a]) > vmax[a]) return false;
        }
      }
      return true;
    };
    if (feasible(1e-6)) {
      double lo = 1e-6, hi = 1.0;
      while (feasible(hi) && hi < 1e6) {
        lo = hi;
        hi *= 2.0;
      }
      if (hi >= 1e6 && feasible(hi)) {
        factor = kInf;
      } else {
        while (hi - lo > 1e-9 * lo) {
          const double mid = 0.5 * (lo + hi);
          (feasible(mid) ? lo : hi) = mid;
        }
        factor = lo;
      }
    }
  }
  res.uniform_duration = factor > 0.0 ? sc.trajectory.duration() / factor : kInf;
  return res;
}

}  // namespace cpmsim
