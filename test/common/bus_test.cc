// The bus wrapper on an in-process bus: typed delivery, foreign messages counted and dropped,
// handler exceptions contained, URL precedence, and a clear error for a bus that cannot open.
#include <gtest/gtest.h>

#include <cstdlib>
#include <stdexcept>

#include "shoal/bus.h"
#include "shoal/channels.h"
#include "shoal/udpm.h"
#include "shoal/depth_t.hpp"
#include "shoal/fin_cmd_t.hpp"

namespace shoal {
namespace {

TEST(Bus, DeliversTypedMessagesInProcess) {
  Bus bus("memq://");
  int got = 0;
  double depth = 0;
  auto sub = bus.subscribe<depth_t>(channels::depth(3), [&](const std::string&, const depth_t& m) {
    ++got;
    depth = m.depth_m;
  });
  depth_t m{};
  m.robot_id = 3;
  m.depth_m = 0.42;
  bus.publish(channels::depth(3), m);
  bus.publish(channels::depth(4), m);  // another robot's channel: not delivered
  EXPECT_EQ(bus.handle(100), 1);
  EXPECT_EQ(got, 1);
  EXPECT_EQ(depth, 0.42);
}

TEST(Bus, ForeignMessageIsCountedAndDropped) {
  Bus bus("memq://");
  int got = 0;
  auto sub = bus.subscribe<fin_cmd_t>("SHOAL_R0_FINS",
                                      [&](const std::string&, const fin_cmd_t&) { ++got; });
  depth_t wrong{};
  bus.publish("SHOAL_R0_FINS", wrong);
  const uint8_t garbage[5] = {1, 2, 3, 4, 5};
  bus.publish_raw("SHOAL_R0_FINS", garbage, sizeof garbage);
  bus.handle(100);
  EXPECT_EQ(got, 0);
  EXPECT_EQ(bus.stats().decode_errors, 2u);
}

TEST(Bus, HandlerExceptionIsContained) {
  Bus bus("memq://");
  auto sub = bus.subscribe<depth_t>("SHOAL_R0_DEPTH", [&](const std::string&, const depth_t&) {
    throw std::runtime_error("bad input");
  });
  bus.publish("SHOAL_R0_DEPTH", depth_t{});
  EXPECT_NO_THROW(bus.handle(100));
  EXPECT_EQ(bus.stats().handler_errors, 1u);
}

TEST(Bus, UnsubscribesWhenSubscriptionIsDestroyed) {
  Bus bus("memq://");
  int got = 0;
  {
    auto sub = bus.subscribe<depth_t>("SHOAL_R0_DEPTH",
                                      [&](const std::string&, const depth_t&) { ++got; });
  }
  bus.publish("SHOAL_R0_DEPTH", depth_t{});
  bus.handle(10);
  EXPECT_EQ(got, 0);
}

TEST(Bus, UrlPrecedenceIsFlagThenEnvironmentThenSimBus) {
  unsetenv("LCM_DEFAULT_URL");
  EXPECT_EQ(Bus::resolve_url(""), kSimBusUrl);
  setenv("LCM_DEFAULT_URL", "udpm://239.255.76.67:7000?ttl=0", 1);
  EXPECT_EQ(Bus::resolve_url(""), "udpm://239.255.76.67:7000?ttl=0");
  EXPECT_EQ(Bus::resolve_url("memq://"), "memq://");
  unsetenv("LCM_DEFAULT_URL");
}

TEST(Bus, RobotBusIsTheMainGroupOnAPortPerRobot) {
  const std::string main_url = kSimBusUrl;
  EXPECT_EQ(robot_bus_url(main_url, 0, RobotBus::kPerRobot),
            "udpm://239.255.76.67:7768?ttl=0&recv_buf_size=8388608");
  EXPECT_EQ(robot_bus_url(main_url, 7, RobotBus::kPerRobot),
            "udpm://239.255.76.67:7775?ttl=0&recv_buf_size=8388608");
  EXPECT_EQ(robot_bus_url(main_url, 7, RobotBus::kShared), main_url);
  EXPECT_EQ(camera_bus_url(main_url, 7, RobotBus::kPerRobot),
            "udpm://239.255.76.67:7875?ttl=0&recv_buf_size=8388608");
  EXPECT_EQ(camera_bus_url(main_url, 7, RobotBus::kShared), main_url);
  EXPECT_THROW(robot_bus_url(main_url, 100, RobotBus::kPerRobot), BusError);
  EXPECT_EQ(robot_bus_url(main_url, 100, RobotBus::kShared), main_url);
  // No port: LCM's default; no options: none added.
  EXPECT_EQ(robot_bus_url("udpm://239.255.76.67", 2, RobotBus::kPerRobot),
            "udpm://239.255.76.67:7769");
  // Transports without ports have no per-robot variant.
  EXPECT_EQ(robot_bus_url("memq://", 2, RobotBus::kPerRobot), "memq://");
  EXPECT_EQ(robot_bus_url("file:///tmp/x.lcmlog?mode=r", 2, RobotBus::kPerRobot),
            "file:///tmp/x.lcmlog?mode=r");
  EXPECT_THROW(robot_bus_url("udpm://239.255.76.67:65500", 1, RobotBus::kPerRobot), BusError);
  EXPECT_THROW(robot_bus_url("udpm://239.255.76.67:port", 1, RobotBus::kPerRobot), BusError);
  // The port read as LCM reads it (strtol, base 0): the robots' buses follow the main bus's.
  EXPECT_EQ(robot_bus_url("udpm://239.255.76.67:0x1df4?ttl=0", 1, RobotBus::kPerRobot),
            "udpm://239.255.76.67:7769?ttl=0");
  EXPECT_EQ(parse_udpm_url("udpm://239.255.76.67:0x1df4").port, 7668);
  // "07668" would be octal to LCM, and not a number: refused, not read as 7668.
  EXPECT_THROW(robot_bus_url("udpm://239.255.76.67:07668", 1, RobotBus::kPerRobot), BusError);
  EXPECT_THROW(robot_bus_url("udpm://239.255.76.67:0", 1, RobotBus::kPerRobot), BusError);
  EXPECT_THROW(robot_bus_url("udpm://:7667", 1, RobotBus::kPerRobot), BusError);
  EXPECT_EQ(parse_robot_bus("shared"), RobotBus::kShared);
  EXPECT_EQ(parse_robot_bus("per-robot"), RobotBus::kPerRobot);
  try {
    parse_robot_bus("private");
    FAIL();
  } catch (const BusError& e) {
    EXPECT_STREQ(e.what(), "robot bus 'private': use per-robot or shared");
  }
}

TEST(Bus, UnopenableBusSaysWhatToDo) {
  try {
    Bus bus("file:///nonexistent/dir/x.log?mode=r");
    FAIL();
  } catch (const BusError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot open the LCM bus"), std::string::npos);
  }
}

}  // namespace
}  // namespace shoal
