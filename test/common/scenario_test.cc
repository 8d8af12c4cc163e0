// Scenario loading: roles and ids, seeded random starts, and named errors.
#include <gtest/gtest.h>

#include <string>

#include "shoal/frames.h"
#include "shoal/scenario.h"

namespace shoal {
namespace {

const std::string kModel = "robot_model: " SHOAL_SOURCE_DIR "/config/bluebot.yaml\n";

TEST(Scenario, LeadersComeFirstAndRandomStartsFollowTheSeed) {
  const std::string text = kModel +
                           "name: t\n"
                           "tank: {type: cylinder, diameter_m: 6.0, depth_m: 2.0}\n"
                           "followers:\n"
                           "  - start: {random: true}\n"
                           "leaders:\n"
                           "  - start: {position_m: [0.6, -1.3, 0.0], yaw_deg: 0}\n";
  const Scenario a = load_scenario_text(text, "t.yaml", 3);
  const Scenario b = load_scenario_text(text, "t.yaml", 3);
  const Scenario c = load_scenario_text(text, "t.yaml", 4);
  ASSERT_EQ(a.robots.size(), 2u);
  EXPECT_EQ(a.robots[0].role, Role::kLeader);
  EXPECT_TRUE(a.robots[0].leds_on);
  EXPECT_EQ(a.robots[1].role, Role::kFollower);
  EXPECT_FALSE(a.robots[1].leds_on);
  EXPECT_EQ(a.robots[1].start.position_m, b.robots[1].start.position_m);
  EXPECT_NE(a.robots[1].start.position_m, c.robots[1].start.position_m);
  const double r = a.robots[1].start.position_m.head<2>().norm();
  EXPECT_GE(r, 0.5);
  EXPECT_LE(r, 2.5);
  EXPECT_LE(a.robots[1].start.position_m.z(), 0.010);
}

TEST(Scenario, RandomYawKeepsThePositionAndFollowsTheSeed) {
  // random_yaw: the fixed position stays, the yaw is drawn from the seed (off by default).
  const std::string text = kModel +
                           "name: t\n"
                           "tank: {type: cylinder, diameter_m: 6.0, depth_m: 2.0}\n"
                           "leaders:\n"
                           "  - start: {position_m: [0.2, -0.7, 0.0], yaw_deg: 30}\n"
                           "  - start: {position_m: [0.2, -0.7, 0.0], random_yaw: true}\n";
  const Scenario a = load_scenario_text(text, "t.yaml", 3);
  const Scenario b = load_scenario_text(text, "t.yaml", 3);
  const Scenario c = load_scenario_text(text, "t.yaml", 4);
  ASSERT_EQ(a.robots.size(), 2u);
  EXPECT_DOUBLE_EQ(a.robots[0].start.yaw_rad, deg2rad(30.0));
  EXPECT_DOUBLE_EQ(c.robots[0].start.yaw_rad, deg2rad(30.0));
  EXPECT_EQ(a.robots[1].start.position_m, Eigen::Vector3d(0.2, -0.7, 0.0));
  EXPECT_EQ(a.robots[1].start.yaw_rad, b.robots[1].start.yaw_rad);
  EXPECT_NE(a.robots[1].start.yaw_rad, c.robots[1].start.yaw_rad);
  EXPECT_GE(a.robots[1].start.yaw_rad, -kPi);
  EXPECT_LT(a.robots[1].start.yaw_rad, kPi);
  try {
    load_scenario_text(kModel + "name: t\ntank: {type: cylinder, diameter_m: 6.0, depth_m: 2.0}\n"
                                "leaders: [{start: {position_m: [0, 0, 0], yaw_deg: 10, random_yaw: true}}]\n",
                       "t.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("random_yaw: cannot be combined with yaw_deg"),
              std::string::npos);
  }
}

TEST(Scenario, UnknownTankTypeIsNamed) {
  try {
    load_scenario_text(kModel + "name: t\ntank: {type: sphere}\nleaders: [{start: {position_m: [0,0,0]}}]\n",
                       "t.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()),
              "t.yaml:3: tank.type: unknown value 'sphere': must be one of box, cylinder");
  }
}

TEST(Scenario, StartOutsideTankIsRejected) {
  try {
    load_scenario_text(kModel + "name: t\ntank: {type: box, length_m: 2.2, width_m: 1.4, depth_m: 0.5}\n"
                                "leaders: [{start: {position_m: [3, 0, 0.1]}}]\n",
                       "t.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("starts outside the tank"), std::string::npos);
  }
}

TEST(Scenario, RngIsReproducible) {
  Rng a(derive_seed(7, 1, 0)), b(derive_seed(7, 1, 0)), c(derive_seed(7, 1, 1));
  for (int i = 0; i < 100; ++i) {
    const uint64_t x = a.next_u64();
    EXPECT_EQ(x, b.next_u64());
    EXPECT_NE(x, c.next_u64());
  }
  Rng u(1);
  for (int i = 0; i < 1000; ++i) {
    const double v = u.uniform();
    EXPECT_GE(v, 0.0);
    EXPECT_LT(v, 1.0);
  }
}

}  // namespace
}  // namespace shoal
