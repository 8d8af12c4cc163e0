// Pairing of depth readings and leader estimates into control cycles (the shell's lockstep).
#include <gtest/gtest.h>

#include <limits>

#include "shoal/controller/lockstep.h"

namespace shoal::controller {
namespace {

TEST(InputPairer, LeaderStepsOnEveryDepthOncePerTick) {
  InputPairer p(/*follower=*/false, 1.0);
  Cycle c;
  ASSERT_TRUE(p.on_depth(200000, 1, 0.3, 0.0, &c));
  EXPECT_EQ(c.tick, 1);
  EXPECT_EQ(c.utime, 200000);
  EXPECT_FALSE(c.with_estimate);
  EXPECT_TRUE(c.has_depth);
  EXPECT_EQ(c.depth_m, 0.3);
  EXPECT_FALSE(p.on_depth(200000, 1, 0.3, 0.0, &c));  // duplicate
  EXPECT_EQ(p.dropped(), 1u);
  EXPECT_FALSE(p.on_wall(5.0, &c));  // a leader never times out
}

TEST(InputPairer, FollowerWaitsForTheDepthAndTheEstimateOfTheSameTick) {
  InputPairer p(true, 1.0);
  Cycle c;
  EXPECT_FALSE(p.on_depth(0, 0, 0.3, 0.0, &c));
  EXPECT_FALSE(p.on_wall(0.5, &c));
  ASSERT_TRUE(p.on_estimate(0, 0, 0.6, &c));
  EXPECT_EQ(c.tick, 0);
  EXPECT_TRUE(c.with_estimate);
  // The estimate first, then the depth.
  EXPECT_FALSE(p.on_estimate(200000, 1, 0.7, &c));
  ASSERT_TRUE(p.on_depth(200000, 1, 0.31, 0.8, &c));
  EXPECT_EQ(c.tick, 1);
  EXPECT_TRUE(c.with_estimate);
  EXPECT_EQ(c.depth_m, 0.31);
  EXPECT_EQ(p.last_tick(), 1);
}

TEST(InputPairer, MissingEstimateTimesOutIntoALostCycle) {
  InputPairer p(true, 1.0);
  Cycle c;
  EXPECT_EQ(p.next_timeout_s(), std::numeric_limits<double>::infinity());
  EXPECT_FALSE(p.on_depth(400000, 2, 0.3, 10.0, &c));
  EXPECT_EQ(p.next_timeout_s(), 11.0);  // what the shell sleeps until, messages aside
  EXPECT_FALSE(p.on_wall(10.9, &c));
  ASSERT_TRUE(p.on_wall(11.1, &c));
  EXPECT_EQ(p.next_timeout_s(), std::numeric_limits<double>::infinity());
  EXPECT_EQ(c.tick, 2);
  EXPECT_EQ(c.utime, 400000);
  EXPECT_FALSE(c.with_estimate);
  EXPECT_EQ(p.timeouts(), 1u);
  EXPECT_FALSE(p.on_estimate(400000, 2, 11.2, &c));  // too late: answered already
  EXPECT_EQ(p.dropped(), 1u);
  EXPECT_FALSE(p.on_wall(20.0, &c));  // nothing pending
}

TEST(InputPairer, WaitingIsADepthWithoutItsEstimate) {
  InputPairer p(true, 1.0);
  Cycle c;
  EXPECT_FALSE(p.waiting());
  EXPECT_FALSE(p.on_estimate(0, 0, 0.0, &c));  // an estimate alone: its depth came first or never
  EXPECT_FALSE(p.waiting());
  ASSERT_TRUE(p.on_depth(0, 0, 0.3, 0.1, &c));
  EXPECT_FALSE(p.waiting());
  EXPECT_FALSE(p.on_depth(200000, 1, 0.3, 0.2, &c));
  EXPECT_TRUE(p.waiting());
  ASSERT_TRUE(p.on_estimate(200000, 1, 0.3, &c));
  EXPECT_FALSE(p.waiting());
  EXPECT_FALSE(p.on_depth(400000, 2, 0.3, 0.4, &c));
  ASSERT_TRUE(p.on_wall(1.5, &c));  // timed out into a lost cycle: no longer waiting
  EXPECT_FALSE(p.waiting());
  // A leader never waits.
  InputPairer leader(false, 1.0);
  ASSERT_TRUE(leader.on_depth(0, 0, 0.3, 0.0, &c));
  EXPECT_FALSE(leader.waiting());
}

TEST(InputPairer, HardwareFollowerStepsOnEveryEstimateAndTimesOutOnDepth) {
  InputPairer p(true, 1.0);
  Cycle c;
  EXPECT_FALSE(p.on_depth(1000, -1, 0.2, 0.0, &c));
  ASSERT_TRUE(p.on_estimate(1100, -1, 0.1, &c));
  EXPECT_EQ(c.tick, -1);
  EXPECT_EQ(c.utime, 1100);
  EXPECT_TRUE(c.with_estimate);
  EXPECT_EQ(c.depth_m, 0.2);
  ASSERT_TRUE(p.on_estimate(1200, -1, 0.3, &c));  // no dedup on hardware
  EXPECT_FALSE(p.on_depth(1300, -1, 0.2, 0.9, &c));
  ASSERT_TRUE(p.on_depth(1400, -1, 0.2, 1.5, &c));  // 1.2 s without an estimate
  EXPECT_FALSE(c.with_estimate);
}

}  // namespace
}  // namespace shoal::controller
