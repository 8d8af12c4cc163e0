// The cube map behind fisheye images: which cube faces (and which part of each) the lens sees,
// how they are packed into one render target, and, per fisheye pixel, where to sample it. One
// cube can serve several views that share a centre (a robot's two cameras), each with its own
// lookup table. Pure geometry, no OpenGL: built once per Renderer from the shared lens model.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <vector>

#include "shoal/lens.h"

namespace shoal::sim {

// One (cropped) cube face, in the cube's frame (for a single view, the camera frame: z optical
// axis, x image right, y image down).
// A direction p lands at tangent coordinates a = p.r / p.f, b = p.u / p.f; texel (i, j) of the
// face has its centre at a = a0 + (i + 0.5) * step, b = b0 + (j + 0.5) * step and sits at
// (x0 + i, y0 + j) of the target (y counted from the bottom row, as OpenGL reads it back).
struct CubeFace {
  Eigen::Vector3d f, r, u;  // forward, right, up; r = f x u
  double a0 = 0.0, b0 = 0.0, step = 0.0;
  int x0 = 0, y0 = 0, w = 0, h = 0;
};

// Where a fisheye pixel samples the target: the texel its ray falls in (nearest).
struct LutEntry {
  int32_t index = -1;  // -1: pixel outside the field of view
};

struct CubeLayout {
  std::vector<CubeFace> faces;
  int atlas_width = 0, atlas_height = 0;
  int image_width = 0, image_height = 0;
  int views = 1;
  std::vector<LutEntry> lut;         // per view, image_width * image_height row-major, view after
                                     // view
  std::vector<Eigen::Vector3f> rays;  // unit ray per pixel, camera frame
  double max_px_per_rad = 0.0;       // densest pixel spacing of the image, pixels per radian
};

// face_px texels span a face's 90 degrees. Each face is cropped to what the lens sees (plus a
// texel), at the full face's texel density. The cube's frame is the camera frame.
CubeLayout build_cube_layout(const FisheyeLens& lens, int face_px);
// One cube for several views of the same lens from one centre: view_to_cube[v] rotates view v's
// camera frame into the cube's frame. The faces and crops cover what any view sees.
CubeLayout build_cube_layout(const FisheyeLens& lens, int face_px,
                             const std::vector<Eigen::Matrix3d>& view_to_cube);

}  // namespace shoal::sim
