// The vision's per-cycle blob record (Vision::blob_debug()) and its message: on images made by
// synth.h, each blob's role is checked against what the test drew there (the LEDs' projections
// through the lens model, their mirror images in the surface, a lamp, glare), never against the
// vision's own output.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "shoal/channels.h"
#include "shoal/frames.h"
#include "shoal/vision/blobs_message.h"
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

// Blobs of the record within tol_px of where `p` projects in camera `cam`.
std::vector<int> blobs_at(const std::vector<BlobDebug>& rec, const Synth& synth, int cam,
                          const Eigen::Vector3d& p, double tol_px) {
  std::vector<int> found;
  double u, v;
  if (!synth.project(cam, p, &u, &v)) return found;
  for (size_t i = 0; i < rec.size(); ++i) {
    const BlobDebug& b = rec[i];
    if (b.camera == cam && std::hypot(b.u_px - u, b.v_px - v) <= tol_px) {
      found.push_back(static_cast<int>(i));
    }
  }
  return found;
}

int count_role(const std::vector<BlobDebug>& rec, BlobRole role) {
  int n = 0;
  for (const BlobDebug& b : rec) n += b.role == role;
  return n;
}

TEST(VisionBlobDebug, LedsReflectionAndNoiseAreMarked) {
  const BluebotModel model;
  Vision vision(model, unsmoothed());
  Synth synth(model);
  // A leader 0.6 m off horizontally on the right, a little higher, broadside (LED3 well apart
  // from LED1), under a surface 0.5 m above the observer's LED1 that mirrors all three LEDs.
  const double observer_depth = 0.5, dz = -0.1, horizontal = 0.6;
  const RelPose pose{std::hypot(horizontal, dz), deg2rad(100.0), std::atan2(dz, horizontal),
                     deg2rad(10.0)};
  const auto leds = test::led_points(model, pose);
  for (const auto& p : leds) {
    synth.draw_led(p);
    synth.draw_led(test::mirrored(p, observer_depth));
  }
  // A speck of noise on the other side, 60 degrees up: inside Snell's window, alone.
  const double up = deg2rad(-60.0), side = deg2rad(-80.0);
  const Eigen::Vector3d noise(std::cos(up) * std::cos(side), std::cos(up) * std::sin(side),
                              std::sin(up));
  synth.draw_point(noise, 1.0);

  const LeaderEstimate& e = vision.process(synth.left(), synth.right(), 0, 0);
  ASSERT_EQ(e.leaders.size(), 1u);
  ASSERT_EQ(e.leaders[0].num_blobs, 3);
  const std::vector<BlobDebug>& rec = vision.blob_debug();

  // Each LED: one blob where it was drawn in each camera that sees it, marked as that LED of
  // leader 0, or as the duplicate of that blob in the other camera.
  const BlobRole led_role[3] = {BlobRole::kLed1, BlobRole::kLed2, BlobRole::kLed3};
  for (int i = 0; i < 3; ++i) {
    int marked = 0, seen_in = 0;
    for (int cam = 0; cam < 2; ++cam) {
      double u, v;
      if (!synth.project(cam, leds[static_cast<size_t>(i)], &u, &v)) continue;
      const std::vector<int> at = blobs_at(rec, synth, cam, leds[static_cast<size_t>(i)], 1.0);
      if (at.empty()) continue;  // outside this camera's circle
      ++seen_in;
      ASSERT_EQ(at.size(), 1u) << "LED" << i + 1 << " camera " << cam;
      const BlobDebug& b = rec[static_cast<size_t>(at[0])];
      if (b.role == BlobRole::kDuplicate) {
        ASSERT_GE(b.twin, 0);
        EXPECT_EQ(rec[static_cast<size_t>(b.twin)].role, led_role[i]);
        EXPECT_EQ(rec[static_cast<size_t>(b.twin)].twin, at[0]);
        continue;
      }
      EXPECT_EQ(b.role, led_role[i]) << "LED" << i + 1 << " camera " << cam;
      EXPECT_EQ(b.leader, 0);
      EXPECT_EQ(b.reason, BlobReject::kNone);
      ++marked;
    }
    EXPECT_GE(seen_in, 1) << "LED" << i + 1;
    EXPECT_EQ(marked, 1) << "LED" << i + 1;
  }
  EXPECT_EQ(count_role(rec, BlobRole::kLed1), 1);
  EXPECT_EQ(count_role(rec, BlobRole::kLed2), 1);
  EXPECT_EQ(count_role(rec, BlobRole::kLed3), 1);

  // The mirror images: every blob drawn there is the leader's reflection (or its duplicate).
  int reflections = 0;
  for (const auto& p : leds) {
    for (int cam = 0; cam < 2; ++cam) {
      for (int k : blobs_at(rec, synth, cam, test::mirrored(p, observer_depth), 1.5)) {
        const BlobDebug& b = rec[static_cast<size_t>(k)];
        if (b.role == BlobRole::kDuplicate) continue;
        EXPECT_EQ(b.role, BlobRole::kReflection) << "blob " << k;
        EXPECT_EQ(b.leader, 0);
        ++reflections;
      }
    }
  }
  EXPECT_GE(reflections, 2);
  EXPECT_EQ(count_role(rec, BlobRole::kReflection), reflections);

  // The noise speck: found, and neither a leader's LED nor a reflection.
  int noise_blobs = 0;
  for (int cam = 0; cam < 2; ++cam) {
    for (int k : blobs_at(rec, synth, cam, noise, 1.0)) {
      const BlobRole r = rec[static_cast<size_t>(k)].role;
      EXPECT_TRUE(r == BlobRole::kUnused || r == BlobRole::kRejected ||
                  r == BlobRole::kDuplicate)
          << "blob " << k << " role " << static_cast<int>(r);
      EXPECT_EQ(rec[static_cast<size_t>(k)].leader, -1);
      ++noise_blobs;
    }
  }
  EXPECT_GE(noise_blobs, 1);
}

TEST(VisionBlobDebug, FrontOverlapDuplicatesPointAtTheirTwins) {
  const BluebotModel model;
  Vision vision(model, unsmoothed());
  Synth synth(model);
  synth.draw_leader(RelPose{0.8, deg2rad(5.0), deg2rad(10.0), deg2rad(90.0)});
  ASSERT_TRUE(vision.process(synth.left(), synth.right(), 0, 0).seen);
  const std::vector<BlobDebug>& rec = vision.blob_debug();
  ASSERT_EQ(vision.stats().duplicates, 3);
  EXPECT_EQ(count_role(rec, BlobRole::kDuplicate), 3);
  for (size_t i = 0; i < rec.size(); ++i) {
    if (rec[i].role != BlobRole::kDuplicate) continue;
    const int t = rec[i].twin;
    ASSERT_GE(t, 0);
    EXPECT_NE(rec[static_cast<size_t>(t)].camera, rec[i].camera);
    EXPECT_EQ(rec[static_cast<size_t>(t)].twin, static_cast<int>(i));
    EXPECT_EQ(rec[static_cast<size_t>(t)].leader, 0);
  }
}

TEST(VisionBlobDebug, LoneBlobHighInSnellsWindowIsRejected) {
  const BluebotModel model;
  Synth synth(model);
  const double up = deg2rad(-60.0);
  synth.draw_led(3.0 * Eigen::Vector3d(std::cos(up), 0.0, std::sin(up)));
  Vision vision(model, unsmoothed());
  EXPECT_FALSE(vision.process(synth.left(), synth.right(), 0, 0).seen);
  const std::vector<BlobDebug>& rec = vision.blob_debug();
  ASSERT_FALSE(rec.empty());
  for (const BlobDebug& b : rec) {
    if (b.role == BlobRole::kDuplicate) continue;
    EXPECT_EQ(b.role, BlobRole::kRejected);
    EXPECT_EQ(b.reason, BlobReject::kAboveSnell);
  }
}

TEST(VisionBlobDebug, FarLeaderIsOneLoneBlob) {
  const BluebotModel model;
  Synth synth(model);
  synth.draw_leader(RelPose{3.5, deg2rad(50.0), deg2rad(2.0), deg2rad(90.0)});
  Vision vision(model, unsmoothed());
  ASSERT_EQ(vision.process(synth.left(), synth.right(), 0, 0).leaders.size(), 1u);
  EXPECT_EQ(count_role(vision.blob_debug(), BlobRole::kLone), 1);
  for (const BlobDebug& b : vision.blob_debug()) {
    if (b.role == BlobRole::kLone) { EXPECT_EQ(b.leader, 0); }
  }
}

TEST(VisionBlobDebug, GlareTooBigIsRecordedAsRejected) {
  const BluebotModel model;
  Synth synth(model);
  synth.draw_leader(RelPose{0.6, deg2rad(-100.0), 0.0, deg2rad(0.0)});
  // About 2800 pixels: more than max_blob_px (1500).
  synth.draw_disc(1, 60.0, 60.0, 30.0, 255);
  Vision vision(model, unsmoothed());
  ASSERT_TRUE(vision.process(synth.left(), synth.right(), 0, 0).seen);
  int big = 0;
  for (const BlobDebug& b : vision.blob_debug()) {
    if (b.reason != BlobReject::kTooBig) continue;
    ++big;
    EXPECT_EQ(b.role, BlobRole::kRejected);
    EXPECT_EQ(b.camera, 1);
    EXPECT_NEAR(b.u_px, 60.0, 0.5);
    EXPECT_NEAR(b.v_px, 60.0, 0.5);
    EXPECT_GT(b.pixels, 1500);
  }
  EXPECT_EQ(big, 1);
  EXPECT_EQ(count_role(vision.blob_debug(), BlobRole::kLed1), 1);
}

// The vision takes raw frames (turned by 180 degrees, image_t.lcm) and records centroids in the
// upright image: a spot at raw row 50, column 60 is upright pixel (u, v) = (W - 61, H - 51).
TEST(VisionBlobDebug, CentroidsOfARawFrameAreUprightPixels) {
  const BluebotModel model;
  const int w = model.lens.width_px, h = model.lens.height_px;
  std::vector<uint8_t> raw(static_cast<size_t>(w * h), 0);
  for (int row = 49; row <= 51; ++row) {
    for (int col = 59; col <= 61; ++col) raw[static_cast<size_t>(row * w + col)] = 200;
  }
  Vision vision(model, unsmoothed());
  vision.process(raw.data(), nullptr, 0, 0);
  ASSERT_EQ(vision.blob_debug().size(), 1u);
  const BlobDebug& b = vision.blob_debug()[0];
  EXPECT_EQ(b.camera, 0);
  EXPECT_NEAR(b.u_px, w - 1 - 60, 1e-9);
  EXPECT_NEAR(b.v_px, h - 1 - 50, 1e-9);
  EXPECT_EQ(b.pixels, 9);
}

TEST(VisionBlobDebug, AnalyticRaysLeaveNoBlobs) {
  const BluebotModel model;
  Vision vision(model, unsmoothed());
  Synth synth(model);
  synth.draw_leader(RelPose{0.6, deg2rad(-100.0), 0.0, deg2rad(0.0)});
  vision.process(synth.left(), synth.right(), 0, 0);
  ASSERT_FALSE(vision.blob_debug().empty());
  const auto pts = test::led_points(model, RelPose{0.9, 1.0, 0.1, 0.4});
  Eigen::Vector3d rays[3];
  for (int i = 0; i < 3; ++i) rays[i] = pts[static_cast<size_t>(i)].normalized();
  EXPECT_TRUE(vision.process_rays(rays, 3, 0, 0).seen);
  EXPECT_TRUE(vision.blob_debug().empty());
}

TEST(VisionBlobMessage, RoundTripsWithItsCounts) {
  EXPECT_EQ(channels::blobs(3), "SHOAL_R3_BLOBS");
  const BluebotModel model;
  Vision vision(model, unsmoothed());
  vision.set_robot_id(3);
  Synth synth(model);
  const RelPose pose{0.8, deg2rad(5.0), deg2rad(10.0), deg2rad(90.0)};
  for (const auto& p : test::led_points(model, pose)) {
    synth.draw_led(p);
    synth.draw_led(test::mirrored(p, 0.4));
  }
  vision.process(synth.left(), synth.right(), 1234567, 89);
  const std::vector<BlobDebug>& rec = vision.blob_debug();
  vision_blobs_t msg;
  to_message(vision, &msg);
  std::vector<uint8_t> buf(static_cast<size_t>(msg.getEncodedSize()));
  ASSERT_EQ(msg.encode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  vision_blobs_t back;
  ASSERT_EQ(back.decode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  EXPECT_EQ(back.utime, 1234567);
  EXPECT_EQ(back.tick, 89);
  EXPECT_EQ(back.robot_id, 3);
  EXPECT_EQ(back.num_omitted, 0);
  ASSERT_EQ(back.num_blobs, static_cast<int>(rec.size()));
  ASSERT_EQ(back.blobs.size(), rec.size());
  int roles[8] = {};
  for (size_t i = 0; i < rec.size(); ++i) {
    const vision_blob_t& m = back.blobs[i];
    EXPECT_EQ(m.camera, rec[i].camera);
    EXPECT_NEAR(m.u_px, rec[i].u_px, 1e-4);
    EXPECT_NEAR(m.v_px, rec[i].v_px, 1e-4);
    EXPECT_EQ(m.pixels, rec[i].pixels);
    EXPECT_EQ(m.role, static_cast<int>(rec[i].role));
    EXPECT_EQ(m.reason, static_cast<int>(rec[i].reason));
    EXPECT_EQ(m.leader, rec[i].leader);
    EXPECT_EQ(m.twin, rec[i].twin);
    ASSERT_TRUE(m.role >= 0 && m.role < 8);
    ++roles[m.role];
  }
  EXPECT_EQ(roles[vision_blob_t::ROLE_LED1], 1);
  EXPECT_EQ(roles[vision_blob_t::ROLE_LED2], 1);
  EXPECT_EQ(roles[vision_blob_t::ROLE_LED3], 1);
  EXPECT_EQ(roles[vision_blob_t::ROLE_DUPLICATE], vision.stats().duplicates);
  EXPECT_GE(roles[vision_blob_t::ROLE_REFLECTION], 2);
}

TEST(VisionBlobMessage, BlobsBeyondTheCapAreCounted) {
  const BluebotModel model;
  VisionParams p = unsmoothed();
  p.max_blobs_per_camera = 40;
  Vision vision(model, p);
  Synth synth(model);
  // A 10 x 10 grid of specks in the left image: 100 blobs, more than the left camera keeps (40,
  // and 40 of the 60 overflowing are recorded) and the message carries (64).
  for (int i = 0; i < 10; ++i) {
    for (int j = 0; j < 10; ++j) synth.draw_disc(0, 80.0 + 8.0 * i, 50.0 + 8.0 * j, 1.0, 255);
  }
  vision.process(synth.left(), synth.right(), 0, 0);
  const std::vector<BlobDebug>& rec = vision.blob_debug();
  const int per_cam = p.max_blobs_per_camera;
  ASSERT_EQ(static_cast<int>(rec.size()), 2 * per_cam);  // kept, then as many dropped recorded
  int overflow = 0;
  for (const BlobDebug& b : rec) overflow += b.reason == BlobReject::kOverflow;
  EXPECT_EQ(overflow, per_cam);
  vision_blobs_t msg;
  to_message(vision, &msg);
  EXPECT_EQ(msg.num_blobs, vision_blobs_t::MAX_BLOBS);
  EXPECT_EQ(msg.num_omitted, static_cast<int>(rec.size()) - vision_blobs_t::MAX_BLOBS);
  for (const vision_blob_t& b : msg.blobs) EXPECT_LT(b.twin, msg.num_blobs);
  // Full, it still fits one Ethernet frame: one datagram, never fragmented by LCM or IP.
  EXPECT_LE(msg.getEncodedSize(), 1400);
}

}  // namespace
}  // namespace shoal::vision
