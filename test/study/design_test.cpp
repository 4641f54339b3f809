// The design search's pure parts: the knee of a front (design_knee) against values worked out by
// hand from its documented rule, and dominance. The search itself runs end to end in
// test/cli/design_cli_test.sh (its front checked pairwise, its members reproduced by other
// commands) and in design_report_browser_test.mjs.
#include "cpmsim/study/design.hpp"

#include <gtest/gtest.h>

namespace cpmsim {
namespace {
// Named, so that the helpers collide with none of the other files of the unity build.
namespace design_test {

DesignResult front_of(const std::vector<std::vector<double>>& objectives) {
  DesignResult r;
  for (std::size_t i = 0; i < objectives.size(); ++i) {
    r.front.push_back({{0.4 + 0.01 * static_cast<double>(i)}, true, 0.0, objectives[i]});
  }
  return r;
}

// The knee's index, 99 for none.
std::size_t knee(const DesignOptions& o, const DesignResult& r) { return design_knee(o, r).value_or(99); }

DesignOptions volume_force_condition() {
  DesignOptions o;
  o.vary = {{"robot.L1", 0.35, 0.65}};
  o.objectives = {DesignObjective::workspace_volume, DesignObjective::peak_force,
                  DesignObjective::mass_condition};
  return o;
}

// Normalised over the front (volume in [1.25, 1.5] maximised, force in [37.5, 38.25] and cond in
// [11, 12.5] minimised): member 0 is u = (0, 1, 1), |u| = 1.414; member 1 (1, 0, 0), 1; member 2
// (0.4, 0.4, 1/3), 0.657: the knee. Without member 2, member 1.
TEST(DesignKnee, NearestTheIdealPointOfTheNormalisedObjectives) {
  const DesignOptions o = volume_force_condition();
  EXPECT_EQ(knee(o, front_of({{1.5, 38.25, 12.5}, {1.25, 37.5, 11.0}, {1.4, 37.8, 11.5}})), 2u);
  EXPECT_EQ(knee(o, front_of({{1.5, 38.25, 12.5}, {1.25, 37.5, 11.0}})), 1u);
  // The sense matters: with the volume minimised instead (cond dropped), member 1 is best at
  // both, u = (0, 0).
  DesignOptions flipped = o;
  flipped.objectives = {DesignObjective::peak_force, DesignObjective::joint_force};
  EXPECT_EQ(knee(flipped, front_of({{38.25, 1.5}, {37.5, 1.25}})), 1u);
}

// An objective on which the members agree adds nothing; of equal distances the lowest index; an
// empty front has no knee; a single member is its own.
TEST(DesignKnee, TiesFlatObjectivesAndSmallFronts) {
  const DesignOptions o = volume_force_condition();
  // cond is 5 for all; the larger volume needs the larger force: members 0 and 2 are at (0, 1)
  // and (1, 0), distance 1, member 1 at (0.5, 0.5), 0.707; without member 1, a tie.
  EXPECT_EQ(knee(o, front_of({{2.0, 40.0, 5.0}, {1.5, 35.0, 5.0}, {1.0, 30.0, 5.0}})), 1u);
  EXPECT_EQ(knee(o, front_of({{2.0, 40.0, 5.0}, {1.0, 30.0, 5.0}})), 0u);
  EXPECT_EQ(knee(o, front_of({{1.0, 30.0, 5.0}, {2.0, 40.0, 5.0}})), 0u);
  EXPECT_EQ(knee(o, front_of({{1.0, 40.0, 5.0}})), 0u);
  EXPECT_FALSE(design_knee(o, DesignResult{}).has_value());
}

TEST(DesignDominates, BetterOnOneAndNoWorseOnAny) {
  const DesignOptions o = volume_force_condition();
  EXPECT_TRUE(design_dominates(o.objectives, {1.5, 37.0, 11.0}, {1.4, 37.0, 11.0}));
  EXPECT_FALSE(design_dominates(o.objectives, {1.5, 37.0, 11.0}, {1.5, 37.0, 11.0}));
  EXPECT_FALSE(design_dominates(o.objectives, {1.5, 38.0, 11.0}, {1.4, 37.0, 11.0}));
}

}  // namespace design_test
}  // namespace
}  // namespace cpmsim
