#include "shoal/sim/forces.h"

#include <algorithm>
#include <cmath>

namespace shoal::sim {

int clamp_fin_command(const BluebotModel& m, FinCommand* cmd) {
  int clamped = 0;
  for (int i = 0; i < kNumFins; ++i) {
    double& hz = cmd->hz[static_cast<size_t>(i)];
    const double max_hz = m.fins[static_cast<size_t>(i)].max_hz;
    const double v = std::isnan(hz) ? 0.0 : std::clamp(hz, 0.0, max_hz) + 0.0;  // -0 -> +0
    if (std::isnan(hz) || v != hz) ++clamped;
    hz = v;
  }
  return clamped;
}

BodyWrench fin_wrench(const BluebotModel& m, const FinCommand& c) {
  auto force = [&](int fin) {
    const FinParams& f = m.fins[static_cast<size_t>(fin)];
    return f.max_force_n * (c.hz[static_cast<size_t>(fin)] / f.full_scale_hz);
  };
  const double caudal = force(kCaudal), left = force(kPectoralLeft);
  const double right = force(kPectoralRight), dorsal = force(kDorsal);
  const double sa = std::sin(m.pectoral_angle_rad), ca = std::cos(m.pectoral_angle_rad);
  BodyWrench w;
  w.force_n.x() = caudal - sa * (left + right);
  w.force_n.y() = ca * (left - right);
  w.force_n.z() = dorsal;
  w.yaw_torque_nm = m.pectoral_lever_arm_m * ca * (left - right);
  return w;
}

BodyWrench drag_wrench(const DragParams& d, const Eigen::Vector3d& v, double yaw_rate) {
  const double q = 0.5 * d.water_density_kgm3;
  const double speed_frac = std::fabs(v.x()) / d.reference_speed_mps;
  const double cd_x = v.x() >= 0.0 ? d.surge_cd_forward : d.surge_cd_backward;
  const double cd_y = d.sway_cd * (1.0 + d.sway_cd_speed_gain * speed_frac);
  const double cd_yaw = d.yaw_cd * (1.0 + d.yaw_cd_speed_gain * speed_frac);
  const double s = d.yaw_lever_m * yaw_rate;
  BodyWrench w;
  w.force_n.x() = -q * cd_x * d.surge_area_m2 * v.x() * std::fabs(v.x());
  w.force_n.y() = -q * cd_y * d.sway_area_m2 * v.y() * std::fabs(v.y());
  w.force_n.z() = -q * d.heave_cd * d.heave_area_m2 * v.z() * std::fabs(v.z());
  w.yaw_torque_nm = -q * cd_yaw * d.yaw_area_m2 * s * std::fabs(s);
  return w;
}

}  // namespace shoal::sim
