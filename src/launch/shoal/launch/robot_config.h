// One robot's processes as it runs them on board (shoal-robot, started by the systemd unit
// shoal-robot@ID.service): its id, its bus, its scenario and its cameras, from
// /etc/shoal/robot-ID.yaml (config/robot/robot-1.yaml is the documented example).
#pragma once

#include <string>

#include "shoal/bus.h"

namespace shoal::launch {

struct RobotCameraConfig {
  std::string left, right;  // shoal-camera's sources: a V4L2 device or index, images, a video
  std::string switch_cmd;   // run with `left` or `right` before each capture ("" = none)
  double period_s = 0.0;    // between captures; 0 = the scenario's perception period
};

struct RobotConfig {
  std::string file;          // where it was read from
  int robot = -1;            // the robot's id in the scenario
  std::string scenario;      // what the robot's programs load (its model, slots, controller)
  std::string lcm_url;       // the main bus (default the simulator's, kSimBusUrl: this host only;
                             // a robot in the loop with a simulator elsewhere needs ttl=1)
  RobotBus robot_bus = RobotBus::kPerRobot;
  RobotCameraConfig camera;  // followers only: a leader runs neither camera nor vision
  std::string bin_dir;       // where shoal-camera, shoal-vision and shoal-controller are; "" = ours
};

// Reads a robot's file. Throws ConfigError "FILE:LINE: key: problem" for a malformed file, an
// unknown key or a missing required one; relative paths in it are taken from the file's folder.
RobotConfig load_robot_config(const std::string& path);

}  // namespace shoal::launch
