// What shoal-camera is configured from: the lens model's image size (the size the vision checks
// every image against) and the default period between capture cycles.
#pragma once

#include <string>

#include "shoal/lens.h"
#include "shoal/overrides.h"

namespace shoal::camera {

struct CameraConfig {
  LensParams lens;              // width_px x height_px: the published images' size
  double period_s = 0.2;        // the perception period: the scenario's, else the robot model's
  std::string model_source;     // where the robot model came from, for the start-up line
};

// `scenario_path`: a scenario (its robot model and perception period, `overrides` applied; the
// robot must be in it), or "" for the robot model alone: `model_path` if given, else the one
// shoal-vision finds the same way (config/bluebot.yaml beside the executable's tree, `exe_dir`,
// else the built-in model). Throws ConfigError with the file, line and key, or
// std::invalid_argument for a wrong combination (overrides without a scenario, a model file
// with a scenario).
CameraConfig load_camera_config(const std::string& scenario_path, const std::string& model_path,
                                const Overrides& overrides, int robot_id,
                                const std::string& exe_dir);

}  // namespace shoal::camera
