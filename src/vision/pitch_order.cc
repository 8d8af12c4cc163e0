#include "shoal/vision/pitch_order.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "shoal/fmath.h"
#include "shoal/frames.h"

namespace shoal::vision {

namespace {

double azimuth(const Eigen::Vector3d& r) { return std::atan2(r.y(), r.x()); }
double pitch(const Eigen::Vector3d& r) { return std::atan2(r.z(), shoal::hypot(r.x(), r.y())); }

}  // namespace

bool parse_pitch_order(const Eigen::Vector3d rays[3], const BluebotModel& robot,
                       LeaderObservation* out) {
  std::array<Eigen::Vector3d, 3> u;
  for (int i = 0; i < 3; ++i) {
    const double n = rays[i].norm();
    if (!(n > 0.0) || !std::isfinite(n)) return false;
    u[static_cast<size_t>(i)] = rays[i] / n;
  }
  std::array<int, 3> by_pitch{0, 1, 2};
  std::stable_sort(by_pitch.begin(), by_pitch.end(),
                   [&](int a, int b) { return pitch(u[a]) < pitch(u[b]); });
  const double same_azimuth = deg2rad(1.0);
  const Eigen::Vector3d& low = u[static_cast<size_t>(by_pitch[2])];
  int led1 = by_pitch[0], led3 = by_pitch[1];
  if (std::fabs(azimuth(u[led1]) - azimuth(low)) >= same_azimuth &&
      std::fabs(azimuth(u[led3]) - azimuth(low)) < same_azimuth) {
    std::swap(led1, led3);
  }
  // LED2 has the largest pitch, so LED1's ray is the upper of the two.
  const Eigen::Vector3d& a = u[static_cast<size_t>(led1)];
  const Eigen::Vector3d& b = low;
  // LED2 = LED1 + (0, 0, drop): d1 a + drop z = d2 b; the x components give d1.
  const double drop = robot.leds_m[1].z() - robot.leds_m[0].z();
  const double den = b.z() * a.x() - a.z() * b.x();
  const double d1 = std::fabs(den) < 1e-4 ? 1e-3 : b.x() * drop / den;  // degenerate: 1 mm
  const Eigen::Vector3d p1 = d1 * a;
  // LED3 at the horizontal distance `reach` from LED1 along its ray: a quadratic in the range;
  // the root that puts LED3 nearer LED1's height.
  const Eigen::Vector3d& r3 = u[static_cast<size_t>(led3)];
  const double reach = shoal::hypot(robot.leds_m[2].x() - robot.leds_m[0].x(),
                                  robot.leds_m[2].y() - robot.leds_m[0].y());
  const double qa = r3.x() * r3.x() + r3.y() * r3.y();
  const double qb = -2.0 * (p1.x() * r3.x() + p1.y() * r3.y());
  const double qc = p1.x() * p1.x() + p1.y() * p1.y() - reach * reach;
  const double disc = std::sqrt(std::max(qb * qb - 4.0 * qa * qc, 0.0));
  const double dp = (-qb + disc) / (2.0 * qa), dm = (-qb - disc) / (2.0 * qa);
  const double d3 = std::fabs(p1.z() - dp * r3.z()) < std::fabs(p1.z() - dm * r3.z()) ? dp : dm;
  const Eigen::Vector3d p3 = d3 * r3;
  if (!p1.allFinite() || !p3.allFinite()) return false;
  out->position_m = p1;
  out->distance_m = p1.norm();
  out->bearing_rad = std::atan2(p1.y(), p1.x());
  out->pitch_rad = pitch(p1);
  out->heading_rad = std::atan2(p3.y() - p1.y(), p3.x() - p1.x());
  out->distance_valid = true;
  out->heading_valid = true;
  out->num_blobs = 3;
  return true;
}

}  // namespace shoal::vision
