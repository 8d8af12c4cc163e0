// The vision node on hardware frames (tick -1, as shoal-camera sends them): when the images stop
// coming, the leader is reported unseen once, kImagesStoppedPeriods perception periods after the
// last, instead of the last estimate standing; frames of the simulator (tick >= 0) never do this.
#include <gtest/gtest.h>

#include <vector>

#include "shoal/convert.h"
#include "shoal/image_t.hpp"
#include "shoal/node_transport.h"
#include "shoal/vision/node.h"
#include "synth.h"

namespace shoal::vision {
namespace {

constexpr int kRobot = 1;

class HardwareFramesTest : public ::testing::Test {
 protected:
  HardwareFramesTest() : synth_(model_) {
    VisionNodeOptions opt;
    opt.robot_id = kRobot;
    opt.timing = Timing::kZero;
    node_ = std::make_unique<VisionNode>(model_, VisionParams{}, opt, &held_);
    synth_.draw_leader({0.6, deg2rad(40.0), deg2rad(-15.0), deg2rad(120.0)});
  }
  // Both frames of a cycle, right then left, as shoal-camera publishes them.
  void cycle(int64_t utime, int64_t tick, double now_s) {
    send(1, utime, tick, synth_.right(), now_s);
    send(0, utime, tick, synth_.left(), now_s);
  }
  void send(int cam, int64_t utime, int64_t tick, const uint8_t* pixels, double now_s) {
    image_t m{};
    m.utime = utime;
    m.tick = tick;
    m.robot_id = kRobot;
    m.camera = static_cast<int8_t>(cam);
    m.width = static_cast<int16_t>(model_.lens.width_px);
    m.height = static_cast<int16_t>(model_.lens.height_px);
    m.pixel_format = image_t::FORMAT_GRAY8;
    m.size = m.width * m.height;
    m.data.assign(pixels, pixels + m.size);
    std::vector<uint8_t> bytes(static_cast<size_t>(m.getEncodedSize()));
    m.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
    const VisionNode::Input in =
        cam == 0 ? VisionNode::Input::kCamLeft : VisionNode::Input::kCamRight;
    ASSERT_TRUE(node_->receive(in, bytes.data(), static_cast<int>(bytes.size()), now_s));
  }
  // The estimate published since the last call, if any.
  bool take(leader_estimate_t* e) {
    if (!held_.estimate) return false;
    *e = *held_.estimate;
    held_.clear();
    return true;
  }

  BluebotModel model_;  // perception period 0.2 s
  HeldOutputs held_;
  test::Synth synth_;
  std::unique_ptr<VisionNode> node_;
};

TEST_F(HardwareFramesTest, WhenTheImagesStopTheLeaderIsReportedUnseenOnce) {
  leader_estimate_t e;
  cycle(5000000, -1, 10.0);
  ASSERT_TRUE(take(&e));
  ASSERT_TRUE(e.seen);
  const double stop_s = 10.0 + VisionNode::kImagesStoppedPeriods * 0.2;  // 0.6 s later
  node_->start(10.3);  // its next hello is due after the stop
  EXPECT_DOUBLE_EQ(node_->next_deadline_s(), stop_s);  // the shell wakes for it
  node_->on_wall(stop_s - 0.01);
  EXPECT_FALSE(take(&e));
  node_->on_wall(stop_s + 0.01);
  ASSERT_TRUE(take(&e));
  EXPECT_FALSE(e.seen);
  EXPECT_EQ(e.num_leaders, 0);
  EXPECT_EQ(e.num_blobs, 0);
  EXPECT_EQ(e.tick, -1);
  EXPECT_EQ(e.utime, 5000000 + 610000);  // the last image's utime plus the time since
  EXPECT_EQ(node_->stats().images_stopped, 1u);
  EXPECT_EQ(node_->stats().cycles, 1u);  // image cycles only: the stop is none
  node_->on_wall(30.0);  // once per stop
  EXPECT_FALSE(take(&e));
  // Images again: estimates as before, and a later stop is reported again.
  cycle(25000000, -1, 31.0);
  ASSERT_TRUE(take(&e));
  EXPECT_TRUE(e.seen);
  node_->on_wall(32.0);
  ASSERT_TRUE(take(&e));
  EXPECT_FALSE(e.seen);
  EXPECT_EQ(node_->stats().images_stopped, 2u);
}

TEST_F(HardwareFramesTest, ImagesThatKeepComingAreNeverReportedStopped) {
  leader_estimate_t e;
  for (int k = 0; k < 20; ++k) {
    cycle(200000 * k, -1, 0.2 * k);
    ASSERT_TRUE(take(&e));
    EXPECT_TRUE(e.seen);
    node_->on_wall(0.2 * k + 0.19);
    EXPECT_FALSE(take(&e));
  }
  EXPECT_EQ(node_->stats().images_stopped, 0u);
}

TEST_F(HardwareFramesTest, TheSimulatorsFramesNeverReportAStop) {
  leader_estimate_t e;
  cycle(200000, 1, 10.0);
  ASSERT_TRUE(take(&e));
  node_->on_wall(100.0);  // lockstep may pause the images for as long as it likes
  EXPECT_FALSE(take(&e));
  EXPECT_EQ(node_->stats().images_stopped, 0u);
}

}  // namespace
}  // namespace shoal::vision
