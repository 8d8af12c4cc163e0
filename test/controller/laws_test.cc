// The zones and tanh laws on their own: the slot's geometry, each law's target and distance, and
// its mode and caudal by distance. Expected numbers are worked by hand from the rules in
// controller.h (defaults: zones 0.1 / 1.0 m, follow 1.2..3 Hz, approach 3 Hz; tanh 3 Hz, 0.6 m).
#include <gtest/gtest.h>

#include <cmath>

#include "shoal/controller/laws.h"

namespace shoal::controller {
namespace {

constexpr double kTol = 1e-12;

// A leader 2 m straight ahead, heading away from us, its LED1 0.3 m below ours; the default
// slot is 0.2 m to its right: (2, 0.2).
SlotGeometry ahead(SlotDistance distance = SlotDistance::kHorizontal) {
  return slot_geometry(SlotParams{}, distance, Eigen::Vector2d(2.0, 0.0), 0.0, 0.3);
}

TEST(SlotGeometry, TheSlotLiesLateralMetresAsideOfTheLeaderAtAlpha) {
  const SlotGeometry g = ahead();
  EXPECT_NEAR(g.slot_m.x(), 2.0, kTol);
  EXPECT_NEAR(g.slot_m.y(), 0.2, kTol);
  EXPECT_NEAR(g.heading.x(), 1.0, kTol);
  EXPECT_NEAR(g.heading.y(), 0.0, kTol);
  EXPECT_NEAR(g.slot_distance_m, std::sqrt(4.04), kTol);
}

TEST(SlotGeometry, ThreeDimensionalDistanceAddsTheDepthDifference) {
  EXPECT_NEAR(ahead(SlotDistance::k3d).slot_distance_m, std::sqrt(4.04 + 0.09), kTol);
}

TEST(ZonesLaw, BeyondApproachItTargetsTheLeaderOrThePointInLine) {
  ZonesLaw law{ZonesParams{}, ApproachParams{}};
  EXPECT_NEAR(law.target_m(ahead()).x(), 2.0, kTol);  // target: leader
  EXPECT_NEAR(law.target_m(ahead()).y(), 0.0, kTol);
  law.approach.target = ApproachTarget::kInLine;  // 0.2 m behind the leader
  EXPECT_NEAR(law.target_m(ahead()).x(), 1.8, kTol);
  EXPECT_NEAR(law.target_m(ahead()).y(), 0.0, kTol);
  law.approach.target = ApproachTarget::kSlot;
  EXPECT_NEAR(law.target_m(ahead()).y(), 0.2, kTol);
  EXPECT_NEAR(law.distance_m(ahead()), std::sqrt(4.04), kTol);
}

TEST(ZonesLaw, WithinApproachItTargetsTheSlot) {
  const ZonesLaw law{ZonesParams{}, ApproachParams{}};
  const SlotGeometry g =
      slot_geometry(SlotParams{}, SlotDistance::kHorizontal, Eigen::Vector2d(0.5, 0.0), 0.0, 0.0);
  EXPECT_NEAR(law.target_m(g).x(), 0.5, kTol);
  EXPECT_NEAR(law.target_m(g).y(), 0.2, kTol);
}

TEST(ZonesLaw, ModeAndCaudalByZone) {
  ZonesLaw law{ZonesParams{}, ApproachParams{}};
  LawCommand c = law(2.0);
  EXPECT_EQ(c.mode, Mode::kApproach);
  EXPECT_TRUE(c.steer);
  EXPECT_NEAR(c.caudal_hz, 3.0, kTol);
  c = law(0.55);  // halfway through the follow zone: 1.2 + 0.5 * 1.8 Hz
  EXPECT_EQ(c.mode, Mode::kFollow);
  EXPECT_TRUE(c.steer);
  EXPECT_NEAR(c.caudal_hz, 2.1, kTol);
  c = law(0.05);
  EXPECT_EQ(c.mode, Mode::kDead);
  EXPECT_FALSE(c.steer);
  EXPECT_FALSE(c.pectorals_hz.has_value());
  law.zones.follow_law = FollowSpeed::kConstant;
  EXPECT_NEAR(law(0.55).caudal_hz, 1.2, kTol);
  law.zones.dead = DeadAction::kBackUp;
  ASSERT_TRUE(law(0.05).pectorals_hz.has_value());
  EXPECT_NEAR(*law(0.05).pectorals_hz, 1.0, kTol);
}

TEST(TanhLaw, CaudalIsMaxTimesTanhOfDistanceOverScale) {
  const TanhLaw law{TanhParams{}};
  const LawCommand c = law(0.6);
  EXPECT_EQ(c.mode, Mode::kTanh);
  EXPECT_TRUE(c.steer);
  EXPECT_NEAR(c.caudal_hz, 3.0 * (std::exp(2.0) - 1.0) / (std::exp(2.0) + 1.0), kTol);
  EXPECT_NEAR(law(0.0).caudal_hz, 0.0, kTol);
}

TEST(TanhLaw, AlwaysTargetsTheSlotAtTheSlotOrLeaderDistance) {
  TanhLaw law{TanhParams{}};
  EXPECT_NEAR(law.target_m(ahead()).y(), 0.2, kTol);
  EXPECT_NEAR(law.distance_m(ahead()), std::sqrt(4.04), kTol);
  law.tanh.distance = TanhDistance::kLeader;
  EXPECT_NEAR(law.target_m(ahead()).y(), 0.2, kTol);
  EXPECT_NEAR(law.distance_m(ahead()), 2.0, kTol);
}

}  // namespace
}  // namespace shoal::controller
