// The hydrodynamic model of a Bluebot as pure functions of the robot model: fin thrust, quadratic
// drag and the clamping of fin commands. The World applies these every internal step; tests call
// them directly. Everything is in the robot frame (x forward, y right, z down), SI units.
#pragma once

#include <Eigen/Core>

#include <cstdint>

#include "shoal/bluebot.h"
#include "shoal/perception.h"

namespace shoal::sim {

// A force through the hull centre plus a torque about the robot's z axis (down; positive turns
// the robot toward +y). Roll and pitch moments are not modelled: the robot is passively stable.
struct BodyWrench {
  Eigen::Vector3d force_n = Eigen::Vector3d::Zero();
  double yaw_torque_nm = 0.0;
};

// Clamps every fin to [0, max_hz]; NaN becomes 0. Returns how many of the four values changed.
int clamp_fin_command(const BluebotModel& m, FinCommand* cmd);

// Thrust of an already clamped command: each fin gives max_force_n * hz / full_scale_hz.
// Caudal +x; dorsal +z; the left pectoral pushes (-sin a, +cos a, 0) (a = pectoral_angle_rad) and
// turns the robot toward +y with torque pectoral_lever_arm_m * (its lateral component); the right
// pectoral mirrors it. Both pectorals together give a pure backward push.
BodyWrench fin_wrench(const BluebotModel& m, const FinCommand& clamped);

// Quadratic drag for the hull-centre velocity `v_body_mps` (robot frame) and the yaw rate:
// F_i = -1/2 rho Cd_i A_i v_i |v_i| per axis, surge Cd forward/backward by sign, sway and yaw Cd
// growing with |vx| / reference speed. Yaw: the facts sheet's model, the "force" 1/2 rho Cd A s|s|
// at the speed s = yaw_lever_m * yaw rate taken as the torque (its moment arm is 1 m); this is
// the model whose steady circle is the facts sheet's 0.97 m.
BodyWrench drag_wrench(const DragParams& d, const Eigen::Vector3d& v_body_mps, double yaw_rate_rps);

}  // namespace shoal::sim
