#include "shoal/sim/renderer.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

#include "shoal/frames.h"
#include "shoal/lens.h"
#include "shoal/sim/render_cube.h"
#include "shoal/sim/render_gl.h"
#include "shoal/sim/render_farm.h"

namespace shoal::sim {

RenderParams load_render_params(ConfigNode n) {
  RenderParams p;
  n.get("face_px", &p.face_px, Range::closed(16, 1024));
  const Range level = Range::closed(0.0, 255.0);
  n.get("water_level", &p.water_level, level);
  n.get("wall_level", &p.wall_level, level);
  n.get("floor_level", &p.floor_level, level);
  n.get("hull_level", &p.hull_level, level);
  n.get("window_level", &p.window_level, level);
  n.get("visibility_m", &p.visibility_m, Range::positive());
  n.get("led_level", &p.led_level, Range::closed(0.0, 1e5));
  n.get("led_radius_m", &p.led_radius_m, Range::closed(0.0, 0.05));
  n.get("led_blur_deg", &p.led_blur_deg, Range::closed(0.1, 10.0));
  n.get("led_full_range_m", &p.led_full_range_m, Range::positive());
  n.get("reflection_factor", &p.reflection_factor, Range::closed(0.0, 1.0));
  n.get("refractive_index", &p.refractive_index, Range::closed(1.0, 3.0));
  n.get("noise_std", &p.noise_std, Range::closed(0.0, 30.0));
  n.get("exposure", &p.exposure, Range::closed(0.0, 100.0));
  n.get("cull", &p.cull);
  n.get("threads", &p.threads, Range::closed(1, RenderFarm::kMaxThreads));
  std::vector<ConfigNode> lamps = n.list("lamps");
  if (static_cast<int>(lamps.size()) > RenderParams::kMaxLamps) {
    n.fail("lamps", "at most " + std::to_string(RenderParams::kMaxLamps) + " lamps");
  }
  for (ConfigNode& l : lamps) {
    Lamp lamp;
    l.get_vector("position_m", lamp.position_m.data(), 3);
    l.get("radius_m", &lamp.radius_m, Range::positive());
    l.get("level", &lamp.level, Range::closed(0.0, 1e5));
    if (!(lamp.position_m.z() < 0.0)) {
      l.fail("position_m", "a lamp hangs above the water: z must be < 0 (z is depth, down)");
    }
    l.finish();
    p.lamps.push_back(lamp);
  }
  n.finish();
  return p;
}

namespace {

// Per vertex: x, y, z (world), material code, the hull's centre (world) and yaw (cos, sin).
constexpr int kFloats = 9;
constexpr float kMinCameraDepth = 1e-3f;  // the mirror needs the camera below the surface
constexpr double kFadeStep_m = 0.002;     // resolution of the distance fade table

// The per-texel pass is compiled for baseline x86-64 (4 lanes) and for AVX2 (8 lanes), picked
// at load time for the CPU at hand. AVX2 without FMA: the same IEEE operations, so the same
// bytes.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define SHOAL_TEXEL_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define SHOAL_TEXEL_CLONES
#endif

// The per-texel pass works in blocks of at most this many texels of a row (stack buffer).
constexpr int kTexelBlock = 128;

// The Bluebot's camera modules are mounted upside down: a frame as a camera delivers it is the
// upright view turned by 180 degrees. The cube's lookup table, the lens model, the LED blobs and
// the noise stream work in upright pixels k = row * width + col (of n); the frame's pixel is
// n - 1 - k, (height - 1 - row, width - 1 - col). The renderer's own lookup (lut16, lut32) is
// laid out so and every other write goes there, so that the images are the bytes a robot's
// camera gives without a pass to turn them.
inline int raw_index(int k, int n) { return n - 1 - k; }

// Material codes written by the rasteriser; the brightness is computed per texel.
enum Material : uint8_t { kNothing = 0, kWall = 1, kFloor = 2, kHull = 3, kMirrored = 4 };

// The rasteriser only decides which hull each texel shows (material and depth): llvmpipe's cost
// goes with triangles and fragment-shader work, so the shading of the fade, Snell's window and
// lamps is left to the per-texel pass (bench/render_bench.cc). The tank is not rasterised: its
// walls and floor are intersected per texel in closed form (draw_cube), which is exact and
// cheaper than the many partly covered blocks of its large triangles.
//
// Nor is a hull's surface: the fragment shader intersects each texel's ray with the hull's
// ellipsoid in closed form, writing the depth of the hit or discarding the fragment, so the hull
// is exact, the same ellipsoid the LED occlusion test uses (hull_blocks). What is rasterised is
// only a proxy that covers every ray that can meet the hull; the ray is the texel's own (from
// gl_FragCoord), not the proxy's, so any proxy that covers the hull gives the same bytes. The
// proxy is a quad (2 triangles) round the hull's silhouette, seen from the cube's centre
// (silhouette_quad), or where the camera is too near the hull for that, its bounding box (12
// triangles, back faces, which cover every ray even from a camera inside the box). llvmpipe's
// cost per hull goes mostly with the triangles it sets up: a tessellated ellipsoid (120) cost
// ten times the box, the box three times the quad (bench/render_bench.cc, BM_RenderSwarm).
const char* kVertexShader = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
layout(location = 1) in float a_code;
layout(location = 2) in vec3 a_center;
layout(location = 3) in vec2 a_yaw;
uniform mat4 u_view_proj;
uniform vec3 u_cam;
uniform vec3 u_inv_half;
flat out float v_code;
flat out vec2 v_yaw;
flat out vec3 v_cam;   // the camera in the hull's frame scaled to a unit sphere
flat out float v_c;    // |v_cam|^2 - 1
void main() {
  v_code = a_code;
  v_yaw = a_yaw;
  vec3 o = u_cam - a_center;
  v_cam = vec3(a_yaw.x * o.x + a_yaw.y * o.y, a_yaw.x * o.y - a_yaw.y * o.x, o.z) * u_inv_half;
  v_c = dot(v_cam, v_cam) - 1.0;
  gl_Position = u_view_proj * vec4(a_pos, 1.0);
}
)";

// Per fragment: the texel's ray from the cube's centre (u_ray0 at the face's corner texel edge
// u_px0, u_ray_dx and u_ray_dy per texel, world frame; the same rays as the tank's table), in
// the hull's frame scaled to a unit sphere (yaw only: robots never pitch or roll, and a mirror
// image in the surface is the same ellipsoid about the mirrored centre); the nearer root t, as
// a window depth of the face's projection (u_depth: f / (f - n) and f n / (f - n)) of the eye
// depth t (d . forward), with one division.
const char* kFragmentShader = R"(#version 330 core
flat in float v_code;
flat in vec2 v_yaw;
flat in vec3 v_cam;
flat in float v_c;
uniform vec3 u_forward;
uniform vec3 u_ray0;
uniform vec3 u_ray_dx;
uniform vec3 u_ray_dy;
uniform vec2 u_px0;
uniform vec3 u_inv_half;
uniform vec2 u_depth;
out vec4 o_color;
void main() {
  vec2 px = gl_FragCoord.xy - u_px0;
  vec3 d = u_ray0 + px.x * u_ray_dx + px.y * u_ray_dy;
  vec3 dl = vec3(v_yaw.x * d.x + v_yaw.y * d.y, v_yaw.x * d.y - v_yaw.y * d.x, d.z) * u_inv_half;
  float a = dot(dl, dl);
  float b = dot(v_cam, dl);
  float disc = b * b - a * v_c;
  if (disc <= 0.0) discard;
  // t = root / a; eye = t (d . forward) = root (d . forward) / a.
  float root = -b - sqrt(disc);
  if (root <= 0.0) discard;  // the camera is inside the hull: it sees none of it, as from inside a shell
  float eye_a = root * dot(d, u_forward);
  if (eye_a <= 0.0) discard;
  gl_FragDepth = u_depth.x - u_depth.y * a / eye_a;
  o_color = vec4(v_code / 255.0, 0.0, 0.0, 1.0);
}
)";

// The hull's bounding box, robot frame: the ellipsoid of hull_length x hull_width x hull_height
// at hull_center_m; its triangles facing outward.
void hull_box(const BluebotModel& m, std::vector<Eigen::Vector3d>* verts,
              std::vector<uint32_t>* idx) {
  const Eigen::Vector3d half(0.5 * m.hull_length_m, 0.5 * m.hull_width_m, 0.5 * m.hull_height_m);
  for (int k = 0; k < 8; ++k) {
    verts->push_back(m.hull_center_m + Eigen::Vector3d((k & 1) ? half.x() : -half.x(),
                                                       (k & 2) ? half.y() : -half.y(),
                                                       (k & 4) ? half.z() : -half.z()));
  }
  // Each face: the corners with one coordinate bit fixed, two triangles.
  for (int axis = 0; axis < 3; ++axis) {
    const int bit = 1 << axis, o1 = 1 << ((axis + 1) % 3), o2 = 1 << ((axis + 2) % 3);
    for (int side = 0; side < 2; ++side) {
      const uint32_t base = side ? bit : 0;
      uint32_t q[4] = {base, base | o1, base | o1 | o2, base | o2};
      for (const auto& t : {std::array<uint32_t, 3>{q[0], q[1], q[2]},
                            std::array<uint32_t, 3>{q[0], q[2], q[3]}}) {
        uint32_t a = t[0], b = t[1], c = t[2];
        const Eigen::Vector3d& pa = (*verts)[a];
        const Eigen::Vector3d n = ((*verts)[b] - pa).cross((*verts)[c] - pa);
        if (n.dot(pa - m.hull_center_m) < 0.0) std::swap(b, c);
        idx->insert(idx->end(), {a, b, c});
      }
    }
  }
}

// One vertex as the vertex shader reads it (kFloats): position, material, the hull's centre
// and yaw; returns the position after it.
float* put_vertex(float* out, const Eigen::Vector3d& pos, float code,
                  const Eigen::Vector3d& center, float yaw_c, float yaw_s) {
  for (const float v : {static_cast<float>(pos.x()), static_cast<float>(pos.y()),
                        static_cast<float>(pos.z()), code, static_cast<float>(center.x()),
                        static_cast<float>(center.y()), static_cast<float>(center.z()), yaw_c,
                        yaw_s}) {
    *out++ = v;
  }
  return out;
}

using Clock = std::chrono::steady_clock;
double seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

}  // namespace

struct Renderer::Impl {
  struct Robot {
    RobotPose pose;
    Eigen::Matrix3d rot;                       // robot -> world
    std::array<Eigen::Vector3d, 3> leds;       // world
    Eigen::Vector3d hull_center;               // world
  };

  BluebotModel model;
  TankSpec tank;
  RenderParams p;
  uint64_t seed;
  FisheyeLens lens;
  // When the two cameras share a centre (the default: both at LED1), one cube in the robot's
  // frame serves both, views 0 and 1; otherwise a cube in each camera's frame, view 0.
  bool shared_cube = false;
  CubeLayout cube;
  double near_m = 0.002, far_m = 20.0;
  double cos_critical = 0.0;
  Eigen::Vector3d hull_half;

  const gl::Api* g = nullptr;
  const void* owner = nullptr;  // the thread's context the GL objects live in
  GLuint program = 0, fbo = 0, rb_color = 0, rb_depth = 0;
  GLuint vao_hull = 0, vbo_hull = 0, ebo_hull = 0;
  GLint loc_view_proj = -1, loc_cam = -1, loc_forward = -1;
  GLint loc_ray0 = -1, loc_ray_dx = -1, loc_ray_dy = -1, loc_px0 = -1;

  std::vector<Eigen::Vector3d> hull_verts;   // robot frame, one hull
  std::vector<uint32_t> hull_idx;            // one hull
  std::vector<float> hull_scratch;           // world-frame vertices of every hull and its mirror
  std::vector<Robot> robots;
  std::vector<Eigen::Vector3d> hull_cam;     // per hull and mirror hull, camera frame (scratch)
  std::vector<uint8_t> hull_wanted;          // per hull and mirror hull: may show (scratch)
  std::vector<uint8_t> hull_quad;            // per hull and mirror hull: drawn as its quad
  std::vector<float> quad_scratch;           // per hull and mirror hull, its quad's vertices
  std::vector<uint32_t> all_idx;             // every hull's triangles, hull after hull
  std::vector<uint32_t> face_idx;            // per cube: the triangles each face draws (scratch)
  struct FaceDraw {
    size_t first = 0, count = 0;             // face_idx range
  };
  std::vector<FaceDraw> face_draws;          // per cube face (scratch)
  std::vector<uint64_t> frames;              // images rendered, per (robot id, camera)
  std::vector<int16_t> noise_table;          // 65536 normal draws * noise_std * 256
  std::vector<uint8_t> atlas;                // material per texel, as rasterised
  std::vector<float> depth;                  // window depth per texel, [0, 1]
  // Gray level per texel, what its pixels show, after one 0 for the pixels outside the field
  // of view (lookup index -1): shade[1 + texel].
  std::vector<uint8_t> shade;
  // cube.lut as shade indices (1 + texel, 0 outside the field of view), per view in the raw
  // frame's pixel order (raw_index), so that compose is a plain gather, as fast as an upright
  // one: in 16 bits when the atlas has fewer than 65535 texels (398 x 96 for the Bluebot's lens
  // at face_px 96), half the bytes to stream per image, the lookup's cost; else in lut32.
  std::vector<uint16_t> lut16;
  std::vector<int32_t> lut32;
  uint64_t scene_version = 0;                // set_scene calls so far
  int cube_slot = -1;                        // the robot whose shared cube is in the atlas...
  uint64_t cube_version = 0;                 // ...for this scene_version
  std::vector<float> fade;                   // exp(-distance / visibility) per kFadeStep
  // Per texel centre of the cube, its ray in the robot frame: the yaw-invariant parts of the
  // closed-form tank intersection (robots never pitch or roll). Structure of arrays, each
  // `tables` * texels long (per camera, one after the other, when each camera has its own
  // cube), so that the per-texel pass vectorises.
  struct TankRays {
    std::vector<float> rx, ry, dz;  // robot-frame unit ray; dz is also world z (down)
    std::vector<float> a, inv_a;    // rx^2 + ry^2 and its inverse, large for a vertical ray
    std::vector<float> inv_dz;      // 1 / dz, large for a horizontal ray
    std::vector<float> eye;         // eye depth per unit range (cosine to the face axis)
  } tank_rays;
  // The texels some pixel samples, as runs [begin, end) of atlas indices, row by row (at most
  // one per face and row); spans of row y are span_row[y] .. span_row[y + 1] - 1.
  struct Span {
    int32_t begin, end;
  };
  std::vector<Span> spans;
  std::vector<int32_t> span_row;
  bool box_tank = false;
  float tank_half_x = 0, tank_half_y = 0, tank_radius = 0, tank_depth = 0;
  std::array<float, 4> level{};              // gray level per material (index: code & 3)
  RenderStats stats;

  Impl(const BluebotModel& m, const TankSpec& t, const RenderParams& params, uint64_t s)
      : model(m), tank(t), p(params), seed(s), lens(m.lens) {
    if (p.face_px < 16 || p.face_px > 1024) {
      throw std::invalid_argument("renderer: face_px must be in [16, 1024]");
    }
    if (static_cast<int>(p.lamps.size()) > RenderParams::kMaxLamps) {
      throw std::invalid_argument("renderer: at most 8 lamps");
    }
    if (!(p.visibility_m > 0.0) || !(p.refractive_index >= 1.0) || !(p.led_blur_deg > 0.0)) {
      throw std::invalid_argument(
          "renderer: visibility_m and led_blur_deg must be > 0, refractive_index >= 1");
    }
    shared_cube = m.cameras[0].position_m == m.cameras[1].position_m;
    cube = shared_cube ? build_cube_layout(lens, p.face_px,
                                           {camera_to_robot(m.cameras[0].azimuth_rad),
                                            camera_to_robot(m.cameras[1].azimuth_rad)})
                       : build_cube_layout(lens, p.face_px);
    cos_critical = std::sqrt(1.0 - 1.0 / (p.refractive_index * p.refractive_index));
    hull_half = Eigen::Vector3d(0.5 * m.hull_length_m, 0.5 * m.hull_width_m, 0.5 * m.hull_height_m);
    const double span = t.type == "box" ? std::hypot(t.length_m, t.width_m) : t.diameter_m;
    far_m = 1.5 * std::hypot(span, 2.0 * t.depth_m) + 1.0;
    hull_box(m, &hull_verts, &hull_idx);
    atlas.resize(static_cast<size_t>(cube.atlas_width) * cube.atlas_height);
    depth.resize(atlas.size());
    shade.assign(1 + atlas.size(), 0);
    const bool narrow = atlas.size() < 65535;
    if (narrow) {
      lut16.resize(cube.lut.size());
    } else {
      lut32.resize(cube.lut.size());
    }
    const int n = cube.image_width * cube.image_height;
    for (size_t k = 0; k < cube.lut.size(); ++k) {
      const size_t view = k / static_cast<size_t>(n);
      const int up = static_cast<int>(k % static_cast<size_t>(n));  // upright pixel of the view
      const size_t raw = view * static_cast<size_t>(n) + static_cast<size_t>(raw_index(up, n));
      const int32_t shade_index = cube.lut[k].index + 1;
      if (narrow) {
        lut16[raw] = static_cast<uint16_t>(shade_index);
      } else {
        lut32[raw] = shade_index;
      }
    }
    if (t.type == "box") {
      box_tank = true;
      tank_half_x = static_cast<float>(0.5 * t.length_m);
      tank_half_y = static_cast<float>(0.5 * t.width_m);
    } else if (t.type == "cylinder") {
      tank_radius = static_cast<float>(0.5 * t.diameter_m);
    } else {
      throw std::invalid_argument("renderer: unknown tank type '" + t.type +
                                  "' (use box or cylinder)");
    }
    tank_depth = static_cast<float>(t.depth_m);
    const size_t texels = static_cast<size_t>(cube.atlas_width) * cube.atlas_height;
    const int tables = shared_cube ? 1 : 2;
    TankRays& tr = tank_rays;
    for (std::vector<float>* v : {&tr.rx, &tr.ry, &tr.dz, &tr.a, &tr.inv_a, &tr.inv_dz, &tr.eye}) {
      v->assign(tables * texels, 0.0f);
    }
    for (int c = 0; c < tables; ++c) {
      const Eigen::Matrix3d to_robot = shared_cube ? Eigen::Matrix3d::Identity()
                                                   : camera_to_robot(m.cameras[c].azimuth_rad);
      for (const CubeFace& f : cube.faces) {
        for (int j = 0; j < f.h; ++j) {
          for (int i = 0; i < f.w; ++i) {
            const Eigen::Vector3d d = f.f + (f.a0 + (i + 0.5) * f.step) * f.r +
                                      (f.b0 + (j + 0.5) * f.step) * f.u;
            const Eigen::Vector3d u = to_robot * d.normalized();
            const size_t k = c * texels + (f.y0 + j) * cube.atlas_width + f.x0 + i;
            const double a = std::max(u.x() * u.x() + u.y() * u.y(), 1e-12);
            tr.rx[k] = static_cast<float>(u.x());
            tr.ry[k] = static_cast<float>(u.y());
            tr.dz[k] = static_cast<float>(u.z());
            tr.a[k] = static_cast<float>(a);
            tr.inv_a[k] = static_cast<float>(1.0 / a);
            tr.inv_dz[k] = static_cast<float>(std::abs(u.z()) > 1e-9 ? 1.0 / u.z() : 1e9);
            tr.eye[k] = static_cast<float>(1.0 / d.norm());
          }
        }
      }
    }
    // Per face and row, the run from the first to the last texel any view's pixel samples.
    std::vector<uint8_t> used(texels, 0);
    for (const LutEntry& e : cube.lut) {
      if (e.index >= 0) used[e.index] = 1;
    }
    span_row.assign(cube.atlas_height + 1, 0);
    for (int y = 0; y < cube.atlas_height; ++y) {
      span_row[y] = static_cast<int32_t>(spans.size());
      for (const CubeFace& f : cube.faces) {
        if (y < f.y0 || y >= f.y0 + f.h) continue;
        int32_t b = -1, e = -1;
        for (int x = f.x0; x < f.x0 + f.w; ++x) {
          const int32_t k = y * cube.atlas_width + x;
          if (!used[k]) continue;
          if (b < 0) b = k;
          e = k + 1;
        }
        if (b < 0) continue;
        // A multiple of 4 texels where the face allows: the vectorised loop then needs no
        // scalar remainder (the extra texels are shaded and never sampled).
        const int32_t row0 = y * cube.atlas_width + f.x0, row1 = row0 + f.w;
        const int32_t len = std::min<int32_t>((e - b + 3) / 4 * 4, f.w);
        e = std::min(row1, b + len);
        b = std::max(row0, e - len);
        // Faces side by side in the atlas whose runs meet make one run: less set-up per texel.
        if (spans.size() > static_cast<size_t>(span_row[y]) && spans.back().end == b) {
          spans.back().end = e;
        } else {
          spans.push_back({b, e});
        }
      }
    }
    span_row[cube.atlas_height] = static_cast<int32_t>(spans.size());
    fade.resize(static_cast<size_t>(std::ceil(far_m / kFadeStep_m)) + 2);
    for (size_t i = 0; i < fade.size(); ++i) {
      fade[i] = static_cast<float>(std::exp(-(static_cast<double>(i) * kFadeStep_m) / p.visibility_m));
    }
    if (p.noise_std > 0.0) {
      Rng rng(derive_seed(static_cast<int64_t>(seed), /*stream=*/0xffff));
      noise_table.resize(65536);
      for (int16_t& v : noise_table) {
        v = static_cast<int16_t>(std::clamp(std::lround(rng.normal() * p.noise_std * 256.0),
                                            -32767L, 32767L));
      }
    }
    level = {static_cast<float>(p.water_level), static_cast<float>(p.wall_level),
             static_cast<float>(p.floor_level), static_cast<float>(p.hull_level)};
    init_gl();
  }

  ~Impl() {
    // GL names are per context: deleting them from another thread's context would delete that
    // context's objects. (A Renderer is destroyed on its own thread; RenderFarm sees to it.)
    if (g == nullptr || gl::current_context_id() != owner) return;
    g->glDeleteProgram(program);
    g->glDeleteFramebuffers(1, &fbo);
    const GLuint rbs[2] = {rb_color, rb_depth};
    g->glDeleteRenderbuffers(2, rbs);
    g->glDeleteVertexArrays(1, &vao_hull);
    const GLuint bufs[2] = {vbo_hull, ebo_hull};
    g->glDeleteBuffers(2, bufs);
  }

  GLuint compile(GLenum type, const char* src) {
    const GLuint s = g->glCreateShader(type);
    g->glShaderSource(s, 1, &src, nullptr);
    g->glCompileShader(s);
    GLint ok = 0;
    g->glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
      char log[2048];
      g->glGetShaderInfoLog(s, sizeof log, nullptr, log);
      throw std::runtime_error(std::string("renderer: shader does not compile: ") + log);
    }
    return s;
  }

  void init_gl() {
    g = &gl::context();
    owner = gl::current_context_id();
    const GLuint vs = compile(GL_VERTEX_SHADER, kVertexShader);
    const GLuint fs = compile(GL_FRAGMENT_SHADER, kFragmentShader);
    program = g->glCreateProgram();
    g->glAttachShader(program, vs);
    g->glAttachShader(program, fs);
    g->glLinkProgram(program);
    g->glDeleteShader(vs);
    g->glDeleteShader(fs);
    GLint ok = 0;
    g->glGetProgramiv(program, GL_LINK_STATUS, &ok);
    if (!ok) {
      char log[2048];
      g->glGetProgramInfoLog(program, sizeof log, nullptr, log);
      throw std::runtime_error(std::string("renderer: shader program does not link: ") + log);
    }
    g->glUseProgram(program);
    loc_view_proj = g->glGetUniformLocation(program, "u_view_proj");
    loc_cam = g->glGetUniformLocation(program, "u_cam");
    loc_forward = g->glGetUniformLocation(program, "u_forward");
    loc_ray0 = g->glGetUniformLocation(program, "u_ray0");
    loc_ray_dx = g->glGetUniformLocation(program, "u_ray_dx");
    loc_ray_dy = g->glGetUniformLocation(program, "u_ray_dy");
    loc_px0 = g->glGetUniformLocation(program, "u_px0");
    g->glUniform3f(g->glGetUniformLocation(program, "u_inv_half"),
                   static_cast<float>(1.0 / hull_half.x()), static_cast<float>(1.0 / hull_half.y()),
                   static_cast<float>(1.0 / hull_half.z()));
    g->glUniform2f(g->glGetUniformLocation(program, "u_depth"),
                   static_cast<float>(far_m / (far_m - near_m)),
                   static_cast<float>(far_m * near_m / (far_m - near_m)));

    g->glGenFramebuffers(1, &fbo);
    g->glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    g->glGenRenderbuffers(1, &rb_color);
    g->glBindRenderbuffer(GL_RENDERBUFFER, rb_color);
    g->glRenderbufferStorage(GL_RENDERBUFFER, GL_R8, cube.atlas_width, cube.atlas_height);
    g->glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb_color);
    g->glGenRenderbuffers(1, &rb_depth);
    g->glBindRenderbuffer(GL_RENDERBUFFER, rb_depth);
    g->glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT32F, cube.atlas_width,
                             cube.atlas_height);
    g->glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, rb_depth);
    if (g->glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
      throw std::runtime_error("renderer: the cube-map render target is incomplete");
    }

    g->glGenVertexArrays(1, &vao_hull);
    g->glBindVertexArray(vao_hull);
    g->glGenBuffers(1, &vbo_hull);
    g->glBindBuffer(GL_ARRAY_BUFFER, vbo_hull);
    g->glGenBuffers(1, &ebo_hull);
    g->glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ebo_hull);
    set_attributes();
    g->glBindVertexArray(0);
    gl::check(*g, "renderer set-up");
  }

  void set_attributes() {
    const GLsizei stride = kFloats * sizeof(float);
    g->glEnableVertexAttribArray(0);
    g->glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, nullptr);
    g->glEnableVertexAttribArray(1);
    g->glVertexAttribPointer(1, 1, GL_FLOAT, GL_FALSE, stride,
                             reinterpret_cast<const void*>(3 * sizeof(float)));
    g->glEnableVertexAttribArray(2);
    g->glVertexAttribPointer(2, 3, GL_FLOAT, GL_FALSE, stride,
                             reinterpret_cast<const void*>(4 * sizeof(float)));
    g->glEnableVertexAttribArray(3);
    g->glVertexAttribPointer(3, 2, GL_FLOAT, GL_FALSE, stride,
                             reinterpret_cast<const void*>(7 * sizeof(float)));
  }

  // Every GL call must come from the thread that made the renderer: its context holds the
  // renderer's objects, another thread's does not.
  void check_thread() const {
    if (gl::current_context_id() != owner) {
      throw std::logic_error("renderer: used on a thread other than the one that made it");
    }
  }

  void set_scene(const std::vector<RobotPose>& poses) {
    check_thread();
    const bool resized = poses.size() != robots.size();
    ++scene_version;
    robots.resize(poses.size());
    hull_cam.resize(2 * poses.size());
    hull_wanted.resize(2 * poses.size());
    hull_quad.resize(2 * poses.size());
    quad_scratch.resize(2 * poses.size() * 4 * kFloats);
    int max_id = -1;
    for (size_t i = 0; i < poses.size(); ++i) {
      if (poses[i].id < 0) {
        throw std::invalid_argument("renderer: robot ids must be >= 0, not " +
                                    std::to_string(poses[i].id));
      }
      Robot& r = robots[i];
      r.pose = poses[i];
      r.rot = rot_z(poses[i].yaw_rad);
      for (int k = 0; k < 3; ++k) r.leds[k] = r.pose.position_m + r.rot * model.leds_m[k];
      r.hull_center = r.pose.position_m + r.rot * model.hull_center_m;
      max_id = std::max(max_id, poses[i].id);
    }
    if (frames.size() < static_cast<size_t>(2 * (max_id + 1))) frames.resize(2 * (max_id + 1), 0);

    // Each robot's block: its hull, then the hull's mirror image in the surface.
    const size_t nv = hull_verts.size();
    hull_scratch.resize(poses.size() * 2 * nv * kFloats);
    float* out = hull_scratch.data();
    for (const Robot& r : robots) {
      const float yaw_c = static_cast<float>(r.rot(0, 0)), yaw_s = static_cast<float>(r.rot(1, 0));
      for (int mirror = 0; mirror < 2; ++mirror) {
        const Eigen::Vector3d flip(1.0, 1.0, mirror ? -1.0 : 1.0);
        const Eigen::Vector3d center = r.hull_center.cwiseProduct(flip);
        for (const Eigen::Vector3d& v : hull_verts) {
          out = put_vertex(out, (r.pose.position_m + r.rot * v).cwiseProduct(flip),
                           mirror ? kHull | kMirrored : kHull, center, yaw_c, yaw_s);
        }
      }
    }
    g = &gl::context();
    g->glBindVertexArray(vao_hull);  // holds the index buffer binding; the vertex buffer
    g->glBindBuffer(GL_ARRAY_BUFFER, vbo_hull);  // binding is context state: bind it here
    const auto bytes = static_cast<GLsizeiptr>(hull_scratch.size() * sizeof(float));
    if (resized) {
      // Every hull's triangles, hull after hull; draw_cube copies the blocks of the hulls a
      // face may show into the element buffer, so that each face is one draw.
      all_idx.clear();
      all_idx.reserve(poses.size() * 2 * hull_idx.size());
      for (size_t b = 0; b < 2 * poses.size(); ++b) {
        const bool mirror = b % 2 == 1;  // a reflection reverses the winding
        for (size_t t = 0; t < hull_idx.size(); t += 3) {
          for (int c : {0, mirror ? 2 : 1, mirror ? 1 : 2}) {
            all_idx.push_back(static_cast<uint32_t>(b * nv + hull_idx[t + c]));
          }
        }
      }
      // At most every hull in every face.
      face_idx.resize(all_idx.size() * cube.faces.size());
      g->glBufferData(GL_ELEMENT_ARRAY_BUFFER,
                      static_cast<GLsizeiptr>(face_idx.size() * sizeof(uint32_t)), nullptr,
                      GL_DYNAMIC_DRAW);
      // The boxes, then a quad's four vertices per hull and mirror hull (draw_cube).
      const auto quad_bytes = static_cast<GLsizeiptr>(quad_scratch.size() * sizeof(float));
      g->glBufferData(GL_ARRAY_BUFFER, bytes + quad_bytes, nullptr, GL_DYNAMIC_DRAW);
      g->glBufferSubData(GL_ARRAY_BUFFER, 0, bytes, hull_scratch.data());
    } else if (bytes > 0) {
      g->glBufferSubData(GL_ARRAY_BUFFER, 0, bytes, hull_scratch.data());
    }
    g->glBindVertexArray(0);
  }

  int slot_of(int robot_id) const {
    for (size_t i = 0; i < robots.size(); ++i) {
      if (robots[i].pose.id == robot_id) return static_cast<int>(i);
    }
    throw std::invalid_argument("renderer: robot " + std::to_string(robot_id) +
                                " is not in the scene (call set_scene first)");
  }

  // The segment a -> b passes through robot r's hull (an ellipsoid).
  bool hull_blocks(const Robot& r, const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
    const Eigen::Vector3d pa = (r.rot.transpose() * (a - r.hull_center)).cwiseQuotient(hull_half);
    const Eigen::Vector3d d = (r.rot.transpose() * (b - a)).cwiseQuotient(hull_half);
    const double qa = d.squaredNorm(), qb = 2.0 * pa.dot(d), qc = pa.squaredNorm() - 1.0;
    const double disc = qb * qb - 4.0 * qa * qc;
    if (!(qa > 0.0) || disc <= 0.0) return false;
    const double sq = std::sqrt(disc);
    const double t0 = (-qb - sq) / (2.0 * qa), t1 = (-qb + sq) / (2.0 * qa);
    return t0 < 1.0 && t1 > 0.0;
  }

  bool blocked(int observer, int owner, const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
    for (size_t j = 0; j < robots.size(); ++j) {
      if (static_cast<int>(j) == observer || static_cast<int>(j) == owner) continue;
      if (hull_blocks(robots[j], a, b)) return true;
    }
    return false;
  }

  // Adds an emitter blob centred on the lens projection of `dir` (camera frame): a disc of the
  // LED's angular radius with a Gaussian halo, measured in angle from the LED's direction.
  void draw_blob(const Eigen::Vector3d& dir, double dist, double peak, uint8_t* out) const {
    double u0, v0;
    if (!(peak > 0.0) || !lens.ray_to_pixel(dir, &u0, &v0)) return;
    const Eigen::Vector3f d = dir.normalized().cast<float>();
    const float alpha = static_cast<float>(std::asin(std::min(1.0, p.led_radius_m / dist)));
    const float sigma = static_cast<float>(deg2rad(p.led_blur_deg));
    const float reach = alpha + 4.0f * sigma;
    const int radius = static_cast<int>(std::ceil(reach * cube.max_px_per_rad)) + 1;
    const int w = cube.image_width, h = cube.image_height, n = w * h;
    const int uc = static_cast<int>(std::lround(u0)), vc = static_cast<int>(std::lround(v0));
    const float inv_sigma = 1.0f / sigma, fpeak = static_cast<float>(peak);
    for (int v = std::max(0, vc - radius); v <= std::min(h - 1, vc + radius); ++v) {
      for (int u = std::max(0, uc - radius); u <= std::min(w - 1, uc + radius); ++u) {
        const int k = v * w + u;
        if (cube.lut[k].index < 0) continue;
        const float chord = (cube.rays[k] - d).norm();
        const float theta = 2.0f * std::asin(std::min(1.0f, 0.5f * chord));
        const float x = std::max(0.0f, theta - alpha) * inv_sigma;
        if (x > 4.0f) continue;
        uint8_t& px = out[raw_index(k, n)];
        const float value = px + fpeak * std::exp(-0.5f * x * x);
        px = static_cast<uint8_t>(std::min(255.0f, value + 0.5f));
      }
    }
  }

  double led_peak(double dist) const {
    const double f = std::min(1.0, p.led_full_range_m / dist);
    return p.led_level * p.exposure * f * f;
  }

  void draw_leds(int observer, const Eigen::Vector3d& cam, const Eigen::Matrix3d& world_to_cam,
                 uint8_t* out) const {
    for (size_t j = 0; j < robots.size(); ++j) {
      const Robot& r = robots[j];
      if (static_cast<int>(j) == observer || !r.pose.leds_on) continue;
      const int owner = static_cast<int>(j);
      for (const Eigen::Vector3d& led : r.leds) {
        const Eigen::Vector3d d = led - cam;
        const double dist = d.norm();
        if (dist > 1e-6 && !blocked(observer, owner, cam, led)) {
          draw_blob(world_to_cam * d, dist, led_peak(dist), out);
        }
        // The mirror image of the LED in the surface, seen where the surface reflects totally.
        if (!(led.z() > 0.0)) continue;
        const Eigen::Vector3d m = Eigen::Vector3d(led.x(), led.y(), -led.z()) - cam;
        const double md = m.norm();
        if (-m.z() >= cos_critical * md) continue;
        const Eigen::Vector3d s = cam + m * (cam.z() / -m.z());
        if (blocked(observer, owner, cam, s) || blocked(observer, owner, s, led)) continue;
        draw_blob(world_to_cam * m, md, led_peak(md) * p.reflection_factor, out);
      }
    }
  }

  // Sensor noise: per pixel, a sample of a table of normal draws (1/256 gray level units)
  // picked by 16 random bits, four pixels per 64-bit draw of the image's own stream, drawn in
  // the upright view's order.
  void add_noise(int robot_id, int camera, uint64_t frame, uint8_t* out) {
    Rng rng(derive_seed(static_cast<int64_t>(seed), static_cast<uint64_t>(2 * robot_id + camera),
                        frame));
    const int n = cube.image_width * cube.image_height;
    const int16_t* table = noise_table.data();
    uint64_t bits = 0;
    for (int k = 0; k < n; ++k) {
      if ((k & 3) == 0) bits = rng.next_u64();
      uint8_t& px = out[raw_index(k, n)];
      const int v = ((px << 8) + table[bits & 0xffff] + 128) >> 8;
      bits >>= 16;
      px = static_cast<uint8_t>(std::clamp(v, 0, 255));
    }
  }

  void render(int robot_id, int camera, uint8_t* out) {
    if (camera != 0 && camera != 1) {
      throw std::invalid_argument("renderer: camera must be 0 (left) or 1 (right), not " +
                                  std::to_string(camera));
    }
    slot_of(robot_id);  // names an unknown robot before the frame counter grows
    uint64_t& frame = frames[static_cast<size_t>(2 * robot_id + camera)];
    render_frame(robot_id, camera, frame++, out);
  }

  void render_frame(int robot_id, int camera, uint64_t frame, uint8_t* out) {
    check_thread();
    if (camera != 0 && camera != 1) {
      throw std::invalid_argument("renderer: camera must be 0 (left) or 1 (right), not " +
                                  std::to_string(camera));
    }
    const int slot = slot_of(robot_id);
    const Robot& r = robots[slot];
    const CameraParams& cp = model.cameras[camera];
    Eigen::Vector3d cam = r.pose.position_m + r.rot * cp.position_m;
    cam.z() = std::max<double>(cam.z(), kMinCameraDepth);
    const Eigen::Matrix3d cam_to_world = r.rot * camera_to_robot(cp.azimuth_rad);

    const Clock::time_point t0 = Clock::now();
    if (!shared_cube) {
      draw_cube(slot, camera, cam, cam_to_world);
    } else if (cube_slot != slot || cube_version != scene_version) {
      cube_slot = -1;  // until the new cube is complete
      draw_cube(slot, 0, cam, r.rot);
      cube_slot = slot;
      cube_version = scene_version;
    }
    const Clock::time_point t1 = Clock::now();
    compose(shared_cube ? camera : 0, out);
    draw_leds(slot, cam, cam_to_world.transpose(), out);
    if (p.noise_std > 0.0) add_noise(robot_id, camera, frame, out);
    const Clock::time_point t2 = Clock::now();
    stats.images++;
    stats.gl_s += seconds(t0, t1);
    stats.compose_s += seconds(t1, t2);
  }

  // Rasterises the hulls into the cube centred on `cam`, its frame rotated into the world by
  // cube_to_world, reads back material and depth per texel, puts the tank (closed form,
  // tank_rays table `table`) behind the hulls and shades each texel (shade_span).
  void draw_cube(int slot, int table, const Eigen::Vector3d& cam,
                 const Eigen::Matrix3d& cube_to_world) {
    g = &gl::context();
    g->glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    g->glUseProgram(program);
    g->glEnable(GL_DEPTH_TEST);
    g->glDepthFunc(GL_LESS);
    g->glEnable(GL_CULL_FACE);
    g->glCullFace(GL_FRONT);  // a hull's box by its back faces (see kFragmentShader)
    g->glDisable(GL_SCISSOR_TEST);
    g->glViewport(0, 0, cube.atlas_width, cube.atlas_height);
    g->glClearColor(0.0f, 0.0f, 0.0f, 1.0f);
    g->glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    g->glEnable(GL_SCISSOR_TEST);
    g->glBindVertexArray(vao_hull);
    g->glUniform3f(loc_cam, static_cast<float>(cam.x()), static_cast<float>(cam.y()),
                   static_cast<float>(cam.z()));

    const GLsizei per_hull = static_cast<GLsizei>(hull_idx.size());
    const double n = near_m, f = far_m;
    const Eigen::Matrix3d world_to_cam = cube_to_world.transpose();
    const double radius = hull_half.maxCoeff();
    // A mirror hull wholly above the surface and, seen from the camera, wholly inside the
    // critical cone changes no texel: whatever it covers there would be a mirror image inside
    // the cone (anything underwater is nearer along a ray going up), which shows Snell's window
    // all the same. Not drawing it saves llvmpipe a draw; the margin of a texel covers the
    // rasteriser's snapping of the hull's edges.
    const double critical = std::acos(cos_critical) - 2.0 / p.face_px;
    // Hull and mirror-hull centres in the cube's frame, for culling against each face.
    for (size_t j = 0; j < robots.size(); ++j) {
      const Eigen::Vector3d& hc = robots[j].hull_center;
      const Eigen::Vector3d mirror = Eigen::Vector3d(hc.x(), hc.y(), -hc.z()) - cam;
      hull_cam[2 * j] = world_to_cam * (hc - cam);
      hull_cam[2 * j + 1] = world_to_cam * mirror;
      hull_wanted[2 * j] = static_cast<int>(j) != slot;  // not the camera's own hull
      const double range = mirror.norm();
      const bool in_window = hc.z() > radius && range > radius &&
                             std::acos(std::clamp(-mirror.z() / range, -1.0, 1.0)) +
                                     std::asin(radius / range) < critical;
      hull_wanted[2 * j + 1] = static_cast<int>(j) != slot && !(p.cull && in_window);
      // Each hull's proxy (see kFragmentShader): with culling, its silhouette's quad where the
      // camera is far enough from the hull; its box otherwise.
      for (int mirror = 0; mirror < 2; ++mirror) {
        const size_t h = 2 * j + mirror;
        hull_quad[h] = hull_wanted[h] && p.cull &&
                       silhouette_quad(mirror ? Eigen::Vector3d(hc.x(), hc.y(), -hc.z()) : hc,
                                       robots[j].rot, cam, mirror ? kHull | kMirrored : kHull,
                                       quad_scratch.data() + h * 4 * kFloats);
      }
    }
    const GLuint quad_base = static_cast<GLuint>(hull_verts.size() * hull_cam.size());
    int draws = 0;
    // First which hulls each face may show (their triangles, face after face, into one element
    // buffer), then one draw per face: in swarm_50 5 calls into llvmpipe per cube rather than
    // 53 runs of neighbouring hulls, 7 % off the drawing.
    face_draws.resize(cube.faces.size());
    size_t filled = 0;
    for (size_t fi = 0; fi < cube.faces.size(); ++fi) {
      const CubeFace& face = cube.faces[fi];
      const double a1 = face.a0 + face.w * face.step, b1 = face.b0 + face.h * face.step;
      // Side planes of the face's frustum, normals inward (camera frame).
      const Eigen::Vector3d planes[4] = {
          (face.r - face.a0 * face.f).normalized(), (a1 * face.f - face.r).normalized(),
          (face.u - face.b0 * face.f).normalized(), (b1 * face.f - face.u).normalized()};
      face_draws[fi].first = filled;
      for (size_t h = 0; h < hull_cam.size(); ++h) {
        if (!hull_wanted[h]) continue;
        if (p.cull) {
          // Outside the face's frustum (its four side planes, or behind the camera) by more
          // than the radius of the hull's bounding sphere: no fragment in the face.
          const Eigen::Vector3d& c = hull_cam[h];
          bool inside = c.dot(face.f) > -radius;
          for (const Eigen::Vector3d& pl : planes) inside = inside && pl.dot(c) > -radius;
          if (!inside) continue;
        }
        ++(hull_quad[h] ? stats.quads : stats.boxes);
        if (hull_quad[h]) {
          const GLuint q = quad_base + static_cast<GLuint>(4 * h);
          const uint32_t two[6] = {q, q + 1, q + 2, q, q + 2, q + 3};
          std::memcpy(face_idx.data() + filled, two, sizeof two);
          filled += 6;
        } else {
          std::memcpy(face_idx.data() + filled, all_idx.data() + h * per_hull,
                      sizeof(uint32_t) * per_hull);
          filled += per_hull;
        }
        ++draws;
      }
      face_draws[fi].count = filled - face_draws[fi].first;
    }
    if (filled > 0) {
      g->glBufferSubData(GL_ELEMENT_ARRAY_BUFFER, 0,
                         static_cast<GLsizeiptr>(filled * sizeof(uint32_t)), face_idx.data());
      if (p.cull) {
        g->glBindBuffer(GL_ARRAY_BUFFER, vbo_hull);
        g->glBufferSubData(GL_ARRAY_BUFFER,
                           static_cast<GLintptr>(hull_scratch.size() * sizeof(float)),
                           static_cast<GLsizeiptr>(quad_scratch.size() * sizeof(float)),
                           quad_scratch.data());
      }
    }
    for (size_t fi = 0; fi < cube.faces.size() && filled > 0; ++fi) {
      const CubeFace& face = cube.faces[fi];
      if (face_draws[fi].count == 0) continue;
      // View: rows right, up, -forward of the face in the world; translation to the camera.
      Eigen::Matrix4d view = Eigen::Matrix4d::Identity();
      Eigen::Matrix3d rw;
      rw.row(0) = (cube_to_world * face.r).transpose();
      rw.row(1) = (cube_to_world * face.u).transpose();
      rw.row(2) = -(cube_to_world * face.f).transpose();
      view.topLeftCorner<3, 3>() = rw;
      view.topRightCorner<3, 1>() = -rw * cam;
      const double a1 = face.a0 + face.w * face.step, b1 = face.b0 + face.h * face.step;
      const double l = face.a0 * n, rt = a1 * n, b = face.b0 * n, t = b1 * n;
      Eigen::Matrix4d proj = Eigen::Matrix4d::Zero();
      proj(0, 0) = 2.0 * n / (rt - l);
      proj(0, 2) = (rt + l) / (rt - l);
      proj(1, 1) = 2.0 * n / (t - b);
      proj(1, 2) = (t + b) / (t - b);
      proj(2, 2) = -(f + n) / (f - n);
      proj(2, 3) = -2.0 * f * n / (f - n);
      proj(3, 2) = -1.0;
      const Eigen::Matrix4f vp = (proj * view).cast<float>();  // column-major, as GL wants
      g->glUniformMatrix4fv(loc_view_proj, 1, GL_FALSE, vp.data());
      const Eigen::Vector3f fw = (cube_to_world * face.f).cast<float>();
      g->glUniform3f(loc_forward, fw.x(), fw.y(), fw.z());
      // The texel rays, as the tank's table has them: f + (a0 + (i + 0.5) step) r + (b0 + (j +
      // 0.5) step) u for texel (i, j) of the face, whose centre is at window x0 + i + 0.5.
      const Eigen::Vector3f ray0 =
          (cube_to_world * (face.f + face.a0 * face.r + face.b0 * face.u)).cast<float>();
      const Eigen::Vector3f dx = (cube_to_world * (face.step * face.r)).cast<float>();
      const Eigen::Vector3f dy = (cube_to_world * (face.step * face.u)).cast<float>();
      g->glUniform3f(loc_ray0, ray0.x(), ray0.y(), ray0.z());
      g->glUniform3f(loc_ray_dx, dx.x(), dx.y(), dx.z());
      g->glUniform3f(loc_ray_dy, dy.x(), dy.y(), dy.z());
      g->glUniform2f(loc_px0, static_cast<float>(face.x0), static_cast<float>(face.y0));
      g->glViewport(face.x0, face.y0, face.w, face.h);
      g->glScissor(face.x0, face.y0, face.w, face.h);
      g->glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(face_draws[fi].count), GL_UNSIGNED_INT,
                        reinterpret_cast<const void*>(sizeof(uint32_t) * face_draws[fi].first));
    }
    g->glBindVertexArray(0);
    if (draws > 0) {  // else no hull in view: the cleared target, without reading it back
      g->glPixelStorei(GL_PACK_ALIGNMENT, 1);
      g->glReadPixels(0, 0, cube.atlas_width, cube.atlas_height, GL_RED, GL_UNSIGNED_BYTE,
                      atlas.data());
      g->glReadPixels(0, 0, cube.atlas_width, cube.atlas_height, GL_DEPTH_COMPONENT, GL_FLOAT,
                      depth.data());
    }
    const Eigen::Matrix3d& rot = robots[slot].rot;  // the robot's yaw
    TexelPass tp;
    tp.c = static_cast<float>(rot(0, 0));
    tp.s = static_cast<float>(rot(1, 0));
    tp.cam = cam;
    tp.cam_x = static_cast<float>(cam.x());
    tp.cam_y = static_cast<float>(cam.y());
    tp.cam_z = static_cast<float>(cam.z());
    // The camera in the robot frame (for a per-camera cube, its table holds robot-frame rays).
    tp.q_x = tp.c * tp.cam_x + tp.s * tp.cam_y;
    tp.q_y = -tp.s * tp.cam_x + tp.c * tp.cam_y;
    tp.cyl_c = tp.cam_x * tp.cam_x + tp.cam_y * tp.cam_y - tank_radius * tank_radius;
    const size_t first = static_cast<size_t>(table) * atlas.size();
    tp.rx = tank_rays.rx.data() + first;
    tp.ry = tank_rays.ry.data() + first;
    tp.dz = tank_rays.dz.data() + first;
    tp.a = tank_rays.a.data() + first;
    tp.inv_a = tank_rays.inv_a.data() + first;
    tp.inv_dz = tank_rays.inv_dz.data() + first;
    tp.eye = tank_rays.eye.data() + first;
    tp.half_x = tank_half_x;
    tp.half_y = tank_half_y;
    tp.floor_z = tank_depth;
    tp.cos_critical = static_cast<float>(cos_critical);
    tp.water_lv = level[0];
    tp.wall_lv = level[kWall];
    tp.floor_lv = level[kFloor];
    tp.window_lv = static_cast<float>(p.window_level);
    tp.gain = static_cast<float>(p.exposure);
    tp.fade = fade.data();
    tp.last_bin = static_cast<int>(fade.size()) - 1;
    const bool hulls = draws > 0, lamps = !p.lamps.empty();
    // One instance of the pass per case, so that the vectorised loop has no branch on them.
    using Pass = void (Impl::*)(const TexelPass&, int32_t, int32_t, bool);
    static constexpr Pass kPass[2][2] = {
        {&Impl::shade_span<false, false>, &Impl::shade_span<false, true>},
        {&Impl::shade_span<true, false>, &Impl::shade_span<true, true>}};
    const Pass pass = kPass[box_tank][lamps];
    for (const Span& sp : spans) (this->*pass)(tp, sp.begin, sp.end, hulls);
  }

  // A quad that every ray from `cam` meeting the hull's ellipsoid about `center` (yaw `rot`)
  // passes through, as four vertices (kFloats each, material `code`) into `out`, its triangles
  // (0 1 2, 0 2 3) facing away from the camera; false, and nothing written, when the camera is
  // too near the hull for the quad (it would grow without bound). In the hull's frame scaled to
  // a unit sphere, the rays that meet the sphere from a point at distance L > 1 form a cone of
  // half-angle asin(1 / L) round the line to the centre; the square in the plane through the
  // centre normal to that line, of half-side L / sqrt(L^2 - 1) (the cone's radius there, plus
  // a margin for rounding), circumscribes the cone's section. The affine map back to the world
  // keeps lines, so every such ray still passes through the square's image.
  bool silhouette_quad(const Eigen::Vector3d& center, const Eigen::Matrix3d& rot,
                       const Eigen::Vector3d& cam, float code, float* out) const {
    constexpr double kMinDistance = 1.05;  // in hull radii: the quad is then 3.3 across
    constexpr double kMargin = 1e-3;
    const Eigen::Vector3d o = (rot.transpose() * (cam - center)).cwiseQuotient(hull_half);
    const double l2 = o.squaredNorm();
    if (!(l2 >= kMinDistance * kMinDistance)) return false;
    const double l = std::sqrt(l2);
    const Eigen::Vector3d e = -o / l;  // towards the centre
    const Eigen::Vector3d side = std::abs(e.z()) < 0.9 ? Eigen::Vector3d::UnitZ()
                                                       : Eigen::Vector3d::UnitX();
    const double half = (1.0 + kMargin) * l / std::sqrt(l2 - 1.0);
    const Eigen::Vector3d p1 = half * e.cross(side).normalized();
    const Eigen::Vector3d p2 = e.cross(p1);  // p1 x p2 = e: the quad faces along e, away
    const Eigen::Vector3d corners[4] = {-p1 - p2, p1 - p2, p1 + p2, p2 - p1};
    const float yaw_c = static_cast<float>(rot(0, 0)), yaw_s = static_cast<float>(rot(1, 0));
    for (const Eigen::Vector3d& q : corners) {
      out = put_vertex(out, center + rot * q.cwiseProduct(hull_half), code, center, yaw_c, yaw_s);
    }
    return true;
  }

  // What the per-texel pass needs: the cube's centre, the robot's yaw, the cube's ray table,
  // and copies of the renderer's constants. The pass reads them from a local copy, not from
  // the renderer: a load from memory under a condition (a select's operand) keeps GCC from
  // vectorising, a local's fields become registers.
  struct TexelPass {
    Eigen::Vector3d cam;        // world
    float cam_x, cam_y, cam_z;  // the same, single precision
    float c, s;                 // the robot's yaw, cosine and sine
    float q_x, q_y;             // the camera in the robot frame
    float cyl_c;                // |cam_xy|^2 - radius^2 (cylindrical tank), < 0 inside
    const float *rx, *ry, *dz, *a, *inv_a, *inv_dz, *eye;  // the cube's part of tank_rays
    float half_x, half_y, floor_z;  // the tank
    float cos_critical;
    float water_lv, wall_lv, floor_lv, window_lv, gain;
    const float* fade;
    int last_bin;
  };

  // Shades texels [begin, end) of one atlas row. First the tank alone, for every texel: a loop
  // written with selects rather than branches and on 32-bit lanes only, so that GCC vectorises
  // it, then the lamps for the texels in Snell's window; then, where the rasteriser drew a hull
  // (a small part of the texels), the hull instead if it is nearer than the tank. Every pixel
  // in a texel shows its level.
  template <bool kBox, bool kLamps>
  SHOAL_TEXEL_CLONES void shade_span(const TexelPass& pass, int32_t begin, int32_t end,
                                     bool hulls) {
    const TexelPass tp = pass;
    // The levels go to a stack buffer first: nothing the loop reads can alias it, so GCC needs
    // no run-time alias checks to vectorise.
    float v[kTexelBlock];
    int32_t window[kTexelBlock];  // with lamps: the texel shows Snell's window
    for (int32_t b = begin; b < end; b += kTexelBlock) {
      const int n = std::min<int32_t>(kTexelBlock, end - b);
      for (int i = 0; i < n; ++i) {
        const int32_t t = b + i;
        bool wall;
        const float dist = tank_distance<kBox>(tp, t, &wall);
        const bool mirrored = dist * tp.dz[t] < -tp.cam_z;  // met above the surface
        v[i] = texel_level<false>(tp, t, wall ? tp.wall_lv : tp.floor_lv, dist, mirrored);
        if constexpr (kLamps) window[i] = mirrored & (-tp.dz[t] > tp.cos_critical);
      }
      // The lamps in a scalar pass over the window's texels only, the loop above stays vector.
      if constexpr (kLamps) {
        for (int i = 0; i < n; ++i) {
          if (window[i]) v[i] = texel_level<true>(tp, b + i, 0.0f, 0.0f, /*mirrored=*/true);
        }
      }
      uint8_t* out = shade.data() + 1 + b;
      for (int i = 0; i < n; ++i) out[i] = gray(v[i]);
    }
    if (!hulls) return;
    const float fn = static_cast<float>(far_m * near_m), fl = static_cast<float>(far_m);
    const float fmn = static_cast<float>(far_m - near_m);
    const float hull_lv = level[kHull];
    // In locals: a byte store may alias anything, so GCC would reload the members per texel.
    const uint8_t* code = atlas.data();
    const float* window_depth = depth.data();
    uint8_t* out = shade.data() + 1;
    for (int32_t t = begin; t < end; ++t) {
      if (t + 8 <= end) {  // most texels show no hull: skip them eight at a time
        uint64_t eight;
        std::memcpy(&eight, code + t, sizeof eight);
        if (eight == 0) {
          t += 7;
          continue;
        }
      }
      if (code[t] == kNothing) continue;
      bool wall;
      const float dist = tank_distance<kBox>(tp, t, &wall);
      const float hull_eye = fn / (fl - window_depth[t] * fmn);  // eye depth from window depth
      if (!(hull_eye < dist * tp.eye[t])) continue;
      out[t] = gray(texel_level<kLamps>(tp, t, hull_lv, hull_eye / tp.eye[t],
                                        (code[t] & kMirrored) != 0));
    }
  }

  // Distance along texel t's ray from the camera to the tank (walls or floor, or their mirror
  // images above the surface), and whether it meets a wall.
  template <bool kBox>
  float tank_distance(const TexelPass& tp, int32_t t, bool* wall) const {
    float t_wall;
    if constexpr (kBox) {
      const float dx = tp.c * tp.rx[t] - tp.s * tp.ry[t], dy = tp.s * tp.rx[t] + tp.c * tp.ry[t];
      const float tx = ((dx > 0 ? tp.half_x : -tp.half_x) - tp.cam_x) / dx;
      const float ty = ((dy > 0 ? tp.half_y : -tp.half_y) - tp.cam_y) / dy;
      t_wall = std::min(std::abs(dx) > 1e-9f ? tx : 1e9f, std::abs(dy) > 1e-9f ? ty : 1e9f);
    } else {
      // |p + t d| = radius in the horizontal plane; the camera is inside: the larger root.
      const float b = tp.q_x * tp.rx[t] + tp.q_y * tp.ry[t];
      // cyl_c < 0 inside the tank, so the discriminant is positive.
      t_wall = (std::sqrt(std::max(0.0f, b * b - tp.cyl_c * tp.a[t])) - b) * tp.inv_a[t];
    }
    const float t_floor = ((tp.inv_dz[t] > 0.0f ? tp.floor_z : -tp.floor_z) - tp.cam_z) *
                          tp.inv_dz[t];
    *wall = t_wall < t_floor;
    return std::min(t_wall, t_floor);
  }

  // Brightness (before the 8-bit clamp) of texel t showing a material of level lv at `range`
  // along its ray: the level fading into the water with the range; where the ray meets a
  // mirror image inside the critical cone it leaves through the surface instead, showing the
  // room (and lamps) fading over the underwater part of the ray.
  template <bool kLamps>
  float texel_level(const TexelPass& tp, int32_t t, float lv, float range, bool mirrored) const {
    const float up = -tp.dz[t];  // world z is down
    const bool window = mirrored & (up > tp.cos_critical);  // &: no branch
    lv = window ? tp.window_lv : lv;
    range = window ? tp.cam_z / up : range;
    if constexpr (kLamps) {
      if (window) {
        const float rx = tp.rx[t], ry = tp.ry[t];
        lv += lamp_light(Eigen::Vector3d(tp.c * rx - tp.s * ry, tp.s * rx + tp.c * ry, -up),
                         tp.cam);
      }
    }
    const float inv_step = static_cast<float>(1.0 / kFadeStep_m);
    const int bin = std::clamp(static_cast<int>(range * inv_step + 0.5f), 0, tp.last_bin);
    return (tp.water_lv + (lv - tp.water_lv) * tp.fade[bin]) * tp.gain;
  }

  static uint8_t gray(float v) {
    return static_cast<uint8_t>(std::min(255.0f, std::max(0.0f, v + 0.5f)));
  }

  // Per pixel of the raw frame, the gray level of the texel it falls in (0 outside the field of
  // view): the lookup is in raw order already.
  void compose(int view, uint8_t* out) const {
    const int n = cube.image_width * cube.image_height;
    const uint8_t* level = shade.data();
    if (!lut16.empty()) {
      const uint16_t* lut = lut16.data() + static_cast<size_t>(view) * n;
      for (int k = 0; k < n; ++k) out[k] = level[lut[k]];
      return;
    }
    const int32_t* lut = lut32.data() + static_cast<size_t>(view) * n;
    for (int k = 0; k < n; ++k) out[k] = level[lut[k]];
  }

  // Lamp light along the world-frame unit ray d from `cam` refracted out through the surface
  // (Snell's law).
  float lamp_light(const Eigen::Vector3d& d, const Eigen::Vector3d& cam) const {
    const Eigen::Vector3d s = cam + d * (cam.z() / -d.z());
    const double horiz = std::hypot(d.x(), d.y());
    const double sin_air = std::min(1.0, p.refractive_index * horiz);
    Eigen::Vector3d air(0.0, 0.0, -1.0);
    if (horiz > 0.0) {
      air = Eigen::Vector3d(d.x() / horiz * sin_air, d.y() / horiz * sin_air,
                            -std::sqrt(1.0 - sin_air * sin_air));
    }
    float light = 0.0f;
    for (const Lamp& lamp : p.lamps) {
      const Eigen::Vector3d l = lamp.position_m - s;
      const double along = l.dot(air);
      if (along > 0.0 && l.squaredNorm() - along * along < lamp.radius_m * lamp.radius_m) {
        light += static_cast<float>(lamp.level);
      }
    }
    return light;
  }
};

Renderer::Renderer(const BluebotModel& robot, const TankSpec& tank, const RenderParams& p,
                   uint64_t seed)
    : impl_(std::make_unique<Impl>(robot, tank, p, seed)) {}

Renderer Renderer::from_scenario(const Scenario& s) {
  ConfigNode sim = s.sim;
  const RenderParams p = load_render_params(sim.child("render"));
  return Renderer(s.robot, s.tank, p, derive_seed(s.seed, /*stream=*/4));
}

Renderer::Renderer(Renderer&&) noexcept = default;
Renderer& Renderer::operator=(Renderer&&) noexcept = default;
Renderer::~Renderer() = default;

void Renderer::set_scene(const std::vector<RobotPose>& robots) { impl_->set_scene(robots); }
void Renderer::render(int robot_id, int camera, uint8_t* out) {
  impl_->render(robot_id, camera, out);
}
void Renderer::render_frame(int robot_id, int camera, uint64_t frame, uint8_t* out) {
  impl_->render_frame(robot_id, camera, frame, out);
}
int Renderer::width() const { return impl_->cube.image_width; }
int Renderer::height() const { return impl_->cube.image_height; }
std::string Renderer::gl_renderer() const { return gl::renderer_string(); }
const RenderParams& Renderer::params() const { return impl_->p; }
const RenderStats& Renderer::stats() const { return impl_->stats; }

}  // namespace shoal::sim
