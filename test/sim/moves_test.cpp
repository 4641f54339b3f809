// Pick-and-place figures (sim/moves.hpp): the moves of each kind of trajectory, dwells, the
// figures of hand-built traces whose answers are known, and the pick-and-place scenario against
// the figures recomputed here from its trace.
#include "cpmsim/sim/moves.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>

#include <gtest/gtest.h>

#include "cpmsim/error.hpp"
#include "cpmsim/io/scenario.hpp"
#include "cpmsim/study/batch.hpp"
#include "support/constants.hpp"


namespace cpmsim {
namespace {

using test_constants::kInf;

WaypointTrajectory with_dwell() {
  // A -> B (0.3 s), dwell at B (0.2 s), B -> C (0.3 s), dwell at C (0.2 s).
  const Eigen::Vector3d A(0.5, 0.35, 0.3), B(0.35, 0.5, 0.35), C(0.5, 0.5, 0.3);
  return WaypointTrajectory({A, B, B, C, C}, {0.3, 0.2, 0.3, 0.2});
}

TEST(Moves, WaypointsOneMovePerSegmentDwellsApart) {
  const std::vector<Move> m = trajectory_moves(with_dwell());
  ASSERT_EQ(m.size(), 2u);
  EXPECT_DOUBLE_EQ(m[0].departure, 0.0);
  EXPECT_DOUBLE_EQ(m[0].arrival, 0.3);
  EXPECT_DOUBLE_EQ(m[0].rest_end, 0.5);  // through the dwell, to the next departure
  EXPECT_DOUBLE_EQ(m[1].departure, 0.5);
  EXPECT_DOUBLE_EQ(m[1].arrival, 0.8);
  EXPECT_EQ(m[1].rest_end, kInf);  // the last: to the run's end
}

TEST(Moves, OtherTrajectories) {
  EXPECT_TRUE(trajectory_moves(CircleTrajectory{}).empty());
  EXPECT_TRUE(trajectory_moves(FourierTrajectory{}).empty());  // periodic, though at rest
  LineTrajectory line;
  line.duration = 0.7;
  ASSERT_EQ(trajectory_moves(line).size(), 1u);
  EXPECT_DOUBLE_EQ(trajectory_moves(line)[0].arrival, 0.7);
  line.end = line.start;  // a line from a point to itself: a dwell
  EXPECT_TRUE(trajectory_moves(line).empty());
  // A spline is at rest at both ends: one move over its duration.
  const SplineTrajectory spline({Eigen::Vector3d(0.5, 0.35, 0.3), Eigen::Vector3d(0.4, 0.45, 0.32),
                                 Eigen::Vector3d(0.35, 0.5, 0.3)},
                                {0.4, 0.5});
  const std::vector<Move> s = trajectory_moves(spline);
  ASSERT_EQ(s.size(), 1u);
  EXPECT_DOUBLE_EQ(s[0].departure, 0.0);
  EXPECT_DOUBLE_EQ(s[0].arrival, 0.9);
}

// A trace at 100 Hz over [0, T] with |e(t)| = err(t) (on the x axis).
Trace error_trace(double T, const std::function<double(double)>& err) {
  Trace tr;
  const int n = static_cast<int>(std::lround(T * 100.0));
  for (int k = 0; k <= n; ++k) {
    const double t = k / 100.0;
    tr.t.push_back(t);
    tr.e.push_back(Eigen::Vector3d(err(t), 0.0, 0.0));
    for (auto* v : {&tr.q, &tr.qd, &tr.q_des, &tr.qd_des, &tr.edot, &tr.force, &tr.requested,
                    &tr.friction}) {
      v->push_back(Eigen::Vector3d::Zero());
    }
    tr.angles.push_back(PassiveAngles{});
    tr.saturated.push_back({false, false, false});
  }
  return tr;
}

TEST(Moves, FiguresOfAHandBuiltTrace) {
  // Move 1 (0 to 0.3 s): |e| = 1e-3 while moving, 4e-4 at the arrival, 2e-4 until 0.35 s, then
  // 5e-5, with one excursion to 3e-4 at 0.42 s (in the dwell, to 0.5 s): it settles at 0.43 s (the first
  // sample after its last exit), 0.13 s after the arrival. Move 2 (0.5 to 0.8 s): 2e-3 while
  // moving, 6e-5 from the arrival on: settled at once.
  const auto err = [](double t) {
    if (t < 0.3 - 1e-9) return 1e-3;
    if (t < 0.3 + 1e-9) return 4e-4;
    if (t < 0.35 - 1e-9) return 2e-4;
    if (std::abs(t - 0.42) < 1e-9) return 3e-4;
    if (t < 0.5 + 1e-9) return 5e-5;
    if (t < 0.8 - 1e-9) return 2e-3;
    return 6e-5;
  };
  const Trace tr = error_trace(1.0, err);
  const MoveReport r = measure_moves(tr, with_dwell(), 1e-4);
  ASSERT_EQ(r.moves.size(), 2u);
  const MoveMetrics& a = r.moves[0];
  EXPECT_DOUBLE_EQ(*a.arrival_error, 4e-4);
  EXPECT_NEAR(*a.settling_time, 0.13, 1e-12);
  EXPECT_DOUBLE_EQ(*a.max_error_moving, 1e-3);
  EXPECT_DOUBLE_EQ(*a.max_error_at_rest, 4e-4);
  const MoveMetrics& b = r.moves[1];
  EXPECT_DOUBLE_EQ(*b.arrival_error, 6e-5);
  EXPECT_EQ(*b.settling_time, 0.0);
  EXPECT_DOUBLE_EQ(*b.max_error_moving, 2e-3);
  EXPECT_DOUBLE_EQ(*b.max_error_at_rest, 6e-5);
  EXPECT_NEAR(*r.cycle_time, 0.8, 1e-12);  // the last move settled on arrival

  // A wider band: move 1 settles on arrival.
  EXPECT_EQ(*measure_moves(tr, with_dwell(), 5e-4).moves[0].settling_time, 0.0);
  // A narrower one: the last move never settles; no cycle time.
  const MoveReport narrow = measure_moves(tr, with_dwell(), 5e-5);
  EXPECT_FALSE(narrow.moves[1].settling_time.has_value());
  EXPECT_FALSE(narrow.cycle_time.has_value());
  EXPECT_TRUE(narrow.moves[1].arrival_error.has_value());
}

TEST(Moves, ARunThatStoppedEarly) {
  // The trace ends at 0.6 s: move 1 and its window are whole, move 2 never arrives.
  Trace tr = error_trace(0.6, [](double t) { return t < 0.3 ? 1e-3 : 1e-5; });
  tr.complete = false;
  const MoveReport r = measure_moves(tr, with_dwell(), 1e-4);
  ASSERT_EQ(r.moves.size(), 2u);
  EXPECT_EQ(*r.moves[0].settling_time, 0.0);
  EXPECT_FALSE(r.moves[1].arrival_error.has_value());
  EXPECT_FALSE(r.moves[1].settling_time.has_value());
  EXPECT_FALSE(r.cycle_time.has_value());
}

TEST(Moves, BadBand) {
  const Trace tr = error_trace(1.0, [](double) { return 0.0; });
  for (double band : {0.0, -1e-4, std::nan(""), kInf}) {
    try {
      measure_moves(tr, with_dwell(), band);
      ADD_FAILURE() << band;
    } catch (const InputError& e) {
      EXPECT_EQ(e.key(), "simulation.settle_band");
      EXPECT_NE(std::string(e.what()).find("> 0"), std::string::npos) << e.what();
    }
  }
}

TEST(Moves, PickAndPlaceAgreesWithItsTrace) {
  Scenario sc =
      load_scenario(std::filesystem::path(CPMSIM_SOURCE_DIR) / "scenarios" / "pick_and_place.toml");
  // The controller does not know the 2 kg tool: PD holds it m g / Kp = 2 x 9.81 / 40000 = 0.49 mm
  // low at rest, so the default band of 0.1 mm is never reached; 0.5 mm is (just).
  sc.simulation.settle_band = 5e-4;
  const SimulationResult res = simulate(job_from_scenario(sc));
  ASSERT_TRUE(res.status.ok());
  const Trace& tr = res.trace;
  const double band = sc.simulation.settle_band;
  const MoveReport r = measure_moves(tr, sc.trajectory, band);
  // Four moves of 0.35, 0.3, 0.35 and 0.25 s back to back.
  const double arrivals[] = {0.35, 0.65, 1.0, 1.25};
  ASSERT_EQ(r.moves.size(), 4u);
  const double end = tr.t.back();
  for (std::size_t j = 0; j < 4; ++j) {
    const double dep = j == 0 ? 0.0 : arrivals[j - 1];
    const double arr = arrivals[j];
    const double rest_end = j + 1 < 4 ? arr : end;  // no dwell: the next move departs on arrival
    double at = -1, moving = 0, rest = 0, last_out = -1;
    for (std::size_t k = 0; k < tr.size(); ++k) {
      const double t = tr.t[k], e = tr.e[k].norm();
      if (std::abs(t - arr) < 1e-9) at = e;
      if (t >= dep - 1e-9 && t <= arr + 1e-9) moving = std::max(moving, e);
      if (t >= arr - 1e-9 && t <= rest_end + 1e-9) {
        rest = std::max(rest, e);
        if (e > band) last_out = t;
      }
    }
    const MoveMetrics& m = r.moves[j];
    EXPECT_NEAR(m.move.arrival, arr, 1e-12);
    ASSERT_TRUE(m.arrival_error.has_value());
    EXPECT_DOUBLE_EQ(*m.arrival_error, at) << j;
    EXPECT_DOUBLE_EQ(*m.max_error_moving, moving) << j;
    EXPECT_DOUBLE_EQ(*m.max_error_at_rest, rest) << j;
    if (last_out < 0) {
      EXPECT_EQ(*m.settling_time, 0.0) << j;
    } else if (last_out >= rest_end - 1e-9) {
      EXPECT_FALSE(m.settling_time.has_value()) << j;
    } else {
      // Settled at the sample after the last one outside the band (1 kHz samples).
      ASSERT_TRUE(m.settling_time.has_value()) << j;
      EXPECT_NEAR(*m.settling_time, last_out + 1e-3 - arr, 1e-9) << j;
    }
  }
  // The sag itself: within 2% of m g / Kp on z at the end.
  EXPECT_NEAR(-tr.e.back().z(), 2.0 * 9.81 / 40000.0, 0.02 * 2.0 * 9.81 / 40000.0);
  // The last move settles in the 0.25 s at rest; the cycle ends then.
  ASSERT_TRUE(r.moves[3].settling_time.has_value());
  ASSERT_TRUE(r.cycle_time.has_value());
  EXPECT_NEAR(*r.cycle_time, 1.25 + *r.moves[3].settling_time, 1e-12);
  EXPECT_GT(*r.cycle_time, 1.25);
}

}  // namespace
}  // namespace cpmsim
