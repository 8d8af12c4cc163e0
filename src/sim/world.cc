#include "shoal/sim/world.h"

#include <btBulletDynamicsCommon.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

#include "shoal/frames.h"
#include "shoal/sim/forces.h"

namespace shoal::sim {

namespace {

std::string num(double v) {
  std::ostringstream o;
  o.precision(17);
  o << v;
  return o.str();
}

// One check of a plain struct's field: "WHAT: FIELD = VALUE: must be BOUND".
void check(bool ok, const std::string& what, const std::string& field, double value,
           const std::string& bound) {
  if (!ok) throw ConfigError(what + ": " + field + " = " + num(value) + ": must be " + bound);
}
void positive(const std::string& what, const std::string& field, double v) {
  check(std::isfinite(v) && v > 0.0, what, field, v, "> 0");
}
void non_negative(const std::string& what, const std::string& field, double v) {
  check(std::isfinite(v) && v >= 0.0, what, field, v, ">= 0");
}

constexpr const char* kModel = "robot model";

}  // namespace

void validate_model(const BluebotModel& m) {
  positive(kModel, "body.hull_length_m", m.hull_length_m);
  positive(kModel, "body.hull_width_m", m.hull_width_m);
  positive(kModel, "body.hull_height_m", m.hull_height_m);
  positive(kModel, "body.effective_mass_kg", m.effective_mass_kg);
  positive(kModel, "body.yaw_inertia_kgm2", m.yaw_inertia_kgm2);
  check(std::isfinite(m.net_buoyancy_n), kModel, "body.net_buoyancy_n", m.net_buoyancy_n,
        "finite");
  for (int i = 0; i < 3; ++i) {
    check(std::isfinite(m.hull_center_m[i]), kModel, "body.hull_center_m", m.hull_center_m[i],
          "finite");
  }
  const DragParams& d = m.drag;
  positive(kModel, "drag.water_density_kgm3", d.water_density_kgm3);
  positive(kModel, "drag.surge_area_m2", d.surge_area_m2);
  positive(kModel, "drag.sway_area_m2", d.sway_area_m2);
  positive(kModel, "drag.heave_area_m2", d.heave_area_m2);
  positive(kModel, "drag.yaw_area_m2", d.yaw_area_m2);
  non_negative(kModel, "drag.surge_cd_forward", d.surge_cd_forward);
  non_negative(kModel, "drag.surge_cd_backward", d.surge_cd_backward);
  non_negative(kModel, "drag.sway_cd", d.sway_cd);
  non_negative(kModel, "drag.sway_cd_speed_gain", d.sway_cd_speed_gain);
  non_negative(kModel, "drag.heave_cd", d.heave_cd);
  non_negative(kModel, "drag.yaw_cd", d.yaw_cd);
  non_negative(kModel, "drag.yaw_cd_speed_gain", d.yaw_cd_speed_gain);
  positive(kModel, "drag.yaw_lever_m", d.yaw_lever_m);
  positive(kModel, "drag.reference_speed_mps", d.reference_speed_mps);
  for (int i = 0; i < kNumFins; ++i) {
    const FinParams& f = m.fins[static_cast<size_t>(i)];
    const std::string fin = std::string("fins.") + fin_name(i) + ".";
    non_negative(kModel, fin + "max_force_n", f.max_force_n);
    positive(kModel, fin + "full_scale_hz", f.full_scale_hz);
    positive(kModel, fin + "max_hz", f.max_hz);
  }
  check(std::isfinite(m.pectoral_angle_rad) && m.pectoral_angle_rad >= 0.0 &&
            m.pectoral_angle_rad <= 0.5 * kPi,
        kModel, "fins.pectoral_angle (rad)", m.pectoral_angle_rad, "in [0, pi/2]");
  non_negative(kModel, "fins.pectoral_lever_arm_m", m.pectoral_lever_arm_m);
}

void validate_tank(const TankSpec& t) {
  if (t.type == "box") {
    positive("tank", "length_m", t.length_m);
    positive("tank", "width_m", t.width_m);
  } else if (t.type == "cylinder") {
    positive("tank", "diameter_m", t.diameter_m);
  } else {
    throw ConfigError("tank: type: unknown tank type '" + t.type +
                      "': must be one of box, cylinder");
  }
  positive("tank", "depth_m", t.depth_m);
}

void validate_physics(const PhysicsParams& p) {
  const char* w = "sim.physics";
  check(std::isfinite(p.step_s) && p.step_s > 0.0 && p.step_s <= 0.1, w, "step_s", p.step_s,
        "in (0, 0.1] s");
  check(std::fabs(std::round(p.step_s * 1e6) * 1e-6 - p.step_s) < 1e-12, w, "step_s", p.step_s,
        "a whole number of microseconds");
  non_negative(w, "depth_noise_std_m", p.depth_noise_std_m);
  non_negative(w, "contact_friction", p.contact_friction);
  check(p.contact_restitution >= 0.0 && p.contact_restitution <= 1.0, w, "contact_restitution",
        p.contact_restitution, "in [0, 1]");
  check(p.collision_margin_m > 0.0 && p.collision_margin_m <= 0.01, w, "collision_margin_m",
        p.collision_margin_m, "in (0, 0.01] m");
  check(p.solver_iterations >= 1 && p.solver_iterations <= 1000, w, "solver_iterations",
        p.solver_iterations, "in [1, 1000]");
  check(p.cylinder_wall_segments >= 16 && p.cylinder_wall_segments <= 4096, w,
        "cylinder_wall_segments", p.cylinder_wall_segments, "in [16, 4096]");
}

PhysicsParams load_physics_params(ConfigNode n) {
  PhysicsParams p;
  n.get("step_s", &p.step_s, Range{0.0, 0.1, true, false});
  if (std::fabs(std::round(p.step_s * 1e6) * 1e-6 - p.step_s) >= 1e-12) {
    n.fail("step_s", "must be a whole number of microseconds");
  }
  n.get("depth_noise_std_m", &p.depth_noise_std_m, Range::non_negative());
  n.get("contact_friction", &p.contact_friction, Range::non_negative());
  n.get("contact_restitution", &p.contact_restitution, Range::closed(0.0, 1.0));
  n.get("collision_margin_m", &p.collision_margin_m, Range{0.0, 0.01, true, false});
  n.get("solver_iterations", &p.solver_iterations, Range::closed(1, 1000));
  n.get("cylinder_wall_segments", &p.cylinder_wall_segments, Range::closed(16, 4096));
  n.get("robot_contacts", &p.robot_contacts);
  n.get("sideslip", &p.sideslip);
  n.finish();
  return p;
}

struct World::Impl {
  struct Robot {
    btRigidBody* body = nullptr;
    FinCommand command;        // clamped
    BodyWrench thrust;         // of `command`, robot frame
    Rng noise{0};
    double depth_reading_m = 0.0;
    double yaw_before = 0.0;   // at the start of the step (sideslip off)
  };

  BluebotModel model;
  TankSpec tank;
  PhysicsParams params;
  int64_t step_us = 0;
  int64_t steps = 0;
  int64_t free_steps = 0;  // steps taken by the free-flight fast path
  int64_t target_us = 0;  // requested time; steps * step_us trails it by less than a step
  uint64_t clamped = 0;
  double surface_offset_z = 0.0;  // highest point of a robot (hull top or LED1) minus centre z
  double hull_radius_xy = 0.0;    // the hull's horizontal half-diagonal, m
  bool tank_is_box = false;       // else a cylinder

  btDefaultCollisionConfiguration collision_config;
  btCollisionDispatcher dispatcher{&collision_config};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld world{&dispatcher, &broadphase, &solver, &collision_config};
  std::unique_ptr<btTriangleMesh> wall_mesh;  // before `shapes`: the mesh shape refers to it
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btRigidBody>> bodies;  // walls first, then robots
  std::vector<Robot> robots;
  // Robot indices in increasing x of their centres at the last free-flight test (scratch, kept
  // from step to step: nearly sorted already, so re-sorting it by insertion is linear).
  std::vector<int> by_x;

  ~Impl() {
    for (auto& b : bodies) world.removeRigidBody(b.get());
  }

  // Collision groups: robots collide with the tank always, with each other only when
  // robot_contacts is on.
  static constexpr int kTankGroup = 1, kRobotGroup = 2;

  btRigidBody* add_body(btCollisionShape* shape, double mass, const btVector3& inertia,
                        const btTransform& pose) {
    btRigidBody::btRigidBodyConstructionInfo info(mass, nullptr, shape, inertia);
    info.m_startWorldTransform = pose;
    // Every body carries sqrt of the coefficient: Bullet multiplies the two bodies' values.
    info.m_friction = std::sqrt(params.contact_friction);
    info.m_restitution = std::sqrt(params.contact_restitution);
    info.m_linearDamping = 0.0;
    info.m_angularDamping = 0.0;
    bodies.push_back(std::make_unique<btRigidBody>(info));
    const bool robot = mass > 0.0;
    const int group = robot ? kRobotGroup : kTankGroup;
    const int mask = robot ? (params.robot_contacts ? kTankGroup | kRobotGroup : kTankGroup)
                           : kRobotGroup;
    world.addRigidBody(bodies.back().get(), group, mask);
    return bodies.back().get();
  }

  void add_plane(const btVector3& normal, double constant) {
    shapes.push_back(std::make_unique<btStaticPlaneShape>(normal, constant));
    add_body(shapes.back().get(), 0.0, btVector3(0, 0, 0), btTransform::getIdentity());
  }

  void build_tank() {
    const double d = tank.depth_m;
    add_plane(btVector3(0, 0, -1), -d);  // floor at z = d, facing up into the water
    if (tank.type == "box") {
      add_plane(btVector3(-1, 0, 0), -0.5 * tank.length_m);
      add_plane(btVector3(1, 0, 0), -0.5 * tank.length_m);
      add_plane(btVector3(0, -1, 0), -0.5 * tank.width_m);
      add_plane(btVector3(0, 1, 0), -0.5 * tank.width_m);
      return;
    }
    // A cylinder: a concave triangle mesh of n flat panels whose faces are tangent to the wall
    // circle (the seams between them lie at most r (1 / cos(pi / n) - 1) outside it: 0.24 mm at
    // r = 3.2 m, n = 256). Measured cheaper than n boxes, as bodies or as one compound (Bullet
    // walks every body, and every child of a compound, each step).
    const int n = params.cylinder_wall_segments;
    const double r = 0.5 * tank.diameter_m / std::cos(kPi / n);  // panel corners
    const double top = -0.1, bottom = d + 0.1;
    wall_mesh = std::make_unique<btTriangleMesh>(/*use32bitIndices=*/true, /*use4componentVertices=*/false);
    for (int i = 0; i < n; ++i) {
      const double a0 = 2.0 * kPi * (i - 0.5) / n, a1 = 2.0 * kPi * (i + 0.5) / n;
      const btVector3 p0(r * std::cos(a0), r * std::sin(a0), top);
      const btVector3 p1(r * std::cos(a1), r * std::sin(a1), top);
      const btVector3 q0(p0.x(), p0.y(), bottom), q1(p1.x(), p1.y(), bottom);
      wall_mesh->addTriangle(p0, p1, q1);
      wall_mesh->addTriangle(p0, q1, q0);
    }
    shapes.push_back(std::make_unique<btBvhTriangleMeshShape>(wall_mesh.get(), true));
    shapes.back()->setMargin(1e-6);
    add_body(shapes.back().get(), 0.0, btVector3(0, 0, 0), btTransform::getIdentity());
  }

  // Footprint corners of a hull centred at `c` with heading `yaw` must lie in the tank (1 mm slack).
  void check_start(int i, const Eigen::Vector3d& c, double yaw) const {
    const std::string who = "robot " + std::to_string(i);
    const double hl = 0.5 * model.hull_length_m, hw = 0.5 * model.hull_width_m;
    const double slack = 1e-3;
    if (!(c.z() + surface_offset_z >= -1e-9) || !(c.z() + 0.5 * model.hull_height_m <= tank.depth_m + slack)) {
      throw ConfigError(who + ": start depth puts the hull out of the water or into the floor");
    }
    for (int sx = -1; sx <= 1; sx += 2) {
      for (int sy = -1; sy <= 1; sy += 2) {
        const Eigen::Vector3d p = c + rot_z(yaw) * Eigen::Vector3d(sx * hl, sy * hw, 0.0);
        const bool inside =
            tank.type == "box"
                ? std::fabs(p.x()) <= 0.5 * tank.length_m + slack &&
                      std::fabs(p.y()) <= 0.5 * tank.width_m + slack
                : std::hypot(p.x(), p.y()) <= 0.5 * tank.diameter_m + slack;
        if (!inside) throw ConfigError(who + ": the hull starts through the tank wall");
      }
    }
  }

  void add_robot(int i, const RobotInit& init, uint64_t seed) {
    if (!init.position_m.allFinite() || !std::isfinite(init.yaw_rad)) {
      throw ConfigError("robot " + std::to_string(i) + ": start position and yaw must be finite");
    }
    const Eigen::Vector3d c = init.position_m + rot_z(init.yaw_rad) * model.hull_center_m;
    check_start(i, c, init.yaw_rad);
    const double inertia = model.yaw_inertia_kgm2;
    btTransform pose(btQuaternion(btVector3(0, 0, 1), init.yaw_rad), btVector3(c.x(), c.y(), c.z()));
    btRigidBody* b = add_body(shapes.front().get(), model.effective_mass_kg,
                              btVector3(inertia, inertia, inertia), pose);
    b->setAngularFactor(btVector3(0, 0, 1));  // passively stable: no roll, no pitch
    b->setFlags(0);                           // no gyroscopic terms: they would couple axes
    b->setActivationState(DISABLE_DEACTIVATION);
    Robot r;
    r.body = b;
    r.noise = Rng(derive_seed(static_cast<int64_t>(seed), /*stream=*/0x646570, static_cast<uint64_t>(i)));
    robots.push_back(r);
    robots.back().depth_reading_m = read_depth(robots.back());
  }

  const Robot& robot(int id) const {
    if (id < 0 || id >= static_cast<int>(robots.size())) {
      throw std::out_of_range("shoal::sim::World: no robot with id " + std::to_string(id) +
                              " (the world has " + std::to_string(robots.size()) + ")");
    }
    return robots[static_cast<size_t>(id)];
  }
  Robot& robot(int id) { return const_cast<Robot&>(static_cast<const Impl*>(this)->robot(id)); }

  double true_depth(const Robot& r) const {
    return r.body->getWorldTransform().getOrigin().z() - model.hull_center_m.z();
  }
  double read_depth(Robot& r) {
    const double d = true_depth(r);
    return params.depth_noise_std_m > 0.0 ? d + params.depth_noise_std_m * r.noise.normal() : d;
  }

  void apply_forces(Robot& r) {
    btRigidBody* b = r.body;
    const btMatrix3x3& basis = b->getWorldTransform().getBasis();
    const double c = basis[0][0], s = basis[1][0];
    const btVector3& v = b->getLinearVelocity();
    const double yaw_rate = b->getAngularVelocity().z();
    const Eigen::Vector3d v_body(c * v.x() + s * v.y(), -s * v.x() + c * v.y(), v.z());
    BodyWrench drag = drag_wrench(model.drag, v_body, yaw_rate);
    // Explicit drag must not reverse a velocity within one step (it only matters for violent
    // contacts or very long steps; in steady motion the limit is far away).
    const double dt = params.step_s, m = model.effective_mass_kg;
    for (int k = 0; k < 3; ++k) {
      const double lim = m * std::fabs(v_body[k]) / dt;
      drag.force_n[k] = std::clamp(drag.force_n[k], -lim, lim);
    }
    const double tlim = model.yaw_inertia_kgm2 * std::fabs(yaw_rate) / dt;
    drag.yaw_torque_nm = std::clamp(drag.yaw_torque_nm, -tlim, tlim);
    const Eigen::Vector3d f = r.thrust.force_n + drag.force_n;
    // Robot frame -> world frame (upright: a rotation about z), plus buoyancy toward -z.
    b->applyCentralForce(btVector3(c * f.x() - s * f.y(), s * f.x() + c * f.y(),
                                   f.z() - model.net_buoyancy_n));
    b->applyTorque(btVector3(0, 0, r.thrust.yaw_torque_nm + drag.yaw_torque_nm));
  }

  // The water surface: a frictionless, perfectly inelastic one-sided limit on the robot's highest
  // point. Also keeps the body exactly upright should any roll or pitch creep in.
  void enforce_limits(Robot& r) {
    btRigidBody* b = r.body;
    btTransform& t = b->getWorldTransform();
    const btQuaternion q = t.getRotation();
    if (q.x() != 0.0 || q.y() != 0.0) {
      t.setRotation(btQuaternion(btVector3(0, 0, 1), 2.0 * std::atan2(q.z(), q.w())));
    }
    const btVector3& w = b->getAngularVelocity();
    if (w.x() != 0.0 || w.y() != 0.0) b->setAngularVelocity(btVector3(0, 0, w.z()));
    const double top = t.getOrigin().z() + surface_offset_z;
    if (top < 0.0) {
      t.getOrigin().setZ(-surface_offset_z);
      const btVector3 v = b->getLinearVelocity();
      if (v.z() < 0.0) b->setLinearVelocity(btVector3(v.x(), v.y(), 0.0));
    }
  }

  // Clearance below which Bullet runs the step. Far above every contact threshold (Bullet keeps
  // and makes contact points within ~1 mm plus margins) and above the few mm a hull moves per step.
  static constexpr double kFreeFlightClearance_m = 0.02;

  // True when two upright hulls' footprints (rectangles) are more than `c` apart along one of
  // their four edge normals (separating axes), which bounds their distance from below.
  bool footprints_apart(const btRigidBody* a, const btRigidBody* b, double dx, double dy,
                        double c) const {
    const btMatrix3x3& ba = a->getWorldTransform().getBasis();
    const btMatrix3x3& bb = b->getWorldTransform().getBasis();
    const double hl = 0.5 * model.hull_length_m, hw = 0.5 * model.hull_width_m;
    const double axes[4][2] = {{ba[0][0], ba[1][0]}, {-ba[1][0], ba[0][0]},
                               {bb[0][0], bb[1][0]}, {-bb[1][0], bb[0][0]}};
    for (const auto& n : axes) {
      auto extent = [&](const double (&u)[2], const double (&v)[2]) {
        return hl * std::fabs(n[0] * u[0] + n[1] * u[1]) + hw * std::fabs(n[0] * v[0] + n[1] * v[1]);
      };
      const double reach = extent(axes[0], axes[1]) + extent(axes[2], axes[3]);
      if (std::fabs(n[0] * dx + n[1] * dy) - reach > c) return true;
    }
    return false;
  }

  // True when, at the start of the step (where Bullet's narrowphase looks), no hull's bounding
  // prism comes within kFreeFlightClearance_m of a wall, the floor or another hull's. The pairs
  // are swept along x (robots sorted by x, each against those less than the gap further on),
  // not all tested: a pair at least the gap apart in x is at least the gap apart, so the
  // answer is that of all pairs, at a cost linear in the robots and in the pairs near each
  // other.
  bool in_free_flight() {
    const double c = kFreeFlightClearance_m, rxy = hull_radius_xy;
    const double hh = 0.5 * model.hull_height_m;
    const size_t n = robots.size();
    auto x_of = [&](int i) {
      return robots[static_cast<size_t>(i)].body->getWorldTransform().getOrigin().x();
    };
    if (by_x.size() != n) {
      by_x.resize(n);
      for (size_t i = 0; i < n; ++i) by_x[i] = static_cast<int>(i);
    }
    for (size_t k = 1; k < n; ++k) {  // insertion sort
      const int i = by_x[k];
      const double x = x_of(i);
      size_t m = k;
      for (; m > 0 && x_of(by_x[m - 1]) > x; --m) by_x[m] = by_x[m - 1];
      by_x[m] = i;
    }
    const double gap = 2.0 * rxy + c;
    for (size_t k = 0; k < n; ++k) {
      const size_t i = static_cast<size_t>(by_x[k]);
      const btVector3& p = robots[i].body->getWorldTransform().getOrigin();
      if (!(p.z() + hh < tank.depth_m - c)) return false;
      if (tank_is_box) {
        if (!(std::fabs(p.x()) + rxy < 0.5 * tank.length_m - c)) return false;
        if (!(std::fabs(p.y()) + rxy < 0.5 * tank.width_m - c)) return false;
      } else {
        // The panels are tangent to the circle of the tank's radius, outside it everywhere else.
        const double reach = 0.5 * tank.diameter_m - c - rxy;
        if (!(reach > 0.0 && p.x() * p.x() + p.y() * p.y() < reach * reach)) return false;
      }
      for (size_t l = k + 1; l < n && params.robot_contacts; ++l) {
        const size_t j = static_cast<size_t>(by_x[l]);
        const btVector3& q = robots[j].body->getWorldTransform().getOrigin();
        if (q.x() - p.x() >= gap) break;  // and every robot after it in x
        const double dx = p.x() - q.x(), dy = p.y() - q.y();
        if (dx * dx + dy * dy >= gap * gap || std::fabs(p.z() - q.z()) >= 2.0 * hh + c) continue;
        if (!footprints_apart(robots[i].body, robots[j].body, dx, dy, c)) return false;
      }
    }
    return true;
  }

  // One step of a body with no contact, exactly as btDiscreteDynamicsWorld::stepSimulation and
  // btSequentialImpulseConstraintSolver do it (Bullet 3.24), operation for operation, so that the
  // bits equal Bullet's: gravity (zero) into the force, damping (zero), velocity += the external
  // impulse (the solver adds its zero contact delta and zero gyroscopic torque first), then the
  // exponential-map pose update, then cleared forces. Non-inline Bullet calls run Bullet's code.
  // The authors' simulator integrates the velocity in the robot frame without the rotating
  // frame's term (omega x v): its velocity turns with the body, so a turn makes no sideslip.
  void turn_velocity_with_body(Robot& r) {
    const double dyaw = yaw_of(r.body) - r.yaw_before;
    const double c = std::cos(dyaw), s = std::sin(dyaw);
    const btVector3 v = r.body->getLinearVelocity();
    r.body->setLinearVelocity(btVector3(c * v.x() - s * v.y(), s * v.x() + c * v.y(), v.z()));
  }

  void free_step(btRigidBody* b) {
    const double dt = params.step_s;
    b->applyGravity();
    // btRigidBody::applyDamping multiplies by pow(1 - damping, dt): with the zero damping of
    // add_body that is pow(1, dt) = 1 exactly, which changes no bit; skipped (it was 15 % here).
    const btVector3 zero(0.0, 0.0, 0.0);
    const btVector3 force_impulse = b->getTotalForce() * b->getInvMass() * dt;
    btVector3 torque_impulse = b->getTotalTorque() * b->getInvInertiaTensorWorld() * dt;
    torque_impulse += zero;  // the solver's gyroscopic term
    btVector3 v = b->getLinearVelocity(), w = b->getAngularVelocity();
    v += zero;  // the solver's contact delta
    w += zero;
    b->setLinearVelocity(v + force_impulse);
    b->setAngularVelocity(w + torque_impulse);
    b->setHitFraction(1.0);
    btTransform predicted;
    b->predictIntegratedTransform(dt, predicted);
    b->proceedToTransform(predicted);
    b->clearForces();
  }

  static double yaw_of(const btRigidBody* b) {
    const btMatrix3x3& m = b->getWorldTransform().getBasis();
    return std::atan2(m[1][0], m[0][0]);
  }

  void step() {
    for (Robot& r : robots) {
      apply_forces(r);
      if (!params.sideslip) r.yaw_before = yaw_of(r.body);
    }
    if (params.free_flight_fast_path && in_free_flight()) {
      // Bullet would drop every cached contact point now (all beyond its breaking threshold).
      for (int i = 0; i < dispatcher.getNumManifolds(); ++i) {
        dispatcher.getManifoldByIndexInternal(i)->clearManifold();
      }
      for (Robot& r : robots) free_step(r.body);
      ++free_steps;
    } else {
      world.stepSimulation(params.step_s, 0);  // exactly one internal step of step_s
    }
    for (Robot& r : robots) {
      if (!params.sideslip) turn_velocity_with_body(r);
      enforce_limits(r);
      r.depth_reading_m = read_depth(r);
    }
    ++steps;
  }
};

World::World(const BluebotModel& robot, const TankSpec& tank, const PhysicsParams& p,
             uint64_t seed, const std::vector<RobotInit>& robots)
    : impl_(std::make_unique<Impl>()) {
  validate_model(robot);
  validate_tank(tank);
  validate_physics(p);
  Impl& w = *impl_;
  w.model = robot;
  w.tank = tank;
  w.params = p;
  w.step_us = std::llround(p.step_s * 1e6);
  w.surface_offset_z = std::min(-0.5 * robot.hull_height_m, -robot.hull_center_m.z());
  w.tank_is_box = tank.type == "box";
  w.hull_radius_xy = std::hypot(0.5 * robot.hull_length_m, 0.5 * robot.hull_width_m);
  w.world.setGravity(btVector3(0, 0, 0));  // buoyancy net of weight is applied as a force
  w.world.getSolverInfo().m_numIterations = p.solver_iterations;
  w.world.setForceUpdateAllAabbs(false);  // the walls never move: skip their bounding boxes
  auto hull = std::make_unique<btBoxShape>(
      btVector3(0.5 * robot.hull_length_m, 0.5 * robot.hull_width_m, 0.5 * robot.hull_height_m));
  hull->setMargin(std::min(p.collision_margin_m, 0.25 * robot.hull_width_m));
  w.shapes.push_back(std::move(hull));
  w.build_tank();
  for (size_t i = 0; i < robots.size(); ++i) w.add_robot(static_cast<int>(i), robots[i], seed);
}

World World::from_scenario(const Scenario& s) {
  ConfigNode sim = s.sim;  // shares the used-key record, so the renderer's finish() sees `physics`
  const PhysicsParams p = load_physics_params(sim.child("physics"));
  std::vector<RobotInit> inits;
  for (const RobotSpec& r : s.robots) inits.push_back({r.start.position_m, r.start.yaw_rad});
  return World(s.robot, s.tank, p, derive_seed(s.seed, 2), inits);
}

World::World(World&&) noexcept = default;
World& World::operator=(World&&) noexcept = default;
World::~World() = default;

int World::num_robots() const { return static_cast<int>(impl_->robots.size()); }
const PhysicsParams& World::params() const { return impl_->params; }

void World::set_command(int id, const FinCommand& cmd) {
  Impl::Robot& r = impl_->robot(id);
  FinCommand c = cmd;
  impl_->clamped += static_cast<uint64_t>(clamp_fin_command(impl_->model, &c));
  r.command = c;
  r.thrust = fin_wrench(impl_->model, c);
}

FinCommand World::command(int id) const { return impl_->robot(id).command; }

Eigen::Matrix3d World::orientation(int id) const {
  const btMatrix3x3& b = impl_->robot(id).body->getWorldTransform().getBasis();
  Eigen::Matrix3d r;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r(i, j) = b[i][j];
  }
  return r;
}

void World::advance(double duration_s) {
  if (!(duration_s >= 0.0) || duration_s > 1e9) {
    throw std::invalid_argument("shoal::sim::World::advance: duration_s = " + num(duration_s) +
                                ": must be in [0, 1e9] s");
  }
  Impl& w = *impl_;
  w.target_us += std::llround(duration_s * 1e6);
  while ((w.steps + 1) * w.step_us <= w.target_us) w.step();
}

int64_t World::time_us() const { return impl_->steps * impl_->step_us; }
int64_t World::steps() const { return impl_->steps; }
int64_t World::free_flight_steps() const { return impl_->free_steps; }

RobotState World::state(int id) const {
  const Impl::Robot& r = impl_->robot(id);
  const btTransform& t = r.body->getWorldTransform();
  const double c = t.getBasis()[0][0], s = t.getBasis()[1][0];
  const btVector3& o = t.getOrigin();
  const btVector3& v = r.body->getLinearVelocity();
  const double w = r.body->getAngularVelocity().z();
  const Eigen::Vector3d& h = impl_->model.hull_center_m;
  // LED1 = centre + R * (-hull_center); its velocity adds w z x (LED1 - centre).
  const Eigen::Vector3d d(-(c * h.x() - s * h.y()), -(s * h.x() + c * h.y()), -h.z());
  RobotState st;
  st.id = id;
  st.position_m = Eigen::Vector3d(o.x(), o.y(), o.z()) + d;
  st.yaw_rad = std::atan2(s, c);
  st.velocity_mps = Eigen::Vector3d(v.x() - w * d.y(), v.y() + w * d.x(), v.z());
  st.yaw_rate_rps = w;
  st.depth_reading_m = r.depth_reading_m;
  return st;
}

void World::set_state(int id, const RobotState& st) {
  Impl::Robot& r = impl_->robot(id);
  if (!st.position_m.allFinite() || !std::isfinite(st.yaw_rad) || !st.velocity_mps.allFinite() ||
      !std::isfinite(st.yaw_rate_rps)) {
    throw std::invalid_argument("World::set_state: robot " + std::to_string(id) +
                                ": every field must be finite");
  }
  const Eigen::Vector3d c = st.position_m + rot_z(st.yaw_rad) * impl_->model.hull_center_m;
  impl_->check_start(id, c, st.yaw_rad);
  r.body->setWorldTransform(
      btTransform(btQuaternion(btVector3(0, 0, 1), st.yaw_rad), btVector3(c.x(), c.y(), c.z())));
  // The centre's velocity: LED1's minus w z x (LED1 - centre), as state() adds it.
  const Eigen::Vector3d d = st.position_m - c;
  const double w = st.yaw_rate_rps;
  r.body->setLinearVelocity(btVector3(st.velocity_mps.x() + w * d.y(),
                                      st.velocity_mps.y() - w * d.x(), st.velocity_mps.z()));
  r.body->setAngularVelocity(btVector3(0, 0, w));
  r.yaw_before = st.yaw_rad;
  r.depth_reading_m = impl_->read_depth(r);
}

double World::sample_depth(int id) {
  Impl::Robot& r = impl_->robot(id);
  r.depth_reading_m = impl_->read_depth(r);
  return r.depth_reading_m;
}

uint64_t World::state_hash() const {
  uint64_t h = 0xcbf29ce484222325ull;
  auto mix = [&h](const void* p, size_t n) {
    const unsigned char* b = static_cast<const unsigned char*>(p);
    for (size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 0x100000001b3ull;
  };
  auto mix_d = [&mix](double v) { mix(&v, sizeof v); };
  mix(&impl_->steps, sizeof impl_->steps);
  for (const Impl::Robot& r : impl_->robots) {
    const btTransform& t = r.body->getWorldTransform();
    for (int i = 0; i < 3; ++i) mix_d(t.getOrigin()[i]);
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) mix_d(t.getBasis()[i][j]);
    }
    for (int i = 0; i < 3; ++i) mix_d(r.body->getLinearVelocity()[i]);
    for (int i = 0; i < 3; ++i) mix_d(r.body->getAngularVelocity()[i]);
  }
  return h;
}

uint64_t World::clamped_commands() const { return impl_->clamped; }

}  // namespace shoal::sim
