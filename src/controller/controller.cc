// The control laws: open-loop leader; follower by zones or tanh with pectoral steering, depth by
// the leader's pitch, and a lost-leader policy. See controller.h for the rules and their keys.
#include "shoal/controller/controller.h"

#include <algorithm>
#include <cmath>

namespace shoal::controller {

const char* mode_name(Mode m) {
  switch (m) {
    case Mode::kIdle: return "idle";
    case Mode::kLeader: return "leader";
    case Mode::kApproach: return "approach";
    case Mode::kFollow: return "follow";
    case Mode::kDead: return "dead";
    case Mode::kTanh: return "tanh";
    case Mode::kBearingOnly: return "bearing_only";
    case Mode::kHold: return "hold";
    case Mode::kSearch: return "search";
    case Mode::kAvoid: return "avoid";
  }
  return "unknown";
}

const char* steer_name(Steer s) {
  switch (s) {
    case Steer::kNone: return "none";
    case Steer::kStraight: return "straight";
    case Steer::kTurn: return "turn";
    case Steer::kSpotTurn: return "spot_turn";
  }
  return "unknown";
}

namespace {

bool finite(double v) { return std::isfinite(v); }

// Inside avoid.escape_frac of the avoid circle with the target away from the leader: how hard
// the way is pushed away from it (at the centre, twice the unit way to the target).
constexpr double kAvoidPush = 2.0;

// The observation's numbers this controller may act on.
bool usable(const LeaderObservation& o) {
  if (!finite(o.bearing_rad) || !finite(o.pitch_rad)) return false;
  if (o.distance_valid && (!finite(o.distance_m) || !o.position_m.allFinite())) return false;
  if (o.heading_valid && !finite(o.heading_rad)) return false;
  return true;
}

}  // namespace

Controller::Controller(const ControllerParams& p, const BluebotModel& robot) : p_(p) {
  for (int i = 0; i < kNumFins; ++i) max_hz_[i] = robot.fins[i].max_hz;
  live_ = p_.leader;
  live_.script.clear();
  live_.script.shrink_to_fit();
}

Controller Controller::from_scenario(const Scenario& s, int robot_id) {
  const RobotSpec& r = s.robot_by_id(robot_id);
  return Controller(load_controller_params(r.controller, s.robot, r.role), s.robot);
}

const FinCommand& Controller::step(const ControllerInputs& in) {
  ++stats_.cycles;
  prev_cmd_ = cmd_;
  cmd_ = FinCommand{};
  steer_ = Steer::kNone;
  if (p_.role == Role::kLeader) {
    step_leader(in);
  } else {
    step_follower(in);
  }
  clamp_output();
  return cmd_;
}

void Controller::step_leader(const ControllerInputs& in) {
  mode_ = Mode::kLeader;
  const double t_s = static_cast<double>(in.utime - time_origin_utime_) * 1e-6;
  const std::vector<ScriptEntry>& script = p_.leader.script;
  while (next_script_ < script.size() && script[next_script_].at_s <= t_s) {
    const ScriptEntry& e = script[next_script_++];
    if (e.caudal_hz) live_.caudal_hz = *e.caudal_hz;
    if (e.pectoral_left_hz) live_.pectoral_left_hz = *e.pectoral_left_hz;
    if (e.pectoral_right_hz) live_.pectoral_right_hz = *e.pectoral_right_hz;
    if (e.dorsal_hz) live_.dorsal_hz = *e.dorsal_hz;
    if (e.depth_m) live_.depth_m = *e.depth_m;
  }
  if (in.has_depth && finite(in.depth_m)) {
    if (!have_depth_ && !live_.depth_m) live_.depth_m = in.depth_m;  // hold the first reading
    have_depth_ = true;
    last_depth_m_ = in.depth_m;
  }
  if (have_depth_ && live_.depth_m) {
    const double half = 0.5 * live_.depth_band_m;
    if (last_depth_m_ < *live_.depth_m - half) dorsal_on_ = true;       // too shallow: dive
    else if (last_depth_m_ > *live_.depth_m + half) dorsal_on_ = false;  // too deep: rise
  } else {
    dorsal_on_ = false;  // no depth yet: float (positively buoyant)
  }
  cmd_.hz[kCaudal] = live_.caudal_hz;
  cmd_.hz[kPectoralLeft] = live_.pectoral_left_hz;
  cmd_.hz[kPectoralRight] = live_.pectoral_right_hz;
  cmd_.hz[kDorsal] = dorsal_on_ ? live_.dorsal_hz : 0.0;
}

void Controller::step_follower(const ControllerInputs& in) {
  const FollowerParams& f = p_.follower;
  if (!stepped_) {
    stepped_ = true;
    last_seen_utime_ = in.utime;  // the hold time counts from the first step
  }
  followed_ = -1;
  const LeaderEstimate* e = in.estimate;
  const bool fresh =
      e != nullptr && e->seen &&
      static_cast<double>(in.utime - e->utime) * 1e-6 <= f.stale_s;
  if (fresh) {
    // The nearest usable leader: a valid distance beats none; then the smaller distance; then
    // the vision's order.
    int best = -1;
    for (size_t i = 0; i < e->leaders.size(); ++i) {
      const LeaderObservation& o = e->leaders[i];
      if (!usable(o)) continue;
      if (!o.distance_valid && f.distance_invalid == DistanceInvalid::kLost) continue;
      if (!o.heading_valid && o.distance_valid && f.heading_invalid == HeadingInvalid::kLost) {
        continue;
      }
      if (best < 0) {
        best = static_cast<int>(i);
        continue;
      }
      const LeaderObservation& b = e->leaders[static_cast<size_t>(best)];
      if (o.distance_valid && (!b.distance_valid || o.distance_m < b.distance_m)) {
        best = static_cast<int>(i);
      }
    }
    if (best < 0) have_heading_ = false;
    if (best >= 0 && follow_observation(e->leaders[static_cast<size_t>(best)], in.utime)) {
      followed_ = best;
      last_seen_utime_ = in.utime;
      last_seen_cmd_ = cmd_;
      last_bearing_rad_ = std::atan2(target_m_.y(), target_m_.x());
      return;
    }
  }
  have_heading_ = false;
  lost(in);
}

bool Controller::follow_observation(const LeaderObservation& seen, int64_t utime) {
  const FollowerParams& f = p_.follower;
  LeaderObservation o = seen;
  if (!o.distance_valid && f.distance_invalid == DistanceInvalid::kApproximate &&
      finite(o.distance_m) && o.distance_m > 0.0 && o.position_m.allFinite()) {
    o.distance_valid = true;  // the vision's range, a few per cent off at most
  }
  if (o.heading_valid) {
    have_measured_heading_ = true;
    measured_heading_rad_ = o.heading_rad;
    measured_heading_utime_ = utime;
  } else if (f.heading_invalid == HeadingInvalid::kBestFit && finite(o.heading_rad)) {
    o.heading_valid = true;  // the vision's best guess (NaN when it has none)
    // Its mirror puts LED3 as far aside of the line of sight: away or toward us.
    if (f.heading_resolve == HeadingResolve::kLastMeasured && have_measured_heading_ &&
        static_cast<double>(utime - measured_heading_utime_) * 1e-6 <= f.heading_hold_s) {
      const double mirror = wrap_angle(2.0 * o.bearing_rad + kPi - o.heading_rad);
      if (std::fabs(wrap_angle(mirror - measured_heading_rad_)) <
          std::fabs(wrap_angle(o.heading_rad - measured_heading_rad_))) {
        o.heading_rad = mirror;
        ++stats_.heading_mirrored;
      }
    }
  }
  if (!follow_law(o, utime)) return false;
  // Never push the leader: no caudal while its hull centre is close ahead of ours. The reported
  // distance is used even when the vision marks it uncertain (a few per cent off at most).
  if (f.avoid_front_m > 0.0 && std::isfinite(o.distance_m) &&
      std::fabs(o.position_m.z()) < f.avoid_vertical_m) {
    const double h = std::hypot(o.position_m.x(), o.position_m.y());
    const double scale = o.distance_m / std::max(o.position_m.norm(), 1e-9);
    const Eigen::Vector2d centre = leader_centre(scale * o.position_m.head<2>(), o);
    if (h > 0.0 && centre.norm() < f.avoid_front_m &&
        std::fabs(std::atan2(centre.y(), centre.x())) < f.avoid_front_rad) {
      cmd_.hz[kCaudal] = 0.0;
    }
  }
  return true;
}

bool Controller::follow_law(const LeaderObservation& o, int64_t utime) {
  const FollowerParams& f = p_.follower;
  depth_by_pitch(o.pitch_rad);

  // Relative yaw rate from successive headings: the follower has no gyro, and its yaw drifts on
  // (little yaw drag at low rates), so steering on the bearing alone weaves.
  heading_rate_rad_s_ = 0.0;
  if (o.heading_valid) {
    if (have_heading_ && utime > last_heading_utime_) {
      const double rate = wrap_angle(o.heading_rad - last_heading_rad_) /
                          (static_cast<double>(utime - last_heading_utime_) * 1e-6);
      if (std::fabs(rate) <= f.max_heading_rate_rad_s) heading_rate_rad_s_ = rate;
    }
    have_heading_ = true;
    last_heading_rad_ = o.heading_rad;
    last_heading_utime_ = utime;
  } else {
    have_heading_ = false;
  }

  if (!o.distance_valid) {
    mode_ = Mode::kBearingOnly;
    target_m_ = Eigen::Vector2d(std::cos(o.bearing_rad), std::sin(o.bearing_rad));
    zone_distance_m_ = 0.0;
    steer_to(o.bearing_rad, f.bearing_caudal_hz);
    return true;
  }

  const Eigen::Vector2d leader = o.position_m.head<2>();
  Eigen::Vector2d target = leader;
  double d = 0.0;  // distance that picks the zone and sets the speed
  bool at_leader_standoff = false;
  if (o.heading_valid) {
    have_valid_heading_ = true;
    valid_heading_rad_ = o.heading_rad;
    valid_heading_utime_ = utime;
  }
  const bool use_last =
      !o.heading_valid && f.heading_invalid == HeadingInvalid::kLast && have_valid_heading_ &&
      static_cast<double>(utime - valid_heading_utime_) * 1e-6 <= f.heading_hold_s;
  const bool assume_away =
      !o.heading_valid && !use_last &&
      (f.heading_invalid == HeadingInvalid::kAssumeAway || f.heading_invalid == HeadingInvalid::kLast ||
       f.heading_invalid == HeadingInvalid::kBestFit);
  if (o.heading_valid || use_last || assume_away) {
    // Without a heading, assume_away takes the leader as swimming straight away along the line
    // of sight, the geometry in which its heading is hidden while trailing in line.
    const double heading = o.heading_valid ? o.heading_rad
                           : use_last      ? valid_heading_rad_
                                           : o.bearing_rad;
    const Eigen::Vector2d h(std::cos(heading), std::sin(heading));
    const double a = heading + f.alpha_rad;
    const Eigen::Vector2d slot = leader + f.lateral_m * Eigen::Vector2d(std::cos(a), std::sin(a));
    target = slot;
    d = f.slot_distance == SlotDistance::k3d ? std::hypot(slot.norm(), o.position_m.z())
                                             : slot.norm();
    if (f.law == FollowLaw::kTanh && f.tanh_distance == TanhDistance::kLeader) d = leader.norm();
    if (f.law == FollowLaw::kZones && d > f.approach_m) {
      if (f.approach_target == ApproachTarget::kInLine) target = leader - f.in_line_m * h;
      if (f.approach_target == ApproachTarget::kLeader) target = leader;
    }
  } else if (f.heading_invalid == HeadingInvalid::kStandoff) {
    at_leader_standoff = true;
    d = std::max(0.0, leader.norm() - f.lateral_m);
  } else {  // kLeader (kLost was filtered out before)
    d = leader.norm();
  }
  target_m_ = target;
  zone_distance_m_ = d;
  double bearing = at_leader_standoff || target.squaredNorm() == 0.0
                       ? o.bearing_rad
                       : std::atan2(target.y(), target.x());

  if (f.avoid_radius_m > 0.0 && !at_leader_standoff &&
      std::fabs(o.position_m.z()) < f.avoid_vertical_m) {
    const Eigen::Vector2d centre = leader_centre(leader, o);
    double around = 0.0;
    if (avoid_bearing(centre, target - f.leader_center_m, &around)) {
      mode_ = Mode::kAvoid;
      const double caudal = f.law == FollowLaw::kTanh
                                ? f.tanh_caudal_max_hz * std::tanh(d / f.tanh_scale_m)
                                : f.approach_caudal_hz;
      steer_to(around, std::min(caudal, f.avoid_caudal_hz));
      // Inside the circle a turn on the spot leaves us in the leader's way (it swims on, open
      // loop): swim on at the law's speed while turning away, unless the leader is ahead of us.
      // (At avoid.caudal_hz the hexagon's front follower ran beside the leader for up to 3.9 s.)
      if (centre.norm() < avoid_radius() && std::fabs(std::atan2(centre.y(), centre.x())) > f.avoid_front_rad) {
        cmd_.hz[kCaudal] = caudal;
      }
      return true;
    }
  }

  if (f.law == FollowLaw::kTanh) {
    mode_ = Mode::kTanh;
    steer_to(bearing, f.tanh_caudal_max_hz * std::tanh(d / f.tanh_scale_m));
    return true;
  }
  if (d > f.approach_m) {
    mode_ = Mode::kApproach;
    steer_to(bearing, f.approach_caudal_hz);
  } else if (d < f.dead_m) {
    mode_ = Mode::kDead;
    if (f.dead == DeadAction::kBackUp) {
      cmd_.hz[kPectoralLeft] = f.back_up_hz;
      cmd_.hz[kPectoralRight] = f.back_up_hz;
    }
  } else {
    mode_ = Mode::kFollow;
    double caudal = f.follow_constant_hz;
    if (f.follow_law == FollowSpeed::kLinear) {
      const double u = (d - f.dead_m) / (f.approach_m - f.dead_m);  // 0 inner edge, 1 outer
      caudal = f.follow_min_hz + (f.follow_max_hz - f.follow_min_hz) * u;
    }
    steer_to(bearing, caudal);
  }
  return true;
}

Eigen::Vector2d Controller::leader_centre(const Eigen::Vector2d& led1,
                                          const LeaderObservation& o) const {
  const Eigen::Vector2d& c = p_.follower.leader_center_m;
  Eigen::Vector2d centre = led1 - c;  // from our own hull centre
  if (o.heading_valid) {  // else taken at its LED1
    const double ch = std::cos(o.heading_rad), sh = std::sin(o.heading_rad);
    centre += Eigen::Vector2d(ch * c.x() - sh * c.y(), sh * c.x() + ch * c.y());
  }
  return centre;
}

double Controller::avoid_radius() const {
  const FollowerParams& f = p_.follower;
  return std::max(f.avoid_radius_m, f.avoid_slot_frac * f.lateral_m);
}

bool Controller::avoid_bearing(const Eigen::Vector2d& centre, const Eigen::Vector2d& target,
                               double* bearing) const {
  const FollowerParams& f = p_.follower;
  const double r = avoid_radius();
  const double dc = centre.norm();
  const double dt = target.norm();
  if (dc == 0.0 || dt == 0.0) return false;
  // Does the straight path to the target pass within r of the centre? Only if the centre lies
  // ahead along it (before the target) and closer than r to the line, or we are inside already.
  const Eigen::Vector2d u = target / dt;
  const double along = centre.dot(u);
  const double across = u.x() * centre.y() - u.y() * centre.x();  // > 0: centre right of path
  const bool inside = dc < r;
  if (along <= 0.0) {
    // The way leads away from the leader: clear, unless we are right beside it (both swimming
    // on side by side, hulls touching): then the way to the target, pushed away from the leader
    // the more, the closer it is.
    // Only where the circle has grown with the slot: a slot right beside the leader (0.2 m, the
    // paper's 4.x and 5.1) keeps a follower close to it by design.
    if (!(f.avoid_slot_frac * f.lateral_m > f.avoid_radius_m && dc < f.avoid_escape_frac * r)) {
      return false;
    }
    const Eigen::Vector2d away = u - kAvoidPush * (1.0 - dc / r) * centre / dc;
    if (away.squaredNorm() == 0.0) return false;
    *bearing = std::atan2(away.y(), away.x());
    return true;
  }
  if (!inside && (along >= dt || std::fabs(across) >= r)) return false;
  // Go round on the target's side of the centre: the side away from the centre's offset.
  const double side = across > 0.0 ? -1.0 : 1.0;  // -1: pass with the centre on our right
  const double to_centre = std::atan2(centre.y(), centre.x());
  const double offset = inside ? 0.5 * kPi + (1.0 - dc / r) * 0.25 * kPi : std::asin(r / dc);
  *bearing = wrap_angle(to_centre + side * offset);
  return true;
}

void Controller::steer_to(double bearing_rad, double caudal_hz) {
  const FollowerParams& f = p_.follower;
  const double raw = wrap_angle(bearing_rad);
  // A target behind is a spot turn whatever the rate; otherwise steer on the damped bearing.
  const double b = std::fabs(raw) > f.spot_turn_rad
                       ? raw
                       : std::clamp(raw + f.damping_s * heading_rate_rad_s_, -f.spot_turn_rad,
                                    f.spot_turn_rad);
  const double ab = std::fabs(b);
  if (ab < f.straight_rad) {
    steer_ = Steer::kStraight;
    turn_sign_ = 0;
    cmd_.hz[kCaudal] = caudal_hz;
    return;
  }
  double pectoral = 0.0;
  if (ab > f.spot_turn_rad) {
    steer_ = Steer::kSpotTurn;
    if (f.spot_turn == SpotTurn::kRightKeepOther) {
      turn_sign_ = 1;
      cmd_.hz[kPectoralLeft] = f.spot_turn_hz;
      cmd_.hz[kPectoralRight] = prev_cmd_.hz[kPectoralRight];
      return;
    }
    if (turn_sign_ == 0) turn_sign_ = b > 0.0 ? 1 : -1;  // keep turning the way it began
    pectoral = f.spot_turn_hz;
  } else {
    steer_ = Steer::kTurn;
    turn_sign_ = b > 0.0 ? 1 : -1;
    pectoral = f.pectoral_min_hz +
               (f.pectoral_max_hz - f.pectoral_min_hz) * std::min(ab / f.pectoral_full_rad, 1.0);
    if (ab < f.caudal_below_rad) cmd_.hz[kCaudal] = caudal_hz;
  }
  // The pectoral on the far side: the left one pushes toward +y and turns the robot right.
  cmd_.hz[turn_sign_ > 0 ? kPectoralLeft : kPectoralRight] = pectoral;
}

void Controller::depth_by_pitch(double pitch_rad) {
  const FollowerParams& f = p_.follower;
  if (pitch_rad > f.pitch_hi_rad) {
    dorsal_on_ = true;  // leader lower than wanted: dive
  } else if (pitch_rad < f.pitch_lo_rad) {
    dorsal_on_ = false;  // leader higher than wanted: rise on buoyancy
  } else if (f.in_range == InRange::kOff) {
    dorsal_on_ = false;
  }
  cmd_.hz[kDorsal] = dorsal_on_ ? f.dorsal_hz : 0.0;
}

void Controller::lost(const ControllerInputs& in) {
  const FollowerParams& f = p_.follower;
  ++stats_.lost_cycles;
  const double since_s = static_cast<double>(in.utime - last_seen_utime_) * 1e-6;
  if (since_s < f.hold_s) {
    mode_ = Mode::kHold;
    cmd_ = last_seen_cmd_;
    return;
  }
  mode_ = Mode::kSearch;
  turn_sign_ = 0;
  if (f.search_dorsal == SearchDorsal::kHold) {
    cmd_.hz[kDorsal] = prev_cmd_.hz[kDorsal];
  } else {
    dorsal_on_ = false;
    cmd_.hz[kDorsal] = f.search_dorsal_hz;
  }
  if (f.search == SearchAction::kTurn) {
    steer_ = Steer::kSpotTurn;
    const bool right = f.search_side == SearchSide::kRight ||
                       (f.search_side == SearchSide::kLastSeen && last_bearing_rad_ >= 0.0);
    cmd_.hz[right ? kPectoralLeft : kPectoralRight] = f.search_pectoral_hz;
    cmd_.hz[kCaudal] = f.search_caudal_hz;
  }
}

void Controller::clamp_output() {
  for (int i = 0; i < kNumFins; ++i) {
    double& v = cmd_.hz[i];
    if (!finite(v)) {
      v = 0.0;
      ++stats_.clamps;
    } else if (v < 0.0) {
      v = 0.0;
      ++stats_.clamps;
    } else if (v > max_hz_[i]) {
      v = max_hz_[i];
      ++stats_.clamps;
    }
  }
}

}  // namespace shoal::controller
