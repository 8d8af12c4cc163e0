// The vision node on an in-process LCM bus (memq://): one estimate per cycle, stamped with its
// inputs, half cycles released by the sim's tick, and bad input counted and dropped. The "sim" is
// this test, publishing on the same bus.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "shoal/bus_transport.h"
#include "shoal/channels.h"
#include "shoal/convert.h"
#include "shoal/vision/node.h"
#include "synth.h"

namespace shoal::vision {
namespace {

constexpr int kRobot = 1;

class VisionNodeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    VisionNodeOptions opt;
    opt.robot_id = kRobot;
    opt.listen_url = "memq://";
    node_ = std::make_unique<VisionNode>(model_, VisionParams{}, opt, &bus_);
    subs_ = subscribe_node(*node_, bus_);
    subs_.push_back(bus_.in().subscribe<leader_estimate_t>(
        channels::leader(kRobot),
        [this](const std::string&, const leader_estimate_t& e) { estimates_.push_back(e); }));
    subs_.push_back(bus_.in().subscribe<vision_blobs_t>(
        channels::blobs(kRobot), [this](const std::string&, const vision_blobs_t&) { ++blobs_; }));
    node_->start(0.0);
  }
  void drain() {
    while (bus_.in().handle(0) > 0) {
    }
  }
  led_rays_t rays_of(const test::RelPose& pose, int64_t tick) const {
    led_rays_t m{};
    m.utime = tick * 200000;
    m.tick = tick;
    m.robot_id = kRobot;
    for (const Eigen::Vector3d& p : test::led_points(model_, pose)) {
      const Eigen::Vector3d r = p.normalized();
      m.rays.push_back({r.x(), r.y(), r.z()});
    }
    m.num_rays = static_cast<int16_t>(m.rays.size());
    return m;
  }
  // Publishes camera `cam`'s frame of `tick`: `pixels` (a raw frame), or a dark one.
  void image(int cam, int64_t tick, int width = 0, const uint8_t* pixels = nullptr) {
    image_t m{};
    m.utime = tick * 200000;
    m.tick = tick;
    m.robot_id = kRobot;
    m.camera = static_cast<int8_t>(cam);
    m.width = static_cast<int16_t>(width ? width : model_.lens.width_px);
    m.height = static_cast<int16_t>(model_.lens.height_px);
    m.pixel_format = image_t::FORMAT_GRAY8;
    m.size = m.width * m.height;
    m.data.assign(static_cast<size_t>(m.size), 0);
    if (pixels) m.data.assign(pixels, pixels + m.size);
    bus_.main().publish(channels::camera(kRobot, cam), m);
    drain();
  }
  void tick(int64_t k, bool final_tick = false) {
    tick_t t{};
    t.tick = k;
    t.final_tick = final_tick;
    bus_.main().publish(channels::kTick, t);
    drain();
  }

  BluebotModel model_;
  BusTransport bus_{kRobot, "memq://", "memq://"};
  std::unique_ptr<VisionNode> node_;
  std::vector<Subscription> subs_;
  std::vector<leader_estimate_t> estimates_;
  int blobs_ = 0;
};

TEST_F(VisionNodeTest, RaysGiveOneEstimateStampedWithTheirTick) {
  bus_.main().publish(channels::led_rays(kRobot), rays_of({0.8, 0.2, 0.05, 0.3}, 9));
  drain();
  ASSERT_EQ(estimates_.size(), 1u);
  const leader_estimate_t& e = estimates_[0];
  EXPECT_EQ(e.tick, 9);
  EXPECT_EQ(e.utime, 1800000);
  EXPECT_EQ(e.robot_id, kRobot);
  ASSERT_TRUE(e.seen);
  EXPECT_NEAR(e.leaders[0].distance_m, 0.8, 1e-6);
  EXPECT_NEAR(e.leaders[0].bearing_rad, 0.2, 1e-9);
  EXPECT_EQ(blobs_, 0);  // the blob record is for image cycles only
}

TEST_F(VisionNodeTest, RaysOfAnotherRobotOrTruncatedDoNotDecode) {
  led_rays_t other = rays_of({0.8, 0.0, 0.0, 0.0}, 1);
  other.robot_id = kRobot + 1;
  bus_.main().publish(channels::led_rays(kRobot), other);
  const led_rays_t whole = rays_of({0.8, 0.0, 0.0, 0.0}, 2);
  std::vector<uint8_t> bytes(static_cast<size_t>(whole.getEncodedSize()));
  whole.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  bus_.main().publish_raw(channels::led_rays(kRobot), bytes.data(),
                          static_cast<int>(bytes.size()) - 8);  // the last ray cut short
  drain();
  EXPECT_TRUE(estimates_.empty());
  EXPECT_EQ(bus_.in().stats().decode_errors, 2u);
}

TEST_F(VisionNodeTest, BothImagesOfATickAreOneCycleWithItsBlobRecord) {
  image(0, 3);
  EXPECT_TRUE(estimates_.empty());
  image(1, 3);
  ASSERT_EQ(estimates_.size(), 1u);
  EXPECT_EQ(estimates_[0].tick, 3);
  EXPECT_FALSE(estimates_[0].seen);  // dark images
  EXPECT_EQ(blobs_, 1);
  EXPECT_EQ(node_->pairing().complete, 1u);
}

// Frames on the bus are raw, as the cameras deliver them (synth.h draws them so): a leader
// ahead-right and above reads at its bearing and pitch.
TEST_F(VisionNodeTest, RawFramesOfALeaderGiveItsBearingAndPitch) {
  const test::RelPose pose{0.6, deg2rad(40.0), deg2rad(-15.0), deg2rad(120.0)};
  test::Synth synth(model_);
  synth.draw_leader(pose);
  image(0, 7, 0, synth.left());
  image(1, 7, 0, synth.right());
  ASSERT_EQ(estimates_.size(), 1u);
  ASSERT_TRUE(estimates_[0].seen);
  const leader_obs_t& o = estimates_[0].leaders[0];
  EXPECT_NEAR(o.bearing_rad, pose.bearing_rad, deg2rad(1.0));
  EXPECT_NEAR(o.pitch_rad, pose.pitch_rad, deg2rad(1.0));
}

TEST_F(VisionNodeTest, TheSimsTickReleasesAHalfCycle) {
  image(1, 5);
  EXPECT_TRUE(estimates_.empty());
  tick(4);  // an earlier tick does not
  EXPECT_TRUE(estimates_.empty());
  tick(5);
  ASSERT_EQ(estimates_.size(), 1u);
  EXPECT_EQ(estimates_[0].tick, 5);
  EXPECT_EQ(node_->pairing().incomplete, 1u);
}

TEST_F(VisionNodeTest, ImagesOfTheWrongSizeOrCameraAreCountedAndDropped) {
  image(0, 1, 128);
  EXPECT_EQ(node_->stats().bad_images[static_cast<int>(ImageError::kSize)], 1u);
  // A right image on the left channel.
  image_t m{};
  m.tick = 2;
  m.robot_id = kRobot;
  m.camera = 1;
  m.width = static_cast<int16_t>(model_.lens.width_px);
  m.height = static_cast<int16_t>(model_.lens.height_px);
  m.pixel_format = image_t::FORMAT_GRAY8;
  m.size = m.width * m.height;
  m.data.assign(static_cast<size_t>(m.size), 0);
  bus_.main().publish(channels::cam_left(kRobot), m);
  drain();
  EXPECT_EQ(node_->stats().bad_images[static_cast<int>(ImageError::kCamera)], 1u);
  EXPECT_EQ(node_->stats().bad_total, 2u);
  EXPECT_TRUE(estimates_.empty());
  EXPECT_GT(node_->problems(bus_.in().stats()), 0u);
}

TEST_F(VisionNodeTest, LeavesAtTheFinalTick) {
  EXPECT_FALSE(node_->finished(0.0));
  tick(10, true);
  EXPECT_TRUE(node_->finished(0.0));
}

TEST_F(VisionNodeTest, InProcessTimingLeavesTheMachineOutOfTheEstimate) {
  HeldOutputs held(false);
  VisionNodeOptions opt;
  opt.robot_id = kRobot;
  opt.timing = Timing::kZero;
  VisionNode direct(model_, VisionParams{}, opt, &held);
  std::vector<uint8_t> dark(static_cast<size_t>(model_.lens.width_px * model_.lens.height_px), 0);
  direct.on_frames(400000, 2, dark.data(), dark.data());
  ASSERT_NE(held.estimate, nullptr);
  EXPECT_EQ(held.estimate->processing_ms, 0.0f);
  EXPECT_EQ(held.estimate->tick, 2);
  EXPECT_EQ(held.blobs, nullptr);  // the transport wants none
}

}  // namespace
}  // namespace shoal::vision
