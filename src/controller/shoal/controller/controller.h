// The Bluebot controller: an open-loop leader and a vision-driven follower (zones or tanh),
// as a pure core over plain structs. No clock, no bus, no files: time is the inputs' utime.
//
// ---------------------------------------------------------------------------------------------
// YAML: the robot's `controller:` block in a scenario. Every key is optional; `{}` is valid.
// Frequencies are Hz of that fin (0 = off) and must lie in [0, max_hz] of the robot model;
// angles are degrees in the file, radians inside; distances metres; times seconds.
//
// Leader (the robot is listed under `leaders:`):
//   type: leader                   optional; must match the list the robot is in
//   motion: straight               straight | circle (only changes the fin defaults below)
//   turn: right                    circle only: right (yaw grows, toward +y; left pectoral on)
//                                  or left (right pectoral on)
//   caudal_hz: 1.2                 straight default (gain 0.4, about 0.10 m/s);
//                                  circle default 0.3 (gain 0.1, the authors' simulator)
//   pectoral_left_hz: 0            circle + turn right: default 1.0 (gain 0.1; radius ~0.97 m)
//   pectoral_right_hz: 0           circle + turn left: default 1.0
//   depth_m: (absent)              depth to hold with the pressure sensor, positive down;
//                                  absent: hold the depth of the first reading
//   depth_band_m: 0.02             bang-bang dorsal: on below depth_m - band/2 (too shallow),
//                                  off beyond depth_m + band/2, unchanged in between
//   dorsal_hz: 0.6                 dorsal frequency when on (gain 0.1, the authors' simulator;
//                                  2 mN down against 1 mN buoyancy; the hardware flaps 6 Hz)
//   script:                        changes at simulation time at_s (utime / 1e6; on hardware the
//     - {at_s: 60, pectoral_left_hz: 5}   shell sets the origin to the first input). Each entry
//     - {at_s: 65, pectoral_left_hz: 0}   sets only the keys it names, from then on:
//                                  caudal_hz, pectoral_left_hz, pectoral_right_hz, dorsal_hz,
//                                  depth_m. Entries are applied in time order.
//   (LED switching is the simulator's, from the robot's `leds:` block.)
//
// Follower (the robot is listed under `followers:`):
//   type: follower
//   law: zones                     zones (the paper, 3.1) | tanh (the paper, 5.1)
//   slot: {alpha_deg: 90,          x_goal = x_leader + lateral_m * Rz(alpha) * h;
//          lateral_m: 0.2}         alpha in [-180, 180] (+90 = leader's right), lateral_m >= 0
//   zones:
//     dead_m: 0.1                  distance to the target below which the follower is in the
//                                  dead zone (> 0)
//     approach_m: 1.0              distance to the slot beyond which it is in the approach
//                                  zone (> dead_m). Section 4.1: 0.5 with approach.target in_line
//     follow_law: linear           linear: caudal from follow_max_hz at approach_m down to
//                                  follow_min_hz at dead_m (the paper) | constant: follow_constant_hz
//                                  (the authors' simulator)
//     follow_max_hz: 3.0           caudal at the outer edge of the follow zone
//     follow_min_hz: 1.2           caudal at the inner edge (set near the leader's cruise caudal:
//                                  below it the follower settles behind its slot); <= follow_max_hz
//     follow_constant_hz: 1.2      constant law (gain 0.4 in the authors' simulator)
//     dead: stop                   stop: all fins off but the dorsal | back_up: both pectorals
//     back_up_hz: 1.0              pectoral frequency for back_up (gain 0.1: about 0.02 m/s back)
//   slot_distance: horizontal      the distance to the slot that picks the zone and the tanh
//                                  speed: horizontal | 3d (includes the depth difference to
//                                  the leader's LED1, as the authors' simulator does)
//   approach:
//     target: leader               leader: head for the leader itself | in_line: for the point
//                                  in_line_m behind the leader (section 4.1) | slot: for the
//                                  slot itself (the authors' simulator)
//     in_line_m: (slot.lateral_m)  >= 0
//     caudal_hz: 3.0               full speed (the paper; the authors' simulator: 2.4)
//   tanh:                          law tanh: caudal = caudal_max_hz * tanh(d / scale_m), d the
//     scale_m: 0.6                 distance to the slot; no zones (the target is always the slot)
//     caudal_max_hz: 3.0
//     distance: slot               slot | leader: d is the horizontal distance to the leader
//                                  instead (the authors' two-leader experiment)
//   steering:                      b = bearing of the target, positive to the right
//     straight_deg: 2              |b| < straight_deg: caudal only
//     caudal_below_deg: 20         caudal stays on while |b| < caudal_below_deg
//     spot_turn_deg: 155           |b| > spot_turn_deg (target behind): turn on the spot, caudal
//                                  off, pectoral at pectoral_max_hz, keeping the turn direction
//                                  it had (no flip-flop across 180 degrees)
//     spot_turn: keep_direction    keep_direction (the rule above) | right_keep_other: the left
//                                  pectoral at spot_turn_hz (a right turn) and the right one
//                                  left as it was on the previous cycle (the authors' simulator)
//     spot_turn_hz: (pectoral_max_hz)  pectoral frequency of a spot turn
//     pectoral_min_hz: 5           otherwise the pectoral on the far side (target right: left
//     pectoral_max_hz: 10          pectoral) at min + (max - min) * min(|b| / pectoral_full_deg, 1)
//     pectoral_full_deg: 180       (the robots' code: 5 + 5 |b| / 180 Hz)
//     damping_s: 1.0               steer on b + damping_s * (rate of the leader's relative
//                                  heading), a yaw-rate damping without a gyro: the robot's yaw
//                                  drag is small at low rates and steering on b alone weaves
//                                  (+-20 deg, trailing the slot by ~0.5 m in the closed-loop
//                                  test). shoal's addition; 0 = the paper's rule. Not applied to
//                                  spot turns, nor when the heading is invalid or jumps.
//                                  Default 1.0, but 0 under zones with follow_law constant:
//                                  where the caudal follows the distance it helps (tanh; the
//                                  linear law in the closed-loop test), under the constant
//                                  speed it costs (docs/VALIDATION.md, 5.1 outside zones)
//                                  Order: 0 <= straight_deg <= caudal_below_deg <= spot_turn_deg <= 180
//   avoid:                         keep clear of the leader followed (shoal's rule; the paper's
//                                  law has none, and a follower whose slot lies beyond the leader
//                                  swims into it): distances horizontal, from the follower's hull
//                                  centre to the leader's (LED1's when its heading is unknown)
//     radius_m: 0.15               a target whose straight path passes closer than this is
//                                  replaced by the tangent to this circle on the target's side;
//                                  from inside the circle, steer along it and outward, swimming
//                                  unless the leader is ahead (unless the target lies away from
//                                  the leader: escape_frac); 0 = off. Below the 0.2 m
//                                  slots of sections 4.1 and 5.1 (0.206 m from the centre)
//     escape_frac: 0.8             closer than this fraction of the radius, even a target away
//                                  from the leader is steered to pushed away from it, swimming
//                                  (beside the leader both swim on: the front slot's follower
//                                  touched it for 3-5 s); only where slot_frac has grown the
//                                  radius (a 0.2 m slot keeps its follower close by design:
//                                  with it, 5.1 inside zones spread 113 mm against 70 mm); 0 = off.
//                                  Rendered hexagon, 30 trials each: 0.8 held 30, 0.6 27, 1.0 22
//     slot_frac: 0.7               the radius is at least this fraction of the slot's lateral_m:
//                                  0.35 m for the hexagon's 0.5 m slots, where with 0.15 m the
//                                  follower ahead ran beside the leader (rendered hexagon, 10
//                                  trials: longest contact 0.2 s against 3.4 s; docs/VALIDATION.md
//                                  columns d and j)
//     vertical_m: 0.10             only while the leader's LED1 is within this of ours in depth
//                                  (hulls are 0.08 m tall; section 4.2's follower is deeper)
//     front_m: 0.25                and whatever the law: no caudal while the leader's hull
//     front_deg: 45                centre is closer than front_m to ours and within front_deg of
//                                  straight ahead (hulls touch in line at 0.15 m); 0 = off
//     caudal_hz: 1.2               the most caudal while the tangent rule steers, so the
//                                  follower goes round at about the leader's speed
//   depth:                         pitch of the leader, positive = leader below
//     pitch_range_deg: [-1, 1]     [lo, hi], lo <= hi, within [-90, 90]. Section 4.2: [-45, -40]
//     dorsal_hz: 0.6               pitch > hi (leader too low): dorsal on; pitch < lo: off
//     in_range: off                inside [lo, hi]: off (the authors' simulator) | hold (keep
//                                  the last state: hysteresis)
//   lost:                          no estimate this cycle, nothing seen, or nothing usable
//     hold_s: 2.0                  repeat the last command computed from a seen leader this long
//     search: turn                 then turn (toward the side the target was last seen, right if
//                                  never seen) | stop: all fins off but the dorsal
//     search_pectoral_hz: 5.0
//     search_caudal_hz: 0.0
//     search_dorsal_hz: (neutral)  dorsal while searching; default: the frequency whose thrust
//                                  cancels the net buoyancy (0.3 Hz for the default model)
//     search_dorsal: fixed         fixed: search_dorsal_hz | hold: the dorsal as it last was
//     search_side: last_seen       turn toward the side the target was last seen | right | left
//     stale_s: 1.0                 an estimate older than this (utime) counts as no estimate
//     heading_invalid: best_fit    leader seen at a known distance but without a valid heading:
//                                  best_fit: the vision's best guess, heading_rad, when finite
//                                  (shoal-vision: the better LED3 fit when its mirror fits
//                                  nearly as well or it is poorly conditioned broadside; from
//                                  LED1's blob widened by a merged LED3, taking the leader as
//                                  heading away; NaN without a guess), else as assume_away. A
//                                  vision that reports 0 for "no heading" needs assume_away
//                                  | assume_away: take the
//                                  leader as heading straight away from the
//                                  follower (true when it trails in line, where the heading is
//                                  hidden; wrong by 180 deg for a leader coming head on) and
//                                  aim for the slot that gives | standoff: steer at the leader,
//                                  zone distance = distance to the leader - lateral_m | leader:
//                                  target the leader itself | lost: the lost policy | last: the
//                                  last valid heading (relative to the follower; it barely
//                                  changes while a formation holds) if it is younger than
//                                  heading_hold_s, else assume_away
//     heading_hold_s: 5.0
//     heading_resolve: last_measured  a heading guess (heading_invalid: best_fit) has a mirror
//                                  reading that puts LED3 just as far aside of the line of sight:
//                                  the leader swimming away or coming toward us (h' = 2 bearing +
//                                  180 deg - h). last_measured: take the one nearer the last
//                                  heading the vision measured (marked valid), if younger than
//                                  heading_hold_s, else the guess as it is | none: the guess as
//                                  it is. The vision guesses "away", wrong for the hexagon's
//                                  front follower, which then circled round the leader through
//                                  the other slots (rendered, 10 trials: 9 held against 4)
//     distance_invalid: approximate  bearing known, distance not: bearing: steer at the leader
//                                  with caudal bearing_caudal_hz | lost: the lost policy |
//                                  approximate: use the range the vision reports anyway (it
//                                  marks it uncertain when LED3 may hide in LED1's blob, a few
//                                  per cent at most), as if it were valid
//     bearing_caudal_hz: 1.2
//   The leader followed is the nearest usable observation (valid distance first, then the
//   vision's order). Observations with non-finite numbers are never used.
//
// Example: {type: follower, slot: {alpha_deg: 90, lateral_m: 0.2}}
// ---------------------------------------------------------------------------------------------
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <optional>
#include <vector>

#include "shoal/bluebot.h"
#include "shoal/config.h"
#include "shoal/frames.h"
#include "shoal/perception.h"
#include "shoal/scenario.h"

namespace shoal::controller {

enum class LeaderMotion { kStraight, kCircle };
enum class FollowLaw { kZones, kTanh };
enum class FollowSpeed { kLinear, kConstant };
enum class DeadAction { kStop, kBackUp };
enum class ApproachTarget { kLeader, kInLine, kSlot };
enum class SlotDistance { kHorizontal, k3d };
enum class TanhDistance { kSlot, kLeader };
enum class SpotTurn { kKeepDirection, kRightKeepOther };
enum class SearchDorsal { kFixed, kHold };
enum class SearchSide { kLastSeen, kRight, kLeft };
enum class InRange { kOff, kHold };
enum class SearchAction { kTurn, kStop };
enum class HeadingInvalid { kAssumeAway, kStandoff, kLeader, kLost, kLast, kBestFit };
enum class DistanceInvalid { kBearing, kLost, kApproximate };
enum class HeadingResolve { kLastMeasured, kNone };

struct ScriptEntry {
  double at_s = 0.0;  // simulation seconds
  std::optional<double> caudal_hz, pectoral_left_hz, pectoral_right_hz, dorsal_hz, depth_m;
};

struct LeaderParams {
  LeaderMotion motion = LeaderMotion::kStraight;
  double caudal_hz = 1.2;
  double pectoral_left_hz = 0.0;
  double pectoral_right_hz = 0.0;
  std::optional<double> depth_m;  // metres, positive down; empty: hold the first reading
  double depth_band_m = 0.02;
  double dorsal_hz = 0.6;
  std::vector<ScriptEntry> script;  // sorted by at_s
};

// `slot:` where the follower wants to be: x_goal = x_leader + lateral_m * Rz(alpha) * h.
struct SlotParams {
  double alpha_rad = deg2rad(90.0);  // slot angle from the leader's heading, positive to the right
  double lateral_m = 0.2;            // slot distance from the leader (horizontal)
};

// `zones:` the zones law (the paper, 3.1): approach, follow and dead zone by distance.
struct ZonesParams {
  double dead_m = 0.1;      // below: dead zone
  double approach_m = 1.0;  // beyond: approach zone (> dead_m)
  FollowSpeed follow_law = FollowSpeed::kLinear;
  double follow_max_hz = 3.0;       // caudal at the outer edge of the follow zone (linear)
  double follow_min_hz = 1.2;       // caudal at its inner edge (linear)
  double follow_constant_hz = 1.2;  // caudal in the follow zone (constant)
  DeadAction dead = DeadAction::kStop;
  double back_up_hz = 1.0;  // both pectorals in the dead zone (back_up)
};

// `approach:` the zones law's approach zone: where it heads for and how fast.
struct ApproachParams {
  ApproachTarget target = ApproachTarget::kLeader;
  double in_line_m = 0.2;  // in_line: this far behind the leader; set to slot.lateral_m by
                           // load_controller_params unless given
  double caudal_hz = 3.0;
};

// `tanh:` the tanh law (the paper, 5.1): caudal = caudal_max_hz * tanh(d / scale_m).
struct TanhParams {
  double scale_m = 0.6;
  double caudal_max_hz = 3.0;
  TanhDistance distance = TanhDistance::kSlot;  // d: to the slot or to the leader
};

// steering.damping_s's default, but under the zones law's constant follow speed: 0.
inline constexpr double kDampingS = 1.0;

// `steering:` pectorals by the target's bearing b.
struct SteeringParams {
  double straight_rad = deg2rad(2.0);       // |b| below: caudal only
  double caudal_below_rad = deg2rad(20.0);  // |b| below: caudal stays on
  double spot_turn_rad = deg2rad(155.0);    // |b| beyond: turn on the spot
  double pectoral_min_hz = 5.0;
  double pectoral_max_hz = 10.0;
  double pectoral_full_rad = deg2rad(180.0);  // |b| at which the pectoral reaches its maximum
  SpotTurn spot_turn = SpotTurn::kKeepDirection;
  double spot_turn_hz = 10.0;  // set to pectoral_max_hz by load_controller_params unless given
  // Bearing used = b + damping_s * d(leader's relative heading)/dt; faster changes of that
  // heading than max_heading_rate_rad_s are glitches: no damping. Default kDampingS, 0 under
  // the zones law's constant follow speed (set by load_controller_params).
  double damping_s = kDampingS;
  double max_heading_rate_rad_s = deg2rad(90.0);
};

// `avoid:` keeping clear of the leader followed (shoal's rule).
struct AvoidParams {
  double radius_m = 0.15;            // 0 = off
  double slot_frac = 0.7;            // the radius is at least slot_frac * slot.lateral_m
  double escape_frac = 0.8;          // 0 = off
  double vertical_m = 0.10;          // only while the leader's LED1 is this close in depth
  double front_m = 0.25;             // no caudal while the leader's hull centre is this close ahead
  double front_rad = deg2rad(45.0);  // and within this of straight ahead; front_m 0 = off
  double caudal_hz = 1.2;            // the most caudal while the tangent rule steers
  // The leader's hull centre from its LED1, leader frame: set from the robot model.
  Eigen::Vector2d leader_center_m = Eigen::Vector2d(0.05, 0.0);
};

// `depth:` the dorsal by the leader's pitch (positive = leader below).
struct DepthParams {
  double pitch_lo_rad = -deg2rad(1.0);
  double pitch_hi_rad = deg2rad(1.0);
  double dorsal_hz = 0.6;
  InRange in_range = InRange::kOff;
};

// `lost:` (its first keys) no usable leader: hold the last command, then search.
struct LostParams {
  double hold_s = 2.0;
  SearchAction search = SearchAction::kTurn;
  double search_pectoral_hz = 5.0;
  double search_caudal_hz = 0.0;
  double search_dorsal_hz = 0.0;  // set by load_controller_params (neutral buoyancy by default)
  SearchDorsal search_dorsal = SearchDorsal::kFixed;
  SearchSide search_side = SearchSide::kLastSeen;
};

// `lost:` (its other keys) what a stale or partly invalid reading is taken for.
struct ReadingParams {
  double stale_s = 1.0;  // an estimate older than this counts as none
  HeadingInvalid heading_invalid = HeadingInvalid::kBestFit;
  double heading_hold_s = 5.0;  // how long a last heading stands in (last, last_measured)
  HeadingResolve heading_resolve = HeadingResolve::kLastMeasured;
  DistanceInvalid distance_invalid = DistanceInvalid::kApproximate;
  double bearing_caudal_hz = 1.2;  // distance_invalid: bearing
};

struct FollowerParams {
  FollowLaw law = FollowLaw::kZones;
  SlotDistance slot_distance = SlotDistance::kHorizontal;  // the distance the laws go by
  SlotParams slot;
  ZonesParams zones;
  ApproachParams approach;
  TanhParams tanh;
  SteeringParams steering;
  AvoidParams avoid;
  DepthParams depth;
  LostParams lost;
  ReadingParams reading;
};

struct ControllerParams {
  Role role = Role::kFollower;
  LeaderParams leader;      // used when role == kLeader
  FollowerParams follower;  // used when role == kFollower
};

// Reads a robot's `controller:` block (keys in the comment above) and calls block.finish().
// Throws ConfigError "FILE:LINE: KEY.PATH: problem" for unknown keys, wrong types, out-of-range
// values (also frequencies beyond the robot's max_hz) and inconsistent pairs.
ControllerParams load_controller_params(ConfigNode block, const BluebotModel& robot, Role role);

struct ControllerInputs {
  int64_t utime = 0;                        // simulation (or robot) time of the inputs, us
  const LeaderEstimate* estimate = nullptr;  // nullptr when no new estimate (leaders: always)
  bool has_depth = false;
  double depth_m = 0.0;  // pressure sensor, positive down
};

// What the controller did on the last step.
enum class Mode {
  kIdle,         // not stepped yet
  kLeader,       // open-loop leader
  kApproach,     // zones: far from the slot, full speed at the leader / in-line point
  kFollow,       // zones: heading for the slot, speed by distance
  kDead,         // zones: too close, fins off but the dorsal (or backing up)
  kTanh,         // tanh law
  kBearingOnly,  // leader's distance unknown: steering at its bearing
  kHold,         // leader lost: repeating the last command
  kSearch,       // leader lost for longer than hold_s: searching
  kAvoid,        // steering round the leader (avoid.radius_m)
};
const char* mode_name(Mode m);

enum class Steer { kNone, kStraight, kTurn, kSpotTurn };
const char* steer_name(Steer s);

struct ControllerStats {
  uint64_t cycles = 0;
  uint64_t lost_cycles = 0;  // kHold or kSearch
  uint64_t clamps = 0;       // outputs pulled into [0, max_hz] (or a non-finite value zeroed)
  uint64_t heading_mirrored = 0;  // heading guesses replaced by their mirror (heading_resolve)
};

class Controller {
 public:
  Controller(const ControllerParams& p, const BluebotModel& robot);
  // Parses s.robot_by_id(robot_id).controller for that robot's role.
  static Controller from_scenario(const Scenario& s, int robot_id);

  // One control cycle. No allocation; deterministic; time only from in.utime.
  const FinCommand& step(const ControllerInputs& in);

  // Script times are utime - origin (default 0: simulation time). The shell sets the first
  // input's utime on hardware, where utime is the wall clock.
  void set_time_origin(int64_t utime) { time_origin_utime_ = utime; }

  const FinCommand& command() const { return cmd_; }
  Mode mode() const { return mode_; }
  const char* mode_name() const { return controller::mode_name(mode_); }
  Steer steer() const { return steer_; }
  // Last target in the robot frame (x, y), metres, and its distance used for the zones.
  const Eigen::Vector2d& target_m() const { return target_m_; }
  double zone_distance_m() const { return zone_distance_m_; }
  // Index into estimate->leaders of the leader followed on the last step (-1: none).
  int followed_index() const { return followed_; }
  const ControllerStats& stats() const { return stats_; }
  const ControllerParams& params() const { return p_; }

 private:
  // The target a law steers for and the distance it goes by (robot frame, horizontal, m).
  struct Aim {
    Eigen::Vector2d target_m;
    double distance_m;
    bool standoff;  // heading_invalid: standoff chose them: steer at the bearing, no avoid rule
  };

  void step_leader(const ControllerInputs& in);
  void step_follower(const ControllerInputs& in);
  void follow_observation(const LeaderObservation& o, int64_t utime);
  void follow_law(const LeaderObservation& o, int64_t utime);  // the law, before the front rule
  void lost(const ControllerInputs& in);
  void steer_to(double bearing_rad, double caudal_hz);
  // The rate of the leader's relative heading, for the steering's damping.
  void track_heading_rate(const LeaderObservation& o, int64_t utime);
  void depth_by_pitch(double pitch_rad);
  void clamp_output();

  // The invalid-reading policies (lost.stale_s, heading_invalid, heading_resolve,
  // distance_invalid, heading_hold_s, bearing_caudal_hz).
  // Whether the policies let the follower act on `o` at all (else it is passed over).
  bool followable(const LeaderObservation& o) const;
  // The observation as the policies read it: an approximate range or a heading guess (or its
  // mirror) taken as valid.
  LeaderObservation resolve_reading(const LeaderObservation& seen, int64_t utime);
  // Distance unknown (distance_invalid: bearing): steer at the leader's bearing.
  void follow_bearing(const LeaderObservation& o);
  // The law's aim at the slot, from the heading or what heading_invalid takes instead.
  Aim aim_at(const LeaderObservation& o, int64_t utime);

  // The avoid rule (avoid.*).
  // Steers round the leader when the way to the aim passes it; false when the way is clear.
  bool avoid(const LeaderObservation& o, const Aim& aim);
  // No caudal while the leader's hull centre is close ahead of ours (avoid.front_m).
  void keep_off_front(const LeaderObservation& o);
  // The leader's hull centre from ours, given its LED1 (horizontal, our frame).
  Eigen::Vector2d leader_centre(const Eigen::Vector2d& led1, const LeaderObservation& o) const;
  // avoid.radius_m, or slot_frac of the slot's distance if more.
  double avoid_radius() const;
  // The bearing round the leader's hull centre `centre` (robot frame) when the straight way to
  // `target` passes within avoid_radius() of it; false when the way is clear.
  bool avoid_bearing(const Eigen::Vector2d& centre, const Eigen::Vector2d& target,
                     double* bearing) const;

  ControllerParams p_;
  std::array<double, kNumFins> max_hz_{};
  FinCommand cmd_;
  FinCommand prev_cmd_;  // the previous cycle's output (right_keep_other spot turns)
  Mode mode_ = Mode::kIdle;
  Steer steer_ = Steer::kNone;
  ControllerStats stats_;
  int64_t time_origin_utime_ = 0;
  // Leader state.
  LeaderParams live_;  // the leader's current settings after script entries
  size_t next_script_ = 0;
  bool have_depth_ = false;
  double last_depth_m_ = 0.0;
  bool dorsal_on_ = false;
  // Follower state.
  bool stepped_ = false;
  int64_t last_seen_utime_ = 0;
  FinCommand last_seen_cmd_;
  double last_bearing_rad_ = 0.0;  // of the target, when last seen
  bool have_heading_ = false;      // the previous step saw a valid heading
  double last_heading_rad_ = 0.0;
  int64_t last_heading_utime_ = 0;
  double heading_rate_rad_s_ = 0.0;
  bool have_valid_heading_ = false;  // a valid heading was seen at valid_heading_utime_
  double valid_heading_rad_ = 0.0;
  int64_t valid_heading_utime_ = 0;  // leader yaw rate minus own, from successive headings
  bool have_measured_heading_ = false;  // the vision's last valid heading (not a guess)
  double measured_heading_rad_ = 0.0;
  int64_t measured_heading_utime_ = 0;
  int turn_sign_ = 0;              // +1 right, -1 left, 0 none yet (spot-turn hysteresis)
  Eigen::Vector2d target_m_ = Eigen::Vector2d::Zero();
  double zone_distance_m_ = 0.0;
  int followed_ = -1;
};

}  // namespace shoal::controller
