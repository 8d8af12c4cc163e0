// Frames and angles. Robot frame: x forward, y right, z down. World frame: origin at the tank
// centre on the water surface, z = depth (down), yaw from +x toward +y. Robots do not roll or
// pitch, so a pose is a position and a yaw.
#pragma once

#include <Eigen/Core>

#include <cmath>

#include "shoal/fmath.h"

namespace shoal {

constexpr double kPi = 3.14159265358979323846;
constexpr double deg2rad(double d) { return d * kPi / 180.0; }
constexpr double rad2deg(double r) { return r * 180.0 / kPi; }

// Wraps an angle to (-pi, pi].
inline double wrap_angle(double a) {
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a <= 0.0) a += 2.0 * kPi;
  return a - kPi;
}

// Rotation about z (down) by yaw: robot frame -> world frame.
inline Eigen::Matrix3d rot_z(double yaw) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  Eigen::Matrix3d r;
  r << c, -s, 0, s, c, 0, 0, 0, 1;
  return r;
}

// Camera frame (z optical axis, x image right, y image down) -> robot frame, for a camera whose
// optical axis lies horizontal at `azimuth` (positive to the right) and whose image is upright.
inline Eigen::Matrix3d camera_to_robot(double azimuth) {
  const double c = std::cos(azimuth), s = std::sin(azimuth);
  Eigen::Matrix3d r;
  r.col(0) << -s, c, 0;  // image right
  r.col(1) << 0, 0, 1;   // image down
  r.col(2) << c, s, 0;   // optical axis
  return r;
}

// Bearing and pitch of a direction in the robot frame (BLUEBOT.md).
inline double bearing_of(const Eigen::Vector3d& p) { return std::atan2(p.y(), p.x()); }
inline double pitch_of(const Eigen::Vector3d& p) {
  return std::atan2(p.z(), shoal::hypot(p.x(), p.y()));
}

}  // namespace shoal
