// Helpers shared by the controller tests: observations built from plain geometry.
#pragma once

#include <cmath>

#include "shoal/controller/controller.h"
#include "shoal/frames.h"

namespace shoal::controller::testing {

// A leader whose LED1 sits at `p` (follower frame) heading `heading_rad`, all fields valid.
inline LeaderObservation observe(const Eigen::Vector3d& p, double heading_rad) {
  LeaderObservation o;
  o.position_m = p;
  o.bearing_rad = bearing_of(p);
  o.pitch_rad = pitch_of(p);
  o.distance_m = p.norm();
  o.heading_rad = heading_rad;
  o.distance_valid = true;
  o.heading_valid = true;
  o.num_blobs = 3;
  return o;
}

// A leader heading along the follower's x axis, placed so that the 90-degree, 0.2 m slot lies
// at `slot` in the follower frame.
inline LeaderObservation leader_for_slot(const Eigen::Vector2d& slot, double lateral_m = 0.2) {
  return observe(Eigen::Vector3d(slot.x(), slot.y() - lateral_m, 0.0), 0.0);
}

inline Eigen::Vector2d polar(double r, double bearing_deg) {
  return {r * std::cos(deg2rad(bearing_deg)), r * std::sin(deg2rad(bearing_deg))};
}

}  // namespace shoal::controller::testing
