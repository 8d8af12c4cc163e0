#include "shoal/launch/robot_config.h"

#include "shoal/config.h"

namespace shoal::launch {
namespace {

// A path as written in `file`: absolute as it is, relative from the file's folder.
std::string beside(const std::string& file, const std::string& path) {
  if (path.empty() || path[0] == '/') return path;
  const size_t slash = file.rfind('/');
  return slash == std::string::npos ? path : file.substr(0, slash + 1) + path;
}

}  // namespace

RobotConfig load_robot_config(const std::string& path) {
  ConfigNode root = ConfigNode::load_file(path);
  RobotConfig c;
  c.file = path;
  if (!root.has("robot")) root.fail("robot", "is required (the robot's id in the scenario)");
  root.get("robot", &c.robot, Range::non_negative());
  root.require("scenario", &c.scenario);
  c.scenario = beside(path, c.scenario);
  c.lcm_url = kSimBusUrl;
  root.get("lcm_url", &c.lcm_url);
  root.get_enum("robot_bus", &c.robot_bus,
                {{"per-robot", RobotBus::kPerRobot}, {"shared", RobotBus::kShared}});
  root.get("bin_dir", &c.bin_dir);
  c.bin_dir = beside(path, c.bin_dir);
  if (root.has("camera")) {
    ConfigNode cam = root.child("camera");
    cam.require("left", &c.camera.left);
    cam.require("right", &c.camera.right);
    cam.get("switch", &c.camera.switch_cmd);
    cam.get("period_s", &c.camera.period_s, Range::non_negative());
    cam.finish();
  }
  root.finish();
  return c;
}

}  // namespace shoal::launch
