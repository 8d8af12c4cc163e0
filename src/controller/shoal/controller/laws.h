// The follower's two laws, zones (the paper, 3.1) and tanh (5.1), each a pure function object
// over its parameters: from where the slot is, the target to steer for and the distance it goes
// by; from that distance, the mode and the caudal. The Controller picks one by
// FollowerParams::law and adds the steering, the avoid rule and the invalid-reading policies.
#pragma once

#include <Eigen/Core>

#include <optional>

#include "shoal/controller/controller.h"

namespace shoal::controller {

// The slot seen from the follower: its frame, horizontal, metres.
struct SlotGeometry {
  Eigen::Vector2d leader_m;  // the leader's LED1
  Eigen::Vector2d heading;   // unit vector of the leader's heading
  Eigen::Vector2d slot_m;
  double slot_distance_m;  // to the slot; slot_distance 3d adds the depth difference
};

// The slot of a leader at `leader_m` heading `heading_rad` (follower frame), whose LED1 is
// `dz_m` from ours in depth (used by SlotDistance::k3d only).
SlotGeometry slot_geometry(const SlotParams& slot, SlotDistance distance,
                           const Eigen::Vector2d& leader_m, double heading_rad, double dz_m);

// What a law asks of the fins this cycle.
struct LawCommand {
  Mode mode = Mode::kFollow;
  bool steer = true;  // steer for the target at caudal_hz; false: no steering, caudal off
  double caudal_hz = 0.0;
  std::optional<double> pectorals_hz;  // both pectorals at this (backing up), when not steering
};

// Approach beyond zones.approach_m (for approach.target at approach.caudal_hz), follow the slot
// down to zones.dead_m (caudal linear in the distance or constant), dead zone below.
struct ZonesLaw {
  ZonesParams zones;
  ApproachParams approach;

  // The slot, or beyond approach_m the leader (target leader) or the point in_line_m behind it.
  Eigen::Vector2d target_m(const SlotGeometry& g) const;
  double distance_m(const SlotGeometry& g) const { return g.slot_distance_m; }
  // The zone of `d_m` (to the slot, or what the heading_invalid policy took instead).
  LawCommand operator()(double d_m) const;
};

// caudal = caudal_max_hz * tanh(d / scale_m), always for the slot.
struct TanhLaw {
  TanhParams tanh;

  Eigen::Vector2d target_m(const SlotGeometry& g) const { return g.slot_m; }
  // To the slot, or with distance: leader the horizontal distance to the leader.
  double distance_m(const SlotGeometry& g) const;
  double caudal_hz(double d_m) const;
  LawCommand operator()(double d_m) const;
};

}  // namespace shoal::controller
