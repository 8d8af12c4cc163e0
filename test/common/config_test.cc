// Each kind of config error names the file, the line and the key path.
#include <gtest/gtest.h>

#include <string>

#include "shoal/bluebot.h"
#include "shoal/config.h"

namespace shoal {
namespace {

struct Sample {
  double mass_kg = 1.0;
  int count = 3;
  std::string mode = "a";
  double inner_m = 0.5;
};

Sample load(const std::string& text) {
  ConfigNode n = ConfigNode::load_string(text, "sample.yaml");
  Sample s;
  n.require("mass_kg", &s.mass_kg, Range::positive());
  n.get("count", &s.count, Range::closed(0, 10));
  n.get_enum("mode", &s.mode, {"a", "b"});
  ConfigNode inner = n.child("inner");
  inner.get("inner_m", &s.inner_m, Range::non_negative());
  inner.finish();
  n.finish();
  return s;
}

std::string error_of(const std::string& text) {
  try {
    load(text);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

TEST(Config, ValidFileFillsStructAndKeepsDefaults) {
  const Sample s = load("mass_kg: 2.5\ninner: {inner_m: 0.25}\n");
  EXPECT_EQ(s.mass_kg, 2.5);
  EXPECT_EQ(s.count, 3);
  EXPECT_EQ(s.mode, "a");
  EXPECT_EQ(s.inner_m, 0.25);
}

TEST(Config, SyntaxErrorNamesFileAndLine) {
  EXPECT_EQ(error_of("mass_kg: 1\ninner: {inner_m: 0.2\n").substr(0, 14), "sample.yaml:3:");
  EXPECT_NE(error_of("mass_kg: 1\ninner: {inner_m: 0.2\n").find("YAML syntax error"),
            std::string::npos);
}

TEST(Config, UnknownKeyNamesLineAndPath) {
  EXPECT_EQ(error_of("mass_kg: 1\ninner:\n  inner_m: 1\n  inenr_m: 2\n"),
            "sample.yaml:4: inner.inenr_m: unknown key");
}

TEST(Config, WrongTypeNamesLineAndKey) {
  EXPECT_EQ(error_of("mass_kg: 1\ncount: lots\n"),
            "sample.yaml:2: count: expected an integer, got 'lots'");
  EXPECT_EQ(error_of("mass_kg: [1, 2]\n"), "sample.yaml:1: mass_kg: expected a number");
}

TEST(Config, MissingRequiredKeyIsNamed) {
  EXPECT_EQ(error_of("count: 1\n"), "sample.yaml:1: (top level): missing required key 'mass_kg'");
}

TEST(Config, OutOfRangeValueNamesBound) {
  EXPECT_EQ(error_of("mass_kg: -0.5\n"),
            "sample.yaml:1: mass_kg: value -0.5 out of range: must be > 0");
  EXPECT_EQ(error_of("mass_kg: 1\ncount: 11\n"),
            "sample.yaml:2: count: value 11 out of range: must be in [0, 10]");
  EXPECT_EQ(error_of("mass_kg: .nan\n"),
            "sample.yaml:1: mass_kg: value nan out of range: must be > 0");
}

TEST(Config, UnknownEnumValueListsChoices) {
  EXPECT_EQ(error_of("mass_kg: 1\nmode: c\n"),
            "sample.yaml:2: mode: unknown value 'c': must be one of a, b");
}

TEST(Config, NonMappingFileIsRejected) {
  EXPECT_EQ(error_of("- 1\n- 2\n"), "sample.yaml:1: the file must be a YAML mapping of keys to values");
}

TEST(Config, MissingFileIsNamed) {
  try {
    ConfigNode::load_file("/nonexistent/shoal.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/shoal.yaml: cannot open file");
  }
}

TEST(Bluebot, ShippedModelMatchesFactsSheet) {
  const BluebotModel m = load_bluebot_file(SHOAL_SOURCE_DIR "/config/bluebot.yaml");
  const BluebotModel d;
  EXPECT_EQ(m.effective_mass_kg, 0.5);
  // The facts sheet rounds m/5 * (l^2 + h^2)/4 = 7.225e-4 to 7.25e-4.
  EXPECT_NEAR(m.yaw_inertia_kgm2, 0.5 / 5 * (0.15 * 0.15 + 0.08 * 0.08) / 4, 3e-6);
  EXPECT_NEAR(m.drag.surge_area_m2, 3.14159265 / 4 * 0.08 * 0.05, 1e-5);
  EXPECT_NEAR(m.drag.sway_area_m2, 3.14159265 / 4 * 0.15 * 0.08 + 1.5e-3, 1e-4);
  EXPECT_NEAR(m.drag.heave_area_m2, 3.14159265 / 4 * 0.15 * 0.05, 1e-5);
  EXPECT_EQ(m.fins[kCaudal].max_force_n, 0.020);
  EXPECT_EQ(m.fins[kPectoralLeft].max_force_n, 0.006);
  EXPECT_NEAR(m.cameras[1].azimuth_rad, 80.0 * 3.14159265358979 / 180.0, 1e-12);
  EXPECT_EQ(m.leds_m[1].z(), 0.086);
  EXPECT_EQ(m.leds_m[2].x(), 0.086);
  EXPECT_EQ(m.lens.poly[0], d.lens.poly[0]);
  EXPECT_EQ(m.lens.width_px, 256);
}

TEST(Bluebot, NegativeMassIsNamed) {
  try {
    load_bluebot(ConfigNode::load_string("body:\n  effective_mass_kg: -1\n", "robot.yaml"));
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()),
              "robot.yaml:2: body.effective_mass_kg: value -1 out of range: must be > 0");
  }
}

TEST(Bluebot, ZeroAreaIsNamed) {
  try {
    load_bluebot(ConfigNode::load_string("drag:\n  surge_area_m2: 0\n", "robot.yaml"));
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()),
              "robot.yaml:2: drag.surge_area_m2: value 0 out of range: must be > 0");
  }
}

// Assigning a ConfigNode rebinds it to the other's node. (Through yaml-cpp's own Node
// assignment, the assigned node would be overwritten in its tree, and each assignment would
// copy an index of the source tree's every node: megabytes for a 50-robot scenario.)
TEST(Config, AssignmentRebindsAndLeavesTheTreeAlone) {
  ConfigNode root = ConfigNode::load_string("a: {k: 1}\nb: {k: 2}\n", "t.yaml");
  ConfigNode x = root.child("a");
  x = root.child("b");
  int k = 0;
  x.get("k", &k);
  EXPECT_EQ(k, 2);
  ConfigNode a = root.child("a");
  a.get("k", &k);
  EXPECT_EQ(k, 1);
  ConfigNode moved;
  moved = std::move(x);
  moved.get("k", &k);
  EXPECT_EQ(k, 2);
}

enum class Shape { kRound, kSquare };

TEST(Config, AChoiceIsReadIntoItsEnumAndAnUnknownWordIsNamedWithTheChoices) {
  auto read = [](const std::string& text) {
    ConfigNode n = ConfigNode::load_string(text, "shape.yaml");
    Shape s = Shape::kSquare;  // the default
    n.get_enum("shape", &s, {{"round", Shape::kRound}, {"square", Shape::kSquare}});
    n.finish();
    return s;
  };
  EXPECT_EQ(read("{}"), Shape::kSquare);
  EXPECT_EQ(read("shape: round\n"), Shape::kRound);
  try {
    read("other: 1\nshape: oval\n");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("shape.yaml:2"), std::string::npos) << what;
    EXPECT_NE(what.find("oval"), std::string::npos) << what;
    EXPECT_NE(what.find("round, square"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace shoal
