// Closed loop against a small planar rigid-body model written here (no Bullet): the facts
// sheet's fin forces and quadratic drag, an ideal vision computing the estimate from the two
// poses every 0.2 s, and a straight-swimming open-loop leader. A follower starting 1.5 m away
// must reach its slot (alpha 90 deg, l = 0.2 m) within 2 BL and stay there.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "shoal/controller/controller.h"
#include "shoal/frames.h"

namespace shoal::controller {
namespace {

// Surge, sway, yaw and heave of one robot; no roll or pitch (the Bluebot is passively stable).
struct Body {
  double x = 0, y = 0, z = 0, yaw = 0;  // world: x, y horizontal, z depth (down)
  double u = 0, v = 0, w = 0, r = 0;    // body-frame velocities, yaw rate
};

// BLUEBOT.md: thrust linear in frequency, F = 1/2 rho Cd A v|v| per axis, pectorals 30 deg
// forward of lateral on a 0.055 m arm (the left one pushes +y and turns right).
void integrate(const BluebotModel& m, const FinCommand& cmd, double dt, Body* b) {
  auto force = [&](int fin) { return m.fins[fin].max_force_n * cmd.hz[fin] / m.fins[fin].full_scale_hz; };
  const DragParams& d = m.drag;
  const double q = 0.5 * d.water_density_kgm3;
  const double fc = force(kCaudal), fl = force(kPectoralLeft), fr = force(kPectoralRight);
  const double s30 = std::sin(m.pectoral_angle_rad), c30 = std::cos(m.pectoral_angle_rad);
  const double speed_ratio = std::fabs(b->u) / d.reference_speed_mps;
  const double surge_cd = b->u >= 0 ? d.surge_cd_forward : d.surge_cd_backward;
  const double fx = fc - s30 * (fl + fr) - q * surge_cd * d.surge_area_m2 * b->u * std::fabs(b->u);
  const double fy = c30 * (fl - fr) -
                    q * d.sway_cd * (1 + d.sway_cd_speed_gain * speed_ratio) * d.sway_area_m2 *
                        b->v * std::fabs(b->v);
  const double yaw_speed = d.yaw_lever_m * b->r;
  const double tz = m.pectoral_lever_arm_m * (fl - fr) -
                    q * d.yaw_cd * (1 + d.yaw_cd_speed_gain * speed_ratio) * d.yaw_area_m2 *
                        yaw_speed * std::fabs(yaw_speed) * d.yaw_lever_m;
  const double fz = force(kDorsal) - m.net_buoyancy_n -
                    q * d.heave_cd * d.heave_area_m2 * b->w * std::fabs(b->w);
  const double mass = m.effective_mass_kg;
  b->u += dt * (fx / mass + b->v * b->r);
  b->v += dt * (fy / mass - b->u * b->r);
  b->r += dt * tz / m.yaw_inertia_kgm2;
  b->w += dt * fz / mass;
  b->yaw = wrap_angle(b->yaw + dt * b->r);
  b->x += dt * (b->u * std::cos(b->yaw) - b->v * std::sin(b->yaw));
  b->y += dt * (b->u * std::sin(b->yaw) + b->v * std::cos(b->yaw));
  b->z = std::max(0.0, b->z + dt * b->w);
  if (b->z == 0.0 && b->w < 0) b->w = 0;  // the surface
}

// What a perfect vision would report about `leader` seen from `me`.
LeaderObservation see(const Body& me, const Body& leader) {
  const Eigen::Vector3d world(leader.x - me.x, leader.y - me.y, leader.z - me.z);
  const Eigen::Vector3d p = rot_z(me.yaw).transpose() * world;
  LeaderObservation o;
  o.position_m = p;
  o.bearing_rad = bearing_of(p);
  o.pitch_rad = pitch_of(p);
  o.distance_m = p.norm();
  o.heading_rad = wrap_angle(leader.yaw - me.yaw);
  o.distance_valid = o.heading_valid = true;
  o.num_blobs = 3;
  return o;
}

struct Outcome {
  double first_reach_s = -1;   // first time within 2 BL of the slot
  double max_late_m = 0;       // largest slot distance over the last 60 s
  double mean_late_m = 0;
  double max_late_depth_m = 0; // largest depth difference to the leader over the last 60 s
};

ControllerParams straight_leader() {
  ControllerParams lp;
  lp.role = Role::kLeader;
  lp.leader.depth_m = 0.3;
  return lp;
}

Outcome run(const ControllerParams& fp, double start_bearing_deg, double start_yaw_deg,
            const ControllerParams& lp = straight_leader(), double duration = 200.0) {
  const BluebotModel m;
  Controller leader_ctl(lp, m), follower_ctl(fp, m);
  Body leader, follower;
  leader.z = follower.z = 0.3;
  leader.u = 0.1 * std::sqrt(lp.leader.caudal_hz / 1.2);
  const double a = deg2rad(start_bearing_deg);
  follower.x = 1.5 * std::cos(a);
  follower.y = 1.5 * std::sin(a);
  follower.yaw = deg2rad(start_yaw_deg);

  const double dt = 0.01, period = 0.2;
  const int steps_per_cycle = static_cast<int>(std::lround(period / dt));
  const int total = static_cast<int>(std::lround(duration / dt));
  LeaderEstimate est;
  est.seen = true;
  est.leaders.resize(1);
  FinCommand lcmd, fcmd;
  Outcome out;
  int late_n = 0;
  for (int k = 0; k <= total; ++k) {
    const double t = k * dt;
    if (k % steps_per_cycle == 0) {
      const int64_t utime = static_cast<int64_t>(std::llround(t * 1e6));
      ControllerInputs li;
      li.utime = utime;
      li.has_depth = true;
      li.depth_m = leader.z;
      lcmd = leader_ctl.step(li);
      est.utime = utime;
      est.leaders[0] = see(follower, leader);
      ControllerInputs fi;
      fi.utime = utime;
      fi.estimate = &est;
      fi.has_depth = true;
      fi.depth_m = follower.z;
      fcmd = follower_ctl.step(fi);
    }
    // The slot in the world: leader + l * Rz(alpha) * heading.
    const double sa = leader.yaw + fp.follower.slot.alpha_rad;
    const double sx = leader.x + fp.follower.slot.lateral_m * std::cos(sa);
    const double sy = leader.y + fp.follower.slot.lateral_m * std::sin(sa);
    const double dist = std::hypot(follower.x - sx, follower.y - sy);
    if (out.first_reach_s < 0 && dist < 0.26) out.first_reach_s = t;
    if (t >= duration - 60.0) {
      out.max_late_m = std::max(out.max_late_m, dist);
      out.mean_late_m += dist;
      out.max_late_depth_m = std::max(out.max_late_depth_m, std::fabs(follower.z - leader.z));
      ++late_n;
    }
    integrate(m, lcmd, dt, &leader);
    integrate(m, fcmd, dt, &follower);
  }
  out.mean_late_m /= late_n;
  return out;
}

ControllerParams follower_params() {
  ControllerParams p;
  p.role = Role::kFollower;
  p.follower.slot.alpha_rad = deg2rad(90.0);
  p.follower.slot.lateral_m = 0.2;
  return p;
}

TEST(ClosedLoop, FollowerReachesItsSlotBesideAStraightLeaderAndStays) {
  const double body_length = 0.13;
  // Starts 1.5 m away: behind, beside on either side, ahead; various headings.
  const double starts[][2] = {{180, 0}, {90, -90}, {-90, 45}, {150, 170}, {-135, -60}, {30, 90}};
  for (const auto& s : starts) {
    const Outcome r = run(follower_params(), s[0], s[1]);
    std::printf("start at %5.0f deg, yaw %5.0f deg: within 2 BL after %6.1f s; last 60 s: "
                "max %.3f m, mean %.3f m, depth error max %.3f m\n",
                s[0], s[1], r.first_reach_s, r.max_late_m, r.mean_late_m, r.max_late_depth_m);
    EXPECT_GE(r.first_reach_s, 0.0) << s[0];
    EXPECT_LT(r.max_late_m, 2 * body_length) << s[0];
    EXPECT_LT(r.max_late_depth_m, 0.05) << s[0];
  }
}

TEST(ClosedLoop, InLineApproachAsInSectionFourOne) {
  ControllerParams p = follower_params();
  p.follower.zones.approach_m = 0.5;
  p.follower.approach.target = ApproachTarget::kInLine;
  const Outcome r = run(p, 180, 0);
  std::printf("4.1 in-line approach: within 2 BL after %.1f s; last 60 s max %.3f m\n",
              r.first_reach_s, r.max_late_m);
  EXPECT_LT(r.max_late_m, 0.26);
}

TEST(ClosedLoop, TanhLawSettlesWhereItsThrustMatchesTheLeaders) {
  // Leader caudal 1.2 Hz: 3 tanh(d / 0.6) = 1.2 at d = 0.6 atanh(0.4) = 0.254 m, plus what
  // steering costs; the law has no dead zone, so the follower trails its slot by about that.
  ControllerParams p = follower_params();
  p.follower.law = FollowLaw::kTanh;
  const Outcome r = run(p, 180, 0);
  std::printf("tanh: within 2 BL after %.1f s; last 60 s max %.3f m, mean %.3f m\n",
              r.first_reach_s, r.max_late_m, r.mean_late_m);
  EXPECT_GT(r.mean_late_m, 0.254);
  EXPECT_LT(r.max_late_m, 0.30);
}

}  // namespace
}  // namespace shoal::controller
