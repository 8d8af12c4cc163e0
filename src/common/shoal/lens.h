// The fisheye lens: Scaramuzza's omnidirectional polynomial (OCamCalib), shared by the renderer
// (pixel -> ray, to resample) and the vision (pixel -> ray, to measure), and tested for round trip.
//
// Camera frame (OpenCV convention): z along the optical axis, x toward increasing image column,
// y toward increasing image row. Pixel coordinates: (u = column, v = row) with pixel centres at
// integers. The calibration is at full sensor resolution and scales to the image size.
#pragma once

#include <Eigen/Core>

#include <array>
#include <vector>

namespace shoal {

struct LensParams {
  double calib_width_px = 2592.0;
  double calib_height_px = 1944.0;
  double center_row_px = 989.066;   // full resolution
  double center_col_px = 1240.888;
  double c = 1.000095, d = 1.3488e-4, e = -2.7664e-5;  // affine (sensor misalignment)
  std::array<double, 5> poly{-550.6325, 0.0, 4.1997e-4, -3.65763e-8, 2.906e-10};  // a0..a4
  double fov_rad = 190.0 * 3.14159265358979323846 / 180.0;  // full field of view
  int width_px = 256;
  int height_px = 192;
};

class FisheyeLens {
 public:
  explicit FisheyeLens(const LensParams& p);

  int width() const { return p_.width_px; }
  int height() const { return p_.height_px; }
  const LensParams& params() const { return p_; }

  // Unit ray in the camera frame for pixel (u, v). False when the pixel lies outside the
  // field of view (the ray is still filled).
  bool pixel_to_ray(double u, double v, Eigen::Vector3d* ray) const;
  // Pixel of a direction in the camera frame. False when the direction is outside the field of
  // view or its pixel is outside the image.
  bool ray_to_pixel(const Eigen::Vector3d& ray, double* u, double* v) const;
  // Angle from the optical axis, radians.
  static double off_axis_angle(const Eigen::Vector3d& ray);

 private:
  double poly(double rho) const;
  double theta_of_rho(double rho) const;
  double rho_of_theta(double theta) const;

  LensParams p_;
  double scale_u_, scale_v_;  // full-resolution pixels per image pixel
  double rho_max_;            // full-resolution radius at the edge of the field of view
  std::vector<double> theta_table_;  // theta at evenly spaced rho in [0, rho_max_]
};

}  // namespace shoal
