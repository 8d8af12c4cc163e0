// The lens model: the optical axis lands on the calibrated centre, projection and
// back-projection invert each other across the field of view, and the field of view ends where
// the configuration says.
#include <gtest/gtest.h>

#include <Eigen/LU>

#include <cmath>

#include "shoal/frames.h"
#include "shoal/lens.h"

namespace shoal {
namespace {

TEST(Lens, OpticalAxisMapsToCalibratedCentre) {
  FisheyeLens lens{LensParams{}};
  double u = 0, v = 0;
  ASSERT_TRUE(lens.ray_to_pixel(Eigen::Vector3d(0, 0, 1), &u, &v));
  // Centre (row, col) = (989.066, 1240.888) at 2592 x 1944, scaled by 10.125.
  EXPECT_NEAR(u, (1240.888 + 0.5) / 10.125 - 0.5, 1e-9);
  EXPECT_NEAR(v, (989.066 + 0.5) / 10.125 - 0.5, 1e-9);
}

TEST(Lens, RoundTripAcrossFieldOfView) {
  FisheyeLens lens{LensParams{}};
  int checked = 0;
  for (double theta_deg = 0.0; theta_deg <= 94.9; theta_deg += 2.5) {
    for (double phi_deg = -180.0; phi_deg < 180.0; phi_deg += 15.0) {
      const double t = deg2rad(theta_deg), p = deg2rad(phi_deg);
      const Eigen::Vector3d ray(std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t));
      double u, v;
      if (!lens.ray_to_pixel(ray, &u, &v)) continue;  // off the image (the circle is cropped)
      Eigen::Vector3d back;
      ASSERT_TRUE(lens.pixel_to_ray(u, v, &back)) << theta_deg << " " << phi_deg;
      EXPECT_LT((back - ray).norm(), 1e-9) << theta_deg << " " << phi_deg;
      ++checked;
    }
  }
  EXPECT_GT(checked, 400);
}

TEST(Lens, PixelRoundTripOverWholeImage) {
  LensParams p;
  p.width_px = 128;  // resolution is configurable: the model scales
  p.height_px = 96;
  FisheyeLens lens(p);
  for (int v = 0; v < p.height_px; v += 7) {
    for (int u = 0; u < p.width_px; u += 7) {
      Eigen::Vector3d ray;
      if (!lens.pixel_to_ray(u, v, &ray)) continue;
      double u2, v2;
      ASSERT_TRUE(lens.ray_to_pixel(ray, &u2, &v2));
      EXPECT_NEAR(u2, u, 1e-6);
      EXPECT_NEAR(v2, v, 1e-6);
    }
  }
}

TEST(Lens, FieldOfViewEndsAtHalfAngle) {
  FisheyeLens lens{LensParams{}};
  double u, v;
  // 96 degrees off axis is outside a 190 degree lens.
  const double t = deg2rad(96.0);
  EXPECT_FALSE(lens.ray_to_pixel(Eigen::Vector3d(std::sin(t), 0, std::cos(t)), &u, &v));
  // Straight down the image column at 90 degrees is inside and on the image.
  const double t2 = deg2rad(90.0);
  EXPECT_TRUE(lens.ray_to_pixel(Eigen::Vector3d(0, std::sin(t2), std::cos(t2)), &u, &v));
}

TEST(Lens, CameraMountPointsAxisAtAzimuth) {
  const Eigen::Matrix3d r = camera_to_robot(deg2rad(80.0));
  const Eigen::Vector3d axis = r * Eigen::Vector3d(0, 0, 1);
  EXPECT_NEAR(rad2deg(bearing_of(axis)), 80.0, 1e-12);
  EXPECT_NEAR(pitch_of(axis), 0.0, 1e-12);
  // Image down is world down; the matrix is a proper rotation.
  EXPECT_NEAR((r * Eigen::Vector3d(0, 1, 0)).z(), 1.0, 1e-12);
  EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
}

}  // namespace
}  // namespace shoal
