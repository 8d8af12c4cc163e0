// Decision tables of the control laws: every zone, the tanh law, the steering thresholds, depth
// by pitch, the lost-leader policy, the nearest-leader choice, the open-loop leader, clamping,
// determinism and the absence of allocation in step(). Expected numbers are worked by hand from
// the rules in controller.h (and BLUEBOT.md), not taken from the code's output.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <new>

#include "test_util.h"

// Counts every allocation in this test binary, to prove step() makes none. GCC, seeing the
// replaced operator delete's free() inlined against operator new, warns of a mismatch that is
// not one: both sides of the pair are replaced here.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
namespace {
std::atomic<long> g_allocations{0};
}
void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace shoal::controller {
namespace {

using testing::leader_for_slot;
using testing::observe;
using testing::polar;

constexpr double kTol = 1e-9;
constexpr int64_t kSecond = 1000000;

class Follower : public ::testing::Test {
 protected:
  Follower() { params_.role = Role::kFollower; }

  // One step seeing `o` at time t_s.
  FinCommand see(Controller& c, const LeaderObservation& o, double t_s = 0.0) {
    est_.utime = static_cast<int64_t>(t_s * kSecond);
    est_.seen = true;
    est_.leaders.assign(1, o);
    ControllerInputs in;
    in.utime = est_.utime;
    in.estimate = &est_;
    return c.step(in);
  }
  FinCommand see(const LeaderObservation& o) {
    Controller c(params_, robot_);
    FinCommand f = see(c, o);
    mode_ = c.mode();
    steer_ = c.steer();
    return f;
  }
  FinCommand nothing(Controller& c, double t_s) {
    ControllerInputs in;
    in.utime = static_cast<int64_t>(t_s * kSecond);
    return c.step(in);
  }
  FollowerParams& f() { return params_.follower; }

  BluebotModel robot_;
  ControllerParams params_;
  LeaderEstimate est_;
  Mode mode_ = Mode::kIdle;
  Steer steer_ = Steer::kNone;
};

void expect_fins(const FinCommand& got, double caudal, double left, double right, double dorsal) {
  EXPECT_NEAR(got.hz[kCaudal], caudal, kTol) << "caudal";
  EXPECT_NEAR(got.hz[kPectoralLeft], left, kTol) << "pectoral_left";
  EXPECT_NEAR(got.hz[kPectoralRight], right, kTol) << "pectoral_right";
  EXPECT_NEAR(got.hz[kDorsal], dorsal, kTol) << "dorsal";
}

// ---- zones ----------------------------------------------------------------------------------

TEST_F(Follower, FarFromTheSlotItApproachesTheLeaderAtFullSpeed) {
  // Slot 2 m ahead: leader at (2, -0.2), bearing atan2(-0.2, 2) = -5.711 deg: the right
  // pectoral at 5 + 5 * 5.711 / 180 Hz, caudal full (3 Hz) since |b| < 20 deg.
  const FinCommand c = see(leader_for_slot({2.0, 0.0}));
  EXPECT_EQ(mode_, Mode::kApproach);
  EXPECT_EQ(steer_, Steer::kTurn);
  const double b_deg = rad2deg(std::atan2(0.2, 2.0));
  expect_fins(c, 3.0, 0.0, 5.0 + 5.0 * b_deg / 180.0, 0.0);
}

TEST_F(Follower, ApproachInLineTargetsThePointBehindTheLeader) {
  f().approach.target = ApproachTarget::kInLine;
  f().approach.in_line_m = 0.2;
  Controller c(params_, robot_);
  see(c, leader_for_slot({2.0, 0.0}));
  EXPECT_EQ(c.mode(), Mode::kApproach);
  EXPECT_NEAR(c.target_m().x(), 1.8, kTol);
  EXPECT_NEAR(c.target_m().y(), -0.2, kTol);
}

TEST_F(Follower, FollowZoneSpeedFallsLinearlyFromOuterToInnerEdge) {
  // d = 0.55: u = (0.55 - 0.1) / 0.9 = 0.5, caudal = 1.2 + (3.0 - 1.2) * 0.5 = 2.1 Hz, dead ahead.
  FinCommand c = see(leader_for_slot({0.55, 0.0}));
  EXPECT_EQ(mode_, Mode::kFollow);
  EXPECT_EQ(steer_, Steer::kStraight);
  expect_fins(c, 2.1, 0.0, 0.0, 0.0);
  // Just inside the outer edge: close to 3 Hz; just outside the inner edge: close to 1.2 Hz.
  EXPECT_NEAR(see(leader_for_slot({0.999, 0.0})).hz[kCaudal], 1.2 + 1.8 * 0.899 / 0.9, kTol);
  EXPECT_NEAR(see(leader_for_slot({0.101, 0.0})).hz[kCaudal], 1.2 + 1.8 * 0.001 / 0.9, kTol);
}

TEST_F(Follower, FollowZoneConstantGainVariant) {
  f().zones.follow_law = FollowSpeed::kConstant;
  EXPECT_NEAR(see(leader_for_slot({0.55, 0.0})).hz[kCaudal], 1.2, kTol);
  EXPECT_NEAR(see(leader_for_slot({0.95, 0.0})).hz[kCaudal], 1.2, kTol);
}

TEST_F(Follower, DeadZoneStopsAllFinsButTheDorsal) {
  // Slot 5 cm ahead, leader 2 degrees below the wanted range: only the dorsal flaps.
  LeaderObservation o = leader_for_slot({0.05, 0.0});
  o.pitch_rad = deg2rad(2.0);
  const FinCommand c = see(o);
  EXPECT_EQ(mode_, Mode::kDead);
  expect_fins(c, 0.0, 0.0, 0.0, 0.6);
}

TEST_F(Follower, DeadZoneBackUpVariantRunsBothPectorals) {
  f().zones.dead = DeadAction::kBackUp;
  const FinCommand c = see(leader_for_slot({0.05, 0.0}));
  EXPECT_EQ(mode_, Mode::kDead);
  expect_fins(c, 0.0, 1.0, 1.0, 0.0);
}

TEST_F(Follower, SlotIsOnTheLeadersRightForPlusNinetyDegrees) {
  // Leader 1 m ahead heading +90 deg (toward +y): its right is -x, so the slot is (0.8, 0).
  Controller c(params_, robot_);
  see(c, observe({1.0, 0.0, 0.0}, deg2rad(90.0)));
  EXPECT_NEAR(c.target_m().x(), 0.8, kTol);
  EXPECT_NEAR(c.target_m().y(), 0.0, 1e-12);
  EXPECT_NEAR(c.zone_distance_m(), 0.8, kTol);
}

// ---- tanh -----------------------------------------------------------------------------------

TEST_F(Follower, TanhCaudalRisesSmoothlyWithDistance) {
  f().law = FollowLaw::kTanh;
  // caudal = 3 tanh(d / 0.6): d = 0.6 -> 3 tanh(1) = 2.28478; d = 0.05 -> 3 tanh(1/12) = 0.24944;
  // d = 3 -> 3 tanh(5) = 2.99973. No dead zone, no approach zone.
  FinCommand c = see(leader_for_slot({0.6, 0.0}));
  EXPECT_EQ(mode_, Mode::kTanh);
  EXPECT_NEAR(c.hz[kCaudal], 2.2847825, 1e-6);
  EXPECT_NEAR(see(leader_for_slot({0.05, 0.0})).hz[kCaudal], 0.2494229, 1e-6);
  EXPECT_EQ(mode_, Mode::kTanh);
  EXPECT_NEAR(see(leader_for_slot({3.0, 0.0})).hz[kCaudal], 2.9997276, 1e-6);
  EXPECT_EQ(mode_, Mode::kTanh);
}

// ---- steering -------------------------------------------------------------------------------

struct SteerRow {
  double bearing_deg;
  Steer steer;
  double caudal, left, right;
};

TEST_F(Follower, SteeringThresholds) {
  // In the follow zone at d = 0.55 (caudal drive 2.1 Hz). Pectoral on the far side at
  // 5 + 5 |b| / 180; caudal only while |b| < 20; beyond 155 a spot turn at 10 Hz.
  const SteerRow rows[] = {
      {0.0, Steer::kStraight, 2.1, 0.0, 0.0},
      {1.9, Steer::kStraight, 2.1, 0.0, 0.0},
      {-1.9, Steer::kStraight, 2.1, 0.0, 0.0},
      {10.0, Steer::kTurn, 2.1, 5.0 + 5.0 * 10.0 / 180.0, 0.0},
      {-10.0, Steer::kTurn, 2.1, 0.0, 5.0 + 5.0 * 10.0 / 180.0},
      {19.9, Steer::kTurn, 2.1, 5.0 + 5.0 * 19.9 / 180.0, 0.0},
      {20.1, Steer::kTurn, 0.0, 5.0 + 5.0 * 20.1 / 180.0, 0.0},
      {-90.0, Steer::kTurn, 0.0, 0.0, 7.5},
      {154.9, Steer::kTurn, 0.0, 5.0 + 5.0 * 154.9 / 180.0, 0.0},
      {156.0, Steer::kSpotTurn, 0.0, 10.0, 0.0},
      {-156.0, Steer::kSpotTurn, 0.0, 0.0, 10.0},
  };
  for (const SteerRow& r : rows) {
    SCOPED_TRACE(r.bearing_deg);
    const FinCommand c = see(leader_for_slot(polar(0.55, r.bearing_deg)));
    EXPECT_EQ(steer_, r.steer) << steer_name(steer_);
    expect_fins(c, r.caudal, r.left, r.right, 0.0);
  }
}

TEST_F(Follower, SpotTurnKeepsItsDirectionAcrossTheBack) {
  Controller c(params_, robot_);
  FinCommand a = see(c, leader_for_slot(polar(0.55, 170.0)), 0.0);
  FinCommand b = see(c, leader_for_slot(polar(0.55, -170.0)), 0.2);  // wrapped past 180
  EXPECT_EQ(c.steer(), Steer::kSpotTurn);
  EXPECT_NEAR(a.hz[kPectoralLeft], 10.0, kTol);
  EXPECT_NEAR(b.hz[kPectoralLeft], 10.0, kTol);
  EXPECT_NEAR(b.hz[kPectoralRight], 0.0, kTol);
}

TEST_F(Follower, RightKeepOtherSpotTurnLeavesTheRightPectoralAsItWas) {
  // The authors' simulator: a target behind sets the left pectoral at spot_turn_hz and leaves
  // the right one as the previous cycle set it. Slot at bearing -30 deg first: right pectoral
  // 5 + 10 * 30 / 155 Hz (gain 0.5 + |b| / 155); then behind: left 5 Hz, right unchanged.
  f().law = FollowLaw::kTanh;
  f().steering.damping_s = 0.0;
  f().steering.pectoral_min_hz = 5.0;
  f().steering.pectoral_max_hz = 15.0;
  f().steering.pectoral_full_rad = deg2rad(155.0);
  f().steering.spot_turn = SpotTurn::kRightKeepOther;
  f().steering.spot_turn_hz = 5.0;
  robot_.fins[kPectoralLeft].max_hz = robot_.fins[kPectoralRight].max_hz = 15.0;
  Controller c(params_, robot_);
  const Eigen::Vector2d side = polar(1.0, -30.0);
  FinCommand a = see(c, leader_for_slot(side), 0.0);
  EXPECT_NEAR(a.hz[kPectoralRight], 5.0 + 10.0 * 30.0 / 155.0, kTol);
  EXPECT_NEAR(a.hz[kCaudal], 0.0, kTol);  // |b| >= 20 deg: caudal off
  const FinCommand b = see(c, leader_for_slot(polar(1.0, 170.0)), 0.5);
  EXPECT_EQ(c.steer(), Steer::kSpotTurn);
  expect_fins(b, 0.0, 5.0, 5.0 + 10.0 * 30.0 / 155.0, 0.0);
  // A second spot turn keeps it again.
  const FinCommand d = see(c, leader_for_slot(polar(1.0, -170.0)), 1.0);
  expect_fins(d, 0.0, 5.0, 5.0 + 10.0 * 30.0 / 155.0, 0.0);
}

TEST_F(Follower, ApproachTowardTheSlotItselfAndThreeDimensionalSlotDistance) {
  // approach.target slot: beyond approach_m the target stays the slot. slot_distance 3d adds the
  // leader's depth offset: slot 0.9 m ahead with the leader 0.5 m deeper is sqrt(0.81 + 0.25) =
  // 1.03 m away, in the approach zone; horizontally it would be in the follow zone.
  f().approach.target = ApproachTarget::kSlot;
  f().slot_distance = SlotDistance::k3d;
  LeaderObservation o = leader_for_slot({0.9, 0.0});
  o.position_m.z() = 0.5;
  o.pitch_rad = pitch_of(o.position_m);
  Controller c(params_, robot_);
  see(c, o);
  EXPECT_EQ(c.mode(), Mode::kApproach);
  EXPECT_NEAR(c.zone_distance_m(), std::sqrt(0.81 + 0.25), kTol);
  EXPECT_NEAR(c.target_m().x(), 0.9, kTol);
  EXPECT_NEAR(c.target_m().y(), 0.0, kTol);
  f().slot_distance = SlotDistance::kHorizontal;
  Controller h(params_, robot_);
  see(h, o);
  EXPECT_EQ(h.mode(), Mode::kFollow);
}

TEST_F(Follower, TanhOnTheDistanceToTheLeaderVariant) {
  // Two-leader experiment: caudal = 3 tanh(|leader| / 0.6), the leader at (0.8, -0.2).
  f().law = FollowLaw::kTanh;
  f().tanh.distance = TanhDistance::kLeader;
  f().avoid.radius_m = 0.0;
  const FinCommand c = see(leader_for_slot({0.8, 0.0}));
  EXPECT_NEAR(c.hz[kCaudal], 3.0 * std::tanh(std::hypot(0.8, 0.2) / 0.6), kTol);
}

TEST_F(Follower, GoesRoundTheLeaderWhenTheWayToTheSlotPassesThroughIt) {
  // Leader 0.4 m dead ahead heading +x, slot 0.5 m ahead of it (alpha 0): the straight way runs
  // through the leader. From our hull centre (0.05 m ahead of LED1) its centre is 0.4 m ahead,
  // so the bearing is the tangent to the 0.15 m circle: asin(0.15 / 0.4) = 22.0 deg off, on
  // either side (the slot is dead ahead: the right by convention).
  f().law = FollowLaw::kTanh;
  f().slot.alpha_rad = 0.0;
  f().slot.lateral_m = 0.5;
  f().steering.damping_s = 0.0;
  f().avoid.slot_frac = 0.0;  // the radius alone (below: at least 0.7 of the slot's distance)
  Controller c(params_, robot_);
  see(c, observe({0.4, 0.0, 0.0}, 0.0));
  EXPECT_EQ(c.mode(), Mode::kAvoid);
  EXPECT_EQ(c.steer(), Steer::kTurn);
  const double off = rad2deg(std::asin(0.15 / 0.4));
  const FinCommand cmd = c.command();
  // |b| = 22 deg >= 20: caudal off; the far pectoral at 5 + 5 * 22.02 / 180 Hz.
  EXPECT_NEAR(cmd.hz[kCaudal], 0.0, kTol);
  EXPECT_NEAR(cmd.hz[kPectoralLeft] + cmd.hz[kPectoralRight], 5.0 + 5.0 * off / 180.0, kTol);
  // Slot off to the side (alpha 90): the way is clear, the plain tanh law.
  f().slot.alpha_rad = deg2rad(90.0);
  Controller d(params_, robot_);
  see(d, observe({0.4, 0.0, 0.0}, 0.0));
  EXPECT_EQ(d.mode(), Mode::kTanh);
  // A leader 0.2 m deeper is no obstacle.
  f().slot.alpha_rad = 0.0;
  Controller e(params_, robot_);
  see(e, observe({0.4, 0.0, 0.2}, 0.0));
  EXPECT_EQ(e.mode(), Mode::kTanh);
}

TEST_F(Follower, AvoidRadiusGrowsWithTheSlotDistance) {
  // slot_frac 0.7 of a 0.5 m slot: a 0.35 m circle, the tangent asin(0.35 / 0.4) = 61 deg off.
  f().law = FollowLaw::kTanh;
  f().slot.alpha_rad = 0.0;
  f().slot.lateral_m = 0.5;
  f().steering.damping_s = 0.0;
  f().avoid.slot_frac = 0.7;
  Controller c(params_, robot_);
  see(c, observe({0.4, 0.0, 0.0}, 0.0));
  EXPECT_EQ(c.mode(), Mode::kAvoid);
  const double off = rad2deg(std::asin(0.35 / 0.4));
  const FinCommand cmd = c.command();
  EXPECT_NEAR(cmd.hz[kPectoralLeft] + cmd.hz[kPectoralRight], 5.0 + 5.0 * off / 180.0, kTol);
  // A 0.2 m slot: 0.14 m, below the 0.15 m radius, which stays.
  f().slot.lateral_m = 0.2;
  Controller d(params_, robot_);
  see(d, observe({0.4, 0.0, 0.0}, 0.0));
  const double off2 = rad2deg(std::asin(0.15 / 0.4));
  const FinCommand cmd2 = d.command();
  EXPECT_NEAR(cmd2.hz[kPectoralLeft] + cmd2.hz[kPectoralRight], 5.0 + 5.0 * off2 / 180.0, kTol);
}

TEST_F(Follower, BesideTheLeaderSteersAwayFromItEvenToATargetAhead) {
  // Leader's LED1 at (-0.1, 0.1), heading +x: its hull centre is 0.141 m from ours, inside
  // escape_frac 0.8 of the 0.35 m circle. The slot 0.5 m ahead of it lies away from it; the way
  // there is pushed away: u - 2 (1 - 0.141 / 0.35) centre / |centre|, 17.6 deg to the left,
  // swimming at the law's speed (the leader is not ahead).
  f().law = FollowLaw::kTanh;
  f().slot.alpha_rad = 0.0;
  f().slot.lateral_m = 0.5;
  f().steering.damping_s = 0.0;
  Controller c(params_, robot_);
  see(c, observe({-0.1, 0.1, 0.0}, 0.0));
  EXPECT_EQ(c.mode(), Mode::kAvoid);
  const Eigen::Vector2d centre(-0.1, 0.1), to_slot(0.35, 0.1);
  const Eigen::Vector2d way =
      to_slot.normalized() - 2.0 * (1.0 - centre.norm() / 0.35) * centre.normalized();
  const double b = rad2deg(std::atan2(way.y(), way.x()));
  ASSERT_LT(b, -2.0);
  const FinCommand cmd = c.command();
  EXPECT_NEAR(cmd.hz[kPectoralRight], 5.0 + 5.0 * std::fabs(b) / 180.0, kTol);
  EXPECT_EQ(cmd.hz[kPectoralLeft], 0.0);
  // Swimming at the law's speed (not avoid.caudal_hz): 3 tanh(|slot| / 0.6), slot (0.4, 0.1).
  EXPECT_NEAR(cmd.hz[kCaudal], 3.0 * std::tanh(std::hypot(0.4, 0.1) / 0.6), kTol);
  // escape_frac 0: the way ahead is clear, the plain tanh law.
  f().avoid.escape_frac = 0.0;
  Controller d(params_, robot_);
  see(d, observe({-0.1, 0.1, 0.0}, 0.0));
  EXPECT_EQ(d.mode(), Mode::kTanh);
}

TEST_F(Follower, InvalidHeadingCanUseTheLastValidHeading) {
  // heading_invalid last: a leader seen broadside with heading 0 at t = 0, then without a heading:
  // the slot still comes from heading 0 until heading_hold_s has passed, then assume_away.
  f().reading.heading_invalid = HeadingInvalid::kLast;
  f().reading.heading_hold_s = 2.0;
  f().law = FollowLaw::kTanh;
  f().avoid.radius_m = 0.0;
  Controller c(params_, robot_);
  LeaderObservation o = observe({0.5, -0.5, 0.0}, 0.0);
  see(c, o, 0.0);
  o.heading_valid = false;
  see(c, o, 1.0);
  EXPECT_NEAR(c.target_m().x(), 0.5, kTol);   // slot = LED1 + 0.2 (cos 90, sin 90)
  EXPECT_NEAR(c.target_m().y(), -0.3, kTol);
  see(c, o, 3.5);
  const double away = std::atan2(-0.5, 0.5) + kPi / 2;  // heading = the bearing, slot 90 right
  EXPECT_NEAR(c.target_m().x(), 0.5 + 0.2 * std::cos(away), kTol);
  EXPECT_NEAR(c.target_m().y(), -0.5 + 0.2 * std::sin(away), kTol);
}

TEST_F(Follower, UncertainHeadingWithLed3UsesTheBestFit) {
  // heading_invalid best_fit: the vision marks the heading uncertain but reports a guess: the
  // slot comes from it. Without a guess (NaN): assume_away.
  f().reading.heading_invalid = HeadingInvalid::kBestFit;
  f().law = FollowLaw::kTanh;
  f().avoid.radius_m = 0.0;
  Controller c(params_, robot_);
  LeaderObservation o = observe({0.5, -0.5, 0.0}, 0.0);
  o.heading_valid = false;
  see(c, o, 0.0);
  EXPECT_NEAR(c.target_m().x(), 0.5, kTol);  // slot = LED1 + 0.2 (cos 90, sin 90)
  EXPECT_NEAR(c.target_m().y(), -0.3, kTol);
  const double guess = o.heading_rad;
  o.heading_rad = std::numeric_limits<double>::quiet_NaN();
  see(c, o, 0.5);
  const double away = std::atan2(-0.5, 0.5) + kPi / 2;
  EXPECT_NEAR(c.target_m().x(), 0.5 + 0.2 * std::cos(away), kTol);
  EXPECT_NEAR(c.target_m().y(), -0.5 + 0.2 * std::sin(away), kTol);
  // assume_away ignores the uncertain heading even with LED3.
  f().reading.heading_invalid = HeadingInvalid::kAssumeAway;
  Controller d(params_, robot_);
  o.heading_rad = guess;
  see(d, o, 0.0);
  EXPECT_NEAR(d.target_m().x(), 0.5 + 0.2 * std::cos(away), kTol);
}

TEST_F(Follower, AHeadingGuessTakesTheMirrorNearerTheLastMeasuredHeading) {
  // A leader 0.5 m straight ahead, measured coming toward us (heading 180 deg) at t = 0. At
  // t = 1 s the vision only guesses, 0.2 rad (LED3 aside as for a leader swimming away). Its
  // mirror about the line of sight, 2 * 0 + pi - 0.2, is nearer the measured 180 deg: the slot
  // (alpha 0, 0.5 m: ahead of the leader) comes from the mirror, between us and the leader.
  f().reading.heading_invalid = HeadingInvalid::kBestFit;
  f().law = FollowLaw::kTanh;
  f().slot.alpha_rad = 0.0;
  f().slot.lateral_m = 0.5;
  f().avoid.radius_m = 0.0;
  f().reading.heading_hold_s = 5.0;
  Controller c(params_, robot_);
  LeaderObservation o = observe({0.5, 0.0, 0.0}, kPi);
  see(c, o, 0.0);
  o.heading_valid = false;
  o.heading_rad = 0.2;
  see(c, o, 1.0);
  EXPECT_NEAR(c.target_m().x(), 0.5 - 0.5 * std::cos(0.2), kTol);
  EXPECT_NEAR(c.target_m().y(), 0.5 * std::sin(0.2), kTol);
  EXPECT_EQ(c.stats().heading_mirrored, 1u);
  // Once the measured heading is older than heading_hold_s, the guess as it is: beyond the leader.
  see(c, o, 6.5);
  EXPECT_NEAR(c.target_m().x(), 0.5 + 0.5 * std::cos(0.2), kTol);
  EXPECT_NEAR(c.target_m().y(), 0.5 * std::sin(0.2), kTol);
  // A guess already nearer the measured heading stays.
  Controller d(params_, robot_);
  see(d, observe({0.5, 0.0, 0.0}, 0.1), 0.0);
  see(d, o, 1.0);
  EXPECT_NEAR(d.target_m().x(), 0.5 + 0.5 * std::cos(0.2), kTol);
  EXPECT_EQ(d.stats().heading_mirrored, 0u);
  // heading_resolve none: the guess as it is, whatever was measured.
  f().reading.heading_resolve = HeadingResolve::kNone;
  Controller e(params_, robot_);
  see(e, observe({0.5, 0.0, 0.0}, kPi), 0.0);
  see(e, o, 1.0);
  EXPECT_NEAR(e.target_m().x(), 0.5 + 0.5 * std::cos(0.2), kTol);
  EXPECT_EQ(e.stats().heading_mirrored, 0u);
}

TEST_F(Follower, SearchToAFixedSideHoldingTheDorsal) {
  // The two-leader experiment's lost rule: at once (hold_s 0) caudal 0.3, left pectoral 1 Hz (a
  // right turn whatever side the leader was last seen on), the dorsal as it was.
  f().lost.hold_s = 0.0;
  f().lost.search_side = SearchSide::kRight;
  f().lost.search_dorsal = SearchDorsal::kHold;
  f().lost.search_caudal_hz = 0.3;
  f().lost.search_pectoral_hz = 1.0;
  Controller c(params_, robot_);
  // Seen below and to the left: dorsal on (0.6 Hz), then lost.
  see(c, observe({0.5, -0.5, 0.1}, 0.0), 0.0);
  ASSERT_NEAR(c.command().hz[kDorsal], 0.6, kTol);
  const FinCommand lost = nothing(c, 0.5);
  EXPECT_EQ(c.mode(), Mode::kSearch);
  expect_fins(lost, 0.3, 1.0, 0.0, 0.6);
}

TEST_F(Follower, SteeringIsDampedByTheRateOfTheLeadersRelativeHeading) {
  // The slot at +10 deg both times, but the leader's relative heading drops 0.1 rad in 0.2 s:
  // the follower turns right at 0.5 rad/s. Damped bearing 10 deg - 1 s * 0.5 rad/s = -18.65 deg:
  // counter-steer with the right pectoral, caudal kept (|b| < 20).
  Controller c(params_, robot_);
  auto slot_at = [](const Eigen::Vector2d& slot, double h) {
    const Eigen::Vector2d l = slot - 0.2 * Eigen::Vector2d(std::cos(h + kPi / 2), std::sin(h + kPi / 2));
    return observe({l.x(), l.y(), 0.0}, h);
  };
  see(c, slot_at(polar(0.55, 10.0), 0.0), 0.0);
  const FinCommand out = see(c, slot_at(polar(0.55, 10.0), -0.1), 0.2);
  const double b_deg = 10.0 - rad2deg(0.5);
  expect_fins(out, 2.1, 0.0, 5.0 + 5.0 * std::fabs(b_deg) / 180.0, 0.0);
  // Without damping (the paper's rule): the left pectoral, toward the slot.
  f().steering.damping_s = 0.0;
  Controller plain(params_, robot_);
  see(plain, slot_at(polar(0.55, 10.0), 0.0), 0.0);
  EXPECT_NEAR(see(plain, slot_at(polar(0.55, 10.0), -0.1), 0.2).hz[kPectoralLeft],
              5.0 + 5.0 * 10.0 / 180.0, kTol);
}

// ---- depth ----------------------------------------------------------------------------------

struct PitchRow {
  double pitch_deg;
  double dorsal;
};

TEST_F(Follower, DorsalHoldsThePitchInsideItsRange) {
  // Range [-1, 1]: leader lower than wanted (pitch > 1) -> dive; otherwise off.
  for (const PitchRow& r : {PitchRow{2.0, 0.6}, PitchRow{1.01, 0.6}, PitchRow{0.5, 0.0},
                            PitchRow{-0.5, 0.0}, PitchRow{-3.0, 0.0}}) {
    LeaderObservation o = leader_for_slot({0.55, 0.0});
    o.pitch_rad = deg2rad(r.pitch_deg);
    EXPECT_NEAR(see(o).hz[kDorsal], r.dorsal, kTol) << r.pitch_deg;
  }
  // Section 4.2, follower deeper: range [-45, -40].
  f().depth.pitch_lo_rad = deg2rad(-45.0);
  f().depth.pitch_hi_rad = deg2rad(-40.0);
  for (const PitchRow& r : {PitchRow{-30.0, 0.6}, PitchRow{-42.0, 0.0}, PitchRow{-50.0, 0.0}}) {
    LeaderObservation o = leader_for_slot({0.55, 0.0});
    o.pitch_rad = deg2rad(r.pitch_deg);
    EXPECT_NEAR(see(o).hz[kDorsal], r.dorsal, kTol) << r.pitch_deg;
  }
}

TEST_F(Follower, DorsalHoldVariantKeepsItsStateInsideTheRange) {
  f().depth.in_range = InRange::kHold;
  Controller c(params_, robot_);
  LeaderObservation o = leader_for_slot({0.55, 0.0});
  const double pitches[] = {2.0, 0.0, -0.9, -2.0, 0.0};
  const double dorsal[] = {0.6, 0.6, 0.6, 0.0, 0.0};
  for (int i = 0; i < 5; ++i) {
    o.pitch_rad = deg2rad(pitches[i]);
    EXPECT_NEAR(see(c, o, 0.2 * i).hz[kDorsal], dorsal[i], kTol) << i;
  }
}

// ---- lost leader ----------------------------------------------------------------------------

TEST_F(Follower, LostLeaderHoldsTheLastCommandThenSearches) {
  f().lost.search_dorsal_hz = 0.3;  // the neutral-buoyancy default of load_controller_params
  Controller c(params_, robot_);
  // Seen at t = 1 s: slot 0.55 m away at +10 deg -> left pectoral, caudal 2.1.
  LeaderObservation o = leader_for_slot(polar(0.55, 10.0));
  o.pitch_rad = deg2rad(3.0);
  const FinCommand seen = see(c, o, 1.0);
  for (double t : {1.2, 2.0, 2.99}) {
    EXPECT_EQ(nothing(c, t), seen) << t;
    EXPECT_EQ(c.mode(), Mode::kHold);
  }
  // hold_s = 2 has passed: search by turning toward the side it was last seen (right: left
  // pectoral) at 5 Hz, caudal off, dorsal at the frequency that cancels the buoyancy.
  expect_fins(nothing(c, 3.01), 0.0, 5.0, 0.0, 0.3);
  EXPECT_EQ(c.mode(), Mode::kSearch);
  EXPECT_EQ(c.stats().lost_cycles, 4u);
  // Seen again: back to following at once.
  see(c, o, 4.0);
  EXPECT_EQ(c.mode(), Mode::kFollow);
}

TEST_F(Follower, SearchStopVariantAndNeverSeenStart) {
  f().lost.search = SearchAction::kStop;
  Controller c(params_, robot_);
  expect_fins(nothing(c, 10.0), 0.0, 0.0, 0.0, 0.0);  // first step: hold the zero command
  EXPECT_EQ(c.mode(), Mode::kHold);
  expect_fins(nothing(c, 12.5), 0.0, 0.0, 0.0, 0.0);
  EXPECT_EQ(c.mode(), Mode::kSearch);
}

TEST_F(Follower, UnseenStaleOrNonFiniteEstimatesUseTheLostPolicy) {
  f().lost.hold_s = 0.0;  // straight to the search, so the lost policy is visible in the output
  Controller c(params_, robot_);
  ControllerInputs in;
  LeaderEstimate e;
  in.estimate = &e;
  // Seen flag false.
  e.seen = false;
  c.step(in);
  EXPECT_EQ(c.mode(), Mode::kSearch);
  // Stale: the images are 1.5 s older than the inputs (stale_s = 1).
  e.seen = true;
  e.leaders.assign(1, leader_for_slot({0.55, 0.0}));
  e.utime = 0;
  in.utime = 1500000;
  c.step(in);
  EXPECT_EQ(c.mode(), Mode::kSearch);
  // NaN anywhere the controller would use it.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  e.utime = in.utime;
  for (int field = 0; field < 4; ++field) {
    LeaderObservation o = leader_for_slot({0.55, 0.0});
    if (field == 0) o.bearing_rad = nan;
    if (field == 1) o.pitch_rad = nan;
    if (field == 2) o.position_m.x() = nan;
    if (field == 3) o.heading_rad = std::numeric_limits<double>::infinity();
    e.leaders.assign(1, o);
    const FinCommand& out = c.step(in);
    EXPECT_EQ(c.mode(), Mode::kSearch) << field;
    for (double hz : out.hz) EXPECT_TRUE(std::isfinite(hz));
  }
}

TEST_F(Follower, InvalidHeadingAssumesTheLeaderSwimsAway) {
  // Leader 0.7 m dead ahead, no heading: taken as heading away (0), so the slot 90 deg to its
  // right at 0.2 m is (0.7, 0.2): zone distance hypot(0.7, 0.2), bearing atan2(0.2, 0.7).
  LeaderObservation o = observe({0.7, 0.0, 0.0}, 0.0);
  o.heading_valid = false;
  const double d = std::hypot(0.7, 0.2), b = rad2deg(std::atan2(0.2, 0.7));
  expect_fins(see(o), 1.2 + 1.8 * (d - 0.1) / 0.9, 5.0 + 5.0 * b / 180.0, 0.0, 0.0);
  EXPECT_EQ(mode_, Mode::kFollow);
}

TEST_F(Follower, InvalidHeadingStandsOffAtTheLateralDistance) {
  f().reading.heading_invalid = HeadingInvalid::kStandoff;
  // Leader 0.7 m ahead, no heading: zone distance 0.7 - 0.2 = 0.5, caudal 1.2 + 1.8 * 0.4 / 0.9.
  LeaderObservation o = observe({0.7, 0.0, 0.0}, 0.0);
  o.heading_valid = false;
  EXPECT_NEAR(see(o).hz[kCaudal], 2.0, kTol);
  EXPECT_EQ(mode_, Mode::kFollow);
  o = observe({0.25, 0.0, 0.0}, 0.0);
  o.heading_valid = false;
  see(o);
  EXPECT_EQ(mode_, Mode::kDead);
  f().reading.heading_invalid = HeadingInvalid::kLost;
  see(o);
  EXPECT_EQ(mode_, Mode::kHold);
}

TEST_F(Follower, InvalidDistanceSteersAtTheBearing) {
  f().reading.distance_invalid = DistanceInvalid::kBearing;
  LeaderObservation o = observe({0.0, 0.0, 0.0}, 0.0);
  o.distance_valid = false;
  o.heading_valid = false;
  o.bearing_rad = deg2rad(30.0);
  o.pitch_rad = 0.0;
  // |b| = 30 >= 20: left pectoral 5 + 5 * 30 / 180, caudal off.
  expect_fins(see(o), 0.0, 5.0 + 5.0 * 30.0 / 180.0, 0.0, 0.0);
  EXPECT_EQ(mode_, Mode::kBearingOnly);
  o.bearing_rad = deg2rad(-1.0);
  expect_fins(see(o), 1.2, 0.0, 0.0, 0.0);
  f().reading.distance_invalid = DistanceInvalid::kLost;
  see(o);
  EXPECT_EQ(mode_, Mode::kHold);
}

TEST_F(Follower, InvalidDistanceApproximateUsesTheReportedRange) {
  // The default: the range the vision marked uncertain is used as if valid. Leader at (0.6, -0.4)
  // heading +x, slot 0.2 m to its right: the tanh law on the slot (0.6, -0.2).
  f().law = FollowLaw::kTanh;
  LeaderObservation o = observe({0.6, -0.4, 0.0}, 0.0);
  o.distance_valid = false;
  Controller c(params_, robot_);
  see(c, o);
  EXPECT_EQ(c.mode(), Mode::kTanh);
  EXPECT_NEAR(c.target_m().x(), 0.6, kTol);
  EXPECT_NEAR(c.target_m().y(), -0.2, kTol);
  // A range that is not a number is not used: the bearing policy's fallback.
  o.distance_m = std::numeric_limits<double>::quiet_NaN();
  Controller d(params_, robot_);
  see(d, o);
  EXPECT_EQ(d.mode(), Mode::kBearingOnly);
}

TEST_F(Follower, NoCaudalWhileTheLeaderIsCloseAhead) {
  // Trailing in line 0.2 m behind LED1 to LED1 (hull centres 0.2 m apart, inside front_m 0.25,
  // dead ahead) with the slot 0.5 m beyond the leader's side: whatever the law asks, the caudal
  // stays off. At 0.3 m it is on again.
  f().law = FollowLaw::kTanh;
  f().avoid.radius_m = 0.0;
  f().slot.alpha_rad = deg2rad(-90.0);
  f().slot.lateral_m = 0.5;
  f().steering.damping_s = 0.0;
  Controller c(params_, robot_);
  see(c, observe({0.2, 0.0, 0.0}, 0.0));
  EXPECT_EQ(c.command().hz[kCaudal], 0.0);
  // The slot at (0.2, -0.5) is 68 deg left: the right pectoral turns, as the law says.
  EXPECT_GT(c.command().hz[kPectoralRight], 5.0);
  f().slot.alpha_rad = 0.0;
  Controller e(params_, robot_);
  see(e, observe({0.3, 0.0, 0.0}, 0.0));  // way blocked only for the avoid rule (off here)
  EXPECT_NEAR(e.command().hz[kCaudal], 3.0 * std::tanh(0.8 / 0.6), kTol);
}

// ---- several leaders ------------------------------------------------------------------------

TEST_F(Follower, FollowsTheNearestUsableLeader) {
  f().reading.distance_invalid = DistanceInvalid::kBearing;
  Controller c(params_, robot_);
  LeaderEstimate e;
  e.seen = true;
  LeaderObservation no_range = observe({0.3, 0.0, 0.0}, 0.0);
  no_range.distance_valid = false;
  LeaderObservation far = observe({1.5, 0.3, 0.0}, 0.0);
  LeaderObservation near = observe({0.6, -0.4, 0.0}, 0.5);
  LeaderObservation broken = observe({0.2, 0.0, 0.0}, 0.0);
  broken.position_m.y() = std::numeric_limits<double>::quiet_NaN();
  e.leaders = {no_range, far, broken, near};  // deliberately not sorted
  ControllerInputs in;
  in.estimate = &e;
  c.step(in);
  EXPECT_EQ(c.followed_index(), 3);
  // Without the near one, the far one (a range beats no range).
  e.leaders = {no_range, far};
  c.step(in);
  EXPECT_EQ(c.followed_index(), 1);
  e.leaders = {no_range};
  c.step(in);
  EXPECT_EQ(c.followed_index(), 0);
  EXPECT_EQ(c.mode(), Mode::kBearingOnly);
}

// ---- outputs --------------------------------------------------------------------------------

TEST_F(Follower, OutputsAreClampedToTheHardwareRange) {
  f().approach.caudal_hz = 7.0;  // beyond the caudal's 3 Hz (load_controller_params refuses it)
  f().steering.pectoral_min_hz = -1.0;
  Controller c(params_, robot_);
  FinCommand out = see(c, leader_for_slot(polar(2.0, 0.0)));
  EXPECT_NEAR(out.hz[kCaudal], 3.0, kTol);
  out = see(c, leader_for_slot(polar(0.5, 10.0)), 0.2);
  EXPECT_GE(out.hz[kPectoralLeft], 0.0);
  EXPECT_GE(c.stats().clamps, 1u);
}

// ---- leader ---------------------------------------------------------------------------------

TEST(Leader, StraightHoldsDepthWithABangBangDorsal) {
  BluebotModel robot;
  ControllerParams p;
  p.role = Role::kLeader;
  p.leader.depth_m = 0.5;  // band 0.02: dive below 0.49, rise beyond 0.51
  Controller c(p, robot);
  ControllerInputs in;
  expect_fins(c.step(in), 1.2, 0.0, 0.0, 0.0);  // no reading yet: float
  EXPECT_EQ(c.mode(), Mode::kLeader);
  in.has_depth = true;
  const double depths[] = {0.30, 0.505, 0.52, 0.495, 0.48};
  const double dorsal[] = {0.6, 0.6, 0.0, 0.0, 0.6};
  for (int i = 0; i < 5; ++i) {
    in.depth_m = depths[i];
    EXPECT_NEAR(c.step(in).hz[kDorsal], dorsal[i], kTol) << depths[i];
  }
}

TEST(Leader, WithoutATargetDepthItHoldsTheFirstReading) {
  BluebotModel robot;
  ControllerParams p;
  p.role = Role::kLeader;
  Controller c(p, robot);
  ControllerInputs in;
  in.has_depth = true;
  in.depth_m = 0.40;
  EXPECT_NEAR(c.step(in).hz[kDorsal], 0.0, kTol);
  in.depth_m = 0.38;
  EXPECT_NEAR(c.step(in).hz[kDorsal], 0.6, kTol);
}

TEST(Leader, ScriptChangesFinsAtTheirTimes) {
  BluebotModel robot;
  ControllerParams p;
  p.role = Role::kLeader;
  ScriptEntry turn;
  turn.at_s = 60.0;
  turn.pectoral_left_hz = 5.0;
  ScriptEntry back;
  back.at_s = 65.0;
  back.pectoral_left_hz = 0.0;
  back.caudal_hz = 2.0;
  p.leader.script = {turn, back};
  Controller c(p, robot);
  ControllerInputs in;
  in.utime = 59999999;
  expect_fins(c.step(in), 1.2, 0.0, 0.0, 0.0);
  in.utime = 60 * kSecond;
  expect_fins(c.step(in), 1.2, 5.0, 0.0, 0.0);
  in.utime = 70 * kSecond;
  expect_fins(c.step(in), 2.0, 0.0, 0.0, 0.0);
  // On hardware the origin is the first input.
  Controller h(p, robot);
  h.set_time_origin(1700000000LL * kSecond);
  in.utime = 1700000000LL * kSecond + 61 * kSecond;
  EXPECT_NEAR(h.step(in).hz[kPectoralLeft], 5.0, kTol);
}

// ---- determinism and allocation -------------------------------------------------------------

// A varied input sequence: seen, unseen, several leaders, NaN, depth.
void drive(Controller& c, int cycles, FinCommand* sum) {
  static LeaderEstimate e;
  e.seen = true;
  e.leaders.reserve(4);
  for (int k = 0; k < cycles; ++k) {
    const double a = 0.37 * k;
    e.utime = 200000LL * k;
    e.leaders.resize(static_cast<size_t>(k % 4));
    for (size_t i = 0; i < e.leaders.size(); ++i) {
      e.leaders[i] = observe({1.5 * std::cos(a + i), 1.2 * std::sin(0.7 * a), 0.1 * std::sin(a)},
                             std::sin(a * 1.3) * 3.0);
      if (k % 7 == 0) e.leaders[i].heading_valid = false;
      if (k % 11 == 0) e.leaders[i].distance_m = std::numeric_limits<double>::quiet_NaN();
    }
    ControllerInputs in;
    in.utime = e.utime;
    in.estimate = (k % 5 == 3) ? nullptr : &e;
    in.has_depth = true;
    in.depth_m = 0.3 + 0.01 * std::sin(a);
    const FinCommand& out = c.step(in);
    for (int i = 0; i < kNumFins; ++i) sum->hz[i] += out.hz[i] * (k + 1);
  }
}

TEST(Controller, StepIsDeterministic) {
  BluebotModel robot;
  ControllerParams p;
  Controller a(p, robot), b(p, robot);
  FinCommand sa, sb;
  drive(a, 2000, &sa);
  drive(b, 2000, &sb);
  EXPECT_EQ(sa, sb);  // bit for bit
  EXPECT_EQ(a.stats().lost_cycles, b.stats().lost_cycles);
}

TEST(Controller, StepAllocatesNothing) {
  BluebotModel robot;
  for (Role role : {Role::kFollower, Role::kLeader}) {
    ControllerParams p;
    p.role = role;
    p.leader.script.resize(3);
    p.leader.script[1].at_s = 100.0;
    p.leader.script[2].at_s = 200.0;
    Controller c(p, robot);
    FinCommand sum;
    drive(c, 10, &sum);  // warm up the estimate's storage
    const long before = g_allocations.load();
    drive(c, 5000, &sum);
    EXPECT_EQ(g_allocations.load() - before, 0) << (role == Role::kLeader ? "leader" : "follower");
  }
}

}  // namespace
}  // namespace shoal::controller
