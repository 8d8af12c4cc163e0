#include "shoal/sim/engine.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "shoal/frames.h"
#include "shoal/lens.h"
#include "shoal/sim/render_farm.h"
#include "shoal/sim/renderer.h"

namespace shoal::sim {

namespace {

// Slab test: does the segment from `a` to `b` pass through the box (centre c, half sizes h,
// rotated by yaw)? Used for hull occlusion.
bool segment_hits_box(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                      const Eigen::Vector3d& h, double yaw) {
  const Eigen::Matrix3d rt = rot_z(yaw).transpose();
  const Eigen::Vector3d p = rt * (a - c), d = rt * (b - a);
  double t0 = 0.0, t1 = 1.0;
  for (int i = 0; i < 3; ++i) {
    if (std::fabs(d[i]) < 1e-15) {
      if (std::fabs(p[i]) > h[i]) return false;
      continue;
    }
    double ta = (-h[i] - p[i]) / d[i], tb = (h[i] - p[i]) / d[i];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  return true;
}

// The authors' simulator's rules: a random visual range, a blind strip behind, and spheres
// round nearer seen robots' LED1 that hide what lies behind them. Every robot takes part, lit
// or not (a follower hides the leader behind it); only lit robots' LEDs are sent.
void reference_led_rays(const Scenario& s, const std::vector<RobotState>& states,
                        const std::vector<bool>& leds_on, int observer, Rng* rng,
                        std::vector<Eigen::Vector3d>* out) {
  const ReferenceVisibility& v = s.perception.reference;
  const RobotState& o = states[static_cast<size_t>(observer)];
  const size_t n = states.size();
  // Scratch reused across calls: this runs for every follower at every perception stop.
  static thread_local std::vector<int> seen, verified;
  static thread_local std::vector<double> dist;
  static thread_local std::vector<char> visible;
  seen.clear();
  verified.clear();
  dist.assign(n, 0.0);
  visible.assign(n, 0);
  for (size_t r = 0; r < n; ++r) {
    if (static_cast<int>(r) == observer) continue;
    const Eigen::Vector3d rel = states[r].position_m - o.position_m;
    dist[r] = rel.norm();
    const double x = v.falloff_per_m * (dist[r] - v.range_m);
    const double p_seen = x < -5.0 ? 1.0 : x > 5.0 ? 0.0 : 1.0 / (1.0 + std::exp(x));
    if (p_seen < rng->uniform()) continue;  // one draw per robot, drawn for every robot
    const Eigen::Vector2d ahead(std::cos(o.yaw_rad), std::sin(o.yaw_rad));
    const double along = ahead.dot(rel.head<2>());
    const double across = std::fabs(ahead.x() * rel.y() - ahead.y() * rel.x());
    if (along < 0.0 && across < 0.5 * v.blind_width_m) continue;
    seen.push_back(static_cast<int>(r));
  }
  std::stable_sort(seen.begin(), seen.end(), [&](int a, int b) { return dist[a] < dist[b]; });
  for (int r : seen) {
    if (dist[r] == 0.0) continue;
    const Eigen::Vector3d rel = states[r].position_m - o.position_m;
    bool hidden = false;
    for (int k : verified) {
      const Eigen::Vector3d relk = states[k].position_m - o.position_m;
      const double c = std::min(1.0, rel.dot(relk) / (dist[r] * dist[k]));
      if (std::acos(c) < std::atan(v.occluder_radius_m / dist[k])) {
        hidden = true;
        break;
      }
    }
    if (hidden) continue;
    verified.push_back(r);
    visible[static_cast<size_t>(r)] = 1;
  }
  const Eigen::Matrix3d o_rot_t = rot_z(o.yaw_rad).transpose();
  for (size_t r = 0; r < n; ++r) {
    if (!visible[r] || !leds_on[r]) continue;
    const Eigen::Matrix3d l_rot = rot_z(states[r].yaw_rad);
    for (const Eigen::Vector3d& led : s.robot.leds_m) {
      const Eigen::Vector3d d = o_rot_t * (states[r].position_m + l_rot * led - o.position_m);
      out->push_back(d.normalized());
    }
  }
}

}  // namespace

void analytic_led_rays(const Scenario& s, const std::vector<RobotState>& states,
                       const std::vector<bool>& leds_on, int observer,
                       std::vector<Eigen::Vector3d>* out, Rng* rng) {
  out->clear();
  if (s.perception.visibility == Visibility::kReference) {
    if (rng == nullptr) throw std::invalid_argument("analytic_led_rays: reference visibility needs an rng");
    reference_led_rays(s, states, leds_on, observer, rng, out);
    return;
  }
  const BluebotModel& m = s.robot;
  static thread_local std::unique_ptr<FisheyeLens> lens;
  if (!lens || lens->params().width_px != m.lens.width_px ||
      lens->params().height_px != m.lens.height_px) {
    lens = std::make_unique<FisheyeLens>(m.lens);
  }
  const RobotState& o = states[static_cast<size_t>(observer)];
  const Eigen::Matrix3d o_rot = rot_z(o.yaw_rad);
  const Eigen::Vector3d half(0.5 * m.hull_length_m, 0.5 * m.hull_width_m, 0.5 * m.hull_height_m);
  for (size_t r = 0; r < states.size(); ++r) {
    if (static_cast<int>(r) == observer || !leds_on[r]) continue;
    const RobotState& l = states[r];
    const Eigen::Matrix3d l_rot = rot_z(l.yaw_rad);
    for (const Eigen::Vector3d& led : m.leds_m) {
      const Eigen::Vector3d p = l.position_m + l_rot * led;
      bool seen = false;
      Eigen::Vector3d ray_robot = Eigen::Vector3d::Zero();
      for (int cam = 0; cam < 2 && !seen; ++cam) {
        const Eigen::Vector3d cam_pos = o.position_m + o_rot * m.cameras[cam].position_m;
        const Eigen::Vector3d d_robot = o_rot.transpose() * (p - cam_pos);
        const Eigen::Vector3d d_cam = camera_to_robot(m.cameras[cam].azimuth_rad).transpose() * d_robot;
        double u, v;
        if (!lens->ray_to_pixel(d_cam, &u, &v)) continue;
        bool occluded = false;
        // The observer's own hull is behind its lenses; a leader's LEDs stand out of its hull
        // and are seen from every side, as the renderer draws them. Other hulls occlude.
        for (size_t k = 0; k < states.size() && !occluded; ++k) {
          if (static_cast<int>(k) == observer || k == r) continue;
          const RobotState& q = states[k];
          const Eigen::Vector3d c = q.position_m + rot_z(q.yaw_rad) * m.hull_center_m;
          occluded = segment_hits_box(cam_pos, p, c, half, q.yaw_rad);
        }
        if (occluded) continue;
        seen = true;
        ray_robot = d_robot.normalized();
      }
      if (seen) out->push_back(ray_robot);
    }
  }
}

Engine::Engine(const Scenario& s, PerceptionMode perception)
    : s_(s), rendered_(perception == PerceptionMode::kRendered) {
  world_ = std::make_unique<World>(World::from_scenario(s));
  const size_t n = s.robots.size();
  if (rendered_) {
    farm_ = RenderFarm::from_scenario(s);
    images_.resize(2 * n);
    image_tick_.assign(2 * n, -1);
    image_at_.resize(2 * n);
    for (size_t k = 0; k < images_.size(); ++k) {
      images_[k].assign(static_cast<size_t>(farm_->width() * farm_->height()), 0);
      image_at_[k] = images_[k].data();
    }
  }
  rays_.resize(n);
  rays_tick_.assign(n, std::numeric_limits<int64_t>::min());
  leds_.resize(n);
  next_due_us_.assign(n, 0);
  step_us_ = std::max<int64_t>(1, std::llround(world_->params().step_s * 1e6));
  end_us_ = std::llround(s.duration_s * 1e6);
  for (size_t i = 0; i < n; ++i) {
    clock_rng_.emplace_back(derive_seed(s.seed, /*stream=*/3, i));
    visibility_rng_.emplace_back(derive_seed(s.seed, /*stream=*/4, i));
    if (s.perception.random_phase) {
      next_due_us_[i] = std::llround(clock_rng_[i].uniform(0.0, s.perception.period_s) * 1e6);
      next_due_us_[i] -= next_due_us_[i] % step_us_;
    }
  }
  update_leds();
}

Engine::~Engine() = default;

bool Engine::is_follower(int id) const {
  return s_.robots[static_cast<size_t>(id)].role == Role::kFollower;
}

int64_t Engine::next_period_us(int id) {
  double period = s_.perception.period_s;
  if (s_.perception.jitter_frac > 0.0) {
    Rng& rng = clock_rng_[static_cast<size_t>(id)];
    period *= s_.perception.jitter == ClockJitter::kNormal
                  ? 1.0 + s_.perception.jitter_frac * rng.normal()
                  : 1.0 + rng.uniform(-s_.perception.jitter_frac, s_.perception.jitter_frac);
  }
  // Stops fall on the physics grid, so advancing never splits an internal step.
  const int64_t us = std::max<int64_t>(step_us_, std::llround(period * 1e6));
  return us - us % step_us_;
}

bool Engine::next_stop(const std::function<void(int64_t time_us)>& between_steps) {
  if (tick_ >= 0) {
    for (int id : due_) next_due_us_[static_cast<size_t>(id)] += next_period_us(id);
  }
  const int64_t t = *std::min_element(next_due_us_.begin(), next_due_us_.end());
  if (t > end_us_) return false;
  if (t > world_->time_us()) {
    if (!between_steps) {
      world_->advance(static_cast<double>(t - world_->time_us()) * 1e-6);
    } else {
      // One internal step at a time; the world carries any remainder, so the steps are the
      // same as in one call.
      for (int64_t done = world_->time_us(); done < t;) {
        const int64_t chunk = std::min(step_us_, t - done);
        world_->advance(static_cast<double>(chunk) * 1e-6);
        done += chunk;
        between_steps(world_->time_us());
      }
    }
  }
  ++tick_;
  due_.clear();
  for (size_t i = 0; i < next_due_us_.size(); ++i) {
    if (next_due_us_[i] == t) due_.push_back(static_cast<int>(i));
  }
  update_leds();
  scene_valid_ = false;
  return true;
}

void Engine::update_leds() {
  const double t = static_cast<double>(world_->time_us()) * 1e-6;
  for (size_t i = 0; i < s_.robots.size(); ++i) {
    bool on = s_.robots[i].leds_on;
    for (const LedEvent& e : s_.robots[i].led_events) {
      if (e.at_s <= t + 1e-9) on = e.on;
    }
    leds_[i] = on;
  }
}

void Engine::update_scene() {
  if (scene_valid_) return;
  if (farm_) {
    std::vector<RobotPose> poses;
    poses.reserve(s_.robots.size());
    for (int i = 0; i < world_->num_robots(); ++i) {
      const RobotState st = world_->state(i);
      poses.push_back({i, st.position_m, st.yaw_rad, leds_[static_cast<size_t>(i)]});
    }
    farm_->set_scene(poses);
  }
  scene_valid_ = true;
}

double Engine::depth_reading(int id) { return world_->sample_depth(id); }

const uint8_t* Engine::image(int id, int camera) {
  update_scene();
  const size_t k = static_cast<size_t>(2 * id + camera);
  if (image_tick_[k] != tick_) {
    // Every due follower's images not rendered yet at this stop, and this one's.
    render_batch_.clear();
    render_out_.clear();
    auto add = [&](int r) {
      const size_t k0 = static_cast<size_t>(2 * r);
      if (image_tick_[k0] == tick_) return;
      render_batch_.push_back(r);
      uint8_t* out[2] = {images_[k0].data(), images_[k0 + 1].data()};
      if (image_target_ && !image_target_(r, &out[0], &out[1])) {
        out[0] = images_[k0].data();
        out[1] = images_[k0 + 1].data();
      }
      for (size_t c = 0; c < 2; ++c) {
        image_tick_[k0 + c] = tick_;
        image_at_[k0 + c] = out[c];
        render_out_.push_back(out[c]);
      }
    };
    add(id);
    for (int r : due_) {
      if (is_follower(r)) add(r);
    }
    farm_->render(render_batch_, render_out_.data(), batch_done_);
  }
  return image_at_[k];
}

void Engine::on_images(ImagesDone f) {
  images_done_ = std::move(f);
  batch_done_ = nullptr;
  if (!images_done_) return;
  batch_done_ = [this](int index) {
    const size_t r = static_cast<size_t>(render_batch_[static_cast<size_t>(index)]);
    images_done_(static_cast<int>(r), image_at_[2 * r], image_at_[2 * r + 1]);
  };
}

Renderer* Engine::renderer() {
  if (!farm_) return nullptr;
  update_scene();
  return &farm_->local();
}

const std::vector<Eigen::Vector3d>& Engine::led_rays(int id) {
  // Once per tick, as the images: the reference visibility draws random numbers, and every
  // reader of this tick's rays (the log, the bus, the in-process vision) must see the same ones.
  const size_t k = static_cast<size_t>(id);
  if (rays_tick_[k] == tick_) return rays_[k];
  rays_tick_[k] = tick_;
  std::vector<RobotState> states;
  states.reserve(s_.robots.size());
  for (int i = 0; i < world_->num_robots(); ++i) states.push_back(world_->state(i));
  analytic_led_rays(s_, states, leds_, id, &rays_[static_cast<size_t>(id)],
                    &visibility_rng_[static_cast<size_t>(id)]);
  return rays_[static_cast<size_t>(id)];
}

int Engine::image_width() const { return farm_ ? farm_->width() : s_.robot.lens.width_px; }
int Engine::image_height() const {
  return farm_ ? farm_->height() : s_.robot.lens.height_px;
}

void Engine::fill_truth(truth_t* out) const {
  out->utime = world_->time_us();
  out->tick = tick_;
  out->num_robots = world_->num_robots();
  out->robots.resize(static_cast<size_t>(out->num_robots));
  for (int i = 0; i < out->num_robots; ++i) {
    const RobotState st = world_->state(i);
    robot_truth_t& r = out->robots[static_cast<size_t>(i)];
    r.id = i;
    for (int k = 0; k < 3; ++k) {
      r.position[k] = st.position_m[k];
      r.velocity[k] = st.velocity_mps[k];
    }
    r.yaw = st.yaw_rad;
    r.yaw_rate = st.yaw_rate_rps;
    r.leds_on = leds_[static_cast<size_t>(i)];
  }
}

}  // namespace shoal::sim
