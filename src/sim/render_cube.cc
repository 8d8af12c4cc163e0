#include "shoal/sim/render_cube.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace shoal::sim {
namespace {

struct FaceAxes {
  Eigen::Vector3d f, u;
};

// All six faces; the lens decides which are used. Up is image-up (-y) for the four faces around
// the optical axis' equator and +z for the faces along y.
const std::array<FaceAxes, 6>& all_faces() {
  static const std::array<FaceAxes, 6> faces{{
      {{0, 0, 1}, {0, -1, 0}},
      {{1, 0, 0}, {0, -1, 0}},
      {{-1, 0, 0}, {0, -1, 0}},
      {{0, 1, 0}, {0, 0, 1}},
      {{0, -1, 0}, {0, 0, 1}},
      {{0, 0, -1}, {0, -1, 0}},
  }};
  return faces;
}

int face_of(const Eigen::Vector3d& p) {
  int best = 0;
  double best_dot = -std::numeric_limits<double>::infinity();
  for (int k = 0; k < 6; ++k) {
    const double d = p.dot(all_faces()[k].f);
    if (d > best_dot) best_dot = d, best = k;
  }
  return best;
}

}  // namespace

CubeLayout build_cube_layout(const FisheyeLens& lens, int face_px) {
  return build_cube_layout(lens, face_px, {Eigen::Matrix3d::Identity()});
}

CubeLayout build_cube_layout(const FisheyeLens& lens, int face_px,
                             const std::vector<Eigen::Matrix3d>& view_to_cube) {
  if (face_px < 8) throw std::invalid_argument("cube layout: face_px must be at least 8");
  if (view_to_cube.empty()) throw std::invalid_argument("cube layout: no views");
  CubeLayout c;
  c.image_width = lens.width();
  c.image_height = lens.height();
  c.views = static_cast<int>(view_to_cube.size());
  const int n = c.image_width * c.image_height;
  const size_t total = static_cast<size_t>(n) * view_to_cube.size();
  c.rays.resize(n);
  c.lut.assign(total, LutEntry{});
  std::vector<int> face(total, -1);
  std::vector<Eigen::Vector2d> ab(total);
  const double inf = std::numeric_limits<double>::infinity();
  std::array<Eigen::Vector4d, 6> box;  // a_min, a_max, b_min, b_max per face
  box.fill(Eigen::Vector4d(inf, -inf, inf, -inf));

  std::vector<uint8_t> inside(n, 0);
  for (int v = 0; v < c.image_height; ++v) {
    for (int u = 0; u < c.image_width; ++u) {
      const int k = v * c.image_width + u;
      Eigen::Vector3d ray;
      inside[k] = lens.pixel_to_ray(u, v, &ray);
      c.rays[k] = ray.cast<float>();
      for (size_t view = 0; view < view_to_cube.size(); ++view) {
        const size_t q = view * n + k;
        if (!inside[k]) continue;
        const Eigen::Vector3d p = view_to_cube[view] * ray;
        const int fi = face_of(p);
        const FaceAxes& fa = all_faces()[fi];
        const Eigen::Vector3d r = fa.f.cross(fa.u);
        const double df = p.dot(fa.f);
        ab[q] = Eigen::Vector2d(p.dot(r) / df, p.dot(fa.u) / df);
        face[q] = fi;
        Eigen::Vector4d& b = box[fi];
        b[0] = std::min(b[0], ab[q].x());
        b[1] = std::max(b[1], ab[q].x());
        b[2] = std::min(b[2], ab[q].y());
        b[3] = std::max(b[3], ab[q].y());
      }
    }
  }

  const double step = 2.0 / face_px;
  std::array<int, 6> slot;
  slot.fill(-1);
  int x = 0, height = 0;
  for (int fi = 0; fi < 6; ++fi) {
    const Eigen::Vector4d& b = box[fi];
    if (!(b[0] <= b[1])) continue;
    CubeFace cf;
    cf.f = all_faces()[fi].f;
    cf.u = all_faces()[fi].u;
    cf.r = cf.f.cross(cf.u);
    cf.step = step;
    // Texel edges on the full face's grid (a = -1 + k * step), one texel of margin.
    const int i0 = std::max(0, static_cast<int>(std::floor((b[0] + 1.0) / step)) - 1);
    const int i1 = std::min(face_px, static_cast<int>(std::ceil((b[1] + 1.0) / step)) + 1);
    const int j0 = std::max(0, static_cast<int>(std::floor((b[2] + 1.0) / step)) - 1);
    const int j1 = std::min(face_px, static_cast<int>(std::ceil((b[3] + 1.0) / step)) + 1);
    cf.a0 = -1.0 + i0 * step;
    cf.b0 = -1.0 + j0 * step;
    cf.w = i1 - i0;
    cf.h = j1 - j0;
    cf.x0 = x;
    cf.y0 = 0;
    x += cf.w;
    height = std::max(height, cf.h);
    slot[fi] = static_cast<int>(c.faces.size());
    c.faces.push_back(cf);
  }
  c.atlas_width = x;
  c.atlas_height = height;

  for (size_t q = 0; q < total; ++q) {
    if (face[q] < 0) continue;
    const CubeFace& cf = c.faces[slot[face[q]]];
    const int i = std::clamp(static_cast<int>(std::floor((ab[q].x() - cf.a0) / step)), 0, cf.w - 1);
    const int j = std::clamp(static_cast<int>(std::floor((ab[q].y() - cf.b0) / step)), 0, cf.h - 1);
    c.lut[q].index = (cf.y0 + j) * c.atlas_width + cf.x0 + i;
  }

  // Densest spacing between neighbouring pixels: bounds a blob's footprint in pixels.
  double min_rad = inf;
  for (int v = 0; v + 1 < c.image_height; ++v) {
    for (int u = 0; u + 1 < c.image_width; ++u) {
      const int k = v * c.image_width + u;
      if (!inside[k] || !inside[k + 1] || !inside[k + c.image_width]) continue;
      const Eigen::Vector3f& p = c.rays[k];
      min_rad = std::min<double>(min_rad, (p - c.rays[k + 1]).norm());
      min_rad = std::min<double>(min_rad, (p - c.rays[k + c.image_width]).norm());
    }
  }
  c.max_px_per_rad = min_rad < inf && min_rad > 0.0 ? 1.0 / min_rad : 1.0;
  return c;
}

}  // namespace shoal::sim
