// The zones and tanh laws. The expressions are the controller's own, operand for operand: a run
// must not change by a bit when they move.
#include "shoal/controller/laws.h"

#include <cmath>

#include "shoal/fmath.h"

namespace shoal::controller {

SlotGeometry slot_geometry(const SlotParams& slot, SlotDistance distance,
                           const Eigen::Vector2d& leader_m, double heading_rad, double dz_m) {
  SlotGeometry g;
  g.leader_m = leader_m;
  g.heading = Eigen::Vector2d(std::cos(heading_rad), std::sin(heading_rad));
  const double a = heading_rad + slot.alpha_rad;
  g.slot_m = leader_m + slot.lateral_m * Eigen::Vector2d(std::cos(a), std::sin(a));
  g.slot_distance_m = distance == SlotDistance::k3d ? shoal::hypot(g.slot_m.norm(), dz_m)
                                                    : g.slot_m.norm();
  return g;
}

Eigen::Vector2d ZonesLaw::target_m(const SlotGeometry& g) const {
  if (distance_m(g) > zones.approach_m) {
    if (approach.target == ApproachTarget::kInLine) {
      return g.leader_m - approach.in_line_m * g.heading;
    }
    if (approach.target == ApproachTarget::kLeader) return g.leader_m;
  }
  return g.slot_m;
}

LawCommand ZonesLaw::operator()(double d_m) const {
  LawCommand c;
  if (d_m > zones.approach_m) {
    c.mode = Mode::kApproach;
    c.caudal_hz = approach.caudal_hz;
  } else if (d_m < zones.dead_m) {
    c.mode = Mode::kDead;
    c.steer = false;
    if (zones.dead == DeadAction::kBackUp) c.pectorals_hz = zones.back_up_hz;
  } else {
    c.mode = Mode::kFollow;
    c.caudal_hz = zones.follow_constant_hz;
    if (zones.follow_law == FollowSpeed::kLinear) {
      // u: 0 at the inner edge, 1 at the outer.
      const double u = (d_m - zones.dead_m) / (zones.approach_m - zones.dead_m);
      c.caudal_hz = zones.follow_min_hz + (zones.follow_max_hz - zones.follow_min_hz) * u;
    }
  }
  return c;
}

double TanhLaw::distance_m(const SlotGeometry& g) const {
  return tanh.distance == TanhDistance::kLeader ? g.leader_m.norm() : g.slot_distance_m;
}

double TanhLaw::caudal_hz(double d_m) const {
  return tanh.caudal_max_hz * std::tanh(d_m / tanh.scale_m);
}

LawCommand TanhLaw::operator()(double d_m) const {
  LawCommand c;
  c.mode = Mode::kTanh;
  c.caudal_hz = caudal_hz(d_m);
  return c;
}

}  // namespace shoal::controller
