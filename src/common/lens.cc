#include "shoal/lens.h"

#include <cmath>
#include <stdexcept>

#include "shoal/fmath.h"

namespace shoal {
namespace {
constexpr int kTableSize = 2048;
}

FisheyeLens::FisheyeLens(const LensParams& p) : p_(p) {
  if (p_.width_px <= 0 || p_.height_px <= 0) throw std::invalid_argument("lens: bad image size");
  scale_u_ = p_.calib_width_px / p_.width_px;
  scale_v_ = p_.calib_height_px / p_.height_px;
  // theta(rho) rises monotonically from 0; find where it reaches half the field of view.
  const double half_fov = 0.5 * p_.fov_rad;
  double lo = 0.0, hi = 1.0;
  while (theta_of_rho(hi) < half_fov) {
    hi *= 2.0;
    if (hi > 1e6) throw std::invalid_argument("lens: polynomial never reaches the field of view");
  }
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (theta_of_rho(mid) < half_fov ? lo : hi) = mid;
  }
  rho_max_ = hi;
  theta_table_.resize(kTableSize + 1);
  for (int i = 0; i <= kTableSize; ++i) theta_table_[i] = theta_of_rho(rho_max_ * i / kTableSize);
  for (int i = 1; i <= kTableSize; ++i) {
    if (!(theta_table_[i] > theta_table_[i - 1])) {
      throw std::invalid_argument("lens: polynomial is not monotonic inside the field of view");
    }
  }
}

double FisheyeLens::poly(double rho) const {
  double r = 0.0;
  for (int i = static_cast<int>(p_.poly.size()) - 1; i >= 0; --i) r = r * rho + p_.poly[i];
  return r;
}

// OCamCalib's sensor frame has the optical axis along -z: a ray (x, y, poly(rho)) with poly < 0
// on axis. The angle from the axis is atan2(rho, -poly(rho)).
double FisheyeLens::theta_of_rho(double rho) const { return std::atan2(rho, -poly(rho)); }

double FisheyeLens::rho_of_theta(double theta) const {
  // Table lookup, then Newton on the exact polynomial (converges in a few steps).
  const double half_fov = 0.5 * p_.fov_rad;
  if (theta <= 0.0) return 0.0;
  if (theta > half_fov) return -1.0;
  int lo = 0, hi = kTableSize;
  while (hi - lo > 1) {
    const int mid = (lo + hi) / 2;
    (theta_table_[mid] < theta ? lo : hi) = mid;
  }
  const double t0 = theta_table_[lo], t1 = theta_table_[hi];
  double rho = rho_max_ * (lo + (theta - t0) / (t1 - t0)) / kTableSize;
  for (int i = 0; i < 6; ++i) {
    const double h = 1e-3;
    const double f = theta_of_rho(rho) - theta;
    const double df = (theta_of_rho(rho + h) - theta_of_rho(rho - h)) / (2.0 * h);
    if (df <= 0.0) break;
    const double step = f / df;
    rho -= step;
    if (std::fabs(step) < 1e-10) break;
  }
  return rho;
}

double FisheyeLens::off_axis_angle(const Eigen::Vector3d& ray) {
  return std::atan2(shoal::hypot(ray.x(), ray.y()), ray.z());
}

bool FisheyeLens::pixel_to_ray(double u, double v, Eigen::Vector3d* ray) const {
  // Image pixel centre -> full-resolution sensor coordinates (row, col).
  const double row = (v + 0.5) * scale_v_ - 0.5;
  const double col = (u + 0.5) * scale_u_ - 0.5;
  const double dr = row - p_.center_row_px, dc = col - p_.center_col_px;
  const double inv_det = 1.0 / (p_.c - p_.d * p_.e);
  const double xs = inv_det * (dr - p_.d * dc);           // along rows
  const double ys = inv_det * (-p_.e * dr + p_.c * dc);   // along columns
  const double rho = shoal::hypot(xs, ys);
  const double zs = poly(rho);
  // Sensor (xs: rows, ys: cols, zs: backward) -> camera (x: cols, y: rows, z: forward).
  Eigen::Vector3d r(ys, xs, -zs);
  *ray = r.normalized();
  return rho <= rho_max_;
}

bool FisheyeLens::ray_to_pixel(const Eigen::Vector3d& ray, double* u, double* v) const {
  const double n = ray.norm();
  if (!(n > 0.0)) return false;
  const double theta = off_axis_angle(ray);
  const double rho = rho_of_theta(theta);
  if (rho < 0.0) return false;
  const double planar = shoal::hypot(ray.x(), ray.y());
  const double xs = planar > 0.0 ? ray.y() / planar * rho : 0.0;  // rows
  const double ys = planar > 0.0 ? ray.x() / planar * rho : 0.0;  // cols
  const double row = p_.c * xs + p_.d * ys + p_.center_row_px;
  const double col = p_.e * xs + ys + p_.center_col_px;
  *v = (row + 0.5) / scale_v_ - 0.5;
  *u = (col + 0.5) / scale_u_ - 0.5;
  return *u >= -0.5 && *u <= p_.width_px - 0.5 && *v >= -0.5 && *v <= p_.height_px - 0.5;
}

}  // namespace shoal
