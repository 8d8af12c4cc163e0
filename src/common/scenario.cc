#include "shoal/scenario.h"

#include <stdexcept>

#include <algorithm>
#include <cmath>
#include <memory>

#include "shoal/fmath.h"
#include "shoal/frames.h"

namespace shoal {

const char* perception_name(PerceptionMode m) {
  return m == PerceptionMode::kAnalytic ? "analytic" : "rendered";
}

PerceptionMode parse_perception(const std::string& name) {
  if (name == "rendered") return PerceptionMode::kRendered;
  if (name == "analytic") return PerceptionMode::kAnalytic;
  throw std::invalid_argument("unknown perception '" + name + "': use rendered or analytic");
}

uint64_t Rng::next_u64() {
  uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

double Rng::uniform() { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }

double Rng::uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

double Rng::normal() {
  const double u1 = 1.0 - uniform();  // (0, 1]
  const double u2 = uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
}

uint64_t derive_seed(int64_t scenario_seed, uint64_t stream, uint64_t index) {
  Rng r(static_cast<uint64_t>(scenario_seed) * 0x100000001B3ull ^ (stream << 32) ^ index);
  r.next_u64();
  return r.next_u64();
}

int Scenario::num_leaders() const {
  return static_cast<int>(std::count_if(robots.begin(), robots.end(),
                                        [](const RobotSpec& r) { return r.role == Role::kLeader; }));
}

const RobotSpec& Scenario::robot_by_id(int id) const {
  if (id < 0 || id >= static_cast<int>(robots.size())) {
    throw ConfigError(file + ": no robot with id " + std::to_string(id) + " (the scenario has " +
                      std::to_string(robots.size()) + " robots, ids 0 to " +
                      std::to_string(static_cast<int>(robots.size()) - 1) + ")");
  }
  return robots[static_cast<size_t>(id)];
}

namespace {

void load_tank(ConfigNode t, TankSpec* tank) {
  t.get_enum("type", &tank->type, {"box", "cylinder"});
  if (tank->type == "box") {
    t.get("length_m", &tank->length_m, Range::positive());
    t.get("width_m", &tank->width_m, Range::positive());
  } else {
    t.get("diameter_m", &tank->diameter_m, Range::positive());
  }
  t.get("depth_m", &tank->depth_m, Range::positive());
  t.finish();
}

bool inside_tank(const TankSpec& t, const Eigen::Vector3d& p) {
  if (p.z() < 0.0 || p.z() > t.depth_m) return false;
  if (t.type == "box") return std::fabs(p.x()) < 0.5 * t.length_m && std::fabs(p.y()) < 0.5 * t.width_m;
  return shoal::hypot(p.x(), p.y()) < 0.5 * t.diameter_m;
}

void load_start(ConfigNode s, const TankSpec& tank, const std::string& who, StartSpec* st) {
  s.get("random", &st->random);
  if (st->random) {
    s.get("ring_min_m", &st->ring_min_m, Range::non_negative());
    s.get("ring_max_m", &st->ring_max_m, Range::positive());
    s.get("depth_min_m", &st->depth_min_m, Range::non_negative());
    s.get("depth_max_m", &st->depth_max_m, Range::non_negative());
    if (st->ring_min_m > st->ring_max_m) s.fail("ring_min_m", "must not exceed ring_max_m");
    if (st->depth_min_m > st->depth_max_m) s.fail("depth_min_m", "must not exceed depth_max_m");
  } else {
    if (!s.has("position_m")) s.fail("", "missing required key 'position_m' (or random: true)");
    double p[3] = {0, 0, 0};
    s.get_vector("position_m", p, 3);
    if (p[2] < 0.0) s.fail("position_m", "depth (z) must be >= 0: z is positive down from the surface");
    st->position_m = Eigen::Vector3d(p[0], p[1], p[2]);
    if (!inside_tank(tank, st->position_m)) {
      s.fail("position_m", "robot " + who + " starts outside the tank");
    }
    s.get_deg("yaw_deg", &st->yaw_rad, Range::closed(-360.0, 360.0));
    s.get("random_yaw", &st->random_yaw);
    if (st->random_yaw && s.has("yaw_deg")) s.fail("random_yaw", "cannot be combined with yaw_deg");
  }
  s.finish();
}

RobotSpec load_robot(ConfigNode r, Role role, int id, const TankSpec& tank) {
  RobotSpec spec;
  spec.id = id;
  spec.role = role;
  spec.name = (role == Role::kLeader ? "leader" : "follower") + std::to_string(id);
  r.get("name", &spec.name);
  load_start(r.child("start", true), tank, spec.name, &spec.start);
  spec.leds_on = role == Role::kLeader;
  ConfigNode leds = r.child("leds");
  leds.get("on", &spec.leds_on);
  for (ConfigNode e : leds.list("events")) {
    LedEvent ev;
    e.require("at_s", &ev.at_s, Range::non_negative());
    e.get("on", &ev.on);
    e.finish();
    spec.led_events.push_back(ev);
  }
  leds.finish();
  std::stable_sort(spec.led_events.begin(), spec.led_events.end(),
                   [](const LedEvent& a, const LedEvent& b) { return a.at_s < b.at_s; });
  spec.controller = r.child("controller");
  r.finish();
  return spec;
}

}  // namespace

Scenario load_scenario_text(const std::string& text, const std::string& name,
                            int64_t seed_override, const std::string* robot_model_text) {
  return load_scenario_text(text, name, seed_override, ResolvedOverrides{}, robot_model_text);
}

Scenario load_scenario_text(const std::string& text, const std::string& name,
                            int64_t seed_override, const ResolvedOverrides& o,
                            const std::string* robot_model_text) {
  return load_scenario_tree(ConfigNode::parse(text, name), text, name, seed_override, o,
                            robot_model_text);
}

Scenario load_scenario_tree(YAML::Node tree, const std::string& text, const std::string& name,
                            int64_t seed_override, const ResolvedOverrides& o,
                            const std::string* robot_model_text) {
  // The merged tree keeps the file's nodes, so errors on keys no override wrote keep FILE:LINE.
  const auto origins = std::make_shared<KeyOrigins>();
  apply_overrides(tree, ConfigTree::kScenario, o, origins.get());
  record_applied(tree, o);
  ConfigNode root(tree, name, "", origins);
  Scenario s;
  s.file = name;
  s.text = o.empty() ? text : emit_yaml(tree);
  root.require("name", &s.name);
  root.get("section", &s.section);
  std::string model = "../bluebot.yaml";
  root.get("robot_model", &model);
  s.robot_model_file = resolve_relative(name, model);
  s.robot_model_text = robot_model_text ? *robot_model_text : read_text_file(s.robot_model_file);
  {
    YAML::Node model_tree = ConfigNode::parse(s.robot_model_text, s.robot_model_file);
    const auto model_origins = std::make_shared<KeyOrigins>();
    apply_overrides(model_tree, ConfigTree::kRobot, o, model_origins.get());
    if (!model_origins->empty()) s.robot_model_text = emit_yaml(model_tree);
    s.robot = load_bluebot(ConfigNode(model_tree, s.robot_model_file, "", model_origins));
  }
  load_tank(root.child("tank", true), &s.tank);
  root.get("duration_s", &s.duration_s, Range::positive());
  root.get("seed", &s.seed, Range::non_negative());
  if (seed_override >= 0) s.seed = seed_override;
  {
    ConfigNode p = root.child("perception");
    std::string mode = perception_name(s.perception.mode);
    p.get_enum("mode", &mode, {"rendered", "analytic"});
    s.perception.mode = parse_perception(mode);
    s.perception.period_s = s.robot.perception_period_s;
    p.get("period_s", &s.perception.period_s, Range{0.01, 10.0});
    p.get("jitter_frac", &s.perception.jitter_frac, Range::closed(0.0, 0.5));
    std::string jitter = "uniform";
    p.get_enum("jitter", &jitter, {"uniform", "normal"});
    s.perception.jitter = jitter == "normal" ? ClockJitter::kNormal : ClockJitter::kUniform;
    p.get("random_phase", &s.perception.random_phase);
    std::string visibility = "cameras";
    p.get_enum("visibility", &visibility, {"cameras", "reference"});
    s.perception.visibility =
        visibility == "reference" ? Visibility::kReference : Visibility::kCameras;
    ConfigNode r = p.child("reference_visibility");
    ReferenceVisibility& rv = s.perception.reference;
    r.get("range_m", &rv.range_m, Range::positive());
    r.get("falloff_per_m", &rv.falloff_per_m, Range::positive());
    r.get("blind_width_m", &rv.blind_width_m, Range::non_negative());
    r.get("occluder_radius_m", &rv.occluder_radius_m, Range::non_negative());
    r.finish();
    p.finish();
  }
  s.sim = root.child("sim");
  s.vision = root.child("vision");
  int id = 0;
  for (ConfigNode r : root.list("leaders")) {
    s.robots.push_back(load_robot(r, Role::kLeader, id++, s.tank));
  }
  for (ConfigNode r : root.list("followers")) {
    s.robots.push_back(load_robot(r, Role::kFollower, id++, s.tank));
  }
  {
    ConfigNode a = root.child("applied");
    a.get("profile", &s.applied_profile);
    a.get("profile_file", &s.applied_profile_file);
    a.get_strings("set", &s.applied_sets);
    a.finish();
  }
  if (s.robots.empty()) root.fail("", "a scenario needs at least one robot under 'leaders' or 'followers'");
  root.finish();

  // Random starts (or only the yaw: random_yaw): one stream per robot, so adding a robot does
  // not move the others.
  for (RobotSpec& r : s.robots) {
    StartSpec& st = r.start;
    if (!st.random && !st.random_yaw) continue;
    Rng rng(derive_seed(s.seed, /*stream=*/1, static_cast<uint64_t>(r.id)));
    if (!st.random) {
      st.yaw_rad = rng.uniform(-kPi, kPi);
      continue;
    }
    const double radius = rng.uniform(st.ring_min_m, st.ring_max_m);
    const double angle = rng.uniform(-kPi, kPi);
    const double depth = rng.uniform(st.depth_min_m, st.depth_max_m);
    st.position_m = Eigen::Vector3d(radius * std::cos(angle), radius * std::sin(angle), depth);
    st.yaw_rad = rng.uniform(-kPi, kPi);
    if (!inside_tank(s.tank, st.position_m)) {
      throw ConfigError(name + ": robot " + r.name + ": the random start ring reaches outside the tank");
    }
  }
  return s;
}

Scenario load_scenario_file(const std::string& path, int64_t seed_override) {
  return load_scenario_text(read_text_file(path), path, seed_override);
}

Scenario load_scenario_file(const std::string& path, int64_t seed_override, const Overrides& o) {
  const ResolvedOverrides resolved = resolve_overrides(o);
  return load_scenario_text(read_text_file(path), path, seed_override, resolved);
}

}  // namespace shoal
