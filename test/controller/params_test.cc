// The `controller:` block: defaults, every key read, and named errors for bad values.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "shoal/controller/controller.h"

namespace shoal::controller {
namespace {

ControllerParams load(const std::string& yaml, Role role = Role::kFollower) {
  return load_controller_params(ConfigNode::load_string(yaml, "s.yaml"), BluebotModel(), role);
}

std::string error_of(const std::string& yaml, Role role = Role::kFollower) {
  try {
    load(yaml, role);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(ControllerParams, ShortFollowerBlockGetsTheDefaults) {
  const ControllerParams p = load("{type: follower, slot: {alpha_deg: 90, lateral_m: 0.2}}");
  const FollowerParams& f = p.follower;
  EXPECT_EQ(p.role, Role::kFollower);
  EXPECT_EQ(f.law, FollowLaw::kZones);
  EXPECT_NEAR(f.slot.alpha_rad, kPi / 2, 1e-12);
  EXPECT_EQ(f.slot.lateral_m, 0.2);
  EXPECT_EQ(f.zones.dead_m, 0.1);
  EXPECT_EQ(f.zones.approach_m, 1.0);
  EXPECT_NEAR(f.depth.pitch_lo_rad, deg2rad(-1.0), 1e-12);
  EXPECT_NEAR(f.depth.pitch_hi_rad, deg2rad(1.0), 1e-12);
  EXPECT_EQ(f.approach.in_line_m, 0.2);
  EXPECT_EQ(f.reading.heading_invalid, HeadingInvalid::kBestFit);
  // Dorsal thrust 20 mN at 6 Hz against 1 mN of net buoyancy: 6 * 1 / 20 = 0.3 Hz holds depth.
  EXPECT_NEAR(f.lost.search_dorsal_hz, 0.3, 1e-12);
  EXPECT_EQ(load("{}").follower.slot.alpha_rad, f.slot.alpha_rad);
}

TEST(ControllerParams, EveryFollowerKeyIsRead) {
  const ControllerParams p = load(
      "type: follower\n"
      "law: tanh\n"
      "slot: {alpha_deg: -90, lateral_m: 0.15}\n"
      "zones: {dead_m: 0.05, approach_m: 0.5, follow_law: constant, follow_max_hz: 2.4,\n"
      "        follow_min_hz: 0.6, follow_constant_hz: 1.2, dead: back_up, back_up_hz: 1.0}\n"
      "approach: {target: in_line, in_line_m: 0.3, caudal_hz: 2.4}\n"
      "tanh: {scale_m: 0.5, caudal_max_hz: 2.7}\n"
      "steering: {straight_deg: 3, caudal_below_deg: 25, spot_turn_deg: 150,\n"
      "           pectoral_min_hz: 4, pectoral_max_hz: 9, pectoral_full_deg: 77.5}\n"
      "depth: {pitch_range_deg: [-45, -40], dorsal_hz: 6, in_range: hold}\n"
      "lost: {hold_s: 1.5, search: stop, search_pectoral_hz: 4, search_caudal_hz: 0.3,\n"
      "       stale_s: 0.5, heading_invalid: leader, distance_invalid: lost,\n"
      "       bearing_caudal_hz: 1.0}\n");
  const FollowerParams& f = p.follower;
  EXPECT_EQ(f.law, FollowLaw::kTanh);
  EXPECT_NEAR(f.slot.alpha_rad, -kPi / 2, 1e-12);
  EXPECT_EQ(f.zones.follow_law, FollowSpeed::kConstant);
  EXPECT_EQ(f.zones.dead, DeadAction::kBackUp);
  EXPECT_EQ(f.approach.target, ApproachTarget::kInLine);
  EXPECT_EQ(f.approach.in_line_m, 0.3);
  EXPECT_EQ(f.tanh.scale_m, 0.5);
  EXPECT_NEAR(f.steering.pectoral_full_rad, deg2rad(77.5), 1e-12);
  EXPECT_NEAR(f.depth.pitch_lo_rad, deg2rad(-45.0), 1e-12);
  EXPECT_EQ(f.depth.in_range, InRange::kHold);
  EXPECT_EQ(f.lost.search, SearchAction::kStop);
  EXPECT_EQ(f.reading.heading_invalid, HeadingInvalid::kLeader);
  EXPECT_EQ(f.reading.distance_invalid, DistanceInvalid::kLost);
  EXPECT_EQ(f.depth.dorsal_hz, 6.0);
}

TEST(ControllerParams, PectoralMaximumBelowTheDefaultMinimumLowersIt) {
  // Only pectoral_max_hz given, below the default minimum (5 Hz): the minimum follows it down.
  const FollowerParams f =
      load("{type: follower, steering: {pectoral_max_hz: 4}}").follower;
  EXPECT_DOUBLE_EQ(f.steering.pectoral_max_hz, 4.0);
  EXPECT_DOUBLE_EQ(f.steering.pectoral_min_hz, 4.0);
  EXPECT_DOUBLE_EQ(f.steering.spot_turn_hz, 4.0);
  // Both given and inverted: named at the key that was written.
  EXPECT_NE(error_of("{type: follower, steering: {pectoral_min_hz: 6, pectoral_max_hz: 4}}")
                .find("pectoral_min_hz: must not exceed pectoral_max_hz"),
            std::string::npos);
}

TEST(ControllerParams, LeaderBlock) {
  ControllerParams p = load("{type: leader}", Role::kLeader);
  EXPECT_EQ(p.leader.caudal_hz, 1.2);
  EXPECT_FALSE(p.leader.depth_m.has_value());
  p = load("{motion: circle}", Role::kLeader);
  EXPECT_EQ(p.leader.caudal_hz, 0.3);
  EXPECT_EQ(p.leader.pectoral_left_hz, 1.0);
  EXPECT_EQ(p.leader.pectoral_right_hz, 0.0);
  p = load("{motion: circle, turn: left, caudal_hz: 0.6}", Role::kLeader);
  EXPECT_EQ(p.leader.caudal_hz, 0.6);
  EXPECT_EQ(p.leader.pectoral_left_hz, 0.0);
  EXPECT_EQ(p.leader.pectoral_right_hz, 1.0);
  p = load(
      "depth_m: 0.4\n"
      "depth_band_m: 0.03\n"
      "script:\n"
      "  - {at_s: 65, pectoral_left_hz: 0}\n"
      "  - {at_s: 60, pectoral_left_hz: 5, depth_m: 0.3}\n",
      Role::kLeader);
  EXPECT_EQ(*p.leader.depth_m, 0.4);
  ASSERT_EQ(p.leader.script.size(), 2u);
  EXPECT_EQ(p.leader.script[0].at_s, 60.0);  // sorted
  EXPECT_EQ(*p.leader.script[0].depth_m, 0.3);
  EXPECT_FALSE(p.leader.script[0].caudal_hz.has_value());
}

struct BadRow {
  const char* yaml;
  Role role;
  const char* error;
};

TEST(ControllerParams, InvalidValuesGiveNamedErrors) {
  const BadRow rows[] = {
      {"slot: {alpha_deg: 200}", Role::kFollower,
       "s.yaml:1: slot.alpha_deg: value 200 out of range: must be in [-180, 180]"},
      {"slot: {lateral_m: -0.2}", Role::kFollower,
       "s.yaml:1: slot.lateral_m: value -0.2 out of range: must be >= 0"},
      {"depth:\n  pitch_range_deg: [-40, -45]\n", Role::kFollower,
       "s.yaml:2: depth.pitch_range_deg: inverted range [-40.000000, -45.000000]: write the "
       "lower bound first, e.g. [-45, -40]"},
      {"zones: {dead_m: 0.5, approach_m: 0.4}", Role::kFollower,
       "s.yaml:1: zones.approach_m: approach_m (0.400000) must exceed dead_m (0.500000)"},
      {"zones: {dead_m: -0.1}", Role::kFollower,
       "s.yaml:1: zones.dead_m: value -0.1 out of range: must be > 0"},
      {"approach: {caudal_hz: 4}", Role::kFollower,
       "s.yaml:1: approach.caudal_hz: value 4 out of range: must be in [0, 3]"},
      {"law: pid", Role::kFollower,
       "s.yaml:1: law: unknown value 'pid': must be one of zones, tanh"},
      {"slot: {alpha: 90}", Role::kFollower, "s.yaml:1: slot.alpha: unknown key"},
      {"type: leader", Role::kFollower,
       "s.yaml:1: type: the robot is listed under 'followers' but its controller says type: "
       "leader"},
      {"motion: straight\nscript: [{pectoral_left_hz: 5}]\n", Role::kLeader,
       "s.yaml:2: script[0]: missing required key 'at_s'"},
      {"turn: left", Role::kLeader, "s.yaml:1: turn: only a circling leader turns: set motion: circle"},
      {"slot: {alpha_deg: 90}", Role::kLeader, "s.yaml:1: slot: unknown key"},
      {"steering: {straight_deg: 30}", Role::kFollower,
       "s.yaml:1: steering.caudal_below_deg: must not be below straight_deg"},
  };
  for (const BadRow& r : rows) EXPECT_EQ(error_of(r.yaml, r.role), r.error) << r.yaml;
}

TEST(ControllerParams, FromScenarioParsesThatRobotsBlock) {
  const std::string text =
      "robot_model: " SHOAL_SOURCE_DIR "/config/bluebot.yaml\n"
      "name: t\n"
      "tank: {type: cylinder, diameter_m: 6.0, depth_m: 2.0}\n"
      "leaders:\n"
      "  - start: {position_m: [0.6, -1.3, 0.3]}\n"
      "    controller: {type: leader, motion: circle, depth_m: 0.3}\n"
      "followers:\n"
      "  - start: {position_m: [0, 0, 0.3]}\n"
      "    controller: {type: follower, slot: {alpha_deg: -90, lateral_m: 0.15}}\n"
      "  - start: {position_m: [1, 0, 0.3]}\n"
      "    controller: {slot: {alpha_deg: 100, lateral_m: 0.2}, zones: {dead_m: 0}}\n";
  const Scenario s = load_scenario_text(text, "t.yaml");
  EXPECT_EQ(Controller::from_scenario(s, 0).params().leader.pectoral_left_hz, 1.0);
  EXPECT_NEAR(Controller::from_scenario(s, 1).params().follower.slot.alpha_rad, -kPi / 2, 1e-12);
  try {
    Controller::from_scenario(s, 2);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()),
              "t.yaml:11: followers[1].controller.zones.dead_m: value 0 out of range: must be > 0");
  }
}

TEST(ControllerParams, EveryShippedScenarioGivesEveryRobotAController) {
  int files = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(SHOAL_SOURCE_DIR "/config/scenarios")) {
    if (entry.path().extension() != ".yaml") continue;
    SCOPED_TRACE(entry.path().string());
    ++files;
    const Scenario s = load_scenario_file(entry.path().string());
    for (const RobotSpec& r : s.robots) {
      try {
        const Controller c = Controller::from_scenario(s, r.id);
        EXPECT_EQ(c.params().role, r.role);
      } catch (const ConfigError& e) {
        ADD_FAILURE() << e.what();
      }
    }
  }
  EXPECT_GT(files, 0);
}

}  // namespace
}  // namespace shoal::controller
