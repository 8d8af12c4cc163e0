// A scenario file: tank, robots and their roles, perception timing, seed. Blocks that belong to
// one module (sim physics options, vision options, each robot's controller) are kept as
// ConfigNodes and parsed by that module, so errors there still name file, line and key.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

#include "shoal/bluebot.h"
#include "shoal/config.h"
#include "shoal/overrides.h"

namespace shoal {

struct TankSpec {
  std::string type = "cylinder";  // "box" or "cylinder"
  double length_m = 2.2;          // box: along x
  double width_m = 1.4;           // box: along y
  double diameter_m = 6.4;        // cylinder
  double depth_m = 2.4;           // water depth, surface to floor
};

struct StartSpec {
  bool random = false;  // draw from the ring below with the scenario seed (BLUEBOT.md, 5.1)
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  // world frame, LED1
  double yaw_rad = 0.0;
  // A fixed position whose yaw is drawn uniformly from [-pi, pi) with the scenario seed (the
  // authors' simulator leaves the second leader of its two-leader experiment so).
  bool random_yaw = false;
  double ring_min_m = 0.5, ring_max_m = 2.5;   // horizontal distance from the tank centre
  double depth_min_m = 0.0, depth_max_m = 0.010;
};

struct LedEvent {
  double at_s = 0.0;
  bool on = true;
};

enum class Role { kLeader, kFollower };

struct RobotSpec {
  int id = 0;
  Role role = Role::kFollower;
  std::string name;
  StartSpec start;
  bool leds_on = false;              // at t = 0 (leaders default on, followers off)
  std::vector<LedEvent> led_events;  // sorted by time
  ConfigNode controller;             // parsed by the controller library
};

enum class ClockJitter {
  kUniform,  // each cycle lasts period * (1 + u), u uniform in [-jitter_frac, jitter_frac]
  kNormal,   // period * (1 + jitter_frac * n), n standard normal (the authors' simulator)
};

// Which LEDs analytic perception shows a robot.
enum class Visibility {
  kCameras,    // what the two fisheye cameras see: field of view, blind cone, hulls occlude
  kReference,  // the authors' simulator's rules (ReferenceVisibility); no field of view
};

// The authors' simulator's visibility rules, per observer and other robot, with distances
// between LED1s. Each visible robot's three LEDs are sent together, as one group.
struct ReferenceVisibility {
  double range_m = 2.0;          // seen with probability 1 / (1 + exp(falloff * (d - range)))
  double falloff_per_m = 5.0;    // (a fresh draw per cycle)
  double blind_width_m = 0.05;   // a robot behind within half this of the observer's axis
  double occluder_radius_m = 0.05;  // each nearer seen robot hides a cone of this radius
};

// How the followers perceive: camera images rendered and read by the vision, or the LEDs'
// exact directions (YAML and --perception: rendered | analytic).
enum class PerceptionMode { kRendered, kAnalytic };
const char* perception_name(PerceptionMode m);
// "rendered" or "analytic"; throws std::invalid_argument naming both.
PerceptionMode parse_perception(const std::string& name);

struct PerceptionSpec {
  PerceptionMode mode = PerceptionMode::kRendered;
  double period_s = 0.2;          // per robot
  double jitter_frac = 0.0;       // spread of each cycle's length, per robot clock (see jitter)
  ClockJitter jitter = ClockJitter::kUniform;
  bool random_phase = false;      // robots start their clocks at random offsets within a period
  Visibility visibility = Visibility::kCameras;  // analytic mode only
  ReferenceVisibility reference;
};

struct Scenario {
  std::string name;
  std::string section;           // the paper section it reproduces
  std::string file;              // path it was loaded from
  std::string text;              // the effective text, overrides applied (recorded in logs)
  std::string robot_model_file;
  std::string robot_model_text;  // the effective robot model text, overrides applied
  // What was applied on top of the file (the `applied:` key of a merged scenario, informational).
  std::string applied_profile;            // as given: a name or a file; "" = none
  std::string applied_profile_file;       // where the profile was read
  std::vector<std::string> applied_sets;  // the --set PATH=VALUE texts, in order
  BluebotModel robot;
  TankSpec tank;
  PerceptionSpec perception;
  double duration_s = 60.0;
  int64_t seed = 1;
  std::vector<RobotSpec> robots;  // leaders first, then followers, ids 0..n-1
  ConfigNode sim;                 // physics and rendering options
  ConfigNode vision;              // vision options (shared by every follower)

  int num_leaders() const;
  const RobotSpec& robot_by_id(int id) const;  // throws ConfigError for an unknown id
};

// Loads and validates the common part of a scenario. `seed_override` >= 0 replaces the file's
// seed. Random starts are drawn here, from the seed, so every process sees the same ones.
Scenario load_scenario_file(const std::string& path, int64_t seed_override = -1);
// `robot_model_text`, when given, is used instead of reading the file the scenario names (a
// scenario recorded in a log carries its robot model).
Scenario load_scenario_text(const std::string& text, const std::string& name,
                            int64_t seed_override = -1,
                            const std::string* robot_model_text = nullptr);

// The same with a profile and --set overrides applied (scenario < profile < each --set): `text`
// and `robot_model_text` of the result are the merged trees and record them under `applied:`.
// An error on a key an override wrote names the override; other errors keep FILE:LINE.
Scenario load_scenario_file(const std::string& path, int64_t seed_override, const Overrides& o);
Scenario load_scenario_text(const std::string& text, const std::string& name,
                            int64_t seed_override, const ResolvedOverrides& o,
                            const std::string* robot_model_text = nullptr);
// The same from `tree`, the text already parsed (ConfigNode::parse(text, name)), which the
// overrides modify: for a caller that has parsed the file to see what it holds.
Scenario load_scenario_tree(YAML::Node tree, const std::string& text, const std::string& name,
                            int64_t seed_override, const ResolvedOverrides& o,
                            const std::string* robot_model_text = nullptr);

// Small deterministic generator (splitmix64), identical on every platform and standard library;
// every random draw in shoal goes through it, seeded from the scenario.
class Rng {
 public:
  explicit Rng(uint64_t seed) : state_(seed) {}
  uint64_t next_u64();
  double uniform();                       // [0, 1)
  double uniform(double lo, double hi);   // [lo, hi)
  double normal();                        // standard normal (Box-Muller)

 private:
  uint64_t state_;
};

// A seed for a named stream derived from the scenario seed, so streams stay independent.
uint64_t derive_seed(int64_t scenario_seed, uint64_t stream, uint64_t index = 0);

}  // namespace shoal
