// The cameras: each robot's two fisheye views, rendered offscreen with OSMesa.
//
// Method: the other robots' hulls and their mirror images in the water surface are rasterised
// into the faces of a cube map centred on the camera (only the faces and the parts of faces the
// lens sees; when a robot's two cameras share a centre, one cube serves both); the tank's walls
// and floor are intersected per texel in closed form behind them. Each texel is shaded once
// (fade with range, Snell's window, lamps, exposure) into a gray level, and the fisheye image
// gathers its pixels' texels (nearest) through a lookup table precomputed from the shared lens
// model (FisheyeLens::pixel_to_ray). The LEDs and their surface reflections are not
// rasterised: each is projected with FisheyeLens::ray_to_pixel, tested for occlusion against
// the hulls analytically, and drawn as a blob in the fisheye image, so a blob's centroid is the
// lens model's projection of the LED.
//
// The images are the frames as the robot's cameras deliver them: the Bluebot's camera modules
// are mounted upside down, so a frame is the upright view (the lens model's pixels) turned by
// 180 degrees, raw pixel (row, col) = upright pixel (height - 1 - row, width - 1 - col)
// (lcmtypes/shoal_image_t.lcm). Brightness is in gray levels of the 8-bit image at exposure 1
// (emitters may exceed 255: they saturate): the camera's blue channel, which the robots' vision
// takes as gray. World frame: origin at the tank centre on the water surface, z = depth (down).
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "shoal/bluebot.h"
#include "shoal/config.h"
#include "shoal/scenario.h"

namespace shoal::sim {

// A lamp above the water (the paper's lab lights): a bright sphere seen only through Snell's
// window, refracted by the surface.
struct Lamp {
  Eigen::Vector3d position_m = Eigen::Vector3d(0.0, 0.0, -1.5);  // world frame, z < 0 (above)
  double radius_m = 0.10;
  double level = 600.0;  // gray levels added inside the lamp's disc
};

struct RenderParams {
  int face_px = 96;              // cube-map face resolution, texels across 90 degrees
  double water_level = 4.0;      // open water: what distant geometry fades into
  double wall_level = 16.0;      // tank walls (dim)
  double floor_level = 22.0;     // tank floor (dim)
  double hull_level = 1.0;       // robot hulls (dark occluders)
  double window_level = 10.0;    // Snell's window: the room above the water, lamps off
  double visibility_m = 4.0;     // contrast against the water falls as exp(-distance / this)
  double led_level = 800.0;      // LED blob peak within led_full_range_m
  double led_radius_m = 0.0025;  // 5 mm LEDs
  double led_blur_deg = 0.8;     // standard deviation of the blob's halo (lens blur, bloom)
  double led_full_range_m = 1.0;  // beyond this the peak falls as 1 / distance^2
  double reflection_factor = 0.3;  // surface reflection peak relative to the LED's
  double refractive_index = 1.333;  // water; the critical angle is asin(1 / n) = 48.6 degrees
  std::vector<Lamp> lamps;       // at most kMaxLamps; none by default
  double noise_std = 0.0;        // sensor noise, gray levels (Gaussian, seeded), <= 30; 0 = off
  double exposure = 1.0;         // gain on every brightness before the 8-bit clamp
  // Culling, exact. Each hull is drawn as a quad round its silhouette rather than as its
  // bounding box, where the camera is not too near it (either covers every ray that can meet
  // the hull, which is the exact ellipsoid in both: see renderer.cc). A hull (or its mirror
  // image) is left out of a cube face when its bounding sphere lies wholly outside the face's
  // frustum (then no fragment of it falls in the face), and a mirror hull wholly above the
  // surface and wholly inside the critical cone is drawn nowhere (every texel it would cover
  // shows Snell's window all the same; a texel's margin covers the rasteriser's snapping).
  // false draws every hull and mirror hull into every face, as its box: the same bytes, slower
  // (for tests and checks). Nothing is culled by size or brightness: with the default levels a
  // hull in front of a wall or the floor at range D differs from it by at least
  // 15 exp(-D / visibility_m) gray levels (3 at 6.3 m, the farthest wall of the 6 m x 2 m
  // cylinder), and even the farthest hull covers whole texels.
  bool cull = true;
  // Renderers working at once in a RenderFarm (the engine's), each on whole robots on a thread
  // of its own, the caller's included (1: the caller alone); the images are the same bytes for
  // any count. A Renderer alone renders on its caller's thread.
  int threads = 2;

  static constexpr int kMaxLamps = 8;
};

// Reads the scenario's `sim: render:` mapping (every key optional) and calls its finish().
// Throws ConfigError naming file, line and key.
RenderParams load_render_params(ConfigNode render_block);

// One robot in the scene. position_m is LED1 (the robot's reference point), world frame.
struct RobotPose {
  int id = 0;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
  bool leds_on = false;
};

// Cumulative wall time spent, for benchmarks and logs.
struct RenderStats {
  uint64_t images = 0;
  double gl_s = 0.0;       // drawing the cube faces, reading them back, shading the texels
  double compose_s = 0.0;  // lookup-table gather, LEDs, reflections, noise
  uint64_t quads = 0;      // hulls drawn into a cube face as their silhouette's quad...
  uint64_t boxes = 0;      // ...and as their bounding box (culling off, or the camera near)
};

class Renderer {
 public:
  // Renders with the calling thread's OSMesa context (made on the thread's first Renderer; the
  // process's first logs GL_RENDERER to stderr). Use it on the thread that made it, and destroy
  // it there: other threads throw std::logic_error. Throws std::runtime_error when no OpenGL 3.3
  // context can be created, std::invalid_argument on bad parameters.
  Renderer(const BluebotModel& robot, const TankSpec& tank, const RenderParams& p, uint64_t seed);
  // Parses s.sim's `render` child (not s.sim itself); the noise seed derives from s.seed.
  static Renderer from_scenario(const Scenario& s);

  Renderer(Renderer&&) noexcept;
  Renderer& operator=(Renderer&&) noexcept;
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;
  ~Renderer();

  // Sets every robot's pose and LED state. No allocation after the first call with a count.
  void set_scene(const std::vector<RobotPose>& robots);
  // Renders camera 0 (left) or 1 (right) of robot `robot_id` of the current scene into
  // out[row * width() + col], the raw frame (turned by 180 degrees, see above). Throws
  // std::invalid_argument for an unknown robot or camera.
  void render(int robot_id, int camera, uint8_t* out);
  // The same, with the number of this camera's image (its noise stream) given: render() counts
  // them itself, one per call.
  void render_frame(int robot_id, int camera, uint64_t frame, uint8_t* out);

  int width() const;
  int height() const;
  std::string gl_renderer() const;
  const RenderParams& params() const;
  const RenderStats& stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Sets the scene to `robots` and writes DIR/R<id>_left.png and DIR/R<id>_right.png for each (the
// raw frames, as a robot's camera saves them), creating DIR if needed. Throws std::runtime_error
// when a file cannot be written.
void write_snapshots(Renderer& r, const std::vector<RobotPose>& robots, const std::string& dir);
// Writes an 8-bit gray image as PNG. Throws std::runtime_error naming the file and the reason.
void write_png_gray(const std::string& path, const uint8_t* pixels, int width, int height);

}  // namespace shoal::sim
