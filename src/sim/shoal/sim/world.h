// The tank world: Bluebots as upright rigid bodies in a Bullet world, driven by fin thrust,
// quadratic drag and net buoyancy (forces.h), colliding with each other, the tank walls and floor,
// and kept under the water surface. No wall clock anywhere: time advances only in whole fixed
// internal steps, counted as integers. Same model, tank, params, seed, robots and command
// sequence give the same bits.
//
// World frame: origin at the tank centre on the water surface, x and y horizontal, z down (depth).
// A robot's pose is that of LED1, the robot frame's origin; the rigid body (a box of the hull's
// size) sits at the hull centre, BluebotModel::hull_center_m in the robot frame.
// The water surface is a one-sided limit on the robot's highest point (the hull top, or LED1 if
// higher): with the default model LED1 sits on the hull top, so a robot at rest under its
// buoyancy has LED1 depth exactly 0. Walls and floor are Bullet contacts (planes for the box and
// the floor, a triangle mesh for a cylinder wall).
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <vector>

#include "shoal/bluebot.h"
#include "shoal/config.h"
#include "shoal/perception.h"
#include "shoal/scenario.h"

namespace shoal::sim {

// Options of the physics, from a scenario's `sim: physics:` block. Robot coefficients are not
// here: they live in the robot model (config/bluebot.yaml).
struct PhysicsParams {
  // Internal fixed step, s; a whole number of microseconds. Measured: steady speeds and the
  // circle do not depend on it (< 0.05 %); robot-robot overlap at impact stays below 1 mm up to
  // 10 ms (0.4 mm) and reaches 4 mm at 20 ms, so 10 ms is the default.
  double step_s = 0.010;
  double depth_noise_std_m = 0.0;  // pressure-sensor noise, standard deviation, m (seeded)
  // Coulomb friction coefficient of every contact (robot-robot, robot-wall, robot-floor), 1.
  double contact_friction = 0.2;
  double contact_restitution = 0.0;  // restitution of every contact, 1 (0: no bounce)
  double collision_margin_m = 0.001; // Bullet's collision margin of hulls and wall boxes, m
  int solver_iterations = 10;        // contact solver iterations per step
  int cylinder_wall_segments = 256;  // flat wall panels round a cylindrical tank (a concave mesh)
  // Robots collide with each other (true) or pass through one another (false: the authors'
  // simulator, whose robots are points); the tank's walls and floor always stop them.
  bool robot_contacts = true;
  // A rigid body that turns keeps its velocity in the world, so it slides outward in a turn
  // (true). false: the velocity turns with the body each step, as the authors' simulator
  // integrates it (robot-frame velocities, no omega x v term).
  bool sideslip = true;
  // Free-flight fast path: a step in which no hull is within free_flight_clearance_m of a wall,
  // the floor or another hull cannot produce a contact, so the World integrates the bodies itself
  // with Bullet's own update (same operations, same bits) instead of running Bullet's collision
  // pipeline. Not a YAML key: tests switch it off to compare against Bullet.
  bool free_flight_fast_path = true;
};

// Reads a `physics:` mapping and calls finish(); throws ConfigError naming file, line and key.
PhysicsParams load_physics_params(ConfigNode physics_block);

struct RobotState {
  int id = 0;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();    // world frame, of LED1
  double yaw_rad = 0.0;                                    // in (-pi, pi]
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();  // world frame, of LED1
  double yaw_rate_rps = 0.0;
  double depth_reading_m = 0.0;  // last pressure-sensor reading of LED1's depth (noisy if set)
};

struct RobotInit {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  // world frame, of LED1
  double yaw_rad = 0.0;
};

class World {
 public:
  // Throws ConfigError on a bad model, tank or params, and on a robot whose hull starts outside
  // the water (each message names the field). Robot ids are the indices of `robots`.
  World(const BluebotModel& robot, const TankSpec& tank, const PhysicsParams& p, uint64_t seed,
        const std::vector<RobotInit>& robots);
  // Parses s.sim's `physics` child (leaving s.sim's other keys to the renderer) and seeds from
  // derive_seed(s.seed, 2).
  static World from_scenario(const Scenario& s);

  World(World&&) noexcept;
  World& operator=(World&&) noexcept;
  ~World();

  int num_robots() const;
  const PhysicsParams& params() const;
  // Hz per fin, held until the next call; clamped to [0, max_hz], NaN -> 0, each clamp counted.
  // Throws std::out_of_range for an unknown id.
  void set_command(int id, const FinCommand& cmd);
  FinCommand command(int id) const;  // the clamped command in force
  // Robot frame -> world frame rotation of the body as simulated (always a pure yaw).
  Eigen::Matrix3d orientation(int id) const;
  // Runs as many whole internal steps as fit; a remainder shorter than a step is carried to the
  // next call, so time never drifts. Throws std::invalid_argument for a negative or NaN duration.
  void advance(double duration_s);
  int64_t time_us() const;      // simulation time = steps() * step
  int64_t steps() const;        // internal steps taken
  int64_t free_flight_steps() const;  // of those, steps taken by the free-flight fast path
  RobotState state(int id) const;
  // Puts robot `id` where `st` says (LED1's position and velocity, yaw, yaw rate; depth_reading_m
  // is ignored): a replay that starts part way through a recorded run (shoal-fit's segments).
  // Throws std::invalid_argument for a non-finite field, ConfigError for a hull out of the water.
  void set_state(int id, const RobotState& st);
  // A fresh pressure reading of LED1's depth (noise from robot `id`'s own seeded stream); it
  // also becomes the robot's depth_reading_m. The world refreshes every reading once per step.
  double sample_depth(int id);
  uint64_t state_hash() const;        // FNV-1a of the step count and every body's exact state
  uint64_t clamped_commands() const;  // fin values clamped so far

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Checks what the World relies on; throws ConfigError naming the offending field.
void validate_model(const BluebotModel& m);
void validate_tank(const TankSpec& t);
void validate_physics(const PhysicsParams& p);

}  // namespace shoal::sim
