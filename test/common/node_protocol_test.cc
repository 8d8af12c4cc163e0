// The handshake and liveness rules every robot-side node follows (NodeProtocol), alone with a
// recording transport and on an in-process LCM bus (memq://) through BusTransport.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "shoal/bus_transport.h"
#include "shoal/channels.h"
#include "shoal/node_protocol.h"

namespace shoal {
namespace {

struct Recorder final : NodeTransport {
  void send_hello(const hello_t& m) override { hellos.push_back(m); }
  void send_estimate(const leader_estimate_t&) override { ++others; }
  void send_blobs(const vision_blobs_t&) override { ++others; }
  void send_fins(const fin_cmd_t&) override { ++others; }
  std::vector<hello_t> hellos;
  int others = 0;
};

hello_t sim_hello(const std::string& run) {
  hello_t h{};
  h.role = hello_t::ROLE_SIM;
  h.robot_id = -1;
  h.run_id = run;
  return h;
}

TEST(NodeProtocol, AnnouncesItselfAtStartWithWhoAndWhereItListens) {
  Recorder r;
  NodeProtocol p(NodeRole::kController, 3, "udpm://239.255.76.67:7771?ttl=0", &r);
  p.start(10.0);
  ASSERT_EQ(r.hellos.size(), 1u);
  EXPECT_EQ(r.hellos[0].role, hello_t::ROLE_CONTROLLER);
  EXPECT_EQ(r.hellos[0].robot_id, 3);
  EXPECT_EQ(r.hellos[0].robot_bus_url, "udpm://239.255.76.67:7771?ttl=0");
  EXPECT_EQ(r.hellos[0].run_id, "");
  EXPECT_GT(r.hellos[0].pid, 0);
  EXPECT_EQ(r.others, 0);
}

TEST(NodeProtocol, AnswersEachSimRunIdOnceAndAtOnce) {
  Recorder r;
  NodeProtocol p(NodeRole::kVision, 1, "memq://", &r);
  p.start(0.0);
  p.on_hello(sim_hello("run-a"), 0.01);
  p.on_hello(sim_hello("run-a"), 0.02);  // the sim repeats its hello: answered once
  p.on_hello(sim_hello("run-b"), 0.03);  // a restarted sim: answered again
  ASSERT_EQ(r.hellos.size(), 3u);
  EXPECT_EQ(r.hellos[1].run_id, "run-a");
  EXPECT_EQ(r.hellos[2].run_id, "run-b");
  EXPECT_EQ(r.hellos[2].role, hello_t::ROLE_VISION);
}

TEST(NodeProtocol, IgnoresHellosOfOtherNodes) {
  Recorder r;
  NodeProtocol p(NodeRole::kVision, 1, "memq://", &r);
  hello_t other = sim_hello("run-a");
  other.role = hello_t::ROLE_CONTROLLER;
  p.on_hello(other, 0.0);
  EXPECT_TRUE(r.hellos.empty());
  EXPECT_TRUE(p.runs_answered().empty());
}

TEST(NodeProtocol, RepeatsItsAnnouncementEveryHalfSecond) {
  Recorder r;
  NodeProtocol p(NodeRole::kController, 0, "memq://", &r);
  p.start(1.0);
  EXPECT_DOUBLE_EQ(p.next_deadline_s(), 1.5);
  p.on_wall(1.49);
  EXPECT_EQ(r.hellos.size(), 1u);
  p.on_wall(1.5);
  EXPECT_EQ(r.hellos.size(), 2u);
  EXPECT_DOUBLE_EQ(p.next_deadline_s(), 2.0);
  // An answer to a sim restarts the period.
  p.on_hello(sim_hello("r"), 1.8);
  EXPECT_DOUBLE_EQ(p.next_deadline_s(), 2.3);
}

TEST(NodeProtocol, RecordsTheFirstFinalTickAndWhenItCame) {
  Recorder r;
  NodeProtocol p(NodeRole::kController, 0, "memq://", &r);
  tick_t t{};
  t.tick = 7;
  p.on_tick(t, 1.0);
  EXPECT_FALSE(p.final_tick_seen());
  t.tick = 8;
  t.final_tick = true;
  p.on_tick(t, 2.0);
  p.on_tick(t, 3.0);
  EXPECT_TRUE(p.final_tick_seen());
  EXPECT_EQ(p.final_tick(), 8);
  EXPECT_DOUBLE_EQ(p.final_tick_wall_s(), 2.0);
}

TEST(BusTransport, PublishesAnnouncementsOnTheMainBus) {
  BusTransport t(2, "memq://", "memq://");
  std::vector<hello_t> seen;
  Subscription s = t.in().subscribe<hello_t>(
      channels::kHello, [&](const std::string&, const hello_t& h) { seen.push_back(h); });
  NodeProtocol p(NodeRole::kController, 2, "memq://", &t);
  p.start(0.0);
  p.on_hello(sim_hello("x"), 0.1);
  while (t.in().handle(0) > 0) {
  }
  // The sim's own hello was not published (it came from the caller), the node's two were.
  ASSERT_EQ(seen.size(), 2u);
  EXPECT_EQ(seen[1].run_id, "x");
  EXPECT_EQ(seen[1].robot_id, 2);
}

}  // namespace
}  // namespace shoal
