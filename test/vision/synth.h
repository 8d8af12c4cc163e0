// Test images made from the lens model alone: each LED centre is projected into each camera with
// ray_to_pixel and drawn as an anti-aliased disc
// of the emitter's physical size (at least the optics' blur). The truth comes from the same poses, never from the vision.
// The images are raw frames, as the cameras deliver them and the vision takes them: the lens
// model's upright pixel (x, y) is drawn at raw pixel (h - 1 - y, w - 1 - x) (image_t.lcm).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "shoal/bluebot.h"
#include "shoal/frames.h"
#include "shoal/lens.h"

namespace shoal::vision::test {

// A leader relative to the observer: LED1 at distance, bearing and pitch; yaw relative to the
// observer's x axis.
struct RelPose {
  double distance_m, bearing_rad, pitch_rad, yaw_rad;
  Eigen::Vector3d led1() const {
    return distance_m * Eigen::Vector3d(std::cos(pitch_rad) * std::cos(bearing_rad),
                                        std::cos(pitch_rad) * std::sin(bearing_rad),
                                        std::sin(pitch_rad));
  }
};

// The three LED positions in the observer's frame.
inline std::array<Eigen::Vector3d, 3> led_points(const BluebotModel& m, const RelPose& pose) {
  std::array<Eigen::Vector3d, 3> pts;
  const Eigen::Matrix3d r = rot_z(pose.yaw_rad);
  for (int i = 0; i < 3; ++i) pts[i] = pose.led1() + r * (m.leds_m[i] - m.leds_m[0]);
  return pts;
}

// Mirror image of a point in the water surface, for an observer whose LED1 is `observer_depth_m`
// below the surface (no roll or pitch, so the observer's z is the world's depth axis).
inline Eigen::Vector3d mirrored(const Eigen::Vector3d& p, double observer_depth_m) {
  return Eigen::Vector3d(p.x(), p.y(), -2.0 * observer_depth_m - p.z());
}

class Synth {
 public:
  explicit Synth(const BluebotModel& m)
      : model_(m), lens_(m.lens), w_(m.lens.width_px), h_(m.lens.height_px) {
    for (auto& img : images_) img.assign(static_cast<size_t>(w_ * h_), 0);
  }
  void clear() {
    for (auto& img : images_) std::fill(img.begin(), img.end(), 0);
  }
  // Draws an LED at p (observer's robot frame) into every camera that sees it: an emitter of
  // physical radius kLedRadiusM seen as an anti-aliased disc (value = 255 * covered area of the
  // pixel, 8 x 8 supersampled), never smaller than the optics' blur, kMinSpotRadiusPx.
  static constexpr double kLedRadiusM = 0.0035;
  static constexpr double kMinSpotRadiusPx = 0.6;
  void draw_led(const Eigen::Vector3d& p) {
    for (int cam = 0; cam < 2; ++cam) {
      double u, v, u2, v2;
      if (!project(cam, p, &u, &v)) continue;
      // Apparent radius: project a point kLedRadiusM aside, perpendicular to the line of sight.
      Eigen::Vector3d side = p.cross(Eigen::Vector3d::UnitZ());
      if (side.norm() < 1e-6 * p.norm()) side = p.cross(Eigen::Vector3d::UnitX());
      side *= kLedRadiusM / side.norm();
      double r = kMinSpotRadiusPx;
      if (project(cam, p + side, &u2, &v2)) r = std::max(r, std::hypot(u2 - u, v2 - v));
      draw_aa_disc(cam, u, v, r, 255.0);
    }
  }
  // Adds peak * (covered fraction of each pixel) for a disc; light adds up and saturates.
  void draw_aa_disc(int cam, double u, double v, double radius_px, double peak) {
    constexpr int kSub = 8;
    const int x0 = static_cast<int>(std::floor(u - radius_px - 0.5));
    const int x1 = static_cast<int>(std::ceil(u + radius_px + 0.5));
    const int y0 = static_cast<int>(std::floor(v - radius_px - 0.5));
    const int y1 = static_cast<int>(std::ceil(v + radius_px + 0.5));
    const double r2 = radius_px * radius_px;
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        if (x < 0 || y < 0 || x >= w_ || y >= h_) continue;
        int in = 0;
        for (int sy = 0; sy < kSub; ++sy) {
          for (int sx = 0; sx < kSub; ++sx) {
            const double dx = x - 0.5 + (sx + 0.5) / kSub - u;
            const double dy = y - 0.5 + (sy + 0.5) / kSub - v;
            in += dx * dx + dy * dy <= r2;
          }
        }
        if (in == 0) continue;
        uint8_t& px = pixel(cam, x, y);
        const double val = px + peak * in / (kSub * kSub);
        px = static_cast<uint8_t>(std::min(255L, std::lround(val)));
      }
    }
  }
  bool project(int cam, const Eigen::Vector3d& p, double* u, double* v) const {
    const Eigen::Matrix3d c2r = camera_to_robot(model_.cameras[cam].azimuth_rad);
    return lens_.ray_to_pixel(c2r.transpose() * (p - model_.cameras[cam].position_m), u, v);
  }
  // Draws a point as a disc of `radius_px` (a lamp, or glare) into every camera that sees it.
  void draw_point(const Eigen::Vector3d& p, double radius_px = 1.5, int peak = 255) {
    for (int cam = 0; cam < 2; ++cam) {
      const Eigen::Matrix3d c2r = camera_to_robot(model_.cameras[cam].azimuth_rad);
      const Eigen::Vector3d ray = c2r.transpose() * (p - model_.cameras[cam].position_m);
      double u, v;
      if (!lens_.ray_to_pixel(ray, &u, &v)) continue;
      draw_disc(cam, u, v, radius_px, peak);
    }
  }
  void draw_disc(int cam, double u, double v, double radius_px, int peak) {
    const int r = static_cast<int>(std::ceil(radius_px + 1.0));
    for (int y = static_cast<int>(std::floor(v)) - r; y <= static_cast<int>(std::ceil(v)) + r; ++y) {
      for (int x = static_cast<int>(std::floor(u)) - r; x <= static_cast<int>(std::ceil(u)) + r; ++x) {
        if (x < 0 || y < 0 || x >= w_ || y >= h_) continue;
        const double d = std::hypot(x - u, y - v);
        const double cover = std::clamp(radius_px + 0.5 - d, 0.0, 1.0);  // soft edge, 1 px wide
        const int val = static_cast<int>(std::lround(peak * cover));
        uint8_t& px = pixel(cam, x, y);
        px = static_cast<uint8_t>(std::max<int>(px, val));
      }
    }
  }
  void draw_leader(const RelPose& pose) {
    for (const auto& p : led_points(model_, pose)) draw_led(p);
  }
  // The raw frames.
  const uint8_t* left() const { return images_[0].data(); }
  const uint8_t* right() const { return images_[1].data(); }

 private:
  // The raw frame's pixel showing upright pixel (x, y) (column, row) of camera `cam`.
  uint8_t& pixel(int cam, int x, int y) {
    return images_[static_cast<size_t>(cam)][static_cast<size_t>(w_ * h_ - 1 - (y * w_ + x))];
  }

  BluebotModel model_;
  FisheyeLens lens_;
  int w_, h_;
  std::array<std::vector<uint8_t>, 2> images_;
};

}  // namespace shoal::vision::test
