// The renderer: LED blobs land on the lens model's projection, the blind cone and other hulls
// hide LEDs, the surface mirrors them beyond the critical angle, the background brightness is
// the closed-form fade of the surface it shows, and identical scenes give identical bytes.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <new>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "shoal/frames.h"
#include "shoal/lens.h"
#include "shoal/sim/render_cube.h"
#include "shoal/sim/render_farm.h"
#include "shoal/sim/renderer.h"

// Counts heap allocations, to show that a frame allocates nothing.
static std::atomic<long> g_allocations{0};
void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
// Every form that frees through the replaced delete must allocate through malloc too: Mesa's
// LLVM allocates with the nothrow and array forms and frees with the plain ones.
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(n == 0 ? 1 : n);
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept { return operator new(n, t); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }

namespace shoal::sim {
namespace {

constexpr int kThreshold = 40;  // the vision's threshold (BLUEBOT.md)

BluebotModel model() { return load_bluebot_file(SHOAL_SOURCE_DIR "/config/bluebot.yaml"); }

// All three LEDs at LED1: one blob per robot, so a centroid measures one LED.
BluebotModel single_led_model() {
  BluebotModel m = model();
  m.leds_m = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  return m;
}

TankSpec deep_tank() {
  TankSpec t;
  t.type = "cylinder";
  t.diameter_m = 8.0;
  t.depth_m = 5.0;
  return t;
}

// Camera position and camera-from-world rotation of robot pose `r`, camera `cam`.
void camera_pose(const BluebotModel& m, const RobotPose& r, int cam, Eigen::Vector3d* pos,
                 Eigen::Matrix3d* cam_from_world) {
  *pos = r.position_m + rot_z(r.yaw_rad) * m.cameras[cam].position_m;
  *cam_from_world = (rot_z(r.yaw_rad) * camera_to_robot(m.cameras[cam].azimuth_rad)).transpose();
}

struct Blob {
  bool found = false;
  double u = 0, v = 0;
  int pixels = 0;
};

// Intensity-weighted centroid of the pixels above threshold within `radius` of (u0, v0).
Blob blob_near(const std::vector<uint8_t>& img, int w, int h, double u0, double v0, int radius) {
  Blob b;
  double su = 0, sv = 0, s = 0;
  for (int v = std::max(0, static_cast<int>(v0) - radius);
       v <= std::min(h - 1, static_cast<int>(v0) + radius); ++v) {
    for (int u = std::max(0, static_cast<int>(u0) - radius);
         u <= std::min(w - 1, static_cast<int>(u0) + radius); ++u) {
      const int value = img[v * w + u];
      if (value <= kThreshold) continue;
      su += value * u;
      sv += value * v;
      s += value;
      b.pixels++;
    }
  }
  if (s > 0) b = {true, su / s, sv / s, b.pixels};
  return b;
}

// The renderer writes raw frames, as the cameras deliver them (turned by 180 degrees,
// image_t.lcm); the lens model is of the upright view. Checks against the lens model render
// the frame and turn it back: a 180-degree turn of a row-major image reverses its pixels.
void render_upright(Renderer& r, int robot_id, int camera, std::vector<uint8_t>* img) {
  r.render(robot_id, camera, img->data());
  std::reverse(img->begin(), img->end());
}

int max_pixel(const std::vector<uint8_t>& img) {
  int m = 0;
  for (uint8_t v : img) m = std::max<int>(m, v);
  return m;
}

TEST(Render, LedBlobCentroidIsTheLensProjectionAcrossTheFieldOfView) {
  const BluebotModel m = single_led_model();
  RenderParams p;
  p.reflection_factor = 0.0;  // only the direct blob
  Renderer r(m, deep_tank(), p, 1);
  const FisheyeLens lens(m.lens);
  const RobotPose observer{0, Eigen::Vector3d(0.1, -0.2, 2.5), 0.3, false};
  std::vector<uint8_t> img(r.width() * r.height());
  double worst = 0.0, sum = 0.0;
  int count = 0;
  for (int cam = 0; cam < 2; ++cam) {
    Eigen::Vector3d c;
    Eigen::Matrix3d cw;
    camera_pose(m, observer, cam, &c, &cw);
    for (double off_deg : {0.0, 20.0, 40.0, 60.0, 75.0, 88.0}) {
      for (double roll_deg = 0.0; roll_deg < 360.0; roll_deg += (off_deg == 0.0 ? 360.0 : 45.0)) {
        for (double range : {0.2, 0.5, 1.0, 2.0}) {
          const double off = deg2rad(off_deg), roll = deg2rad(roll_deg);
          const Eigen::Vector3d dir_cam(std::sin(off) * std::cos(roll),
                                        std::sin(off) * std::sin(roll), std::cos(off));
          const Eigen::Vector3d led = c + range * (cw.transpose() * dir_cam);
          r.set_scene({observer, {1, led, 1.0, true}});
          render_upright(r, 0, cam, &img);
          double u0, v0;
          ASSERT_TRUE(lens.ray_to_pixel(cw * (led - c), &u0, &v0));
          const Blob b = blob_near(img, r.width(), r.height(), u0, v0, 6);
          ASSERT_TRUE(b.found) << "off " << off_deg << " roll " << roll_deg << " range " << range;
          const double err = std::hypot(b.u - u0, b.v - v0);
          EXPECT_LT(err, 1.0) << "off " << off_deg << " roll " << roll_deg << " range " << range;
          worst = std::max(worst, err);
          sum += err;
          ++count;
        }
      }
    }
  }
  std::printf("LED centroid error over %d placements: mean %.3f px, max %.3f px\n", count,
              sum / count, worst);
}

TEST(Render, LedInTheBlindConeMakesNoBlob) {
  const BluebotModel m = single_led_model();
  Renderer r(m, deep_tank(), RenderParams{}, 1);
  std::vector<uint8_t> img(r.width() * r.height());
  const RobotPose observer{0, Eigen::Vector3d(0, 0, 2.5), 0.0, false};
  // Straight behind (azimuth 180 degrees: 100 degrees off both optical axes), then beside.
  r.set_scene({observer, {1, Eigen::Vector3d(-0.5, 0, 2.5), 0.0, true}});
  for (int cam = 0; cam < 2; ++cam) {
    r.render(0, cam, img.data());
    EXPECT_LE(max_pixel(img), kThreshold) << "camera " << cam;
  }
  r.set_scene({observer, {1, Eigen::Vector3d(0, 0.5, 2.5), 0.0, true}});
  r.render(0, 1, img.data());
  EXPECT_EQ(max_pixel(img), 255);
}

TEST(Render, LedBehindAnotherHullMakesNoBlob) {
  const BluebotModel m = single_led_model();
  RenderParams p;
  p.reflection_factor = 0.0;
  Renderer r(m, deep_tank(), p, 1);
  std::vector<uint8_t> img(r.width() * r.height());
  const RobotPose observer{0, Eigen::Vector3d(0, 0, 2.5), 0.0, false};
  const RobotPose leader{1, Eigen::Vector3d(0, 1.0, 2.5), 0.0, true};
  // A third robot whose hull centre sits on the line of sight, halfway.
  const RobotPose blocker{2, Eigen::Vector3d(0, 0.5, 2.5) - m.hull_center_m, 0.0, false};
  r.set_scene({observer, leader});
  r.render(0, 1, img.data());
  EXPECT_EQ(max_pixel(img), 255);
  r.set_scene({observer, leader, blocker});
  r.render(0, 1, img.data());
  EXPECT_LE(max_pixel(img), kThreshold);
}

TEST(Render, SurfaceReflectionAppearsWhereTheMirrorPutsIt) {
  const BluebotModel m = single_led_model();
  Renderer r(m, deep_tank(), RenderParams{}, 1);
  const FisheyeLens lens(m.lens);
  std::vector<uint8_t> img(r.width() * r.height());
  const RobotPose observer{0, Eigen::Vector3d(0, 0, 0.3), 0.0, false};
  Eigen::Vector3d c;
  Eigen::Matrix3d cw;
  camera_pose(m, observer, 1, &c, &cw);

  // 1 m to the side at the same depth: the mirror image is 59 degrees from the vertical, beyond
  // the critical angle (48.6 degrees): a dimmer blob above the LED.
  const Eigen::Vector3d led(0, 1.0, 0.3);
  r.set_scene({observer, {1, led, 0.0, true}});
  render_upright(r, 0, 1, &img);
  double u, v, um, vm;
  ASSERT_TRUE(lens.ray_to_pixel(cw * (led - c), &u, &v));
  ASSERT_TRUE(lens.ray_to_pixel(cw * (Eigen::Vector3d(led.x(), led.y(), -led.z()) - c), &um, &vm));
  ASSERT_LT(vm, v - 10.0);  // above the LED in the image
  const Blob direct = blob_near(img, r.width(), r.height(), u, v, 5);
  const Blob mirror = blob_near(img, r.width(), r.height(), um, vm, 5);
  ASSERT_TRUE(direct.found);
  ASSERT_TRUE(mirror.found);
  EXPECT_LT(std::hypot(mirror.u - um, mirror.v - vm), 1.0);
  EXPECT_LT(mirror.pixels, direct.pixels);  // dimmer: a smaller blob above threshold
  std::printf("reflection centroid error %.3f px (%d pixels; direct blob %d pixels)\n",
              std::hypot(mirror.u - um, mirror.v - vm), mirror.pixels, direct.pixels);

  // 0.3 m to the side: the mirror image is 27 degrees from the vertical, inside Snell's window,
  // where the surface transmits: no reflection.
  const Eigen::Vector3d near_led(0, 0.3, 0.3);
  r.set_scene({observer, {1, near_led, 0.0, true}});
  render_upright(r, 0, 1, &img);
  ASSERT_TRUE(lens.ray_to_pixel(cw * (Eigen::Vector3d(0, 0.3, -0.3) - c), &um, &vm));
  EXPECT_FALSE(blob_near(img, r.width(), r.height(), um, vm, 5).found);
}

// Brightness where a ray from the camera meets a surface at `dist` metres (the shader's fade).
int faded(const RenderParams& p, double level, double dist) {
  return static_cast<int>(
      std::lround(p.water_level + (level - p.water_level) * std::exp(-dist / p.visibility_m)));
}

TEST(Render, BackgroundShowsFloorWallHullAndSnellsWindow) {
  const BluebotModel m = model();
  TankSpec box;
  box.type = "box";
  box.length_m = 2.2;
  box.width_m = 1.4;
  box.depth_m = 2.4;
  RenderParams p;
  Renderer r(m, box, p, 1);
  const FisheyeLens lens(m.lens);
  std::vector<uint8_t> img(r.width() * r.height());
  // Right camera (azimuth +80 degrees) turned to look along world +x, 0.3 m deep at the centre.
  const RobotPose observer{0, Eigen::Vector3d(0, 0, 0.3), -m.cameras[1].azimuth_rad, false};
  r.set_scene({observer});
  render_upright(r, 0, 1, &img);
  auto at = [&](const Eigen::Vector3d& ray_cam) {
    double u, v;
    EXPECT_TRUE(lens.ray_to_pixel(ray_cam, &u, &v));
    return static_cast<int>(img[std::lround(v) * r.width() + std::lround(u)]);
  };
  // Camera frame: z forward (world +x), x right (world +y), y down (world +z).
  EXPECT_NEAR(at({0, 0, 1}), faded(p, p.wall_level, 1.1), 1);     // end wall, 1.1 m ahead
  // Straight down passes through the observer's own hull, which never hides its own view.
  EXPECT_NEAR(at({0, 1, 0}), faded(p, p.floor_level, 2.1), 1);    // floor, 2.1 m below
  EXPECT_NEAR(at({0, -1, 0}), faded(p, p.window_level, 0.3), 1);  // straight up: Snell's window
  // 60 degrees from the vertical, beyond the critical angle: the ray meets the surface 0.52 m
  // ahead and the mirror shows the end wall, 1.1 / sin(60 degrees) away along the folded ray.
  const Eigen::Vector3d up60(0, -std::cos(deg2rad(60)), std::sin(deg2rad(60)));
  EXPECT_NEAR(at(up60), faded(p, p.wall_level, 1.1 / std::sin(deg2rad(60))), 1);
  // 40 degrees from the vertical, inside the window.
  const Eigen::Vector3d up40(0, -std::cos(deg2rad(40)), std::sin(deg2rad(40)));
  EXPECT_NEAR(at(up40), faded(p, p.window_level, 0.3 / std::cos(deg2rad(40))), 1);
  // Another robot's hull 0.3 m ahead (its centre on the axis) hides the wall.
  const RobotPose blocker{1, Eigen::Vector3d(0.3, 0, 0.3) - m.hull_center_m, 0.0, false};
  r.set_scene({observer, blocker});
  render_upright(r, 0, 1, &img);
  EXPECT_NEAR(at({0, 0, 1}), faded(p, p.hull_level, 0.3 - 0.5 * m.hull_length_m), 1);
}

// A hull is the ellipsoid itself, not a tessellation of it: every pixel shows a hull exactly
// where the ray of the texel it samples meets another robot's ellipsoid (or, above the surface
// and outside Snell's window, the ellipsoid's mirror image), computed here in closed form in
// double precision. Only texels whose centre grazes a silhouette may disagree (single-precision
// rounding in the shader: 1 of 2544 hull pixels here). An inscribed 120-triangle ellipsoid would
// miss a few per cent of them along every silhouette.
TEST(Render, HullsAreTheExactEllipsoid) {
  const BluebotModel m = model();
  RenderParams p;
  p.water_level = p.wall_level = p.floor_level = p.window_level = 0.0;
  p.hull_level = 200.0;
  p.visibility_m = 1e6;  // no fade: a hull is 200, anything else 0
  Renderer r(m, TankSpec{}, p, 1);
  const FisheyeLens lens(m.lens);
  const CubeLayout cube = build_cube_layout(
      lens, p.face_px, {camera_to_robot(m.cameras[0].azimuth_rad),
                        camera_to_robot(m.cameras[1].azimuth_rad)});
  ASSERT_EQ(m.cameras[0].position_m, m.cameras[1].position_m);  // one cube for both cameras
  const Eigen::Vector3d half(0.5 * m.hull_length_m, 0.5 * m.hull_width_m, 0.5 * m.hull_height_m);
  const double cos_critical = std::sqrt(1.0 - 1.0 / (p.refractive_index * p.refractive_index));
  Rng rng(5);
  std::vector<uint8_t> img(static_cast<size_t>(r.width() * r.height()));
  int hull_pixels = 0, differ = 0;
  for (int frame = 0; frame < 4; ++frame) {
    std::vector<RobotPose> scene{{0, Eigen::Vector3d(0.3, -0.2, 0.6), rng.uniform(-kPi, kPi), false}};
    for (int i = 1; i <= 8; ++i) {  // neighbours 0.3 to 1.2 m away, some near the surface
      const double a = rng.uniform(-kPi, kPi), d = rng.uniform(0.3, 1.2);
      scene.push_back({i,
                       scene[0].position_m + Eigen::Vector3d(d * std::cos(a), d * std::sin(a),
                                                             rng.uniform(-0.5, 0.3)),
                       rng.uniform(-kPi, kPi), false});
    }
    r.set_scene(scene);
    const Eigen::Matrix3d rot = rot_z(scene[0].yaw_rad);
    const Eigen::Vector3d cam = scene[0].position_m + rot * m.cameras[0].position_m;
    // Nearest positive hit of the ray cam + t d with robot j's ellipsoid (mirrored: its image
    // in the surface), or infinity.
    auto hit = [&](const Eigen::Vector3d& d, const RobotPose& rp, bool mirrored) {
      const Eigen::Matrix3d R = rot_z(rp.yaw_rad);
      Eigen::Vector3d c = rp.position_m + R * m.hull_center_m;
      if (mirrored) c.z() = -c.z();
      const Eigen::Vector3d o = (R.transpose() * (cam - c)).cwiseQuotient(half);
      const Eigen::Vector3d v = (R.transpose() * d).cwiseQuotient(half);
      const double qa = v.squaredNorm(), qb = o.dot(v), qc = o.squaredNorm() - 1.0;
      const double disc = qb * qb - qa * qc;
      if (disc <= 0.0) return std::numeric_limits<double>::infinity();
      const double t = (-qb - std::sqrt(disc)) / qa;
      return t > 0.0 ? t : std::numeric_limits<double>::infinity();
    };
    for (int camera = 0; camera < 2; ++camera) {
      render_upright(r, 0, camera, &img);
      const int n = cube.image_width * cube.image_height;
      for (int k = 0; k < n; ++k) {
        const int32_t texel = cube.lut[static_cast<size_t>(camera * n + k)].index;
        if (texel < 0) continue;
        const int x = texel % cube.atlas_width, y = texel / cube.atlas_width;
        Eigen::Vector3d d = Eigen::Vector3d::Zero();
        for (const CubeFace& f : cube.faces) {
          if (x < f.x0 || x >= f.x0 + f.w || y < f.y0 || y >= f.y0 + f.h) continue;
          d = rot * (f.f + (f.a0 + (x - f.x0 + 0.5) * f.step) * f.r +
                     (f.b0 + (y - f.y0 + 0.5) * f.step) * f.u).normalized();
        }
        ASSERT_GT(d.norm(), 0.5);
        bool want = false;
        for (size_t j = 1; j < scene.size(); ++j) {
          if (std::isfinite(hit(d, scene[j], false))) want = true;
          // A mirror image is met above the surface, outside the window (inside it shows the
          // room, level 0 here).
          const double tm = hit(d, scene[j], true);
          if (std::isfinite(tm) && (cam + tm * d).z() < 0.0 && !(-d.z() > cos_critical)) {
            want = true;
          }
        }
        const bool got = img[static_cast<size_t>(k)] >= 100;
        hull_pixels += want;
        differ += want != got;
      }
    }
  }
  EXPECT_GT(hull_pixels, 2000);
  EXPECT_LE(differ, hull_pixels / 200) << differ << " of " << hull_pixels << " hull pixels";
}

TEST(Render, LampsShowOnlyThroughSnellsWindow) {
  const BluebotModel m = model();
  RenderParams p;
  p.lamps.push_back({Eigen::Vector3d(0, 0, -1.5), 0.15, 600});  // above the robot
  p.lamps.push_back({Eigen::Vector3d(1.5, 0, -0.3), 0.25, 600});  // low: 1.7 to 21 degrees up
  Renderer r(m, deep_tank(), p, 1);
  const FisheyeLens lens(m.lens);
  std::vector<uint8_t> img(r.width() * r.height());
  r.set_scene({{0, Eigen::Vector3d(0, 0, 0.5), 0.0, false}});
  render_upright(r, 0, 1, &img);
  double u, v;
  ASSERT_TRUE(lens.ray_to_pixel({0, -1, 0}, &u, &v));
  EXPECT_EQ(img[std::lround(v) * r.width() + std::lround(u)], 255);
  // Every lamp pixel looks up within the critical angle (plus the resampling's footprint); the
  // low lamp shows at the window's rim, not near the horizon.
  const double critical = std::asin(1.0 / p.refractive_index);
  int bright = 0;
  double widest = 0.0;
  for (int row = 0; row < r.height(); ++row) {
    for (int col = 0; col < r.width(); ++col) {
      if (img[row * r.width() + col] <= kThreshold) continue;
      Eigen::Vector3d ray;
      lens.pixel_to_ray(col, row, &ray);
      widest = std::max(widest, std::acos(-ray.y()));
      ++bright;
    }
  }
  EXPECT_GT(bright, 20);
  EXPECT_GT(widest, critical - deg2rad(3.0));  // the low lamp, at the rim
  EXPECT_LT(widest, critical + deg2rad(2.0));
}

std::vector<RobotPose> hexagon_scene() {
  std::vector<RobotPose> s{{0, Eigen::Vector3d(0.6, -1.3, 0.3), 0.0, true}};
  for (int i = 0; i < 6; ++i) {
    const double a = deg2rad(60.0 * i);
    s.push_back({i + 1, Eigen::Vector3d(0.6 + 0.5 * std::cos(a), -1.3 + 0.5 * std::sin(a),
                                        0.3 + 0.05 * i),
                 a + 1.0, false});
  }
  return s;
}

TEST(Render, IdenticalScenesRenderIdenticalBytes) {
  const BluebotModel m = model();
  RenderParams p;
  p.noise_std = 2.0;
  p.lamps.push_back({Eigen::Vector3d(0, 0, -1.0), 0.2, 400});
  TankSpec t;  // the large cylindrical tank
  Renderer a(m, t, p, 42);
  Renderer b(m, t, p, 42);
  const std::vector<RobotPose> scene = hexagon_scene();
  a.set_scene(scene);
  b.set_scene(scene);
  std::vector<uint8_t> ia(a.width() * a.height()), ib(ia.size()), again(ia.size());
  for (const RobotPose& rp : scene) {
    for (int cam = 0; cam < 2; ++cam) {
      a.render(rp.id, cam, ia.data());
      b.render(rp.id, cam, ib.data());
      EXPECT_EQ(ia, ib) << "robot " << rp.id << " camera " << cam;
    }
  }
  // The noise is fresh each frame: the same scene again differs, by about noise_std.
  a.render(1, 0, again.data());
  b.render(1, 0, ib.data());
  EXPECT_EQ(again, ib);
  a.render(1, 0, ia.data());
  const FisheyeLens lens(m.lens);
  double sq = 0;
  int n = 0;
  for (size_t k = 0; k < ia.size(); ++k) {
    Eigen::Vector3d ray;
    const size_t up = ia.size() - 1 - k;  // raw pixel k shows upright pixel `up`
    const bool inside = lens.pixel_to_ray(static_cast<double>(up % a.width()),
                                          static_cast<double>(up / a.width()), &ray);
    if (!inside || ia[k] == 255 || again[k] == 255) continue;
    const double d = static_cast<double>(ia[k]) - again[k];
    sq += d * d;
    ++n;
  }
  EXPECT_NEAR(std::sqrt(sq / n / 2.0), p.noise_std, 0.3);
}

// A farm renders each robot whole on one of its threads, the noise numbered per camera: any
// thread count gives the bytes of one Renderer rendering every robot in turn, with noise and
// lamps on, in both tank shapes, over moving frames.
TEST(Render, ThreadCountDoesNotChangeABit) {
  const BluebotModel m = model();
  RenderParams p;
  p.noise_std = 2.0;
  p.lamps.push_back({Eigen::Vector3d(0, 0, -1.0), 0.2, 400});
  TankSpec box;
  box.type = "box";
  box.length_m = 4.0;  // holds the hexagon, which sits at (0.6, -1.3)
  box.width_m = 3.5;
  box.depth_m = 1.0;
  for (const TankSpec& t : {TankSpec{}, box}) {
    RenderParams p1 = p, p2 = p, p3 = p;
    p1.threads = 1;
    p2.threads = 2;
    p3.threads = 3;
    Renderer alone(m, t, p, 7);
    RenderFarm a(m, t, p1, 7), b(m, t, p2, 7), c(m, t, p3, 7);
    EXPECT_EQ(b.params().threads, 2);
    std::vector<RobotPose> scene = hexagon_scene();
    const size_t n = static_cast<size_t>(alone.width() * alone.height());
    std::vector<int> ids;
    for (const RobotPose& rp : scene) ids.push_back(rp.id);
    std::vector<std::vector<uint8_t>> want(2 * scene.size()), ia = want, ib = want, ic = want;
    auto pointers = [&](std::vector<std::vector<uint8_t>>& v) {
      std::vector<uint8_t*> out;
      for (auto& img : v) {
        img.assign(n, 0);
        out.push_back(img.data());
      }
      return out;
    };
    std::vector<uint8_t*> pa = pointers(ia), pb = pointers(ib), pc = pointers(ic);
    for (auto& img : want) img.assign(n, 0);
    for (int frame = 0; frame < 3; ++frame) {
      for (RobotPose& rp : scene) rp.position_m.x() += 0.01;
      alone.set_scene(scene);
      for (size_t i = 0; i < scene.size(); ++i) {
        alone.render(scene[i].id, 1, want[2 * i + 1].data());
        alone.render(scene[i].id, 0, want[2 * i].data());
      }
      for (RenderFarm* f : {&a, &b, &c}) f->set_scene(scene);
      a.render(ids, pa.data());
      b.render(ids, pb.data());
      c.render(ids, pc.data());
      for (size_t k = 0; k < want.size(); ++k) {
        ASSERT_EQ(want[k], ia[k]) << t.type << " frame " << frame << " image " << k;
        ASSERT_EQ(want[k], ib[k]) << t.type << " frame " << frame << " image " << k;
        ASSERT_EQ(want[k], ic[k]) << t.type << " frame " << frame << " image " << k;
      }
    }
    EXPECT_EQ(c.stats().images, 3 * 2 * scene.size());
    // A robot that is not in the scene is named, whichever thread met it.
    std::vector<int> bad = {ids[0], 99, ids[1]};
    std::vector<uint8_t*> out(6, pc[0]);
    EXPECT_THROW(c.render(bad, out.data()), std::invalid_argument);
  }
  EXPECT_THROW(load_render_params(ConfigNode::load_string("threads: 0\n", "r.yaml")),
               ConfigError);
  EXPECT_EQ(load_render_params(ConfigNode::load_string("threads: 1\n", "r.yaml")).threads, 1);
}

// A renderer's OpenGL objects live in its thread's context: another thread cannot use it.
TEST(Render, ARendererRefusesAnotherThread) {
  Renderer r(model(), TankSpec{}, RenderParams{}, 1);
  r.set_scene(hexagon_scene());
  std::vector<uint8_t> img(static_cast<size_t>(r.width() * r.height()));
  bool refused = false;
  std::thread other([&] {
    try {
      r.render(1, 0, img.data());
    } catch (const std::logic_error&) {
      refused = true;
    }
  });
  other.join();
  EXPECT_TRUE(refused);
  r.render(1, 0, img.data());  // its own thread still can
}

// A swarm of 50: a leader and 49 followers on three rings round it (config/scenarios/
// swarm_50.yaml's slots), jittered in position, depth and heading by `rng`, some of them just
// under the surface (their mirror images next to them) and a few touching their neighbours.
std::vector<RobotPose> swarm_scene(Rng& rng) {
  std::vector<RobotPose> s{{0, Eigen::Vector3d(0.6, -0.3, 0.5), 0.0, true}};
  const struct { double radius_m; int slots; } rings[] = {{0.4, 8}, {0.8, 16}, {1.2, 25}};
  for (const auto& ring : rings) {
    for (int k = 0; k < ring.slots; ++k) {
      const double a = 2.0 * kPi * k / ring.slots + rng.uniform(-0.1, 0.1);
      const double r = ring.radius_m + rng.uniform(-0.05, 0.05);
      const int id = static_cast<int>(s.size());
      const double depth = id % 7 == 0 ? rng.uniform(0.0, 0.05) : rng.uniform(0.1, 1.5);
      s.push_back({id, Eigen::Vector3d(0.6 + r * std::cos(a), -0.3 + r * std::sin(a), depth),
                   rng.uniform(-kPi, kPi), id % 10 == 0});
    }
  }
  return s;
}

// The culling rule (RenderParams::cull) is exact: a hull is left out of a cube face only when
// it cannot put a fragment into it (its bounding sphere is outside the face's frustum) or when
// every texel it would cover shows Snell's window all the same (a mirror hull wholly inside the
// critical cone), and the quad it is drawn as covers every ray that meets it, as its box does.
// So every camera of every robot of a 50-robot swarm gives the same bytes with the rule as when
// every hull is drawn as its box into every face, in both tank shapes, over moving frames, with
// noise and lamps: not one pixel differs. (A quad 5 % too small fails here.)
TEST(Render, CullingChangesNoPixel) {
  const BluebotModel m = model();
  RenderParams on;
  on.noise_std = 2.0;
  on.lamps.push_back({Eigen::Vector3d(0.5, -0.3, -1.0), 0.2, 400});
  RenderParams off = on;
  off.cull = false;
  TankSpec box;
  box.type = "box";
  box.length_m = 4.0;
  box.width_m = 3.5;
  box.depth_m = 2.0;
  Rng rng(17);
  int images = 0;
  for (const TankSpec& t : {TankSpec{}, box}) {
    Renderer a(m, t, on, 3), b(m, t, off, 3);
    // With the rule most hulls are quads, a few boxes (a camera next to a hull); without, boxes.
    auto proxies_are_checked = [&] {
      EXPECT_GT(a.stats().quads, 20 * a.stats().boxes) << t.type;
      EXPECT_GT(a.stats().boxes, 0u) << t.type;
      EXPECT_EQ(b.stats().quads, 0u) << t.type;
      EXPECT_GT(b.stats().boxes, a.stats().quads + a.stats().boxes) << t.type;
    };
    std::vector<uint8_t> ia(a.width() * a.height()), ib(ia.size());
    for (int frame = 0; frame < 2; ++frame) {
      std::vector<RobotPose> scene = swarm_scene(rng);
      // And one more whose hull all but touches robot 1's cameras (1 mm off, beside them):
      // too near for a quad, so drawn as its box.
      const RobotPose& r1 = scene[1];
      const Eigen::Vector3d cam1 = r1.position_m + rot_z(r1.yaw_rad) * m.cameras[0].position_m;
      scene.push_back({50, cam1 + Eigen::Vector3d(0.0, 0.5 * m.hull_width_m + 0.001, 0.0) -
                               m.hull_center_m,
                       0.0, true});
      a.set_scene(scene);
      b.set_scene(scene);
      for (const RobotPose& rp : scene) {
        for (int cam = 0; cam < 2; ++cam) {
          a.render(rp.id, cam, ia.data());
          b.render(rp.id, cam, ib.data());
          int differ = 0;
          for (size_t k = 0; k < ia.size(); ++k) differ += ia[k] != ib[k];
          ASSERT_EQ(differ, 0) << t.type << " frame " << frame << " robot " << rp.id << " cam "
                               << cam;
          ++images;
        }
      }
    }
    proxies_are_checked();
  }
  EXPECT_EQ(images, 2 * 2 * 51 * 2);  // tanks, frames, robots, cameras
  EXPECT_FALSE(load_render_params(ConfigNode::load_string("cull: false\n", "r.yaml")).cull);
  EXPECT_TRUE(load_render_params(ConfigNode::load_string("face_px: 64\n", "r.yaml")).cull);
}

TEST(Render, CamerasShareTheRobotsCubeOnlyWithinAScene) {
  Renderer r(model(), TankSpec{}, RenderParams{}, 1);
  std::vector<RobotPose> scene = hexagon_scene();
  std::vector<uint8_t> both(r.width() * r.height()), alone(both.size()), moved(both.size());
  r.set_scene(scene);
  r.render(2, 1, both.data());
  r.render(2, 0, both.data());  // from the cube camera 1 rendered
  r.set_scene(scene);
  r.render(2, 0, alone.data());  // a fresh cube
  EXPECT_EQ(both, alone);
  scene[2].yaw_rad += 0.5;
  r.set_scene(scene);
  r.render(2, 0, moved.data());  // the new scene's cube, not the cached one
  EXPECT_NE(moved, alone);
}

TEST(Render, CamerasApartEachSeeTheLedFromTheirOwnCentre) {
  BluebotModel m = single_led_model();
  m.cameras[0].position_m = Eigen::Vector3d(0.0, -0.02, 0.0);
  m.cameras[1].position_m = Eigen::Vector3d(0.0, 0.02, 0.0);
  RenderParams p;
  p.reflection_factor = 0.0;
  Renderer r(m, deep_tank(), p, 1);
  const FisheyeLens lens(m.lens);
  const RobotPose observer{0, Eigen::Vector3d(0.1, -0.2, 2.5), 0.3, false};
  std::vector<uint8_t> img(r.width() * r.height());
  for (int cam = 0; cam < 2; ++cam) {
    Eigen::Vector3d c;
    Eigen::Matrix3d cw;
    camera_pose(m, observer, cam, &c, &cw);
    const Eigen::Vector3d led = c + 0.2 * (cw.transpose() * Eigen::Vector3d(0.5, 0.0, 0.866));
    r.set_scene({observer, {1, led, 1.0, true}});
    render_upright(r, 0, cam, &img);
    double u0, v0;
    ASSERT_TRUE(lens.ray_to_pixel(cw * (led - c), &u0, &v0));
    const Blob b = blob_near(img, r.width(), r.height(), u0, v0, 6);
    ASSERT_TRUE(b.found) << "camera " << cam;
    EXPECT_LT(std::hypot(b.u - u0, b.v - v0), 1.0) << "camera " << cam;
  }
}

TEST(Render, AFrameAllocatesNothing) {
  const BluebotModel m = model();
  Renderer r(m, TankSpec{}, RenderParams{}, 1);
  std::vector<RobotPose> scene = hexagon_scene();
  std::vector<uint8_t> img(r.width() * r.height());
  r.set_scene(scene);
  r.render(0, 0, img.data());
  const long before = g_allocations.load();
  for (int i = 0; i < 5; ++i) {
    scene[0].position_m.x() += 0.01;
    r.set_scene(scene);
    for (const RobotPose& rp : scene) r.render(rp.id, i % 2, img.data());
  }
  EXPECT_EQ(g_allocations.load(), before);
}

// Writes the hexagon scene's images; set SHOAL_SNAPSHOT_DIR to keep them for a look (with a
// lamp above the leader) and SHOAL_SNAPSHOT_EXPOSURE to brighten the dim tank.
TEST(Render, SnapshotsWriteOnePngPerCamera) {
  const char* keep = std::getenv("SHOAL_SNAPSHOT_DIR");
  const std::string dir = keep ? keep : ::testing::TempDir() + "/shoal-render-snap";
  RenderParams p;
  if (keep) p.lamps.push_back({Eigen::Vector3d(0.6, -1.3, -1.2), 0.15, 600});
  if (const char* e = std::getenv("SHOAL_SNAPSHOT_EXPOSURE")) p.exposure = std::atof(e);
  Renderer r(model(), TankSpec{}, p, 1);
  const std::vector<RobotPose> scene = hexagon_scene();
  write_snapshots(r, scene, dir);
  for (const RobotPose& rp : scene) {
    for (const char* side : {"_left.png", "_right.png"}) {
      const std::string path = dir + "/R" + std::to_string(rp.id) + side;
      // Read back by an independent decoder: the very bytes the renderer makes.
      const cv::Mat png = cv::imread(path, cv::IMREAD_UNCHANGED);
      ASSERT_FALSE(png.empty()) << path;
      ASSERT_EQ(png.type(), CV_8UC1) << path;
      ASSERT_EQ(png.cols, r.width());
      ASSERT_EQ(png.rows, r.height());
      std::vector<uint8_t> direct(static_cast<size_t>(r.width()) * r.height());
      r.render(rp.id, side[1] == 'l' ? 0 : 1, direct.data());
      EXPECT_TRUE(std::equal(direct.begin(), direct.end(), png.data)) << path;
    }
  }
  EXPECT_THROW(write_snapshots(r, scene, "/proc/shoal-no-such-dir"), std::runtime_error);
}

TEST(Render, UnknownRobotOrCameraIsNamed) {
  Renderer r(model(), TankSpec{}, RenderParams{}, 1);
  std::vector<uint8_t> img(r.width() * r.height());
  r.set_scene({{0, Eigen::Vector3d(0, 0, 0.5), 0.0, true}});
  EXPECT_THROW(r.render(3, 0, img.data()), std::invalid_argument);
  EXPECT_THROW(r.render(0, 2, img.data()), std::invalid_argument);
  EXPECT_NE(r.gl_renderer().find("llvmpipe"), std::string::npos) << r.gl_renderer();
}

TEST(Render, CubeLayoutUsesOnlyTheFacesTheLensSees) {
  const BluebotModel m = model();
  const CubeLayout c = build_cube_layout(FisheyeLens(m.lens), 96);
  // 190 degrees: the front face and four cropped side faces; the rear face starts at 125
  // degrees off axis.
  EXPECT_EQ(c.faces.size(), 5u);
  for (const CubeFace& f : c.faces) EXPECT_GT(f.f.z(), -0.5);
  std::printf("cube atlas %d x %d texels for a %d x %d image\n", c.atlas_width, c.atlas_height,
              c.image_width, c.image_height);
}

TEST(RenderParams, LoadsEveryKeyAndNamesErrors) {
  const RenderParams p = load_render_params(ConfigNode::load_string(
      "face_px: 64\nwater_level: 3\nwall_level: 12\nfloor_level: 20\nhull_level: 0\n"
      "window_level: 9\nvisibility_m: 5\nled_level: 900\nled_radius_m: 0.003\n"
      "led_blur_deg: 1.0\nled_full_range_m: 0.8\nreflection_factor: 0.2\n"
      "refractive_index: 1.33\nnoise_std: 1.5\nexposure: 0.8\n"
      "lamps:\n  - {position_m: [0.5, 0, -1.2], radius_m: 0.2, level: 500}\n",
      "r.yaml"));
  EXPECT_EQ(p.face_px, 64);
  EXPECT_DOUBLE_EQ(p.reflection_factor, 0.2);
  ASSERT_EQ(p.lamps.size(), 1u);
  EXPECT_DOUBLE_EQ(p.lamps[0].position_m.z(), -1.2);
  EXPECT_THROW(load_render_params(ConfigNode::load_string("face_pix: 64\n", "r.yaml")),
               ConfigError);
  EXPECT_THROW(load_render_params(ConfigNode::load_string("reflection_factor: 2\n", "r.yaml")),
               ConfigError);
  try {
    load_render_params(ConfigNode::load_string("lamps: [{position_m: [0, 0, 0.5]}]\n", "r.yaml"));
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("position_m"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("above the water"), std::string::npos) << e.what();
  }
}

TEST(RenderParams, ScenarioRenderBlockReachesTheRenderer) {
  const Scenario s = load_scenario_text(
      "robot_model: " SHOAL_SOURCE_DIR "/config/bluebot.yaml\nname: t\n"
      "tank: {type: box, length_m: 2.2, width_m: 1.4, depth_m: 0.5}\n"
      "leaders: [{start: {position_m: [0, 0, 0.2]}}]\n"
      "sim: {render: {face_px: 48, exposure: 0.5}}\n",
      "t.yaml");
  Renderer r = Renderer::from_scenario(s);
  EXPECT_EQ(r.params().face_px, 48);
  EXPECT_DOUBLE_EQ(r.params().exposure, 0.5);
  EXPECT_EQ(r.width(), 256);
  EXPECT_EQ(r.height(), 192);
}

}  // namespace
}  // namespace shoal::sim
