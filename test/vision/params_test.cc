// VisionParams: defaults are valid and match the facts sheet; YAML in degrees lands in radians;
// typos, wrong types and out-of-range values are errors that name the key.
#include <gtest/gtest.h>

#include "shoal/frames.h"
#include "shoal/vision/vision.h"

namespace shoal::vision {
namespace {

std::string load_error(const std::string& yaml) {
  try {
    load_vision_params(ConfigNode::load_string(yaml, "test.yaml").child("vision"));
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(VisionParams, DefaultsAreValidAndFollowTheFactsSheet) {
  const VisionParams p;
  EXPECT_EQ(p.check(), "");
  EXPECT_EQ(p.threshold, 40);
  EXPECT_NEAR(p.pair_azimuth_tol_rad, deg2rad(5.0), 1e-3);
  EXPECT_NEAR(p.led3_pitch_tol_rad, deg2rad(6.0), 1e-3);
  // Off by default: the robots' EMA (alpha 0.3) made the 5.1 inside follower weave in shoal
  // (docs/VALIDATION.md); it stays a key, smoothing_alpha: 0.3 as on the robots.
  EXPECT_DOUBLE_EQ(p.smoothing_alpha, 0.0);
  EXPECT_EQ(p.ray_parse, RayParse::kFit);
}

TEST(VisionParams, LoadsDegreesAsRadians) {
  const VisionParams p = load_vision_params(
      ConfigNode::load_string("vision:\n  threshold: 60\n  pair_azimuth_tol_deg: 4\n"
                              "  smoothing_alpha: 0\n  max_leaders: 2\n",
                              "test.yaml")
          .child("vision"));
  EXPECT_EQ(p.threshold, 60);
  EXPECT_NEAR(p.pair_azimuth_tol_rad, deg2rad(4.0), 1e-12);
  EXPECT_EQ(p.smoothing_alpha, 0.0);
  EXPECT_EQ(p.max_leaders, 2);
}

TEST(VisionParams, UnknownKeyIsNamed) {
  EXPECT_NE(load_error("vision:\n  treshold: 40\n").find("treshold"), std::string::npos);
}

TEST(VisionParams, OutOfRangeIsNamed) {
  EXPECT_NE(load_error("vision:\n  threshold: 300\n").find("threshold"), std::string::npos);
  EXPECT_NE(load_error("vision:\n  smoothing_alpha: 1.5\n").find("smoothing_alpha"),
            std::string::npos);
  EXPECT_NE(load_error("vision:\n  min_blob_px: 10\n  max_blob_px: 5\n").find("max_blob_px"),
            std::string::npos);
}

TEST(VisionParams, WrongTypeIsNamed) {
  EXPECT_NE(load_error("vision:\n  max_leaders: many\n").find("max_leaders"), std::string::npos);
}

// One range table: what a file may not say, a program may not set either.
TEST(VisionParams, FileAndProgramAreHeldToTheSameBounds) {
  EXPECT_NE(load_error("vision:\n  duplicate_tol_deg: 31\n").find("duplicate_tol_deg"),
            std::string::npos);
  VisionParams p;
  p.duplicate_tol_rad = deg2rad(31.0);
  EXPECT_EQ(p.check(), "duplicate_tol_deg: must be in [0, 30] degrees");
  p.duplicate_tol_rad = deg2rad(30.0);  // the bound itself is allowed in both
  EXPECT_EQ(p.check(), "");
  EXPECT_EQ(load_error("vision:\n  duplicate_tol_deg: 30\n"), "");
  p.pair_azimuth_tol_rad = 0.0;  // open at 0
  EXPECT_EQ(p.check(), "pair_azimuth_tol_deg: must be in (0, 45] degrees");
  EXPECT_NE(load_error("vision:\n  pair_azimuth_tol_deg: 0\n").find("pair_azimuth_tol_deg"),
            std::string::npos);
  VisionParams q;
  q.max_leaders = 65;
  EXPECT_EQ(q.check(), "max_leaders: must be in [1, 64]");
  q.max_leaders = 4;
  q.max_distance_m = q.min_distance_m;
  EXPECT_EQ(q.check(), "max_distance_m: must be > min_distance_m");
}

TEST(VisionParams, ConstructorRejectsInvalidParams) {
  VisionParams p;
  p.max_distance_m = 0.01;
  EXPECT_THROW(Vision(BluebotModel{}, p), std::invalid_argument);
}

}  // namespace
}  // namespace shoal::vision
