#include "shoal/camera/config.h"

#include <stdexcept>

#include "shoal/scenario.h"
#include "shoal/vision/node.h"

namespace shoal::camera {

CameraConfig load_camera_config(const std::string& scenario_path, const std::string& model_path,
                                const Overrides& overrides, int robot_id,
                                const std::string& exe_dir) {
  CameraConfig c;
  if (!scenario_path.empty()) {
    if (!model_path.empty()) {
      throw std::invalid_argument("--robot-model and --scenario both give a robot model: drop one");
    }
    const Scenario s = load_scenario_file(scenario_path, -1, overrides);
    s.robot_by_id(robot_id);  // throws for an id the scenario does not have
    c.lens = s.robot.lens;
    c.period_s = s.perception.period_s;
    c.model_source = "the robot model of " + scenario_path;
    return c;
  }
  if (!overrides.empty()) throw std::invalid_argument("--profile and --set need --scenario FILE");
  // The robot model exactly as shoal-vision resolves it, so that both agree on the image size.
  std::string note;
  const vision::VisionNodeConfig v =
      vision::load_vision_node_config("", model_path, overrides, robot_id, exe_dir, &note);
  c.lens = v.model.lens;
  c.period_s = v.model.perception_period_s;
  c.model_source = !note.empty() ? note : (model_path.empty() ? "config/bluebot.yaml" : model_path);
  return c;
}

}  // namespace shoal::camera
