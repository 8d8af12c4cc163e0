// The Bluebot robot model: body, drag, fins, LEDs and cameras. Loaded from config/bluebot.yaml;
// the defaults below are the same numbers, so a test can build a model without a file.
// Frames: robot frame x forward, y right, z down; origin at LED1 (the upper rear LED).
#pragma once

#include <Eigen/Core>

#include <array>
#include <string>

#include "shoal/config.h"
#include "shoal/lens.h"

namespace shoal {

enum Fin { kCaudal = 0, kPectoralLeft = 1, kPectoralRight = 2, kDorsal = 3, kNumFins = 4 };
const char* fin_name(int fin);

struct FinParams {
  double max_force_n = 0.0;    // force at full-scale frequency
  double full_scale_hz = 1.0;  // frequency that gives max_force_n (force is linear in Hz)
  double max_hz = 1.0;         // highest command the hardware accepts; commands are clamped here
  double min_hz = 0.0;         // lowest frequency the hardware flaps reliably (informational)
};

struct DragParams {
  double water_density_kgm3 = 998.0;
  double surge_area_m2 = 3.14e-3;
  double surge_cd_forward = 0.5;
  double surge_cd_backward = 1.0;
  double sway_area_m2 = 1.09e-2;
  double sway_cd = 2.1;             // at rest; times (1 + sway_cd_speed_gain * |vx| / ref speed)
  double sway_cd_speed_gain = 4.0;
  double heave_area_m2 = 5.89e-3;
  double heave_cd = 10.0;
  double yaw_area_m2 = 1.09e-2;
  double yaw_cd = 1.0;              // at rest; times (1 + yaw_cd_speed_gain * |vx| / ref speed)
  double yaw_cd_speed_gain = 9.0;
  double yaw_lever_m = 0.150 / 6.0; // the yaw torque uses the speed yaw_lever_m * yaw rate
  double reference_speed_mps = 0.16;
};

struct CameraParams {
  double azimuth_rad = 0.0;                       // optical axis azimuth in the robot frame
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  // in the robot frame
};

struct BluebotModel {
  double body_length_m = 0.130;
  double hull_length_m = 0.150;
  double hull_width_m = 0.050;
  double hull_height_m = 0.080;
  // Hull centre relative to LED1, robot frame (LED1 sits at the upper rear of the hull).
  Eigen::Vector3d hull_center_m{0.050, 0.0, 0.040};
  double effective_mass_kg = 0.5;
  double yaw_inertia_kgm2 = 7.25e-4;
  double net_buoyancy_n = 0.001;  // upward (toward -z) when positive
  DragParams drag;
  std::array<FinParams, kNumFins> fins{};
  double pectoral_angle_rad = 30.0 * 3.14159265358979323846 / 180.0;  // forward of lateral
  double pectoral_lever_arm_m = 0.055;
  std::array<Eigen::Vector3d, 3> leds_m{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 0, 0.086),
                                        Eigen::Vector3d(0.086, 0, 0)};
  std::array<CameraParams, 2> cameras{};  // [0] left, [1] right
  LensParams lens;
  double perception_period_s = 0.2;

  BluebotModel();  // fills fins and cameras with the facts-sheet values
};

// Reads a robot model mapping; throws ConfigError naming file, line and key.
BluebotModel load_bluebot(ConfigNode node);
BluebotModel load_bluebot_file(const std::string& path);

}  // namespace shoal
