// Loading and validating the `controller:` block (keys documented in controller.h).
#include <algorithm>
#include <cmath>
#include <string>

#include "shoal/controller/controller.h"

namespace shoal::controller {
namespace {

Range hz_range(const BluebotModel& robot, Fin fin) {
  return Range::closed(0.0, robot.fins[fin].max_hz);
}

void get_opt(ConfigNode& n, const char* key, std::optional<double>* out, Range r) {
  if (!n.has(key)) {
    double ignored = 0.0;
    n.get(key, &ignored, r);  // marks a null value as read
    return;
  }
  double v = 0.0;
  n.get(key, &v, r);
  *out = v;
}

void check_role(ConfigNode& block, Role role) {
  std::string type = role == Role::kLeader ? "leader" : "follower";
  block.get_enum("type", &type, {"leader", "follower"});
  const bool leader = type == "leader";
  if (leader != (role == Role::kLeader)) {
    block.fail("type", std::string("the robot is listed under '") +
                           (role == Role::kLeader ? "leaders" : "followers") +
                           "' but its controller says type: " + type);
  }
}

LeaderParams load_leader(ConfigNode& b, const BluebotModel& robot) {
  LeaderParams p;
  std::string motion = "straight";
  b.get_enum("motion", &motion, {"straight", "circle"});
  std::string turn = "right";
  if (motion == "circle") {
    p.motion = LeaderMotion::kCircle;
    b.get_enum("turn", &turn, {"right", "left"});
    p.caudal_hz = 0.3;
    (turn == "right" ? p.pectoral_left_hz : p.pectoral_right_hz) = 1.0;
  } else if (b.has("turn")) {
    b.fail("turn", "only a circling leader turns: set motion: circle");
  }
  b.get("caudal_hz", &p.caudal_hz, hz_range(robot, kCaudal));
  b.get("pectoral_left_hz", &p.pectoral_left_hz, hz_range(robot, kPectoralLeft));
  b.get("pectoral_right_hz", &p.pectoral_right_hz, hz_range(robot, kPectoralRight));
  get_opt(b, "depth_m", &p.depth_m, Range::non_negative());
  b.get("depth_band_m", &p.depth_band_m, Range::non_negative());
  b.get("dorsal_hz", &p.dorsal_hz, hz_range(robot, kDorsal));
  for (ConfigNode e : b.list("script")) {
    ScriptEntry s;
    e.require("at_s", &s.at_s, Range::non_negative());
    get_opt(e, "caudal_hz", &s.caudal_hz, hz_range(robot, kCaudal));
    get_opt(e, "pectoral_left_hz", &s.pectoral_left_hz, hz_range(robot, kPectoralLeft));
    get_opt(e, "pectoral_right_hz", &s.pectoral_right_hz, hz_range(robot, kPectoralRight));
    get_opt(e, "dorsal_hz", &s.dorsal_hz, hz_range(robot, kDorsal));
    get_opt(e, "depth_m", &s.depth_m, Range::non_negative());
    e.finish();
    p.script.push_back(s);
  }
  std::stable_sort(p.script.begin(), p.script.end(),
                   [](const ScriptEntry& a, const ScriptEntry& c) { return a.at_s < c.at_s; });
  return p;
}

SlotParams load_slot(ConfigNode& n) {
  SlotParams p;
  n.get_deg("alpha_deg", &p.alpha_rad, Range::closed(-180.0, 180.0));
  n.get("lateral_m", &p.lateral_m, Range::non_negative());
  return p;
}

ZonesParams load_zones(ConfigNode& n, const BluebotModel& robot) {
  ZonesParams p;
  n.get("dead_m", &p.dead_m, Range::positive());
  n.get("approach_m", &p.approach_m, Range::positive());
  if (p.approach_m <= p.dead_m) {
    n.fail(n.has("approach_m") ? "approach_m" : "dead_m",
           "approach_m (" + std::to_string(p.approach_m) + ") must exceed dead_m (" +
               std::to_string(p.dead_m) + ")");
  }
  n.get_enum("follow_law", &p.follow_law,
             {{"linear", FollowSpeed::kLinear}, {"constant", FollowSpeed::kConstant}});
  n.get("follow_max_hz", &p.follow_max_hz, hz_range(robot, kCaudal));
  n.get("follow_min_hz", &p.follow_min_hz, hz_range(robot, kCaudal));
  if (p.follow_min_hz > p.follow_max_hz) {
    n.fail(n.has("follow_min_hz") ? "follow_min_hz" : "follow_max_hz",
           "follow_min_hz must not exceed follow_max_hz");
  }
  n.get("follow_constant_hz", &p.follow_constant_hz, hz_range(robot, kCaudal));
  n.get_enum("dead", &p.dead, {{"stop", DeadAction::kStop}, {"back_up", DeadAction::kBackUp}});
  n.get("back_up_hz", &p.back_up_hz,
        Range::closed(0.0, std::min(robot.fins[kPectoralLeft].max_hz,
                                    robot.fins[kPectoralRight].max_hz)));
  return p;
}

ApproachParams load_approach(ConfigNode& n, const BluebotModel& robot, double lateral_m) {
  ApproachParams p;
  n.get_enum("target", &p.target,
             {{"leader", ApproachTarget::kLeader}, {"in_line", ApproachTarget::kInLine},
              {"slot", ApproachTarget::kSlot}});
  p.in_line_m = lateral_m;
  n.get("in_line_m", &p.in_line_m, Range::non_negative());
  n.get("caudal_hz", &p.caudal_hz, hz_range(robot, kCaudal));
  return p;
}

TanhParams load_tanh(ConfigNode& n, const BluebotModel& robot) {
  TanhParams p;
  n.get("scale_m", &p.scale_m, Range::positive());
  n.get("caudal_max_hz", &p.caudal_max_hz, hz_range(robot, kCaudal));
  n.get_enum("distance", &p.distance,
             {{"slot", TanhDistance::kSlot}, {"leader", TanhDistance::kLeader}});
  return p;
}

SteeringParams load_steering(ConfigNode& n, const BluebotModel& robot, double damping_s) {
  SteeringParams p;
  p.damping_s = damping_s;
  const Range deg = Range::closed(0.0, 180.0);
  n.get_deg("straight_deg", &p.straight_rad, deg);
  n.get_deg("caudal_below_deg", &p.caudal_below_rad, deg);
  n.get_deg("spot_turn_deg", &p.spot_turn_rad, deg);
  if (p.caudal_below_rad < p.straight_rad) {
    n.fail("caudal_below_deg", "must not be below straight_deg");
  }
  if (p.spot_turn_rad < p.caudal_below_rad) {
    n.fail("spot_turn_deg", "must not be below caudal_below_deg");
  }
  const double pect_max =
      std::min(robot.fins[kPectoralLeft].max_hz, robot.fins[kPectoralRight].max_hz);
  // Defaults within the model's range: the maximum first, then the minimum at most the
  // maximum given (a pectoral_max_hz below the default minimum is not an error of a key the
  // user did not write).
  p.pectoral_max_hz = std::min(p.pectoral_max_hz, pect_max);
  n.get("pectoral_max_hz", &p.pectoral_max_hz, Range::closed(0.0, pect_max));
  p.pectoral_min_hz = std::min(p.pectoral_min_hz, p.pectoral_max_hz);
  n.get("pectoral_min_hz", &p.pectoral_min_hz, Range::closed(0.0, pect_max));
  if (p.pectoral_min_hz > p.pectoral_max_hz) {
    n.fail("pectoral_min_hz", "must not exceed pectoral_max_hz");
  }
  n.get_deg("pectoral_full_deg", &p.pectoral_full_rad, Range{0.0, 180.0, true, false});
  n.get("damping_s", &p.damping_s, Range::closed(0.0, 10.0));
  n.get_enum("spot_turn", &p.spot_turn,
             {{"keep_direction", SpotTurn::kKeepDirection},
              {"right_keep_other", SpotTurn::kRightKeepOther}});
  p.spot_turn_hz = p.pectoral_max_hz;
  n.get("spot_turn_hz", &p.spot_turn_hz, Range::closed(0.0, pect_max));
  return p;
}

AvoidParams load_avoid(ConfigNode& n, const BluebotModel& robot) {
  AvoidParams p;
  n.get("radius_m", &p.radius_m, Range::non_negative());
  n.get("slot_frac", &p.slot_frac, Range::closed(0.0, 1.0));
  n.get("escape_frac", &p.escape_frac, Range::closed(0.0, 1.0));
  n.get("caudal_hz", &p.caudal_hz, hz_range(robot, kCaudal));
  n.get("vertical_m", &p.vertical_m, Range::non_negative());
  n.get("front_m", &p.front_m, Range::non_negative());
  n.get_deg("front_deg", &p.front_rad, Range::closed(0.0, 180.0));
  p.leader_center_m = Eigen::Vector2d(robot.hull_center_m.x(), robot.hull_center_m.y());
  return p;
}

DepthParams load_depth(ConfigNode& n, const BluebotModel& robot) {
  DepthParams p;
  double range[2] = {rad2deg(p.pitch_lo_rad), rad2deg(p.pitch_hi_rad)};
  n.get_vector("pitch_range_deg", range, 2, Range::closed(-90.0, 90.0));
  if (range[0] > range[1]) {
    n.fail("pitch_range_deg", "inverted range [" + std::to_string(range[0]) + ", " +
                                  std::to_string(range[1]) +
                                  "]: write the lower bound first, e.g. [-45, -40]");
  }
  p.pitch_lo_rad = deg2rad(range[0]);
  p.pitch_hi_rad = deg2rad(range[1]);
  n.get("dorsal_hz", &p.dorsal_hz, hz_range(robot, kDorsal));
  n.get_enum("in_range", &p.in_range, {{"off", InRange::kOff}, {"hold", InRange::kHold}});
  return p;
}

// The `lost:` block's keys of the lost policy proper.
LostParams load_lost(ConfigNode& n, const BluebotModel& robot) {
  LostParams p;
  n.get("hold_s", &p.hold_s, Range::non_negative());
  n.get_enum("search", &p.search, {{"turn", SearchAction::kTurn}, {"stop", SearchAction::kStop}});
  n.get("search_pectoral_hz", &p.search_pectoral_hz,
        Range::closed(0.0, std::min(robot.fins[kPectoralLeft].max_hz,
                                    robot.fins[kPectoralRight].max_hz)));
  n.get("search_caudal_hz", &p.search_caudal_hz, hz_range(robot, kCaudal));
  // Default: the dorsal frequency whose thrust cancels the net buoyancy, so a searching
  // follower neither sinks nor floats up out of its leader's plane.
  const FinParams& dorsal = robot.fins[kDorsal];
  p.search_dorsal_hz = std::clamp(robot.net_buoyancy_n / dorsal.max_force_n * dorsal.full_scale_hz,
                                  0.0, dorsal.max_hz);
  n.get("search_dorsal_hz", &p.search_dorsal_hz, hz_range(robot, kDorsal));
  n.get_enum("search_dorsal", &p.search_dorsal,
             {{"fixed", SearchDorsal::kFixed}, {"hold", SearchDorsal::kHold}});
  n.get_enum("search_side", &p.search_side,
             {{"last_seen", SearchSide::kLastSeen}, {"right", SearchSide::kRight},
              {"left", SearchSide::kLeft}});
  return p;
}

// The `lost:` block's keys of the invalid-reading policies.
ReadingParams load_reading(ConfigNode& n, const BluebotModel& robot) {
  ReadingParams p;
  n.get("stale_s", &p.stale_s, Range::positive());
  n.get_enum("heading_invalid", &p.heading_invalid,
             {{"best_fit", HeadingInvalid::kBestFit}, {"assume_away", HeadingInvalid::kAssumeAway},
              {"standoff", HeadingInvalid::kStandoff}, {"leader", HeadingInvalid::kLeader},
              {"lost", HeadingInvalid::kLost}, {"last", HeadingInvalid::kLast}});
  n.get_enum("distance_invalid", &p.distance_invalid,
             {{"bearing", DistanceInvalid::kBearing}, {"lost", DistanceInvalid::kLost},
              {"approximate", DistanceInvalid::kApproximate}});
  n.get("heading_hold_s", &p.heading_hold_s, Range::non_negative());
  n.get_enum("heading_resolve", &p.heading_resolve,
             {{"last_measured", HeadingResolve::kLastMeasured}, {"none", HeadingResolve::kNone}});
  n.get("bearing_caudal_hz", &p.bearing_caudal_hz, hz_range(robot, kCaudal));
  return p;
}

FollowerParams load_follower(ConfigNode& b, const BluebotModel& robot) {
  FollowerParams p;

  b.get_enum("law", &p.law, {{"zones", FollowLaw::kZones}, {"tanh", FollowLaw::kTanh}});

  {
    ConfigNode n = b.child("slot");
    p.slot = load_slot(n);
    n.finish();
  }
  b.get_enum("slot_distance", &p.slot_distance,
             {{"horizontal", SlotDistance::kHorizontal}, {"3d", SlotDistance::k3d}});
  {
    ConfigNode n = b.child("zones");
    p.zones = load_zones(n, robot);
    n.finish();
  }
  {
    ConfigNode n = b.child("approach");
    p.approach = load_approach(n, robot, p.slot.lateral_m);
    n.finish();
  }
  {
    ConfigNode n = b.child("tanh");
    p.tanh = load_tanh(n, robot);
    n.finish();
  }
  {
    ConfigNode n = b.child("steering");
    // Damping by default where the caudal follows the distance (tanh, the linear follow
    // law), not under the zones' constant follow speed.
    p.steering = load_steering(
        n, robot,
        p.law == FollowLaw::kZones && p.zones.follow_law == FollowSpeed::kConstant
            ? 0.0
            : kDampingS);
    n.finish();
  }
  {
    ConfigNode n = b.child("avoid");
    p.avoid = load_avoid(n, robot);
    n.finish();
  }
  {
    ConfigNode n = b.child("depth");
    p.depth = load_depth(n, robot);
    n.finish();
  }
  {
    ConfigNode n = b.child("lost");
    p.lost = load_lost(n, robot);
    p.reading = load_reading(n, robot);
    n.finish();
  }
  return p;
}

}  // namespace

ControllerParams load_controller_params(ConfigNode block, const BluebotModel& robot, Role role) {
  ControllerParams p;
  p.role = role;
  check_role(block, role);
  if (role == Role::kLeader) {
    p.leader = load_leader(block, robot);
  } else {
    p.follower = load_follower(block, robot);
  }
  block.finish();
  return p;
}

}  // namespace shoal::controller
