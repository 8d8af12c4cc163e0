// The tank world against numbers derived by hand from the facts sheet (BLUEBOT.md): closed-form
// steady states of quadratic drag, the coasting law, contacts, determinism and named errors.
// Every expected value below is computed here from the facts sheet's literals, not from the code.
#include <gtest/gtest.h>

#include <Eigen/QR>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "shoal/frames.h"
#include "shoal/scenario.h"
#include "shoal/sim/forces.h"
#include "shoal/sim/world.h"

namespace shoal::sim {
namespace {

const std::string kModelFile = SHOAL_SOURCE_DIR "/config/bluebot.yaml";

// Facts-sheet literals, used only to derive expectations.
constexpr double kRho = 998.0;
constexpr double kSurgeK = 0.5 * kRho * 0.5 * 3.14e-3;       // 1/2 rho Cd A, forward
constexpr double kSurgeBackK = 0.5 * kRho * 1.0 * 3.14e-3;   // backward
constexpr double kHeaveK = 0.5 * kRho * 10.0 * 5.89e-3;      // the paper's simulator's Cd
constexpr double kMass = 0.5;
constexpr double kBuoyancy = 0.001;
constexpr double kCaudalMax = 0.020, kPectoralMax = 0.006, kDorsalMax = 0.020;
constexpr double kCaudalFullHz = 3.0, kPectoralFullHz = 10.0, kDorsalFullHz = 6.0;

double closed_form_speed(double force, double k) { return std::sqrt(force / k); }

BluebotModel model() { return load_bluebot_file(kModelFile); }

TankSpec big_cylinder() { return TankSpec{"cylinder", 0, 0, 6.4, 2.4}; }
TankSpec paper_cylinder() { return TankSpec{"cylinder", 0, 0, 6.0, 2.0}; }
TankSpec small_pool() { return TankSpec{"box", 2.2, 1.4, 0, 0.5}; }

FinCommand fins(double caudal, double left = 0, double right = 0, double dorsal = 0) {
  FinCommand c;
  c.hz = {caudal, left, right, dorsal};
  return c;
}

World one_robot(const TankSpec& tank, const RobotInit& init, PhysicsParams p = {}) {
  return World(model(), tank, p, 1, {init});
}

double horizontal_speed(const RobotState& s) { return s.velocity_mps.head<2>().norm(); }

TEST(Physics, ClosedFormSteadySpeedsMatchTheFactsSheet) {
  // The facts sheet's numbers are the authors' model; check that model is what we think it is.
  EXPECT_NEAR(closed_form_speed(kCaudalMax, kSurgeK), 0.160, 0.005 * 0.160);
  EXPECT_NEAR(closed_form_speed(0.4 * kCaudalMax, kSurgeK), 0.101, 0.005 * 0.101);
  EXPECT_NEAR(closed_form_speed(0.1 * kCaudalMax, kSurgeK), 0.050, 0.011 * 0.050);
  EXPECT_NEAR(closed_form_speed(2 * 0.1 * kPectoralMax * std::sin(deg2rad(30)), kSurgeBackK),
              0.020, 0.03 * 0.020);
}

TEST(Physics, SteadyForwardSpeedFollowsCaudalFrequency) {
  // Each run lasts > 6 time constants m / (k v) of the approach to steady speed, short of the wall.
  const struct { double gain, facts_mps, run_s; } cases[] = {
      {1.0, 0.160, 30.0}, {0.4, 0.101, 40.0}, {0.1, 0.050, 80.0}};
  for (const auto& c : cases) {
    World w = one_robot(big_cylinder(), {{-2.9, 0.0, 1.2}, 0.0});
    w.set_command(0, fins(c.gain * kCaudalFullHz));
    w.advance(c.run_s);
    const RobotState s = w.state(0);
    const double v = s.velocity_mps.x();
    EXPECT_NEAR(v, c.facts_mps, 0.05 * c.facts_mps) << "gain " << c.gain;
    EXPECT_NEAR(v, closed_form_speed(c.gain * kCaudalMax, kSurgeK), 0.002 * c.facts_mps)
        << "gain " << c.gain;
    EXPECT_EQ(s.velocity_mps.y(), 0.0);
    EXPECT_EQ(s.yaw_rad, 0.0);
  }
}

TEST(Physics, BothPectoralsBackUp) {
  World w = one_robot(big_cylinder(), {{1.0, 0.0, 1.2}, 0.0});
  w.set_command(0, fins(0, 0.1 * kPectoralFullHz, 0.1 * kPectoralFullHz));
  w.advance(150.0);
  const double expected = closed_form_speed(2 * 0.1 * kPectoralMax * 0.5, kSurgeBackK);
  EXPECT_NEAR(w.state(0).velocity_mps.x(), -expected, 0.01 * expected);
  EXPECT_NEAR(w.state(0).yaw_rate_rps, 0.0, 1e-12);
}

// Least-squares circle through points (Kasa): returns the radius.
double fit_circle_radius(const std::vector<Eigen::Vector2d>& pts) {
  Eigen::MatrixXd a(static_cast<Eigen::Index>(pts.size()), 3);
  Eigen::VectorXd b(static_cast<Eigen::Index>(pts.size()));
  for (size_t i = 0; i < pts.size(); ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    a(k, 0) = pts[i].x();
    a(k, 1) = pts[i].y();
    a(k, 2) = 1.0;
    b(k) = pts[i].squaredNorm();
  }
  const Eigen::Vector3d s = a.colPivHouseholderQr().solve(b);
  const double cx = s(0) / 2, cy = s(1) / 2;
  return std::sqrt(s(2) + cx * cx + cy * cy);
}

TEST(Physics, LeaderCirclesWithTheFactsSheetRadius) {
  World w = one_robot(big_cylinder(), {{0.0, -1.0, 1.2}, 0.0});
  w.set_command(0, fins(0.1 * kCaudalFullHz, 0.1 * kPectoralFullHz));
  w.advance(150.0);  // settle
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i < 140; ++i) {  // a little over one period
    w.advance(1.0);
    pts.push_back(w.state(0).position_m.head<2>());
  }
  const RobotState s = w.state(0);
  EXPECT_GT(s.yaw_rate_rps, 0.0) << "the left pectoral turns the robot right (toward +y)";
  const double r = fit_circle_radius(pts);
  EXPECT_NEAR(r, 0.97, 0.05 * 0.97);
  EXPECT_NEAR(horizontal_speed(s), 0.047, 0.05 * 0.047);
  EXPECT_NEAR(2 * kPi / s.yaw_rate_rps, 130.0, 0.05 * 130.0);

  // Independent steady turn of the facts-sheet model as a rigid body, in the robot frame:
  //   0 = Fx - kx vx^2 + m w vy,  0 = Fy - ky(vx) vy|vy| - m w vx,  0 = T - kyaw(vx) (L w)^2.
  const double s30 = std::sin(deg2rad(30)), c30 = std::cos(deg2rad(30));
  const double fx = 0.1 * kCaudalMax - 0.1 * kPectoralMax * s30;
  const double fy = 0.1 * kPectoralMax * c30, torque = 0.055 * fy;
  auto yaw_k = [](double vx) {
    return 0.5 * kRho * 1.0 * (1 + 9 * vx / 0.16) * 1.09e-2 * std::pow(0.150 / 6, 2);
  };
  auto sway_k = [](double vx) { return 0.5 * kRho * 2.1 * (1 + 4 * vx / 0.16) * 1.09e-2; };
  double vx = closed_form_speed(fx, kSurgeK), vy = 0.0, rate = 0.0;
  for (int i = 0; i < 200; ++i) {
    rate = std::sqrt(torque / yaw_k(vx));
    const double fy_net = fy - kMass * rate * vx;  // what sway drag must balance
    vy = std::copysign(std::sqrt(std::fabs(fy_net) / sway_k(vx)), fy_net);
    vx = closed_form_speed(fx + kMass * rate * vy, kSurgeK);
  }
  // LED1 is 0.05 m behind the hull centre; the turn's centre lies at (-vy, vx) / w from the hull.
  const Eigen::Vector2d icr(-vy / rate, vx / rate), led1(-0.050, 0.0);
  const double led1_radius = (led1 - icr).norm();
  EXPECT_NEAR(s.yaw_rate_rps, rate, 0.002 * rate);
  EXPECT_NEAR(r, led1_radius, 0.005 * led1_radius);
  // Without sway and the turn's inertia the same balances give the facts sheet's 0.97 m.
  const double v_plain = closed_form_speed(fx, kSurgeK);
  EXPECT_NEAR(v_plain / std::sqrt(torque / yaw_k(v_plain)), 0.97, 0.005 * 0.97);
}

TEST(Physics, WithoutSideslipTheCircleIsThePlainBalance) {
  // sideslip: false turns the velocity with the body (the authors' simulator): no sway in the
  // turn, so the steady turn is surge drag = thrust, yaw drag = torque, radius v / w = 0.97 m
  // (the facts sheet's), for the hull centre; LED1, 0.05 m behind it, at hypot(r, 0.05).
  PhysicsParams p;
  p.sideslip = false;
  World w = one_robot(big_cylinder(), {{0.0, -1.0, 1.2}, 0.0}, p);
  w.set_command(0, fins(0.1 * kCaudalFullHz, 0.1 * kPectoralFullHz));
  w.advance(150.0);
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i < 140; ++i) {
    w.advance(1.0);
    pts.push_back(w.state(0).position_m.head<2>());
  }
  const double s30 = std::sin(deg2rad(30));
  const double fx = 0.1 * kCaudalMax - 0.1 * kPectoralMax * s30;
  const double torque = 0.055 * 0.1 * kPectoralMax * std::cos(deg2rad(30));
  const double v = closed_form_speed(fx, kSurgeK);
  const double yaw_k = 0.5 * kRho * 1.0 * (1 + 9 * v / 0.16) * 1.09e-2 * std::pow(0.150 / 6, 2);
  const double r = v / std::sqrt(torque / yaw_k);
  EXPECT_NEAR(fit_circle_radius(pts), std::hypot(r, 0.05), 0.005 * r);
  EXPECT_NEAR(horizontal_speed(w.state(0)), v, 0.01 * v);
}

TEST(Physics, RisesWithFinsOffAndRestsAtTheSurface) {
  World w = one_robot(big_cylinder(), {{0.0, 0.0, 1.0}, 0.3});
  w.advance(20.0);
  const double rise = closed_form_speed(kBuoyancy, kHeaveK);
  EXPECT_NEAR(w.state(0).velocity_mps.z(), -rise, 0.01 * rise);
  w.advance(200.0);
  const RobotState s = w.state(0);
  EXPECT_EQ(s.position_m.z(), 0.0) << "LED1 (the hull top) rests exactly at the surface";
  EXPECT_EQ(s.velocity_mps.z(), 0.0);
  EXPECT_EQ(s.depth_reading_m, 0.0);
  EXPECT_NEAR(s.yaw_rad, 0.3, 1e-12);
}

TEST(Physics, DivesWithTheDorsalFin) {
  for (const double gain : {1.0, 0.1}) {
    World w = one_robot(big_cylinder(), {{0.0, 0.0, 0.0}, 0.0});
    w.set_command(0, fins(0, 0, 0, gain * kDorsalFullHz));
    w.advance(30.0);
    const double dive = closed_form_speed(gain * kDorsalMax - kBuoyancy, kHeaveK);
    EXPECT_NEAR(w.state(0).velocity_mps.z(), dive, 0.01 * dive) << "gain " << gain;
    EXPECT_GT(w.state(0).position_m.z(), 0.0);
  }
}

TEST(Physics, CoastingSlowsAsQuadraticDragPredicts) {
  World w = one_robot(big_cylinder(), {{-2.9, 0.0, 1.2}, 0.0});
  w.set_command(0, fins(kCaudalFullHz));
  w.advance(25.0);
  const double v0 = w.state(0).velocity_mps.x();
  w.set_command(0, fins(0));
  // m dv/dt = -k v^2  =>  v(t) = v0 / (1 + k v0 t / m).
  double elapsed = 0.0;
  for (const double t : {5.0, 10.0, 20.0}) {
    w.advance(t - elapsed);
    elapsed = t;
    const double expected = v0 / (1.0 + kSurgeK * v0 * t / kMass);
    EXPECT_NEAR(w.state(0).velocity_mps.x(), expected, 0.005 * expected) << "t " << t;
  }
}

TEST(Physics, NoRollOrPitchUnderAnyCommand) {
  World w(model(), small_pool(), PhysicsParams{}, 3,
          {{{0.0, 0.0, 0.2}, 0.0}, {{0.3, 0.1, 0.2}, 2.0}, {{-0.5, -0.3, 0.1}, -1.0}});
  Rng rng(11);
  for (int k = 0; k < 300; ++k) {  // 60 s of random commands, with wall and robot collisions
    for (int id = 0; id < w.num_robots(); ++id) {
      w.set_command(id, fins(rng.uniform(0, 3), rng.uniform(0, 10), rng.uniform(0, 10),
                             rng.uniform() < 0.3 ? 6.0 : 0.0));
    }
    w.advance(0.2);
    for (int id = 0; id < w.num_robots(); ++id) {
      const Eigen::Matrix3d r = w.orientation(id);
      ASSERT_EQ(r(2, 2), 1.0);
      ASSERT_EQ(r(0, 2), 0.0);
      ASSERT_EQ(r(1, 2), 0.0);
      ASSERT_EQ(r(2, 0), 0.0);
      ASSERT_EQ(r(2, 1), 0.0);
      ASSERT_GE(w.state(id).position_m.z(), 0.0);
    }
  }
}

// Front of the hull along x for a robot heading +x: LED1 + hull centre offset + half length.
double hull_front_x(const BluebotModel& m, const RobotState& s) {
  return s.position_m.x() + m.hull_center_m.x() + 0.5 * m.hull_length_m;
}

TEST(Physics, RobotDrivenIntoAWallStopsAtIt) {
  const BluebotModel m = model();
  const struct { TankSpec tank; double wall_x; } cases[] = {
      {small_pool(), 1.1}, {big_cylinder(), 3.2}, {paper_cylinder(), 3.0}};
  for (const auto& c : cases) {
    World w(m, c.tank, PhysicsParams{}, 1, {{{0.0, 0.0, 0.2}, 0.0}});
    w.set_command(0, fins(kCaudalFullHz));
    double deepest = -1.0;
    for (int i = 0; i < 400; ++i) {
      w.advance(0.1);
      deepest = std::max(deepest, hull_front_x(m, w.state(0)) - c.wall_x);
    }
    const RobotState s = w.state(0);
    EXPECT_NEAR(hull_front_x(m, s), c.wall_x, 1e-3) << c.tank.type << " " << c.wall_x;
    EXPECT_LT(deepest, 2e-3) << "penetration into the wall, m";
    EXPECT_NEAR(s.velocity_mps.x(), 0.0, 1e-3);
    // Pressing straight into a wall is a balance: a contact off the centreline may turn it a hair.
    EXPECT_NEAR(s.yaw_rad, 0.0, 0.01);
  }
}

TEST(Physics, RobotDrivenIntoTheFloorStopsAtIt) {
  const BluebotModel m = model();
  World w(m, small_pool(), PhysicsParams{}, 1, {{{0.0, 0.0, 0.3}, 0.0}});
  w.set_command(0, fins(0, 0, 0, kDorsalFullHz));
  w.advance(30.0);
  const double bottom = w.state(0).position_m.z() + m.hull_center_m.z() + 0.5 * m.hull_height_m;
  EXPECT_NEAR(bottom, 0.5, 1e-3);
  EXPECT_NEAR(w.state(0).velocity_mps.z(), 0.0, 1e-4);
}

// Penetration depth of two upright hull rectangles (separating axis test); <= 0 when apart.
double hull_overlap(const BluebotModel& m, const RobotState& a, const RobotState& b) {
  auto centre = [&](const RobotState& s) {
    return Eigen::Vector2d((s.position_m + rot_z(s.yaw_rad) * m.hull_center_m).head<2>());
  };
  const Eigen::Vector2d ca = centre(a), cb = centre(b);
  const double hl = 0.5 * m.hull_length_m, hw = 0.5 * m.hull_width_m;
  double overlap = std::numeric_limits<double>::infinity();
  for (double yaw : {a.yaw_rad, b.yaw_rad}) {
    for (int k = 0; k < 2; ++k) {
      const double ang = yaw + k * kPi / 2;
      const Eigen::Vector2d axis(std::cos(ang), std::sin(ang));
      auto extent = [&](double y) {
        const double d = ang - y;
        return hl * std::fabs(std::cos(d)) + hw * std::fabs(std::sin(d));
      };
      const double gap = std::fabs(axis.dot(cb - ca)) - extent(a.yaw_rad) - extent(b.yaw_rad);
      overlap = std::min(overlap, -gap);
    }
  }
  return overlap;
}

TEST(Physics, RobotsDrivenIntoEachOtherDoNotPassThrough) {
  const BluebotModel m = model();
  for (const double offset : {0.0, 0.02}) {
    World w(m, small_pool(), PhysicsParams{}, 1,
            {{{-0.4, 0.0, 0.2}, 0.0}, {{0.4 - 2 * m.hull_center_m.x(), offset, 0.2}, kPi}});
    w.set_command(0, fins(kCaudalFullHz));
    w.set_command(1, fins(kCaudalFullHz));
    double worst = -1.0;
    for (int i = 0; i < 300; ++i) {
      w.advance(0.1);
      worst = std::max(worst, hull_overlap(m, w.state(0), w.state(1)));
      if (offset == 0.0) {
        ASSERT_LT(w.state(0).position_m.x(), w.state(1).position_m.x());
      }
    }
    EXPECT_LT(worst, 2e-3) << "offset " << offset;
  }
}

TEST(Physics, WithRobotContactsOffRobotsPassThroughEachOther) {
  // The authors' simulator's point robots: head on at full speed, they cross, the walls still hold.
  const BluebotModel m = model();
  PhysicsParams p;
  p.robot_contacts = false;
  World w(m, small_pool(), p, 1,
          {{{-0.4, 0.0, 0.2}, 0.0}, {{0.4 - 2 * m.hull_center_m.x(), 0.0, 0.2}, kPi}});
  w.set_command(0, fins(kCaudalFullHz));
  w.set_command(1, fins(kCaudalFullHz));
  w.advance(6.0);  // about 0.16 m/s each: they meet after ~2.3 s and are well past by 6 s
  EXPECT_GT(w.state(0).position_m.x(), w.state(1).position_m.x() + 0.3);
  EXPECT_LT(w.state(0).position_m.x(), 0.5 * small_pool().length_m);
}

TEST(Physics, FinCommandsAreClampedAndCounted) {
  World w = one_robot(small_pool(), {{0.0, 0.0, 0.2}, 0.0});
  const double nan = std::numeric_limits<double>::quiet_NaN();
  w.set_command(0, fins(nan, -1.0, 20.0, 6.0));
  EXPECT_EQ(w.command(0), fins(0.0, 0.0, 10.0, 6.0));
  EXPECT_EQ(w.clamped_commands(), 3u);
  w.set_command(0, fins(std::numeric_limits<double>::infinity(), 1.0, 1.0, 0.0));
  EXPECT_EQ(w.command(0), fins(3.0, 1.0, 1.0, 0.0));
  EXPECT_EQ(w.clamped_commands(), 4u);
  EXPECT_THROW(w.set_command(1, fins(0)), std::out_of_range);
}

TEST(Physics, FinThrustIsLinearInFrequencyAndPectoralsTurnAndBrake) {
  const BluebotModel m = model();
  const BodyWrench half = fin_wrench(m, fins(1.5));
  EXPECT_NEAR(half.force_n.x(), 0.010, 1e-15);
  const BodyWrench left = fin_wrench(m, fins(0, 10.0));
  EXPECT_NEAR(left.force_n.x(), -0.006 * 0.5, 1e-15);
  EXPECT_NEAR(left.force_n.y(), 0.006 * std::sqrt(3.0) / 2, 1e-15);
  EXPECT_NEAR(left.yaw_torque_nm, 0.055 * 0.006 * std::sqrt(3.0) / 2, 1e-15);
  const BodyWrench both = fin_wrench(m, fins(0, 10.0, 10.0));
  EXPECT_NEAR(both.force_n.y(), 0.0, 1e-18);
  EXPECT_NEAR(both.yaw_torque_nm, 0.0, 1e-18);
  EXPECT_NEAR(fin_wrench(m, fins(0, 0, 0, 6.0)).force_n.z(), 0.020, 1e-15);
}

TEST(Physics, TimeAdvancesInWholeStepsWithoutDrift) {
  PhysicsParams p;
  p.step_s = 0.004;
  World w = one_robot(small_pool(), {{0.0, 0.0, 0.2}, 0.0}, p);
  for (int i = 0; i < 1000; ++i) w.advance(0.01);  // 2.5 steps each: the remainder carries over
  EXPECT_EQ(w.time_us(), 10'000'000);
  EXPECT_EQ(w.steps(), 2500);
  w.advance(0.003);
  EXPECT_EQ(w.time_us(), 10'000'000);
  w.advance(0.001);
  EXPECT_EQ(w.time_us(), 10'004'000);
  EXPECT_THROW(w.advance(-1.0), std::invalid_argument);
  EXPECT_THROW(w.advance(std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
}

TEST(Physics, DepthSensorNoiseIsSeededAndHasTheConfiguredSpread) {
  PhysicsParams p;
  p.depth_noise_std_m = 0.01;
  auto make = [&](uint64_t seed) {
    return World(model(), big_cylinder(), p, seed, {{{0, 0, 1.0}, 0}, {{1, 0, 1.0}, 0}});
  };
  World a = make(5), b = make(5), c = make(6);
  double sum = 0, sum2 = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const double d = a.sample_depth(0) - 1.0;
    EXPECT_EQ(a.state(0).depth_reading_m - 1.0, d);
    sum += d;
    sum2 += d * d;
    ASSERT_EQ(b.sample_depth(0) - 1.0, d);
  }
  EXPECT_NEAR(sum / n, 0.0, 4 * 0.01 / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(sum2 / n), 0.01, 0.03 * 0.01);
  EXPECT_NE(c.sample_depth(0), make(5).sample_depth(0));
  EXPECT_NE(make(5).sample_depth(1), make(5).sample_depth(0) + 0.0) << "one stream per robot";
  World quiet = one_robot(big_cylinder(), {{0, 0, 1.0}, 0});
  EXPECT_EQ(quiet.sample_depth(0), 1.0);
}

// A fixed 60 s scene: three robots in the small pool under seeded random commands, hitting walls,
// the floor, the surface and each other.
uint64_t golden_scene_hash(bool fast_path = true) {
  PhysicsParams p;
  p.depth_noise_std_m = 0.002;
  p.free_flight_fast_path = fast_path;
  World w(model(), small_pool(), p, 42,
          {{{0.0, 0.0, 0.1}, 0.0}, {{0.5, 0.2, 0.3}, 2.5}, {{-0.6, -0.3, 0.05}, -1.2}});
  Rng rng(2024);
  for (int k = 0; k < 120; ++k) {
    for (int id = 0; id < w.num_robots(); ++id) {
      w.set_command(id, fins(rng.uniform(0, 3.5), rng.uniform() < 0.5 ? rng.uniform(0, 10) : 0,
                             rng.uniform() < 0.5 ? rng.uniform(0, 10) : 0,
                             rng.uniform() < 0.4 ? 6.0 : 0));
    }
    w.advance(0.5);
  }
  EXPECT_EQ(w.time_us(), 60'000'000);
  return w.state_hash();
}

TEST(Physics, FixedSceneHashesToTheGoldenValue) {
  const uint64_t h = golden_scene_hash();
  EXPECT_EQ(h, golden_scene_hash()) << "two runs of the same scene differ";
  // Debian 12 x86-64, Bullet 3.24 float64. A change here is a change in the physics: explain it.
  EXPECT_EQ(h, 0x5558cbaf074465b5ull) << std::hex << "got 0x" << h;
}

// Seven robots in the large cylinder under seeded commands, from open water into the wall and
// each other; with the free-flight fast path on or off, returning the hash and the steps taken.
uint64_t cylinder_scene_hash(bool fast_path) {
  PhysicsParams p;
  p.free_flight_fast_path = fast_path;
  std::vector<RobotInit> inits;
  for (int i = 0; i < 7; ++i) {
    const double a = 2.0 * kPi * i / 7, r = 0.4 + 0.7 * (i % 4);
    inits.push_back({{r * std::cos(a), r * std::sin(a), 0.3 + 0.05 * (i % 3)}, a + kPi / 2});
  }
  World w(model(), big_cylinder(), p, 3, inits);
  Rng rng(99);
  for (int k = 0; k < 60; ++k) {
    for (int id = 0; id < w.num_robots(); ++id) {
      w.set_command(id, fins(rng.uniform(0, 3), rng.uniform(0, 10), rng.uniform(0, 10),
                             rng.uniform() < 0.3 ? 6.0 : 0));
    }
    w.advance(1.0);
  }
  if (fast_path) {  // both paths are exercised: open water and contacts
    EXPECT_GT(w.free_flight_steps(), w.steps() / 10);
    EXPECT_LT(w.free_flight_steps(), w.steps() * 9 / 10);
  }
  return w.state_hash();
}

TEST(Physics, FreeFlightFastPathGivesBulletsBitsExactly) {
  // The fast path replays Bullet's own contact-free update; the hashes cover every bit of state.
  EXPECT_EQ(golden_scene_hash(true), golden_scene_hash(false));
  EXPECT_EQ(cylinder_scene_hash(true), cylinder_scene_hash(false));
  // One robot swimming a circle in open water: every step takes the fast path.
  PhysicsParams off;
  off.free_flight_fast_path = false;
  World a = one_robot(big_cylinder(), {{0.0, 0.0, 1.0}, 0.3});
  World b = one_robot(big_cylinder(), {{0.0, 0.0, 1.0}, 0.3}, off);
  for (World* w : {&a, &b}) {
    w->set_command(0, fins(3.0, 10.0, 0.0, 3.0));
    w->advance(20.0);
  }
  EXPECT_EQ(a.free_flight_steps(), a.steps());
  EXPECT_EQ(b.free_flight_steps(), 0);
  EXPECT_EQ(a.state_hash(), b.state_hash());
}

TEST(Physics, BadModelTankOrParamsAreNamed) {
  auto expect_error = [](auto&& f, const std::string& needle) {
    try {
      f();
      ADD_FAILURE() << "no error for " << needle;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  // From a file: the model loader names the key and line.
  std::string text = read_text_file(kModelFile);
  auto replaced = [&](const std::string& from, const std::string& to) {
    std::string t = text;
    t.replace(t.find(from), from.size(), to);
    return t;
  };
  expect_error([&] {
    load_bluebot(ConfigNode::load_string(replaced("effective_mass_kg: 0.5", "effective_mass_kg: -0.5"), "m.yaml"));
  }, "body.effective_mass_kg");
  expect_error([&] {
    load_bluebot(ConfigNode::load_string(replaced("surge_area_m2: 3.14e-3", "surge_area_m2: 0"), "m.yaml"));
  }, "drag.surge_area_m2");
  // Built in code: the World names the field.
  BluebotModel m = model();
  m.effective_mass_kg = -0.5;
  expect_error([&] { World(m, small_pool(), {}, 1, {}); }, "body.effective_mass_kg");
  m = model();
  m.drag.sway_area_m2 = 0.0;
  expect_error([&] { World(m, small_pool(), {}, 1, {}); }, "drag.sway_area_m2");
  TankSpec t = small_pool();
  t.type = "sphere";
  expect_error([&] { World(model(), t, {}, 1, {}); }, "unknown tank type 'sphere'");
  expect_error([&] { World(model(), small_pool(), {}, 1, {{{2.0, 0.0, 0.2}, 0.0}}); },
               "robot 0: the hull starts through the tank wall");
  // A scenario: unknown tank type, and the physics block's own keys.
  const std::string head = "robot_model: " + kModelFile + "\nname: t\n";
  const std::string robot = "leaders: [{start: {position_m: [0, 0, 0.1]}}]\n";
  expect_error([&] { load_scenario_text(head + "tank: {type: torus}\n" + robot, "s.yaml"); },
               "tank.type: unknown value 'torus'");
  auto world_from = [&](const std::string& sim) {
    return World::from_scenario(load_scenario_text(
        head + "tank: {type: box, length_m: 2.2, width_m: 1.4, depth_m: 0.5}\n" + robot + sim,
        "s.yaml"));
  };
  expect_error([&] { world_from("sim: {physics: {stepsize: 0.01}}\n"); }, "sim.physics.stepsize");
  expect_error([&] { world_from("sim: {physics: {step_s: 0.0000005}}\n"); },
               "step_s: must be a whole number of microseconds");
  expect_error([&] { world_from("sim: {physics: {depth_noise_std_m: -1}}\n"); },
               "sim.physics.depth_noise_std_m");
  const World w = world_from("sim: {physics: {step_s: 0.005}, render: {anything: 1}}\n");
  EXPECT_EQ(w.params().step_s, 0.005);
  EXPECT_EQ(w.num_robots(), 1);
}

}  // namespace
}  // namespace shoal::sim
