// The vision core on images synthesised from the lens model alone (synth.h): accuracy over a grid
// of relative poses against the geometric truth, reflections, lamps, several leaders, merged LEDs,
// smoothing and determinism. Bounds come from issue 5 (5 % within 1 m, 10 % within 2 m, bearing
// 1 degree, heading 10 degrees where reported valid). Distance is checked where it is reported
// valid: a reading whose LED3 may share LED1's or LED2's blob, or whose pair is tighter than the
// image resolves, says distance_valid = false instead of giving a wrong range; the grid test
// reports how often that happens per band.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include "shoal/frames.h"
#include "shoal/vision/vision.h"
#include "synth.h"

namespace shoal::vision {
namespace {

using test::RelPose;
using test::Synth;

VisionParams unsmoothed() {
  VisionParams p;
  p.smoothing_alpha = 0.0;
  return p;
}

struct Band {
  double max_d;
  std::vector<double> dist_err, bearing_err, heading_err;
  int poses = 0, seen = 0, range_valid = 0, heading_valid = 0;
};

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}
double maxv(const std::vector<double>& v) { return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end()); }

TEST(VisionAccuracy, SynthesisedImagesOverGridOfPoses) {
  const BluebotModel model;
  Vision vision(model, unsmoothed());
  Synth synth(model);
  std::vector<Band> bands{{0.5, {}, {}, {}}, {1.0, {}, {}, {}}, {1.5, {}, {}, {}}, {2.0, {}, {}, {}}};
  std::vector<double> bearings{0.0};
  for (int k = 0; k < 18; ++k) bearings.push_back(-170.0 + 20.0 * k);
  for (double d : {0.2, 0.3, 0.5, 0.75, 1.0, 1.25, 1.5, 2.0}) {
    Band& band = *std::find_if(bands.begin(), bands.end(), [d](const Band& b) { return d <= b.max_d; });
    for (double b : bearings) {
      for (double pitch = -45.0; pitch <= 45.0; pitch += 15.0) {
        for (double yaw = -180.0; yaw < 180.0; yaw += 30.0) {
          const RelPose pose{d, deg2rad(b), deg2rad(pitch), deg2rad(yaw)};
          synth.clear();
          synth.draw_leader(pose);
          const LeaderEstimate& e = vision.process(synth.left(), synth.right(), 0, 0);
          ++band.poses;
          if (!e.seen) continue;
          ++band.seen;
          ASSERT_EQ(e.leaders.size(), 1u) << d << " " << b << " " << pitch << " " << yaw;
          const LeaderObservation& o = e.leaders[0];
          const double be = rad2deg(std::fabs(wrap_angle(o.bearing_rad - pose.bearing_rad)));
          band.bearing_err.push_back(be);
          // One blob (a pair too tight to resolve, bearing only): LED3 may share it and pull its
          // centroid by up to the blob merge angle.
          EXPECT_LT(be, o.num_blobs == 1 ? 4.0 : 1.0) << d << " " << b << " " << pitch << " " << yaw;
          if (o.num_blobs == 1) EXPECT_FALSE(o.distance_valid || o.heading_valid);
          if (o.distance_valid) {
            ++band.range_valid;
            const double de = std::fabs(o.distance_m - d) / d;
            band.dist_err.push_back(de);
            EXPECT_LT(de, d <= 1.0 ? 0.05 : 0.10) << d << " " << b << " " << pitch << " " << yaw;
            EXPECT_NEAR(rad2deg(o.pitch_rad), pitch, 1.0) << d << " " << b << " " << yaw;
          }
          if (o.heading_valid) {
            ++band.heading_valid;
            const double he = rad2deg(std::fabs(wrap_angle(o.heading_rad - pose.yaw_rad)));
            band.heading_err.push_back(he);
            EXPECT_LT(he, 10.0) << d << " " << b << " " << pitch << " " << yaw;
          }
        }
      }
    }
  }
  std::printf("band      poses  seen  range-valid  dist%% max/med  bearing deg max/med  heading: valid"
              "  deg max/med\n");
  // Floors measured on this grid, to catch regressions (the ratios are what the vision honestly
  // reports; the error bounds above are the issue's). At 2 m the pair is ~2.3 px apart and often
  // merges into one blob (not seen), and LED3 may bias the pair (distance_valid = false).
  const double seen_floor[] = {0.99, 0.99, 0.99, 0.91};
  const double range_floor[] = {0.97, 0.87, 0.70, 0.15};
  for (size_t k = 0; k < bands.size(); ++k) {
    const Band& band = bands[k];
    std::printf("<= %.1f m  %5d  %4d  %5d        %5.2f / %4.2f     %5.2f / %4.2f          %5d  %5.2f / %4.2f\n",
                band.max_d, band.poses, band.seen, band.range_valid, 100 * maxv(band.dist_err),
                100 * median(band.dist_err), maxv(band.bearing_err), median(band.bearing_err),
                band.heading_valid, maxv(band.heading_err), median(band.heading_err));
    EXPECT_GT(band.seen, seen_floor[k] * band.poses);
    EXPECT_GT(band.range_valid, range_floor[k] * band.poses);
  }
}

TEST(VisionAccuracy, ExactRaysGiveExactGeometry) {
  const BluebotModel model;
  Vision vision(model, unsmoothed());
  for (double d : {0.3, 1.0, 2.5}) {
    for (double b = -170.0; b <= 170.0; b += 34.0) {
      for (double pitch : {-40.0, -10.0, 20.0}) {
        for (double yaw = -150.0; yaw <= 180.0; yaw += 60.0) {
          const RelPose pose{d, deg2rad(b), deg2rad(pitch), deg2rad(yaw)};
          const auto pts = test::led_points(model, pose);
          Eigen::Vector3d rays[3];
          for (int i = 0; i < 3; ++i) rays[i] = pts[i].normalized();
          const LeaderEstimate& e = vision.process_rays(rays, 3, 7, 3);
          ASSERT_TRUE(e.seen);
          EXPECT_EQ(e.utime, 7);
          EXPECT_EQ(e.tick, 3);
          const LeaderObservation& o = e.leaders[0];
          EXPECT_NEAR(o.distance_m, d, 1e-9);
          EXPECT_LT((o.position_m - pose.led1()).norm(), 1e-9);
          EXPECT_EQ(o.num_blobs, 3);
          if (o.heading_valid) {
            EXPECT_NEAR(wrap_angle(o.heading_rad - pose.yaw_rad), 0.0, 1e-5)
                << d << " " << b << " " << pitch << " " << yaw;
          }
        }
      }
    }
  }
}

TEST(VisionAccuracy, OffPlaneLeaderHasValidHeading) {
  // 20 degrees below, broadside: LED3 stands well apart and only one heading fits.
  const BluebotModel model;
  Vision vision(model, unsmoothed());
  Synth synth(model);
  const RelPose pose{0.6, deg2rad(70.0), deg2rad(20.0), deg2rad(-30.0)};
  synth.draw_leader(pose);
  const LeaderEstimate& e = vision.process(synth.left(), synth.right(), 0, 0);
  ASSERT_TRUE(e.seen);
  ASSERT_TRUE(e.leaders[0].heading_valid);
  EXPECT_NEAR(rad2deg(wrap_angle(e.leaders[0].heading_rad - pose.yaw_rad)), 0.0, 5.0);
}

TEST(VisionHeading, InvalidWhenLed1AndLed3Merge) {
  // Leader straight ahead, pointing away or toward the observer: LED3 hides behind (or in front
  // of) LED1 and both are one blob.
  const BluebotModel model;
  Vision vision(model, unsmoothed());
  Synth synth(model);
  for (double yaw : {0.0, 10.0, -10.0, 180.0, 170.0}) {
    for (double d : {0.5, 1.0, 1.5}) {
      synth.clear();
      synth.draw_leader(RelPose{d, 0.0, 0.0, deg2rad(yaw)});
      const LeaderEstimate& e = vision.process(synth.left(), synth.right(), 0, 0);
      ASSERT_TRUE(e.seen) << yaw << " " << d;
      EXPECT_FALSE(e.leaders[0].heading_valid) << yaw << " " << d;
      EXPECT_NEAR(e.leaders[0].distance_m, d, 0.05 * d);
      EXPECT_NEAR(e.leaders[0].bearing_rad, 0.0, deg2rad(1.0));
    }
  }
}

TEST(VisionHeading, SameDepthFrontBackAmbiguityIsFlagged) {
  // At the observer's depth LED3 nearer or farther than LED1 looks the same: never guess.
  const BluebotModel model;
  Vision vision(model, unsmoothed());
  Synth synth(model);
  synth.draw_leader(RelPose{0.5, deg2rad(40.0), 0.0, deg2rad(0.0)});
  const LeaderEstimate& e = vision.process(synth.left(), synth.right(), 0, 0);
  ASSERT_TRUE(e.seen);
  EXPECT_EQ(e.leaders[0].num_blobs, 3);
  EXPECT_FALSE(e.leaders[0].heading_valid);
}

// The real LEDs win over their mirror images above: the reported leader has the real LED1's
// bearing and pitch (the mirror is far higher), never a second leader, and its position is right
// wherever the range is reported valid. Where LED3 lies along the line of sight and shares a blob
// with LED1 or LED2 the range is biased and correctly reported invalid (5 of the 135 poses).
TEST(VisionReflections, MirroredLedsAboveAreRejected) {
  const BluebotModel model;
  Vision vision(model, unsmoothed());
  Synth synth(model);
  int checked = 0, range_valid = 0;
  for (double observer_depth : {0.3, 0.6, 1.0}) {
    for (double leader_depth : {0.1, 0.4, 0.8}) {
      for (double b : {-120.0, -30.0, 0.0, 45.0, 100.0}) {
        for (double yaw : {-90.0, 0.0, 60.0}) {
          const double dz = leader_depth - observer_depth;
          const double horizontal = 0.6;
          const double d = std::hypot(horizontal, dz);
          const RelPose pose{d, deg2rad(b), std::atan2(dz, horizontal), deg2rad(yaw)};
          synth.clear();
          for (const auto& p : test::led_points(model, pose)) {
            synth.draw_led(p);
            synth.draw_led(test::mirrored(p, observer_depth));
          }
          const LeaderEstimate& e = vision.process(synth.left(), synth.right(), 0, 0);
          ASSERT_TRUE(e.seen);
          ASSERT_EQ(e.leaders.size(), 1u) << observer_depth << " " << leader_depth << " " << b;
          const LeaderObservation& o = e.leaders[0];
          const Eigen::Vector3d led1 = pose.led1();
          EXPECT_LT(std::fabs(rad2deg(wrap_angle(o.bearing_rad - bearing_of(led1)))), 1.0)
              << observer_depth << " " << leader_depth << " " << b << " " << yaw;
          EXPECT_LT(std::fabs(rad2deg(o.pitch_rad - pitch_of(led1))), 1.0)
              << observer_depth << " " << leader_depth << " " << b << " " << yaw;
          if (o.distance_valid) {
            EXPECT_LT((o.position_m - led1).norm(), 0.05 * d)
                << observer_depth << " " << leader_depth << " " << b << " " << yaw;
            ++range_valid;
          }
          ++checked;
        }
      }
    }
  }
  EXPECT_EQ(checked, 135);
  EXPECT_GE(range_valid, 117);  // measured: 117 of 135
}

TEST(VisionReflections, LampFarAboveIsNotTheLeader) {
  const BluebotModel model;
  Vision vision(model, unsmoothed());
  Synth synth(model);
  for (double lamp_bearing : {-60.0, 0.0, 30.0, 90.0}) {
    const RelPose pose{0.8, deg2rad(30.0), deg2rad(5.0), deg2rad(90.0)};
    synth.clear();
    synth.draw_leader(pose);
    // A ceiling lamp: a big blob 60 degrees up, and a small one right above the leader.
    const double up = deg2rad(-60.0), lb = deg2rad(lamp_bearing);
    synth.draw_point(Eigen::Vector3d(std::cos(up) * std::cos(lb), std::cos(up) * std::sin(lb),
                                     std::sin(up)),
                     4.0);
    synth.draw_led(pose.led1() + Eigen::Vector3d(0, 0, -0.5));
    const LeaderEstimate& e = vision.process(synth.left(), synth.right(), 0, 0);
    ASSERT_TRUE(e.seen);
    EXPECT_LT((e.leaders[0].position_m - pose.led1()).norm(), 0.04) << lamp_bearing;
  }
}

TEST(VisionLoneBlob, FarLeaderIsOneBlobWithABearingOnly) {
  // At 3.5 m the 86 mm pair is ~1.4 deg apart: one blob. Reported as a leader without range or
  // heading (lone_blob: bearing), or not at all (ignore).
  const BluebotModel model;
  const RelPose pose{3.5, deg2rad(50.0), deg2rad(2.0), deg2rad(90.0)};
  Synth synth(model);
  synth.draw_leader(pose);
  {
    Vision vision(model, unsmoothed());
    const LeaderEstimate& e = vision.process(synth.left(), synth.right(), 0, 0);
    ASSERT_EQ(e.num_blobs, 1);
    ASSERT_TRUE(e.seen);
    ASSERT_EQ(e.leaders.size(), 1u);
    const LeaderObservation& o = e.leaders[0];
    EXPECT_EQ(o.num_blobs, 1);
    EXPECT_FALSE(o.distance_valid);
    EXPECT_FALSE(o.heading_valid);
    EXPECT_NEAR(o.bearing_rad, pose.bearing_rad, deg2rad(2.5));
    EXPECT_EQ(vision.stats().lone_blobs, 1);
  }
  VisionParams p = unsmoothed();
  p.lone_blob = LoneBlob::kIgnore;
  Vision ignore(model, p);
  EXPECT_FALSE(ignore.process(synth.left(), synth.right(), 0, 0).seen);
}

TEST(VisionLoneBlob, BlobHighInSnellsWindowIsNotALeader) {
  const BluebotModel model;
  Synth synth(model);
  const double up = deg2rad(-60.0);
  synth.draw_led(3.0 * Eigen::Vector3d(std::cos(up), 0.0, std::sin(up)));
  Vision vision(model, unsmoothed());
  EXPECT_FALSE(vision.process(synth.left(), synth.right(), 0, 0).seen);
}

TEST(VisionHeading, Led3MergedIntoLed1GivesAGuessNotAValidHeading) {
  // Seen from behind, a few degrees off the leader's axis, LED3 shares LED1's blob and pulls it
  // aside: the heading is reported invalid, with a guess (leader heading away) from the pull.
  const BluebotModel model;
  Vision vision(model, unsmoothed());
  Synth synth(model);
  int guessed = 0;
  for (double off : {-6.0, -3.0, 0.0, 3.0, 6.0}) {
    const double b = deg2rad(20.0);
    const RelPose pose{0.6, b, 0.0, b + deg2rad(off)};
    synth.clear();
    synth.draw_leader(pose);
    const LeaderEstimate& e = vision.process(synth.left(), synth.right(), 0, 0);
    ASSERT_TRUE(e.seen) << off;
    const LeaderObservation& o = e.leaders[0];
    if (o.num_blobs != 2) continue;
    ++guessed;
    EXPECT_FALSE(o.heading_valid) << off;
    ASSERT_TRUE(std::isfinite(o.heading_rad)) << off;
    EXPECT_LT(rad2deg(std::fabs(wrap_angle(o.heading_rad - pose.yaw_rad))), 3.0) << off;
  }
  EXPECT_GE(guessed, 3);
}

TEST(VisionPairs, TwoSmallBlobsFarApartInPitchAreNotALeaderUpClose) {
  // A far leader's merged LEDs (one small blob at the horizon) under their surface reflection
  // (a small blob 33 deg higher at the same azimuth) solve, as a pair, to a leader 0.13 m away,
  // whose LEDs would be large blobs. Not a pair: the lower blob is the leader, bearing only.
  const BluebotModel model;
  const double az = deg2rad(40.0), up = deg2rad(-33.0);
  Synth synth(model);
  synth.draw_led(3.0 * Eigen::Vector3d(std::cos(az), std::sin(az), 0.0));
  synth.draw_led(3.6 * Eigen::Vector3d(std::cos(up) * std::cos(az), std::cos(up) * std::sin(az),
                                       std::sin(up)));
  Vision vision(model, unsmoothed());
  const LeaderEstimate& e = vision.process(synth.left(), synth.right(), 0, 0);
  ASSERT_TRUE(e.seen);
  EXPECT_FALSE(e.leaders[0].distance_valid);
  EXPECT_EQ(e.leaders[0].num_blobs, 1);
  EXPECT_NEAR(e.leaders[0].bearing_rad, az, deg2rad(1.0));
  EXPECT_NEAR(e.leaders[0].pitch_rad, 0.0, deg2rad(1.0));
  // Without the rule the two blobs are read as a leader 0.13 m away.
  VisionParams p = unsmoothed();
  p.pair_min_area_frac = 0.0;
  Vision off(model, p);
  const LeaderEstimate& g = off.process(synth.left(), synth.right(), 0, 0);
  ASSERT_TRUE(g.seen);
  EXPECT_TRUE(g.leaders[0].distance_valid);
  EXPECT_LT(g.leaders[0].distance_m, 0.2);
}

TEST(VisionLeaders, TwoLeadersNearestFirst) {
  const BluebotModel model;
  Vision vision(model, unsmoothed());
  Synth synth(model);
  const RelPose near{0.5, deg2rad(60.0), deg2rad(10.0), deg2rad(45.0)};
  const RelPose far{1.2, deg2rad(-40.0), deg2rad(-5.0), deg2rad(-120.0)};
  synth.draw_leader(far);
  synth.draw_leader(near);
  const LeaderEstimate& e = vision.process(synth.left(), synth.right(), 0, 0);
  ASSERT_EQ(e.leaders.size(), 2u);
  EXPECT_NEAR(e.leaders[0].distance_m, 0.5, 0.025);
  EXPECT_NEAR(e.leaders[1].distance_m, 1.2, 0.12);
  EXPECT_NEAR(e.leaders[0].bearing_rad, near.bearing_rad, deg2rad(1.0));
  EXPECT_NEAR(e.leaders[1].bearing_rad, far.bearing_rad, deg2rad(1.0));
}

TEST(VisionLeaders, MaxLeadersCapsTheList) {
  const BluebotModel model;
  VisionParams p = unsmoothed();
  p.max_leaders = 1;
  Vision vision(model, p);
  Synth synth(model);
  synth.draw_leader(RelPose{1.0, deg2rad(-50.0), 0.0, 0.5});
  synth.draw_leader(RelPose{0.4, deg2rad(120.0), 0.0, 0.5});
  const LeaderEstimate& e = vision.process(synth.left(), synth.right(), 0, 0);
  ASSERT_EQ(e.leaders.size(), 1u);
  EXPECT_NEAR(e.leaders[0].distance_m, 0.4, 0.02);
}

TEST(VisionCycle, NothingSeenIsReportedWithStamps) {
  const BluebotModel model;
  Vision vision(model, VisionParams{});
  Synth synth(model);
  const LeaderEstimate& e = vision.process(synth.left(), synth.right(), 123456, 42);
  EXPECT_FALSE(e.seen);
  EXPECT_EQ(e.utime, 123456);
  EXPECT_EQ(e.tick, 42);
  EXPECT_TRUE(e.leaders.empty());
}

TEST(VisionCycle, OneCameraMissingStillSeesItsSide) {
  const BluebotModel model;
  Vision vision(model, unsmoothed());
  Synth synth(model);
  synth.draw_leader(RelPose{0.7, deg2rad(-90.0), 0.0, 0.3});
  EXPECT_TRUE(vision.process(synth.left(), nullptr, 0, 0).seen);
  EXPECT_FALSE(vision.process(nullptr, synth.right(), 0, 0).seen);
  EXPECT_FALSE(vision.process(nullptr, nullptr, 0, 0).seen);
}

TEST(VisionCycle, FrontOverlapDuplicatesAreMerged) {
  const BluebotModel model;
  Vision vision(model, unsmoothed());
  Synth synth(model);
  synth.draw_leader(RelPose{0.8, deg2rad(5.0), deg2rad(10.0), deg2rad(90.0)});
  const LeaderEstimate& e = vision.process(synth.left(), synth.right(), 0, 0);
  EXPECT_EQ(vision.stats().duplicates, 3);
  EXPECT_EQ(e.num_blobs, 3);
  ASSERT_TRUE(e.seen);
}

TEST(VisionSmoothing, MovingAverageOnDistance) {
  const BluebotModel model;
  VisionParams p;
  p.smoothing_alpha = 0.3;
  Vision vision(model, p);
  auto rays_at = [&](double d, Eigen::Vector3d* rays) {
    const auto pts = test::led_points(model, RelPose{d, 0.7, 0.2, 1.0});
    for (int i = 0; i < 3; ++i) rays[i] = pts[i].normalized();
  };
  Eigen::Vector3d rays[3];
  rays_at(1.0, rays);
  EXPECT_NEAR(vision.process_rays(rays, 3, 0, 0).leaders[0].distance_m, 1.0, 1e-9);
  rays_at(2.0, rays);
  const LeaderObservation o = vision.process_rays(rays, 3, 0, 1).leaders[0];
  EXPECT_NEAR(o.distance_m, 0.3 * 2.0 + 0.7 * 1.0, 1e-9);
  EXPECT_NEAR(o.position_m.norm(), o.distance_m, 1e-9);
  vision.reset();
  EXPECT_NEAR(vision.process_rays(rays, 3, 0, 2).leaders[0].distance_m, 2.0, 1e-9);
  vision.process_rays(rays, 0, 0, 3);  // unseen: the history ends
  rays_at(1.0, rays);
  EXPECT_NEAR(vision.process_rays(rays, 3, 0, 4).leaders[0].distance_m, 1.0, 1e-9);
}

TEST(VisionDeterminism, SameBitsInSameBitsOut) {
  const BluebotModel model;
  Synth synth(model);
  synth.draw_leader(RelPose{0.9, deg2rad(-35.0), deg2rad(12.0), deg2rad(77.0)});
  synth.draw_leader(RelPose{1.4, deg2rad(100.0), deg2rad(-20.0), deg2rad(-10.0)});
  Vision a(model, VisionParams{}), b(model, VisionParams{});
  for (int i = 0; i < 3; ++i) a.process(synth.left(), synth.right(), i, i);
  b.process(synth.left(), synth.right(), 0, 0);
  b.process(synth.left(), synth.right(), 1, 1);
  b.process(synth.left(), synth.right(), 2, 2);
  const LeaderEstimate& ea = a.estimate();
  const LeaderEstimate& eb = b.estimate();
  ASSERT_EQ(ea.leaders.size(), eb.leaders.size());
  ASSERT_EQ(ea.leaders.size(), 2u);
  for (size_t i = 0; i < ea.leaders.size(); ++i) {
    const LeaderObservation &x = ea.leaders[i], &y = eb.leaders[i];
    EXPECT_EQ(std::memcmp(&x.distance_m, &y.distance_m, sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(&x.heading_rad, &y.heading_rad, sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(x.position_m.data(), y.position_m.data(), 3 * sizeof(double)), 0);
    EXPECT_EQ(x.heading_valid, y.heading_valid);
  }
}

}  // namespace
}  // namespace shoal::vision
