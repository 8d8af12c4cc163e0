// The controller node on an in-process LCM bus (memq://): what it answers, when, with which
// stamp, and what it drops. The "sim" is this test, publishing on the same bus.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "shoal/bus_transport.h"
#include "shoal/channels.h"
#include "shoal/controller/node.h"
#include "shoal/scenario.h"

namespace shoal::controller {
namespace {

constexpr int kLeader = 0, kFollower = 1;  // 4_1_side_by_side.yaml: one of each

class ControllerNodeTest : public ::testing::Test {
 protected:
  void start(int id, double timeout_s = 1.0) {
    ControllerNodeOptions opt;
    opt.listen_url = "memq://";
    opt.estimate_timeout_s = timeout_s;
    node_ = std::make_unique<ControllerNode>(scenario_, id, opt, &bus_);
    subs_ = subscribe_node(*node_, bus_);
    subs_.push_back(bus_.in().subscribe<fin_cmd_t>(
        channels::fins(id), [this](const std::string&, const fin_cmd_t& f) { fins_.push_back(f); }));
    node_->start(0.0);
  }
  void drain() {
    while (bus_.in().handle(0) > 0) {
    }
  }
  void depth(int id, int64_t tick, double depth_m = 0.3) {
    depth_t d{};
    d.utime = tick * 200000;
    d.tick = tick;
    d.robot_id = id;
    d.depth_m = depth_m;
    bus_.main().publish(channels::depth(id), d);
    drain();
  }
  void estimate(int id, int64_t tick, bool seen = true) {
    leader_estimate_t e{};
    e.utime = tick * 200000;
    e.tick = tick;
    e.robot_id = id;
    e.seen = seen;
    if (seen) {
      leader_obs_t o{};
      o.distance_m = 0.5;
      o.distance_valid = true;
      o.position_m[0] = 0.5;
      e.leaders.push_back(o);
      e.num_leaders = 1;
    }
    bus_.main().publish(channels::leader(id), e);
    drain();
  }

  Scenario scenario_ = load_scenario_file(SHOAL_SOURCE_DIR "/config/scenarios/4_1_side_by_side.yaml");
  BusTransport bus_{kFollower, "memq://", "memq://"};
  std::unique_ptr<ControllerNode> node_;
  std::vector<Subscription> subs_;
  std::vector<fin_cmd_t> fins_;
};

TEST_F(ControllerNodeTest, FollowerAnswersATickOnceItsDepthAndEstimateAreInStampedWithIt) {
  start(kFollower);
  depth(kFollower, 4);
  EXPECT_TRUE(fins_.empty());  // waits for the estimate of tick 4
  estimate(kFollower, 4);
  ASSERT_EQ(fins_.size(), 1u);
  EXPECT_EQ(fins_[0].tick, 4);
  EXPECT_EQ(fins_[0].utime, 800000);
  EXPECT_EQ(fins_[0].robot_id, kFollower);
  estimate(kFollower, 4);  // a duplicate: dropped, not answered again
  EXPECT_EQ(fins_.size(), 1u);
  EXPECT_EQ(node_->pairing().dropped(), 1u);
}

TEST_F(ControllerNodeTest, FollowerWithoutItsEstimateStepsOnceTheTimeoutHasPassed) {
  start(kFollower, 0.5);
  const double t0 = monotonic_s();
  depth(kFollower, 2);
  EXPECT_LE(node_->next_deadline_s(), t0 + 0.5 + 1.0);
  node_->on_wall(monotonic_s() + 0.1);
  EXPECT_TRUE(fins_.empty());
  node_->on_wall(monotonic_s() + 0.6);
  drain();
  ASSERT_EQ(fins_.size(), 1u);
  EXPECT_EQ(fins_[0].tick, 2);
  EXPECT_EQ(node_->pairing().timeouts(), 1u);
  EXPECT_EQ(node_->controller().stats().lost_cycles, 1u);
}

TEST_F(ControllerNodeTest, LeaderStepsOnEachDepthAndReadsNoEstimates) {
  BusTransport leader_bus(kLeader, "memq://", "memq://");
  ControllerNode leader(scenario_, kLeader, ControllerNodeOptions{"memq://", 1.0}, &leader_bus);
  for (const auto& [channel, input] : leader.inputs()) {
    EXPECT_NE(channel, channels::leader(kLeader));
  }
  depth_t d{};
  d.tick = 1;
  d.robot_id = kLeader;
  HeldOutputs held;
  ControllerNode direct(scenario_, kLeader, ControllerNodeOptions{}, &held);
  direct.on_depth(d, 0.0);
  ASSERT_TRUE(held.has_fins);
  EXPECT_EQ(held.fins.tick, 1);
  EXPECT_GT(held.fins.caudal_hz, 0.0);  // the scenario's leader swims straight at 1.2 Hz
}

TEST_F(ControllerNodeTest, ForeignAndInconsistentMessagesAreCountedAndDropped) {
  start(kFollower);
  const uint8_t junk[5] = {1, 2, 3, 4, 5};
  bus_.main().publish_raw(channels::depth(kFollower), junk, sizeof junk);
  drain();
  EXPECT_EQ(bus_.in().stats().decode_errors, 1u);
  depth(kFollower, 1);
  leader_estimate_t bad{};
  bad.tick = 1;
  bad.num_leaders = 2;  // but no observations (cannot be encoded: handed over in process)
  node_->on_estimate(bad, monotonic_s());
  EXPECT_EQ(node_->bad_estimates(), 1u);
  EXPECT_TRUE(fins_.empty());
}

TEST_F(ControllerNodeTest, LeavesAfterTheFinalTickOnceNothingWaits) {
  start(kFollower);
  depth(kFollower, 1);
  tick_t t{};
  t.tick = 1;
  t.final_tick = true;
  bus_.main().publish(channels::kTick, t);
  drain();
  const double now = monotonic_s();
  EXPECT_FALSE(node_->finished(now));  // tick 1's depth still waits for its estimate
  estimate(kFollower, 1);
  EXPECT_TRUE(node_->finished(monotonic_s()));
  EXPECT_EQ(fins_.size(), 1u);
}

TEST_F(ControllerNodeTest, AnswersTheSimsHelloWithItsRunId) {
  std::vector<hello_t> hellos;
  Subscription s = bus_.in().subscribe<hello_t>(
      channels::kHello, [&](const std::string&, const hello_t& h) {
        if (h.role == hello_t::ROLE_CONTROLLER) hellos.push_back(h);
      });
  start(kFollower);
  hello_t sim{};
  sim.role = hello_t::ROLE_SIM;
  sim.robot_id = -1;
  sim.run_id = "run-7";
  bus_.main().publish(channels::kHello, sim);
  drain();
  ASSERT_EQ(hellos.size(), 2u);  // its announcement, then the answer
  EXPECT_EQ(hellos[1].run_id, "run-7");
  EXPECT_EQ(hellos[1].robot_bus_url, "memq://");
}

}  // namespace
}  // namespace shoal::controller
