// Every message type survives encode -> decode unchanged, and a foreign or truncated buffer is
// rejected by decode instead of being misread.
#include <gtest/gtest.h>

#include <utility>
#include <vector>

#include "shoal/convert.h"
#include "shoal/depth_t.hpp"
#include "shoal/fin_cmd_t.hpp"
#include "shoal/hello_t.hpp"
#include "shoal/image_t.hpp"
#include "shoal/leader_estimate_t.hpp"
#include "shoal/run_info_t.hpp"
#include "shoal/tick_t.hpp"
#include "shoal/truth_t.hpp"

namespace shoal {
namespace {

template <class M>
M round_trip(const M& in) {
  std::vector<uint8_t> buf(static_cast<size_t>(in.getEncodedSize()));
  EXPECT_EQ(in.encode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  M out;
  EXPECT_EQ(out.decode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  return out;
}

TEST(Messages, ImageRoundTripsAndFitsOneDatagram) {
  image_t m;
  m.utime = 1234567;
  m.tick = 6;
  m.robot_id = 3;
  m.camera = image_t::CAMERA_RIGHT;
  m.width = 256;
  m.height = 192;
  m.pixel_format = image_t::FORMAT_GRAY8;
  m.size = 256 * 192;
  m.data.resize(static_cast<size_t>(m.size));
  for (size_t i = 0; i < m.data.size(); ++i) m.data[i] = static_cast<uint8_t>(i * 7);
  const image_t r = round_trip(m);
  EXPECT_EQ(r.utime, m.utime);
  EXPECT_EQ(r.tick, m.tick);
  EXPECT_EQ(r.robot_id, 3);
  EXPECT_EQ(r.camera, image_t::CAMERA_RIGHT);
  EXPECT_EQ(r.width, 256);
  EXPECT_EQ(r.height, 192);
  EXPECT_EQ(r.data, m.data);
  // LCM splits messages above 65,499 bytes (channel name and header included) into fragments.
  EXPECT_LT(m.getEncodedSize() + 64, 65499);
}

TEST(Messages, ImageEncodedFromItsPixelsIsImageTsEncoding) {
  for (const auto& [w, h] : {std::pair{256, 192}, std::pair{3, 2}, std::pair{0, 0}}) {
    image_t m;
    m.utime = -98765432101;
    m.tick = 1LL << 40;
    m.robot_id = 49;
    m.camera = image_t::CAMERA_LEFT;
    m.width = static_cast<int16_t>(w);
    m.height = static_cast<int16_t>(h);
    m.pixel_format = image_t::FORMAT_GRAY8;
    m.size = w * h;
    m.data.resize(static_cast<size_t>(m.size));
    for (size_t i = 0; i < m.data.size(); ++i) m.data[i] = static_cast<uint8_t>(i * 13 + 5);
    std::vector<uint8_t> want(static_cast<size_t>(m.getEncodedSize()));
    m.encode(want.data(), 0, static_cast<int>(want.size()));

    image_t header = m;
    header.data.clear();
    header.size = 12345;  // ignored: the pixels' count is width * height
    ASSERT_EQ(encoded_image_size(header), static_cast<int>(want.size()));
    std::vector<uint8_t> got(want.size() + 1, 0xAB);
    EXPECT_EQ(encode_image(header, m.data.data(), got.data()), static_cast<int>(want.size()));
    EXPECT_EQ(got.back(), 0xAB);  // not a byte past its end
    got.pop_back();
    EXPECT_EQ(got, want) << w << "x" << h;
  }
}

TEST(Messages, DepthRoundTrips) {
  depth_t m;
  m.utime = 42;
  m.tick = 1;
  m.robot_id = 2;
  m.depth_m = 0.3141;
  const depth_t r = round_trip(m);
  EXPECT_EQ(r.utime, 42);
  EXPECT_EQ(r.robot_id, 2);
  EXPECT_EQ(r.depth_m, 0.3141);
}

TEST(Messages, FinCommandRoundTrips) {
  fin_cmd_t m;
  m.utime = 5;
  m.tick = 9;
  m.robot_id = 1;
  m.caudal_hz = 2.2;
  m.pectoral_left_hz = 5.5;
  m.pectoral_right_hz = 0;
  m.dorsal_hz = 6;
  const fin_cmd_t r = round_trip(m);
  EXPECT_EQ(r.tick, 9);
  EXPECT_EQ(r.caudal_hz, 2.2);
  EXPECT_EQ(r.pectoral_left_hz, 5.5);
  EXPECT_EQ(r.pectoral_right_hz, 0.0);
  EXPECT_EQ(r.dorsal_hz, 6.0);
}

TEST(Messages, LeaderEstimateRoundTripsWithSeveralLeaders) {
  leader_estimate_t m;
  m.utime = 200000;
  m.tick = 1;
  m.robot_id = 4;
  m.seen = true;
  m.num_blobs = 5;
  m.processing_ms = 0.25f;
  for (int i = 0; i < 2; ++i) {
    leader_obs_t o;
    o.bearing_rad = 0.1 * i;
    o.pitch_rad = -0.2;
    o.distance_m = 0.5 + i;
    o.heading_rad = 1.0;
    o.position_m[0] = 0.4;
    o.position_m[1] = 0.1;
    o.position_m[2] = -0.05 * i;
    o.distance_valid = true;
    o.heading_valid = i == 0;
    o.num_blobs = static_cast<int16_t>(3 - i);
    m.leaders.push_back(o);
  }
  m.num_leaders = 2;
  const leader_estimate_t r = round_trip(m);
  ASSERT_EQ(r.num_leaders, 2);
  EXPECT_EQ(r.leaders[1].distance_m, 1.5);
  EXPECT_EQ(r.leaders[1].position_m[2], -0.05);
  EXPECT_TRUE(r.leaders[0].heading_valid);
  EXPECT_FALSE(r.leaders[1].heading_valid);
  EXPECT_EQ(r.leaders[1].num_blobs, 2);
  EXPECT_FLOAT_EQ(r.processing_ms, 0.25f);
}

TEST(Messages, TickRoundTrips) {
  tick_t m;
  m.utime = 400000;
  m.tick = 2;
  m.next_utime = 600000;
  m.expected_ids = {0, 1, 2};
  m.num_expected = 3;
  m.lockstep = true;
  m.final_tick = false;
  const tick_t r = round_trip(m);
  EXPECT_EQ(r.next_utime, 600000);
  EXPECT_EQ(r.expected_ids, (std::vector<int32_t>{0, 1, 2}));
  EXPECT_TRUE(r.lockstep);
}

TEST(Messages, HelloRoundTrips) {
  hello_t m;
  m.utime = 0;
  m.role = hello_t::ROLE_CONTROLLER;
  m.robot_id = 5;
  m.pid = 1234;
  m.version = "0.1.0";
  m.run_id = "abc";
  const hello_t r = round_trip(m);
  EXPECT_EQ(r.role, hello_t::ROLE_CONTROLLER);
  EXPECT_EQ(r.pid, 1234);
  EXPECT_EQ(r.version, "0.1.0");
  EXPECT_EQ(r.run_id, "abc");
}

TEST(Messages, RunInfoRoundTrips) {
  run_info_t m;
  m.utime = 0;
  m.run_id = "r1";
  m.version = "v";
  m.scenario_name = "4_1_side_by_side";
  m.scenario_path = "config/scenarios/4_1_side_by_side.yaml";
  m.scenario_yaml = "name: x\n";
  m.robot_model_yaml = "body: {}\n";
  m.seed = 7;
  m.mode = "lockstep";
  m.perception = "rendered";
  const run_info_t r = round_trip(m);
  EXPECT_EQ(r.scenario_yaml, "name: x\n");
  EXPECT_EQ(r.seed, 7);
  EXPECT_EQ(r.perception, "rendered");
}

TEST(Messages, TruthRoundTripsAndKeepsTheFixedContract) {
  truth_t m;
  m.utime = 600000;
  m.tick = 3;
  for (int i = 0; i < 3; ++i) {
    robot_truth_t t;
    t.id = i;
    t.position[0] = 0.1 * i;
    t.position[1] = -0.2;
    t.position[2] = 0.3;
    t.yaw = 0.5 * i;
    t.velocity[0] = 0.01;
    t.velocity[1] = 0.02;
    t.velocity[2] = -0.03;
    t.yaw_rate = 0.04;
    t.leds_on = i == 0;
    m.robots.push_back(t);
  }
  m.num_robots = 3;
  const truth_t r = round_trip(m);
  ASSERT_EQ(r.num_robots, 3);
  EXPECT_EQ(r.robots[2].position[0], 0.2);
  EXPECT_EQ(r.robots[2].yaw, 1.0);
  EXPECT_EQ(r.robots[1].velocity[2], -0.03);
  EXPECT_TRUE(r.robots[0].leds_on);
  EXPECT_FALSE(r.robots[1].leds_on);
  // Layout of the external contract: 8 (fingerprint) + 8 utime + 8 tick + 4 count, then per
  // robot 4 id + 3*8 position + 8 yaw + 3*8 velocity + 8 yaw_rate + 1 leds_on.
  EXPECT_EQ(m.getEncodedSize(), 8 + 8 + 8 + 4 + 3 * (4 + 24 + 8 + 24 + 8 + 1));
}

TEST(Messages, ForeignOrTruncatedBytesDoNotDecode) {
  depth_t d;
  d.utime = 1;
  d.tick = 1;
  d.robot_id = 0;
  d.depth_m = 1.0;
  std::vector<uint8_t> buf(static_cast<size_t>(d.getEncodedSize()));
  d.encode(buf.data(), 0, static_cast<int>(buf.size()));
  fin_cmd_t f;
  EXPECT_LT(f.decode(buf.data(), 0, static_cast<int>(buf.size())), 0);  // wrong fingerprint
  depth_t again;
  EXPECT_LT(again.decode(buf.data(), 0, static_cast<int>(buf.size()) - 3), 0);  // truncated
}

}  // namespace
}  // namespace shoal
