// The controller: open-loop leader; follower by the zones or tanh law (laws.cc) with pectoral
// steering, the avoid rule, the invalid-reading policies, depth by the leader's pitch, and a
// lost-leader policy. See controller.h for the rules and their keys.
#include "shoal/controller/controller.h"

#include <algorithm>
#include <cmath>

#include "shoal/fmath.h"
#include "shoal/controller/laws.h"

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
      static_cast<double>(in.utime - e->utime) * 1e-6 <= f.reading.stale_s;
  if (fresh) {
    // The nearest usable leader: a valid distance beats none; then the smaller distance; then
    // the vision's order.
    int best = -1;
    for (size_t i = 0; i < e->leaders.size(); ++i) {
      const LeaderObservation& o = e->leaders[i];
      if (!followable(o)) continue;
      if (best < 0) {
        best = static_cast<int>(i);
        continue;
      }
      const LeaderObservation& b = e->leaders[static_cast<size_t>(best)];
      if (o.distance_valid && (!b.distance_valid || o.distance_m < b.distance_m)) {
        best = static_cast<int>(i);
      }
    }
    if (best >= 0) {
      follow_observation(e->leaders[static_cast<size_t>(best)], in.utime);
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

void Controller::follow_observation(const LeaderObservation& seen, int64_t utime) {
  const LeaderObservation o = resolve_reading(seen, utime);
  follow_law(o, utime);
  keep_off_front(o);
}

void Controller::follow_law(const LeaderObservation& o, int64_t utime) {
  const FollowerParams& f = p_.follower;
  depth_by_pitch(o.pitch_rad);
  track_heading_rate(o, utime);
  if (!o.distance_valid) {
    follow_bearing(o);
    return;
  }
  const Aim aim = aim_at(o, utime);
  target_m_ = aim.target_m;
  zone_distance_m_ = aim.distance_m;
  if (avoid(o, aim)) return;
  const LawCommand c = f.law == FollowLaw::kTanh ? TanhLaw{f.tanh}(aim.distance_m)
                                                 : ZonesLaw{f.zones, f.approach}(aim.distance_m);
  mode_ = c.mode;
  if (c.steer) {
    const double bearing = aim.standoff || aim.target_m.squaredNorm() == 0.0
                               ? o.bearing_rad
                               : std::atan2(aim.target_m.y(), aim.target_m.x());
    steer_to(bearing, c.caudal_hz);
  }
  if (c.pectorals_hz) {
    cmd_.hz[kPectoralLeft] = *c.pectorals_hz;
    cmd_.hz[kPectoralRight] = *c.pectorals_hz;
  }
}

void Controller::track_heading_rate(const LeaderObservation& o, int64_t utime) {
  // Relative yaw rate from successive headings: the follower has no gyro, and its yaw drifts on
  // (little yaw drag at low rates), so steering on the bearing alone weaves.
  heading_rate_rad_s_ = 0.0;
  if (!o.heading_valid) {
    have_heading_ = false;
    return;
  }
  if (have_heading_ && utime > last_heading_utime_) {
    const double rate = wrap_angle(o.heading_rad - last_heading_rad_) /
                        (static_cast<double>(utime - last_heading_utime_) * 1e-6);
    if (std::fabs(rate) <= p_.follower.steering.max_heading_rate_rad_s) heading_rate_rad_s_ = rate;
  }
  have_heading_ = true;
  last_heading_rad_ = o.heading_rad;
  last_heading_utime_ = utime;
}

// ---- the invalid-reading policies -----------------------------------------------------------

bool Controller::followable(const LeaderObservation& o) const {
  const ReadingParams& r = p_.follower.reading;
  if (!usable(o)) return false;
  if (!o.distance_valid && r.distance_invalid == DistanceInvalid::kLost) return false;
  if (!o.heading_valid && o.distance_valid && r.heading_invalid == HeadingInvalid::kLost) {
    return false;
  }
  return true;
}

LeaderObservation Controller::resolve_reading(const LeaderObservation& seen, int64_t utime) {
  const ReadingParams& r = p_.follower.reading;
  LeaderObservation o = seen;
  if (!o.distance_valid && r.distance_invalid == DistanceInvalid::kApproximate &&
      finite(o.distance_m) && o.distance_m > 0.0 && o.position_m.allFinite()) {
    o.distance_valid = true;  // the vision's range, a few per cent off at most
  }
  if (o.heading_valid) {
    have_measured_heading_ = true;
    measured_heading_rad_ = o.heading_rad;
    measured_heading_utime_ = utime;
  } else if (r.heading_invalid == HeadingInvalid::kBestFit && finite(o.heading_rad)) {
    o.heading_valid = true;  // the vision's best guess (NaN when it has none)
    // Its mirror puts LED3 as far aside of the line of sight: away or toward us.
    if (r.heading_resolve == HeadingResolve::kLastMeasured && have_measured_heading_ &&
        static_cast<double>(utime - measured_heading_utime_) * 1e-6 <= r.heading_hold_s) {
      const double mirror = wrap_angle(2.0 * o.bearing_rad + kPi - o.heading_rad);
      if (std::fabs(wrap_angle(mirror - measured_heading_rad_)) <
          std::fabs(wrap_angle(o.heading_rad - measured_heading_rad_))) {
        o.heading_rad = mirror;
        ++stats_.heading_mirrored;
      }
    }
  }
  return o;
}

void Controller::follow_bearing(const LeaderObservation& o) {
  mode_ = Mode::kBearingOnly;
  target_m_ = Eigen::Vector2d(std::cos(o.bearing_rad), std::sin(o.bearing_rad));
  zone_distance_m_ = 0.0;
  steer_to(o.bearing_rad, p_.follower.reading.bearing_caudal_hz);
}

Controller::Aim Controller::aim_at(const LeaderObservation& o, int64_t utime) {
  const FollowerParams& f = p_.follower;
  const HeadingInvalid policy = f.reading.heading_invalid;
  const Eigen::Vector2d leader = o.position_m.head<2>();
  if (o.heading_valid) {
    have_valid_heading_ = true;
    valid_heading_rad_ = o.heading_rad;
    valid_heading_utime_ = utime;
  }
  const bool use_last =
      !o.heading_valid && policy == HeadingInvalid::kLast && have_valid_heading_ &&
      static_cast<double>(utime - valid_heading_utime_) * 1e-6 <= f.reading.heading_hold_s;
  const bool assume_away =
      !o.heading_valid && !use_last &&
      (policy == HeadingInvalid::kAssumeAway || policy == HeadingInvalid::kLast ||
       policy == HeadingInvalid::kBestFit);
  if (o.heading_valid || use_last || assume_away) {
    // Without a heading, assume_away takes the leader as swimming straight away along the line
    // of sight, the geometry in which its heading is hidden while trailing in line.
    const double heading = o.heading_valid ? o.heading_rad
                           : use_last      ? valid_heading_rad_
                                           : o.bearing_rad;
    const SlotGeometry g =
        slot_geometry(f.slot, f.slot_distance, leader, heading, o.position_m.z());
    if (f.law == FollowLaw::kTanh) {
      const TanhLaw law{f.tanh};
      return {law.target_m(g), law.distance_m(g), false};
    }
    const ZonesLaw law{f.zones, f.approach};
    return {law.target_m(g), law.distance_m(g), false};
  }
  if (policy == HeadingInvalid::kStandoff) {
    return {leader, std::max(0.0, leader.norm() - f.slot.lateral_m), true};
  }
  return {leader, leader.norm(), false};  // kLeader (kLost was filtered out before)
}

// ---- the avoid rule -------------------------------------------------------------------------

bool Controller::avoid(const LeaderObservation& o, const Aim& aim) {
  const FollowerParams& f = p_.follower;
  const AvoidParams& a = f.avoid;
  if (a.radius_m > 0.0 && !aim.standoff && std::fabs(o.position_m.z()) < a.vertical_m) {
    const Eigen::Vector2d centre = leader_centre(o.position_m.head<2>(), o);
    double around = 0.0;
    if (avoid_bearing(centre, aim.target_m - a.leader_center_m, &around)) {
      mode_ = Mode::kAvoid;
      // The law's speed: tanh's, or the zones' approach speed in whichever zone but the dead
      // zone, where the law stops (swimming on at approach speed there, a follower inside the
      // circle beside a 0.25 m inside slot converged in 4 of 30 trials against 11).
      const double caudal =
          f.law == FollowLaw::kTanh ? TanhLaw{f.tanh}.caudal_hz(aim.distance_m)
          : ZonesLaw{f.zones, f.approach}(aim.distance_m).mode == Mode::kDead ? 0.0
                                                                             : f.approach.caudal_hz;
      steer_to(around, std::min(caudal, a.caudal_hz));
      // Inside the circle a turn on the spot leaves us in the leader's way (it swims on, open
      // loop): swim on at the law's speed while turning away, unless the leader is ahead of us.
      // (At avoid.caudal_hz the hexagon's front follower ran beside the leader for up to 3.9 s.)
      if (centre.norm() < avoid_radius() &&
          std::fabs(std::atan2(centre.y(), centre.x())) > a.front_rad) {
        cmd_.hz[kCaudal] = caudal;
      }
      return true;
    }
  }
  return false;
}

void Controller::keep_off_front(const LeaderObservation& o) {
  const AvoidParams& a = p_.follower.avoid;
  // Never push the leader: no caudal while its hull centre is close ahead of ours. The reported
  // distance is used even when the vision marks it uncertain (a few per cent off at most).
  if (a.front_m > 0.0 && std::isfinite(o.distance_m) &&
      std::fabs(o.position_m.z()) < a.vertical_m) {
    const double h = shoal::hypot(o.position_m.x(), o.position_m.y());
    const double scale = o.distance_m / std::max(o.position_m.norm(), 1e-9);
    const Eigen::Vector2d centre = leader_centre(scale * o.position_m.head<2>(), o);
    if (h > 0.0 && centre.norm() < a.front_m &&
        std::fabs(std::atan2(centre.y(), centre.x())) < a.front_rad) {
      cmd_.hz[kCaudal] = 0.0;
    }
  }
}

Eigen::Vector2d Controller::leader_centre(const Eigen::Vector2d& led1,
                                          const LeaderObservation& o) const {
  const Eigen::Vector2d& c = p_.follower.avoid.leader_center_m;
  Eigen::Vector2d centre = led1 - c;  // from our own hull centre
  if (o.heading_valid) {  // else taken at its LED1
    const double ch = std::cos(o.heading_rad), sh = std::sin(o.heading_rad);
    centre += Eigen::Vector2d(ch * c.x() - sh * c.y(), sh * c.x() + ch * c.y());
  }
  return centre;
}

double Controller::avoid_radius() const {
  const FollowerParams& f = p_.follower;
  return std::max(f.avoid.radius_m, f.avoid.slot_frac * f.slot.lateral_m);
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
    if (!(f.avoid.slot_frac * f.slot.lateral_m > f.avoid.radius_m &&
          dc < f.avoid.escape_frac * r)) {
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

// ---- steering, depth, lost ------------------------------------------------------------------

void Controller::steer_to(double bearing_rad, double caudal_hz) {
  const SteeringParams& s = p_.follower.steering;
  const double raw = wrap_angle(bearing_rad);
  // A target behind is a spot turn whatever the rate; otherwise steer on the damped bearing.
  const double b = std::fabs(raw) > s.spot_turn_rad
                       ? raw
                       : std::clamp(raw + s.damping_s * heading_rate_rad_s_, -s.spot_turn_rad,
                                    s.spot_turn_rad);
  const double ab = std::fabs(b);
  if (ab < s.straight_rad) {
    steer_ = Steer::kStraight;
    turn_sign_ = 0;
    cmd_.hz[kCaudal] = caudal_hz;
    return;
  }
  double pectoral = 0.0;
  if (ab > s.spot_turn_rad) {
    steer_ = Steer::kSpotTurn;
    if (s.spot_turn == SpotTurn::kRightKeepOther) {
      turn_sign_ = 1;
      cmd_.hz[kPectoralLeft] = s.spot_turn_hz;
      cmd_.hz[kPectoralRight] = prev_cmd_.hz[kPectoralRight];
      return;
    }
    if (turn_sign_ == 0) turn_sign_ = b > 0.0 ? 1 : -1;  // keep turning the way it began
    pectoral = s.spot_turn_hz;
  } else {
    steer_ = Steer::kTurn;
    turn_sign_ = b > 0.0 ? 1 : -1;
    pectoral = s.pectoral_min_hz +
               (s.pectoral_max_hz - s.pectoral_min_hz) * std::min(ab / s.pectoral_full_rad, 1.0);
    if (ab < s.caudal_below_rad) cmd_.hz[kCaudal] = caudal_hz;
  }
  // The pectoral on the far side: the left one pushes toward +y and turns the robot right.
  cmd_.hz[turn_sign_ > 0 ? kPectoralLeft : kPectoralRight] = pectoral;
}

void Controller::depth_by_pitch(double pitch_rad) {
  const DepthParams& d = p_.follower.depth;
  if (pitch_rad > d.pitch_hi_rad) {
    dorsal_on_ = true;  // leader lower than wanted: dive
  } else if (pitch_rad < d.pitch_lo_rad) {
    dorsal_on_ = false;  // leader higher than wanted: rise on buoyancy
  } else if (d.in_range == InRange::kOff) {
    dorsal_on_ = false;
  }
  cmd_.hz[kDorsal] = dorsal_on_ ? d.dorsal_hz : 0.0;
}

void Controller::lost(const ControllerInputs& in) {
  const LostParams& l = p_.follower.lost;
  ++stats_.lost_cycles;
  const double since_s = static_cast<double>(in.utime - last_seen_utime_) * 1e-6;
  if (since_s < l.hold_s) {
    mode_ = Mode::kHold;
    cmd_ = last_seen_cmd_;
    return;
  }
  mode_ = Mode::kSearch;
  turn_sign_ = 0;
  if (l.search_dorsal == SearchDorsal::kHold) {
    cmd_.hz[kDorsal] = prev_cmd_.hz[kDorsal];
  } else {
    dorsal_on_ = false;
    cmd_.hz[kDorsal] = l.search_dorsal_hz;
  }
  if (l.search == SearchAction::kTurn) {
    steer_ = Steer::kSpotTurn;
    const bool right = l.search_side == SearchSide::kRight ||
                       (l.search_side == SearchSide::kLastSeen && last_bearing_rad_ >= 0.0);
    cmd_.hz[right ? kPectoralLeft : kPectoralRight] = l.search_pectoral_hz;
    cmd_.hz[kCaudal] = l.search_caudal_hz;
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
