// The authors' simulator's LED labelling (pitch_order.h) on exact rays: exact position and
// heading in general, the mislabelling it makes from straight behind when the follower is
// above the leader's plane, and the Vision's grouping of rays in threes.
#include <gtest/gtest.h>

#include <cmath>

#include "shoal/frames.h"
#include "shoal/vision/pitch_order.h"
#include "shoal/vision/vision.h"

namespace shoal::vision {
namespace {

// The three LED rays of a leader with LED1 at `p1` (observer frame) and heading `h`.
void leader_rays(const BluebotModel& m, const Eigen::Vector3d& p1, double h, Eigen::Vector3d out[3]) {
  for (int i = 0; i < 3; ++i) out[i] = (p1 + rot_z(h) * m.leds_m[static_cast<size_t>(i)]).normalized();
}

TEST(PitchOrder, ExactRaysGiveTheExactPositionAndHeading) {
  const BluebotModel m;
  for (const double h : {0.3, 1.2, -2.0, 2.9}) {
    const Eigen::Vector3d p1(0.6, -0.4, -0.05);  // leader 5 cm above
    Eigen::Vector3d rays[3];
    leader_rays(m, p1, h, rays);
    LeaderObservation o;
    ASSERT_TRUE(parse_pitch_order(rays, m, &o));
    EXPECT_NEAR((o.position_m - p1).norm(), 0.0, 1e-9) << h;
    EXPECT_NEAR(wrap_angle(o.heading_rad - h), 0.0, 1e-9) << h;
    EXPECT_NEAR(o.bearing_rad, std::atan2(-0.4, 0.6), 1e-12);
  }
}

TEST(PitchOrder, FromStraightBehindAndAboveLed3IsTakenForLed1) {
  // Leader 0.5 m ahead, 2 cm below, heading away: LED1 and LED3 share LED2's azimuth; LED3,
  // farther, looks higher (smaller pitch), so the rule labels it LED1 and the heading flips.
  const BluebotModel m;
  const Eigen::Vector3d p1(0.5, 0.0, 0.02);
  Eigen::Vector3d rays[3];
  leader_rays(m, p1, 0.0, rays);
  LeaderObservation o;
  ASSERT_TRUE(parse_pitch_order(rays, m, &o));
  EXPECT_GT(std::fabs(wrap_angle(o.heading_rad)), deg2rad(90.0));
  // From below the plane the lower-pitch ray is LED1's: right.
  leader_rays(m, Eigen::Vector3d(0.5, 0.0, -0.02), 0.0, rays);
  ASSERT_TRUE(parse_pitch_order(rays, m, &o));
  EXPECT_NEAR(wrap_angle(o.heading_rad), 0.0, 1e-9);
  EXPECT_NEAR(o.distance_m, std::hypot(0.5, 0.02), 1e-9);
}

TEST(PitchOrder, VisionReadsRaysInGroupsOfThreeNearestFirst) {
  const BluebotModel m;
  VisionParams p;
  p.ray_parse = RayParse::kPitchOrder;
  Vision v(m, p);
  Eigen::Vector3d rays[7];
  leader_rays(m, {1.5, 0.5, -0.1}, 0.5, rays);
  leader_rays(m, {0.7, -0.2, -0.1}, -1.0, rays + 3);
  rays[6] = Eigen::Vector3d(1, 0, 0);  // an incomplete group: ignored
  const LeaderEstimate& e = v.process_rays(rays, 7, 5, 1);
  ASSERT_TRUE(e.seen);
  ASSERT_EQ(e.leaders.size(), 2u);
  EXPECT_NEAR(e.leaders[0].position_m.x(), 0.7, 1e-9);
  EXPECT_NEAR(e.leaders[0].heading_rad, -1.0, 1e-9);
  EXPECT_NEAR(e.leaders[1].position_m.y(), 0.5, 1e-9);
  EXPECT_FALSE(v.process_rays(rays, 0, 6, 2).seen);
}

}  // namespace
}  // namespace shoal::vision
