// The usable workspace: every grid point's classification against the closed-form reach and
// margin conditions (computed here from the geometry, with the law of cosines), the volume of an
// exactly integrable case and of the paper's robot (Monte Carlo with its own error bar, and a
// much finer grid) within the stated bound, the measures against their definitions, and the
// independence of the thread count.
#include "cpmsim/study/workspace.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <map>
#include <random>
#include <tuple>

#include <Eigen/SVD>
#include <gtest/gtest.h>

#include "cpmsim/dynamics/dynamics.hpp"
#include "cpmsim/error.hpp"
#include "cpmsim/io/scenario.hpp"
#include "cpmsim/study/paper.hpp"

namespace cpmsim {
namespace {
// Named, so that the helpers collide with none of the other files of the unity build.
namespace workspace_oracle {

constexpr double kPi = 3.14159265358979323846;  // in this file's namespace only

// Limb i's planar arm: the distance from A_i to B_i, from eq. 1-9 written out again.
double limb_reach(const RobotParams& r, const Eigen::Vector3d& q, int limb) {
  double u = 0.0, v = 0.0;
  if (limb == 0) {
    u = q.y() - r.L;
    v = q.z();
  } else if (limb == 1) {
    u = q.z();
    v = q.x() - r.L;
  } else {
    u = q.x();
    v = r.D - r.L - q.y();
  }
  return std::hypot(u, v);
}

// The closed-form verdict at q: reach (|L1 - L2| <= r <= L1 + L2), then the measure from the law
// of cosines cos(th_i2 - th_i1) = (r^2 - L1^2 - L2^2) / (2 L1 L2), then the strokes. `near` is set
// when q lies within `tol` of one of the conditions' boundaries (rounding may decide it).
struct Verdict {
  bool usable = true;
  bool near = false;
  double min_measure = 2.0;
  int min_limb = -1;
};

Verdict closed_form(const RobotParams& r, double margin, const Eigen::Vector3d& q, double tol) {
  Verdict v;
  for (int i = 0; i < 3; ++i) {
    const double reach = limb_reach(r, q, i);
    const double lo = std::abs(r.L1 - r.L2), hi = r.L1 + r.L2;
    if (std::abs(reach - lo) < tol || std::abs(reach - hi) < tol) v.near = true;
    if (reach < lo || reach > hi) {
      v.usable = false;
      continue;
    }
    const double c = (reach * reach - r.L1 * r.L1 - r.L2 * r.L2) / (2.0 * r.L1 * r.L2);
    const double measure = std::sqrt(std::max(0.0, 1.0 - c * c));
    if (std::abs(measure - margin) < tol) v.near = true;
    if (measure < margin) v.usable = false;
    if (measure < v.min_measure) {
      v.min_measure = measure;
      v.min_limb = i;
    }
  }
  for (int i = 0; i < 3; ++i) {
    if (std::abs(q[i] - r.stroke_min[i]) < tol || std::abs(q[i] - r.stroke_max[i]) < tol) v.near = true;
    if (q[i] < r.stroke_min[i] || q[i] > r.stroke_max[i]) v.usable = false;
  }
  return v;
}

// Every grid centre of the result's grid, classified here, against the result's usable points.
// Returns the number of usable centres the oracle found.
int check_every_grid_point(const RobotParams& r, double margin, const WorkspaceResult& w) {
  std::map<std::tuple<long, long, long>, std::size_t> listed;
  for (std::size_t n = 0; n < w.points.size(); ++n) {
    const Eigen::Vector3d idx = (w.points.q[n] - w.box_min) / w.resolution;
    listed[{std::lround(idx.x() - 0.5), std::lround(idx.y() - 0.5), std::lround(idx.z() - 0.5)}] = n;
  }
  EXPECT_EQ(listed.size(), w.points.size()) << "two usable points on one grid centre";
  int usable = 0, skipped = 0;
  for (long k = 0; k < w.cells[2]; ++k) {
    for (long j = 0; j < w.cells[1]; ++j) {
      for (long i = 0; i < w.cells[0]; ++i) {
        const Eigen::Vector3d q =
            w.box_min + w.resolution * Eigen::Vector3d(i + 0.5, j + 0.5, k + 0.5);
        const Verdict v = closed_form(r, margin, q, 1e-9);
        const auto found = listed.find({i, j, k});
        if (v.near) {
          ++skipped;
          continue;
        }
        if ((found != listed.end()) != v.usable) {
          ADD_FAILURE() << "grid point (" << q.transpose() << ") m: the closed form says "
                        << (v.usable ? "usable" : "not usable");
          return -1;
        }
        if (!v.usable) continue;
        ++usable;
        const std::size_t n = found->second;
        EXPECT_NEAR(w.points.min_measure[n], v.min_measure, 1e-9) << q.transpose();
        EXPECT_GE(w.points.min_measure[n], margin);
        if (std::abs(w.points.min_measure[n] - v.min_measure) < 1e-9) {
          // The limb, unless two limbs tie.
          double second = 2.0;
          for (int l = 0; l < 3; ++l) {
            if (l == v.min_limb) continue;
            const double reach = limb_reach(r, q, l);
            const double c = (reach * reach - r.L1 * r.L1 - r.L2 * r.L2) / (2.0 * r.L1 * r.L2);
            second = std::min(second, std::sqrt(std::max(0.0, 1.0 - c * c)));
          }
          if (second - v.min_measure > 1e-9) {
            EXPECT_EQ(w.points.min_limb[n], v.min_limb);
          }
        }
      }
    }
  }
  EXPECT_LT(skipped, 10) << "too many grid points at a boundary for the check to mean much";
  return usable;
}

WorkspaceResult run(const RobotParams& r, double max_force, double h, double margin, int refine,
                    unsigned threads = 0, bool keep = true) {
  WorkspaceOptions o;
  o.resolution = h;
  o.margin = margin;
  o.refine = refine;
  o.threads = threads;
  o.keep_points = keep;
  return compute_workspace(r, max_force, o);
}


TEST(Workspace, BoundingBoxIsTheLimbsSquares) {
  const RobotParams r;
  Eigen::Vector3d lo, hi;
  workspace_bounding_box(r, lo, hi);
  const double R = r.L1 + r.L2;
  // limb 1: |y - L|, |z| <= R; limb 2: |z|, |x - L| <= R; limb 3: |x|, |D - L - y| <= R.
  EXPECT_DOUBLE_EQ(lo.x(), std::max(r.L - R, -R));
  EXPECT_DOUBLE_EQ(hi.x(), std::min(r.L + R, R));
  EXPECT_DOUBLE_EQ(lo.y(), std::max(r.L - R, r.D - r.L - R));
  EXPECT_DOUBLE_EQ(hi.y(), std::min(r.L + R, r.D - r.L + R));
  EXPECT_DOUBLE_EQ(lo.z(), -R);
  EXPECT_DOUBLE_EQ(hi.z(), R);
  RobotParams s;
  s.stroke_min = Eigen::Vector3d(0.0, 0.1, -0.2);
  s.stroke_max = Eigen::Vector3d(0.7, 5.0, 0.4);
  workspace_bounding_box(s, lo, hi);
  EXPECT_EQ(lo, Eigen::Vector3d(0.0, 0.1, -0.2));
  EXPECT_EQ(hi, Eigen::Vector3d(0.7, std::min(r.L + R, r.D - r.L + R), 0.4));
}

TEST(Workspace, EveryGridPointIsClassifiedAsTheClosedFormSays) {
  // The paper's robot at the reach limits alone (margin 0) and at a margin, and a robot with
  // strokes and another posture (which changes nothing of the classification).
  const RobotParams paper;
  for (double margin : {0.0, 0.3}) {
    SCOPED_TRACE(margin);
    const WorkspaceResult w = run(paper, 120.0, 0.037, margin, 1);
    const int usable = check_every_grid_point(paper, margin, w);
    EXPECT_EQ(usable, static_cast<int>(w.usable_points));
    EXPECT_GT(usable, 1000);                  // the check saw usable points
    EXPECT_LT(usable, w.grid_points - 1000);  // and unusable ones
  }
  RobotParams s;
  s.posture = {-1, 1, -1};
  s.stroke_min = Eigen::Vector3d(0.1, 0.0, 0.05);
  s.stroke_max = Eigen::Vector3d(0.75, 0.8, 0.55);
  const WorkspaceResult w = run(s, 120.0, 0.021, 0.1, 2);
  const int usable = check_every_grid_point(s, 0.1, w);
  EXPECT_GT(usable, 1000);
  EXPECT_LT(usable, w.grid_points);
  EXPECT_TRUE(workspace_contains(s, 0.1, Eigen::Vector3d(0.425, 0.425, 0.3)));
  EXPECT_FALSE(workspace_contains(s, 0.1, Eigen::Vector3d(0.425, 0.425, 0.6)));  // z's stroke
}

// A case integrable by hand: limb 3's guide brought near (D = 2L) and strokes that keep limbs 2
// and 3 wholly within their annuli, so that only limb 1's inner circle (radius r_lo about
// (y, z) = (L, 0)) cuts the box: V = (x extent) x (square - pi r_lo^2).
TEST(Workspace, VolumeOfAnExactlyIntegrableCaseIsWithinTheBound) {
  RobotParams r;
  r.D = 2.0 * r.L;
  const double a = 0.3;  // half side of limb 1's square in (y - L, z)
  r.stroke_min = Eigen::Vector3d(r.L + 0.3, r.L - a, -a);
  r.stroke_max = Eigen::Vector3d(r.L + 0.6, r.L + a, a);
  for (double margin : {0.0, 0.2, 0.5}) {
    SCOPED_TRACE(margin);
    const double c = std::sqrt(1.0 - margin * margin);
    const double s2 = r.L1 * r.L1 + r.L2 * r.L2;
    const double r_lo = std::sqrt(s2 - 2.0 * r.L1 * r.L2 * c);
    const double r_hi = std::sqrt(s2 + 2.0 * r.L1 * r.L2 * c);
    // The premises: limb 1's hole inside its square, the square's corners inside r_hi; limb 2's
    // (z, x - L) in [-a, a] x [0.3, 0.6] and limb 3's (x, D - L - y) in [L + 0.3, L + 0.6] x [-a, a]
    // within [r_lo, r_hi] (nearest and farthest points of each rectangle).
    ASSERT_LT(r_lo, a);
    ASSERT_LT(std::hypot(a, a), r_hi);
    ASSERT_GT(0.3, r_lo);
    ASSERT_LT(std::hypot(a, 0.6), r_hi);
    ASSERT_GT(r.L + 0.3, r_lo);
    ASSERT_LT(std::hypot(r.L + 0.6, a), r_hi);
    const double exact = 0.3 * (4.0 * a * a - kPi * r_lo * r_lo);
    for (double h : {0.02, 0.013}) {
      for (int refine : {0, 2, 4}) {
        SCOPED_TRACE(testing::Message() << "h = " << h << ", refine = " << refine);
        const WorkspaceResult w = run(r, 120.0, h, margin, refine, 0, false);
        EXPECT_LE(w.volume_lower, exact);
        EXPECT_GE(w.volume_upper, exact);
        EXPECT_LE(std::abs(w.volume - exact), w.volume_error_bound);
        EXPECT_GT(w.volume_error_bound, 0.0);
        // The bound is not idle: well below the volume, and it shrinks with refinement.
        EXPECT_LT(w.volume_error_bound, 0.25 * exact);
        if (refine > 0) {
          const WorkspaceResult coarse = run(r, 120.0, h, margin, refine - 2 < 0 ? 0 : refine - 2, 0, false);
          EXPECT_LT(w.volume_error_bound, coarse.volume_error_bound);
        }
      }
    }
  }
}

TEST(Workspace, VolumeOfThePaperRobotAgreesWithMonteCarloAndAFinerGrid) {
  const RobotParams r;
  const double margin = 0.01;
  const WorkspaceResult w = run(r, 120.0, 0.03, margin, 2, 0, false);
  // Monte Carlo over the box with the closed form, its standard error from the binomial count.
  std::mt19937_64 rng(7);
  const auto uniform = [&](double lo, double hi) {
    return lo + (hi - lo) * static_cast<double>(rng() >> 11) * 0x1.0p-53;
  };
  const int n = 400000;
  int hits = 0;
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d q(uniform(w.box_min.x(), w.box_max.x()),
                            uniform(w.box_min.y(), w.box_max.y()),
                            uniform(w.box_min.z(), w.box_max.z()));
    if (closed_form(r, margin, q, 0.0).usable) ++hits;
  }
  const double p = static_cast<double>(hits) / n;
  const double v_mc = w.box_volume * p;
  const double sigma = w.box_volume * std::sqrt(p * (1.0 - p) / n);
  EXPECT_LE(std::abs(w.volume - v_mc), w.volume_error_bound + 5.0 * sigma)
      << "grid " << w.volume << " +- " << w.volume_error_bound << ", Monte Carlo " << v_mc
      << " +- " << sigma;
  EXPECT_LT(5.0 * sigma, 0.05 * v_mc);  // the Monte Carlo check has teeth
  // A grid four times finer: its enclosure lies within the coarse one's.
  const WorkspaceResult fine = run(r, 120.0, 0.0075, margin, 2, 0, false);
  EXPECT_GE(fine.volume_lower, w.volume_lower - 1e-12);
  EXPECT_LE(fine.volume_upper, w.volume_upper + 1e-12);
  EXPECT_LE(std::abs(fine.volume - w.volume), w.volume_error_bound + fine.volume_error_bound);
  EXPECT_LT(fine.volume_error_bound, w.volume_error_bound / 3.0);
}

TEST(Workspace, MeasuresAreTheirDefinitions) {
  RobotParams r;
  const double max_force = 120.0;
  const WorkspaceResult w = run(r, max_force, 0.06, 0.05, 0);
  ASSERT_GT(w.points.size(), 100u);
  const Model model(r);
  std::mt19937 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  int can_hold = 0, cannot_hold = 0;
  for (std::size_t n = 0; n < w.points.size(); n += 37) {
    const Eigen::Vector3d q = w.points.q[n];
    SCOPED_TRACE(testing::Message() << "q = " << q.transpose());
    DynamicsData d;
    Eigen::Vector3d F;
    // The holding force: inverse dynamics at rest.
    ASSERT_EQ(inverse_dynamics(model, q, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), d, F),
              KinematicsStatus::ok);
    EXPECT_LT((w.points.holding_force[n] - F).norm(), 1e-9 * (1.0 + F.norm()));
    // cond(M): the ratio of M's singular values (an SVD, not the eigen solver).
    Eigen::JacobiSVD<Eigen::Matrix3d> svd;
    svd.compute(d.terms.M);
    const Eigen::Vector3d sv = svd.singularValues();
    const double cond = sv(0) / sv(2);
    EXPECT_NEAR(w.points.mass_condition[n], cond, 1e-9 * cond);
    // The force capability alpha: every acceleration of norm alpha needs |F_i| <= max_force, and
    // some direction needs max_force exactly.
    const double alpha = w.points.force_capability[n];
    const Eigen::Vector3d K = F;
    if (alpha < 0.0) {
      // The actuators cannot even hold the platform there.
      EXPECT_GT(K.cwiseAbs().maxCoeff(), max_force);
      ++cannot_hold;
      continue;
    }
    EXPECT_LE(K.cwiseAbs().maxCoeff(), max_force);
    ++can_hold;
    double worst = 0.0;
    for (int k = 0; k < 2000; ++k) {
      const Eigen::Vector3d u = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
      const Eigen::Vector3d a = alpha * u;
      Eigen::Vector3d Fa;
      ASSERT_EQ(inverse_dynamics(model, q, Eigen::Vector3d::Zero(), a, d, Fa), KinematicsStatus::ok);
      worst = std::max(worst, Fa.cwiseAbs().maxCoeff());
    }
    EXPECT_LE(worst, max_force * (1.0 + 1e-9));
    // The direction of the binding row i: a = alpha sign(K_i) M_i / |M_i| gives |F_i| = max_force.
    double best = 0.0;
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector3d row = d.terms.M.row(i).transpose();
      const Eigen::Vector3d a = alpha * (K[i] >= 0.0 ? 1.0 : -1.0) * row.normalized();
      Eigen::Vector3d Fa;
      ASSERT_EQ(inverse_dynamics(model, q, Eigen::Vector3d::Zero(), a, d, Fa), KinematicsStatus::ok);
      best = std::max(best, Fa.cwiseAbs().maxCoeff());
    }
    EXPECT_NEAR(best, max_force, 1e-9 * max_force);
  }
  EXPECT_GT(can_hold, 10);
  EXPECT_GT(cannot_hold, 0);  // both signs were checked
  // Without a force limit the capability is unbounded.
  const WorkspaceResult unlimited = run(r, std::numeric_limits<double>::infinity(), 0.1, 0.05, 0);
  ASSERT_GT(unlimited.points.size(), 0u);
  EXPECT_TRUE(std::isinf(unlimited.points.force_capability.front()));
}

TEST(Workspace, ResultsDoNotDependOnTheThreadCount) {
  RobotParams r;
  r.stroke_min = Eigen::Vector3d(0.0, 0.0, 0.0);
  const WorkspaceResult one = run(r, 120.0, 0.03, 0.05, 2, 1);
  for (unsigned threads : {2u, 3u}) {
    const WorkspaceResult w = run(r, 120.0, 0.03, 0.05, 2, threads);
    EXPECT_EQ(w.volume, one.volume);
    EXPECT_EQ(w.volume_error_bound, one.volume_error_bound);
    EXPECT_EQ(w.usable_points, one.usable_points);
    EXPECT_EQ(w.boundary_leaves, one.boundary_leaves);
    EXPECT_EQ(w.min_measure.value, one.min_measure.value);
    EXPECT_EQ(w.min_measure.q, one.min_measure.q);
    EXPECT_EQ(w.max_mass_condition.q, one.max_mass_condition.q);
    EXPECT_EQ(w.points.q, one.points.q);
    EXPECT_EQ(w.points.mass_condition, one.points.mass_condition);
    EXPECT_EQ(w.points.force_capability, one.points.force_capability);
  }
}

TEST(Workspace, BadOptionsAreNamed) {
  const RobotParams r;
  const auto key_of = [&](double h, double margin, int refine) -> std::string {
    try {
      run(r, 120.0, h, margin, refine);
    } catch (const InputError& e) {
      return e.key() + ": " + e.what();
    }
    return "accepted";
  };
  EXPECT_EQ(key_of(0.0, 0.0, 1).rfind("resolution: --resolution = 0 m", 0), 0u);
  EXPECT_EQ(key_of(std::nan(""), 0.0, 1).rfind("resolution: ", 0), 0u);
  EXPECT_EQ(key_of(1e-5, 0.0, 1).rfind("resolution: --resolution = 1e-05 m: the grid would have", 0), 0u);
  EXPECT_EQ(key_of(0.1, 1.0, 1).rfind("margin: --margin = 1: must be in [0, 1)", 0), 0u);
  EXPECT_EQ(key_of(0.1, -0.1, 1).rfind("margin: ", 0), 0u);
  EXPECT_EQ(key_of(0.1, 0.0, 7).rfind("refine: --refine = 7", 0), 0u);
}

TEST(Workspace, CancelledBeforeItStarts) {
  std::atomic<bool> cancel{true};
  WorkspaceOptions o;
  o.resolution = 0.05;
  o.cancel = &cancel;
  EXPECT_TRUE(compute_workspace(RobotParams{}, 120.0, o).cancelled);
  cancel = false;
  EXPECT_FALSE(compute_workspace(RobotParams{}, 120.0, o).cancelled);
}

TEST(Workspace, ThePaperCircleLiesInsideAtTheSimulationsMargin) {
  const Scenario sc = paper_scenario();
  EXPECT_EQ(workspace_margin(sc, std::nullopt), sc.simulation.singularity_margin);
  EXPECT_EQ(workspace_margin(sc, 0.4), 0.4);
  const WorkspacePathCheck c = check_workspace_path(sc, workspace_margin(sc, std::nullopt), 50);
  EXPECT_TRUE(c.inside);
  EXPECT_EQ(c.samples.size(), 50u);
  // The circle's smallest measure, by the closed form over its points (1 ms apart).
  double smallest = 2.0;
  for (int k = 0; k <= 4000; ++k) {
    smallest = std::min(smallest, closed_form(sc.robot, 0.0, sc.trajectory.at(k * 1e-3).q, 0.0).min_measure);
  }
  EXPECT_NEAR(c.min_singularity_measure, smallest, 1e-6);
  // At a margin above it the path leaves the usable workspace, where the closed form says.
  const double margin = smallest + 0.02;
  const WorkspacePathCheck out = check_workspace_path(sc, margin, 2);
  EXPECT_FALSE(out.inside);
  EXPECT_FALSE(closed_form(sc.robot, margin, out.first_outside_point, 0.0).usable);
  const double before = out.first_outside_time - sc.simulation.dt;
  if (before >= 0.0) {
    EXPECT_TRUE(closed_form(sc.robot, margin, sc.trajectory.at(before).q, 0.0).usable);
  }
}

}  // namespace workspace_oracle
}  // namespace
}  // namespace cpmsim
