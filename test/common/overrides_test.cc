// Overrides: PATH parsing, profile and --set overlays on YAML trees, their precedence, errors that
// name the override, and the merged text recorded for the log.
#include <gtest/gtest.h>

#include <functional>
#include <string>

#include "shoal/overrides.h"
#include "shoal/scenario.h"

namespace shoal {
namespace {

const std::string kScenario =
    "robot_model: " SHOAL_SOURCE_DIR "/config/bluebot.yaml\n"
    "name: t\n"
    "tank: {type: cylinder, diameter_m: 6.0, depth_m: 2.0}\n"
    "leaders:\n"
    "  - start: {position_m: [0.6, -1.3, 0.3], yaw_deg: 0}\n"
    "followers:\n"
    "  - start: {position_m: [0.0, 1.0, 0.3]}\n"
    "    controller: {type: follower, slot: {alpha_deg: -90, lateral_m: 0.2}}\n"
    "  - start: {position_m: [0.0, -1.0, 0.3]}\n"
    "    controller: {type: follower, slot: {alpha_deg: 90, lateral_m: 0.2}}\n";

ResolvedOverrides sets(std::initializer_list<const char*> texts) {
  ResolvedOverrides o;
  for (const char* t : texts) o.sets.push_back(parse_set(t));
  return o;
}

Scenario load(const ResolvedOverrides& o) { return load_scenario_text(kScenario, "t.yaml", -1, o); }

double slot_value(const Scenario& s, int id, const char* key) {
  return s.robot_by_id(id).controller.yaml()["slot"][key].as<double>();
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

std::string load_error(std::initializer_list<const char*> texts) {
  return error_of([&] { load(sets(texts)); });
}

TEST(OverridePath, DotsIndicesAndStarsAreSteps) {
  const std::vector<PathStep> p = parse_path("followers.*.controller.slot.lateral_m");
  ASSERT_EQ(p.size(), 5u);
  EXPECT_EQ(p[0].kind, PathStep::Kind::kKey);
  EXPECT_EQ(p[0].key, "followers");
  EXPECT_EQ(p[1].kind, PathStep::Kind::kEvery);
  EXPECT_EQ(p[4].key, "lateral_m");
  const std::vector<PathStep> q = parse_path("leaders.0.start.position_m.2");
  EXPECT_EQ(q[1].kind, PathStep::Kind::kIndex);
  EXPECT_EQ(q[1].index, 0);
  EXPECT_EQ(q[4].index, 2);
}

TEST(OverridePath, EmptySegmentsAreRejected) {
  for (const char* bad : {"", "a..b", ".a", "a."}) {
    EXPECT_THROW(parse_path(bad), ConfigError) << bad;
  }
  EXPECT_EQ(error_of([] { parse_set("tank..depth_m=1"); }),
            "--set tank..depth_m=1: tank..depth_m: empty segment at character 6");
}

TEST(OverrideSet, ValueIsYaml) {
  EXPECT_EQ(parse_set("a=0").value.as<double>(), 0.0);
  EXPECT_TRUE(parse_set("a=true").value.as<bool>());
  EXPECT_TRUE(parse_set("a=[0, 0]").value.IsSequence());
  const SetOverride m = parse_set("a={alpha_deg: 90, lateral_m: 0.2}");
  EXPECT_EQ(m.value["lateral_m"].as<double>(), 0.2);
  EXPECT_EQ(m.tree, ConfigTree::kScenario);
  const SetOverride r = parse_set("robot.drag.heave_cd=10");
  EXPECT_EQ(r.tree, ConfigTree::kRobot);
  ASSERT_EQ(r.path.size(), 2u);
  EXPECT_EQ(r.path[0].key, "drag");
}

TEST(OverrideSet, MalformedArgumentsAreNamed) {
  EXPECT_EQ(error_of([] { parse_set("tank.depth_m"); }), "--set tank.depth_m: expected PATH=VALUE");
  EXPECT_EQ(error_of([] { parse_set("tank.depth_m="); }),
            "--set tank.depth_m=: empty VALUE (write ~ for none)");
  EXPECT_NE(error_of([] { parse_set("a=[0,"); }).find("--set a=[0,: VALUE is not valid YAML"),
            std::string::npos);
}

TEST(OverrideSet, StarFansOutToEveryElement) {
  const Scenario s = load(sets({"followers.*.controller.slot.lateral_m=0.3"}));
  EXPECT_EQ(slot_value(s, 1, "lateral_m"), 0.3);
  EXPECT_EQ(slot_value(s, 2, "lateral_m"), 0.3);
  EXPECT_EQ(slot_value(s, 1, "alpha_deg"), -90.0);  // its sibling untouched
}

TEST(OverrideSet, IndexAddressesAnElementOfAFlowSequence) {
  const Scenario s = load(sets({"leaders.0.start.position_m.2=0.5"}));
  EXPECT_EQ(s.robots[0].start.position_m, Eigen::Vector3d(0.6, -1.3, 0.5));
}

TEST(OverrideSet, AbsentMappingKeysAreCreated) {
  const Scenario s = load(sets({"followers.1.controller.steering.damping_s=0"}));
  EXPECT_EQ(s.robot_by_id(2).controller.yaml()["steering"]["damping_s"].as<double>(), 0.0);
  EXPECT_EQ(s.perception.mode, PerceptionMode::kRendered);
  EXPECT_EQ(load(sets({"perception.mode=analytic"})).perception.mode, PerceptionMode::kAnalytic);
}

TEST(OverrideSet, RobotPathsOverlayTheRobotModel) {
  const Scenario s = load(sets({"robot.drag.heave_cd=3", "robot.fins.pectoral_left.max_hz=15"}));
  EXPECT_EQ(s.robot.drag.heave_cd, 3.0);
  EXPECT_EQ(s.robot.fins[kPectoralLeft].max_hz, 15.0);
  EXPECT_EQ(s.robot.fins[kPectoralRight].max_hz, 10.0);
  EXPECT_NE(s.robot_model_text.find("heave_cd: 3"), std::string::npos);
}

TEST(OverridePrecedence, ScenarioThenProfileThenEachSetInOrder) {
  ResolvedOverrides o;
  o.has_profile = true;
  o.profile = parse_profile("followers: {\"*\": {controller: {slot: {lateral_m: 0.25}}}}\n",
                            "p.yaml", "p");
  EXPECT_EQ(slot_value(load(ResolvedOverrides{}), 1, "lateral_m"), 0.2);
  EXPECT_EQ(slot_value(load(o), 1, "lateral_m"), 0.25);
  o.sets = sets({"followers.0.controller.slot.lateral_m=0.3",
                 "followers.0.controller.slot.lateral_m=0.4"}).sets;
  const Scenario s = load(o);
  EXPECT_EQ(slot_value(s, 1, "lateral_m"), 0.4);
  EXPECT_EQ(slot_value(s, 2, "lateral_m"), 0.25);
}

TEST(OverrideSet, ASetReplacesAMappingWhole) {
  const Scenario s = load(sets({"followers.0.controller.slot={lateral_m: 0.5}"}));
  EXPECT_EQ(slot_value(s, 1, "lateral_m"), 0.5);
  EXPECT_FALSE(s.robot_by_id(1).controller.yaml()["slot"]["alpha_deg"]);
}

TEST(OverrideErrors, BadPathsNameTheOverride) {
  EXPECT_EQ(load_error({"followerz.0.law=tanh"}),
            "--set followerz.0.law=tanh: followerz: no such list");
  EXPECT_EQ(load_error({"followers.2.law=tanh"}),
            "--set followers.2.law=tanh: followers.2: index 2 out of range: the list has 2 "
            "elements");
  EXPECT_EQ(load_error({"tank.*=1"}),
            "--set tank.*=1: tank: is a mapping, not a list: '*' needs a list");
  EXPECT_EQ(load_error({"tank.depth_m.x=1"}),
            "--set tank.depth_m.x=1: tank.depth_m: is a scalar ('2.0'): there is no 'x' inside it");
  EXPECT_EQ(load_error({"followers.law=tanh"}),
            "--set followers.law=tanh: followers: is a list: address its elements by index or *, "
            "not 'law'");
}

TEST(OverrideErrors, TypedLoaderErrorsNameTheOverride) {
  EXPECT_EQ(load_error({"tank.depth_m=deep"}),
            "--set tank.depth_m=deep: tank.depth_m: expected a number, got 'deep'");
  EXPECT_EQ(load_error({"robot.drag.heave_cd=-1"}),
            "--set robot.drag.heave_cd=-1: robot.drag.heave_cd: value -1 out of range: must be >= 0");
  EXPECT_EQ(load_error({"leaders.0.start.position_m.2=-1"}),
            "--set leaders.0.start.position_m.2=-1: leaders.0.start.position_m: depth (z) must be "
            ">= 0: z is positive down from the surface");
  EXPECT_EQ(load_error({"tank.colour=blue"}), "--set tank.colour=blue: tank.colour: unknown key");
  EXPECT_EQ(load_error({"leaders.0.start.position_m.0=9"}),
            "--set leaders.0.start.position_m.0=9: leaders.0.start.position_m: robot leader0 starts "
            "outside the tank");
}

TEST(OverrideErrors, ModuleBlocksParsedLaterStillNameTheOverride) {
  const Scenario s = load(sets({"followers.*.controller.slot.lateral_m=-1"}));
  ConfigNode controller = s.robot_by_id(1).controller;
  ConfigNode slot = controller.child("slot");
  double lateral_m = 0.0;
  EXPECT_EQ(error_of([&] { slot.get("lateral_m", &lateral_m, Range::non_negative()); }),
            "--set followers.*.controller.slot.lateral_m=-1: followers.*.controller.slot."
            "lateral_m: value -1 out of range: must be >= 0");
}

TEST(OverrideErrors, KeysNoOverrideTouchedKeepFileAndLine) {
  const std::string text = kScenario + "duration_s: -5\n";
  EXPECT_EQ(error_of([&] {
              load_scenario_text(text, "t.yaml", -1, sets({"tank.depth_m=1.5"}));
            }),
            "t.yaml:11: duration_s: value -5 out of range: must be > 0");
}

TEST(OverrideErrors, ProfileErrorsNameTheProfileLine) {
  ResolvedOverrides o;
  o.has_profile = true;
  o.profile = parse_profile(
      "description: typo\n"
      "followers:\n"
      "  \"*\":\n"
      "    controller:\n"
      "      steerng: {damping_s: 0}\n",
      "config/profiles/x.yaml", "x");
  const Scenario s = load(o);
  ConfigNode controller = s.robot_by_id(1).controller;  // read as the controller library would
  std::string type;
  controller.get("type", &type);
  controller.child("slot");
  EXPECT_EQ(error_of([&] { controller.finish(); }),
            "profile config/profiles/x.yaml:5: followers.*.controller.steerng: unknown key");
  o.profile = parse_profile("followers: {5: {name: x}}\n", "p.yaml", "p");
  EXPECT_EQ(error_of([&] { load(o); }),
            "profile p.yaml:1: followers.5: index 5 out of range: the list has 2 elements");
}

TEST(OverrideErrors, MissingProfileNamesEveryPlaceSearched) {
  EXPECT_EQ(error_of([] { find_profile("nope", "/src"); }),
            "profile 'nope' not found; looked for config/profiles/nope.yaml, "
            "/src/config/profiles/nope.yaml");
  EXPECT_EQ(error_of([] { find_profile("dir/nope.yaml", "/src"); }),
            "profile dir/nope.yaml: no such file");
}

TEST(OverrideProfile, FileWithStarListKeysAndRobotOverlay) {
  Overrides cli;
  cli.profile = SHOAL_SOURCE_DIR "/test/common/data/wide_slots.yaml";
  const ResolvedOverrides o = resolve_overrides(cli);
  EXPECT_EQ(o.profile.description, "wider slots for the overrides test");
  const Scenario s = load(o);
  EXPECT_EQ(slot_value(s, 1, "lateral_m"), 0.35);
  EXPECT_EQ(slot_value(s, 2, "lateral_m"), 0.35);
  EXPECT_EQ(slot_value(s, 1, "alpha_deg"), 45.0);
  EXPECT_EQ(slot_value(s, 2, "alpha_deg"), 90.0);
  EXPECT_EQ(s.robot.drag.heave_cd, 12.5);
  EXPECT_EQ(s.applied_profile_file, cli.profile);
}

TEST(OverrideProfile, DefaultProfileIsAnEmptyOverlay) {
  Overrides cli;
  cli.profile = "default";  // the tests run in the source tree
  const ResolvedOverrides o = resolve_overrides(cli);
  EXPECT_EQ(o.profile.description, "shoal as shipped");
  const Scenario s = load(o);
  EXPECT_EQ(s.applied_profile, "default");
  EXPECT_EQ(s.applied_profile_file, "config/profiles/default.yaml");
  EXPECT_EQ(slot_value(s, 1, "lateral_m"), 0.2);
}

TEST(OverrideRecord, MergedTextReloadsToTheSameScenarioWithoutReapplying) {
  ResolvedOverrides o = sets({"followers.*.controller.slot.lateral_m=0.3",
                              "leaders.0.start.position_m.2=0.4", "robot.drag.heave_cd=3"});
  o.has_profile = true;
  o.profile = parse_profile("description: d\nduration_s: 20\n", "p.yaml", "p");
  const Scenario a = load(o);
  EXPECT_EQ(a.applied_profile, "p");
  EXPECT_EQ(a.applied_profile_file, "p.yaml");
  ASSERT_EQ(a.applied_sets.size(), 3u);
  EXPECT_EQ(a.applied_sets[0], "followers.*.controller.slot.lateral_m=0.3");
  const Scenario b = load_scenario_text(a.text, a.file, -1, &a.robot_model_text);
  EXPECT_EQ(b.text, a.text);
  EXPECT_EQ(b.robot_model_text, a.robot_model_text);
  EXPECT_EQ(b.applied_profile, a.applied_profile);
  EXPECT_EQ(b.applied_sets, a.applied_sets);
  EXPECT_EQ(b.duration_s, 20.0);
  EXPECT_EQ(b.robots[0].start.position_m, a.robots[0].start.position_m);
  EXPECT_EQ(slot_value(b, 2, "lateral_m"), 0.3);
  EXPECT_EQ(b.robot.drag.heave_cd, 3.0);
  EXPECT_EQ(b.robot.drag.sway_cd, a.robot.drag.sway_cd);
}

TEST(OverrideRecord, NoOverridesKeepTheFileTextAsItIs) {
  const Scenario s = load(ResolvedOverrides{});
  EXPECT_EQ(s.text, kScenario);
  EXPECT_TRUE(s.applied_profile.empty());
  EXPECT_TRUE(s.applied_sets.empty());
}

}  // namespace
}  // namespace shoal
