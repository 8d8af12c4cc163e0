#include "shoal/vision/vision.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "shoal/frames.h"

namespace shoal::vision {
namespace {

constexpr int kHeadingSamples = 48;    // coarse scan of the LED3 heading fit
constexpr int kGoldenIterations = 28;  // refinement of each local optimum
constexpr int kMaxPartners = 3;        // LED1 hypotheses tried above each LED2 candidate

double mean_azimuth(double a, double b) {
  return std::atan2(std::sin(a) + std::sin(b), std::cos(a) + std::cos(b));
}


}  // namespace

Vision::Vision(const BluebotModel& robot, const VisionParams& p)
    : p_(p),
      model_(robot),
      lens_(robot.lens),
      detector_(robot.lens.width_px, robot.lens.height_px, std::max(1, p.max_blobs_per_camera)) {
  if (const std::string err = p.check(); !err.empty()) {
    throw std::invalid_argument("vision params: " + err);
  }
  for (int i = 0; i < 2; ++i) cam_to_robot_[i] = camera_to_robot(robot.cameras[i].azimuth_rad);
  cam_origin_ = 0.5 * (robot.cameras[0].position_m + robot.cameras[1].position_m);
  const Eigen::Vector3d o2 = robot.leds_m[1] - robot.leds_m[0];
  if (std::hypot(o2.x(), o2.y()) > 1e-9 || !(o2.z() > 0.0)) {
    throw std::invalid_argument("vision: the LED parsing needs LED2 directly below LED1");
  }
  led2_drop_m_ = o2.z();
  led3_offset_ = robot.leds_m[2] - robot.leds_m[0];
  if (std::hypot(led3_offset_.x(), led3_offset_.y()) < 1e-6) {
    throw std::invalid_argument("vision: LED3 must lie horizontally apart from LED1");
  }
  const size_t per_cam = static_cast<size_t>(p_.max_blobs_per_camera);
  cam_rays_[0].resize(per_cam);
  cam_rays_[1].resize(per_cam);
  rays_.resize(2 * per_cam);
  order_.resize(2 * per_cam);
  used_.resize(2 * per_cam);
  candidates_.resize(2 * per_cam);
  smoothed_.assign(static_cast<size_t>(p_.max_leaders), -1.0);
  estimate_.leaders.reserve(static_cast<size_t>(p_.max_leaders));
}

void Vision::reset() { std::fill(smoothed_.begin(), smoothed_.end(), -1.0); }

int Vision::rays_from_camera(int cam, const uint8_t* image, Ray* out) {
  const int n = detector_.detect(image, p_.threshold, p_.min_blob_px, p_.max_blob_px);
  stats_.overflow += detector_.overflow();
  int k = 0;
  for (int i = 0; i < n; ++i) {
    const Blob& b = detector_.blobs()[i];
    Eigen::Vector3d r;
    if (!lens_.pixel_to_ray(b.u_px, b.v_px, &r)) continue;  // outside the field of view
    Ray& ray = out[k++];
    ray.dir = (cam_to_robot_[cam] * r).normalized();
    ray.azimuth = bearing_of(ray.dir);
    ray.pitch = pitch_of(ray.dir);
    ray.pixels = b.pixels;
  }
  return k;
}

const LeaderEstimate& Vision::process(const uint8_t* left, const uint8_t* right, int64_t utime,
                                      int64_t tick) {
  const auto t0 = std::chrono::steady_clock::now();
  stats_ = VisionStats{};
  const int nl = left ? rays_from_camera(0, left, cam_rays_[0].data()) : 0;
  const int nr = right ? rays_from_camera(1, right, cam_rays_[1].data()) : 0;
  stats_.blobs_left = nl;
  stats_.blobs_right = nr;
  // The front views overlap: an LED seen by both cameras becomes one ray (mean direction).
  const double cos_tol = std::cos(p_.duplicate_tol_rad);
  std::fill(used_.begin(), used_.begin() + nr, 0);
  int n = 0;
  for (int i = 0; i < nl; ++i) {
    const Ray& a = cam_rays_[0][static_cast<size_t>(i)];
    int best = -1;
    double best_dot = cos_tol;
    for (int j = 0; j < nr; ++j) {
      const double d = a.dir.dot(cam_rays_[1][static_cast<size_t>(j)].dir);
      if (!used_[static_cast<size_t>(j)] && d > best_dot) {
        best_dot = d;
        best = j;
      }
    }
    Ray& out = rays_[static_cast<size_t>(n++)];
    out = a;
    if (best >= 0) {
      const Ray& b = cam_rays_[1][static_cast<size_t>(best)];
      used_[static_cast<size_t>(best)] = 1;
      out.dir = (a.dir + b.dir).normalized();
      out.azimuth = bearing_of(out.dir);
      out.pitch = pitch_of(out.dir);
      out.pixels = std::max(a.pixels, b.pixels);
      ++stats_.duplicates;
    }
  }
  for (int j = 0; j < nr; ++j) {
    if (!used_[static_cast<size_t>(j)]) rays_[static_cast<size_t>(n++)] = cam_rays_[1][static_cast<size_t>(j)];
  }
  num_rays_ = n;
  parse(utime, tick);
  estimate_.processing_ms = std::chrono::duration<float, std::milli>(
                                std::chrono::steady_clock::now() - t0).count();
  return estimate_;
}

const LeaderEstimate& Vision::process_rays(const Eigen::Vector3d* rays_robot, int n,
                                           int64_t utime, int64_t tick) {
  const auto t0 = std::chrono::steady_clock::now();
  stats_ = VisionStats{};
  int k = 0;
  const int cap = static_cast<int>(rays_.size());
  for (int i = 0; i < n && k < cap; ++i) {
    const double norm = rays_robot[i].norm();
    if (!(norm > 0.0) || !std::isfinite(norm)) continue;
    Ray& r = rays_[static_cast<size_t>(k++)];
    r.dir = rays_robot[i] / norm;
    r.azimuth = bearing_of(r.dir);
    r.pitch = pitch_of(r.dir);
    r.pixels = 1;
  }
  num_rays_ = k;
  parse(utime, tick);
  estimate_.processing_ms = std::chrono::duration<float, std::milli>(
                                std::chrono::steady_clock::now() - t0).count();
  return estimate_;
}

bool Vision::fit_led3(const Eigen::Vector3d& p1, const Eigen::Vector3d& ray, double* heading,
                      double* residual, bool* ambiguous) const {
  // LED3 sits at p1 + Rz(h) * offset for the unknown leader yaw h. Maximise the cosine between
  // the measured ray and that point's direction; there are usually two optima (LED3 nearer or
  // farther than LED1), which only the height of the view tells apart.
  const double reach = std::asin(std::min(1.0, led3_offset_.norm() / p1.norm()));
  const double cos_limit = std::cos(std::min(kPi, reach + p_.led3_max_residual_rad));
  if (ray.dot(p1.normalized()) < cos_limit) return false;
  const double a = led3_offset_.x(), b = led3_offset_.y(), c = led3_offset_.z();
  auto f = [&](double h) {
    const double ch = std::cos(h), sh = std::sin(h);
    const Eigen::Vector3d x(p1.x() + a * ch - b * sh, p1.y() + a * sh + b * ch, p1.z() + c);
    return ray.dot(x) / x.norm();
  };
  const double step = 2.0 * kPi / kHeadingSamples;
  std::array<double, kHeadingSamples> fs;
  for (int i = 0; i < kHeadingSamples; ++i) fs[static_cast<size_t>(i)] = f(-kPi + i * step);
  double best_h[2] = {0.0, 0.0}, best_f[2] = {-2.0, -2.0};
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  for (int i = 0; i < kHeadingSamples; ++i) {
    const double fp = fs[static_cast<size_t>((i + kHeadingSamples - 1) % kHeadingSamples)];
    const double fn = fs[static_cast<size_t>((i + 1) % kHeadingSamples)];
    const double fi = fs[static_cast<size_t>(i)];
    if (!(fi >= fp && fi > fn)) continue;
    // Golden-section search for the maximum in the bracket around the sample.
    double lo = -kPi + (i - 1) * step, hi = -kPi + (i + 1) * step;
    double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
    double f1 = f(x1), f2 = f(x2);
    for (int it = 0; it < kGoldenIterations; ++it) {
      if (f1 > f2) {
        hi = x2;
        x2 = x1;
        f2 = f1;
        x1 = hi - g * (hi - lo);
        f1 = f(x1);
      } else {
        lo = x1;
        x1 = x2;
        f1 = f2;
        x2 = lo + g * (hi - lo);
        f2 = f(x2);
      }
    }
    const double h = 0.5 * (lo + hi), fh = f(h);
    if (fh > best_f[0]) {
      best_h[1] = best_h[0];
      best_f[1] = best_f[0];
      best_h[0] = h;
      best_f[0] = fh;
    } else if (fh > best_f[1]) {
      best_h[1] = h;
      best_f[1] = fh;
    }
  }
  if (best_f[0] < -1.5) return false;
  const double r0 = std::acos(std::min(1.0, best_f[0]));
  if (r0 > p_.led3_max_residual_rad) return false;
  *heading = wrap_angle(best_h[0]);
  *residual = r0;
  *ambiguous = false;
  if (best_f[1] > -1.5) {
    const double r1 = std::acos(std::min(1.0, best_f[1]));
    if (r1 - r0 < p_.heading_margin_rad &&
        std::fabs(wrap_angle(best_h[1] - best_h[0])) > p_.heading_agree_rad) {
      *ambiguous = true;
    }
  }
  return true;
}

bool Vision::partner_above(int lower, int upper) const {
  if (used_[static_cast<size_t>(upper)]) return false;
  const Ray& lo = rays_[static_cast<size_t>(lower)];
  const Ray& up = rays_[static_cast<size_t>(upper)];
  return std::fabs(wrap_angle(up.azimuth - lo.azimuth)) <= p_.pair_azimuth_tol_rad &&
         std::tan(lo.pitch) > std::tan(up.pitch);
}

Vision::Hypothesis Vision::evaluate_pair(int led1, int led2, int led3_only,
                                         int num_candidates) const {
  Hypothesis h;
  const Ray& upper = rays_[static_cast<size_t>(led1)];
  const Ray& lower = rays_[static_cast<size_t>(led2)];
  // Both LEDs at the same horizontal range R: R (tan(pitch2) - tan(pitch1)) = LED spacing.
  const double tan1 = std::tan(upper.pitch);
  const double range_h = led2_drop_m_ / (std::tan(lower.pitch) - tan1);
  const double dist = range_h * std::sqrt(1.0 + tan1 * tan1);
  if (!(dist >= p_.min_distance_m && dist <= p_.max_distance_m)) return h;
  const double az = mean_azimuth(upper.azimuth, lower.azimuth);
  h.led1 = led1;
  h.led2 = led2;
  // A reflection repeats an accepted leader above it, at the same azimuth and horizontal range.
  for (int c = 0; c < num_candidates; ++c) {
    const Candidate& acc = candidates_[static_cast<size_t>(c)];
    if (std::fabs(wrap_angle(az - acc.azimuth)) < p_.pair_azimuth_tol_rad &&
        lower.pitch < acc.led1_pitch &&
        std::fabs(range_h - acc.horizontal_m) <= p_.reflection_range_tol * acc.horizontal_m) {
      h.reflection = true;
      return h;
    }
  }
  const Eigen::Vector3d p1c(range_h * std::cos(az), range_h * std::sin(az), range_h * tan1);
  // LED3's pitch matches LED1's within the tolerance, beyond what its 86 mm can change it by.
  const double r3 = std::hypot(led3_offset_.x(), led3_offset_.y());
  const double z3 = p1c.z() + led3_offset_.z();
  const double span =
      range_h > r3 ? std::max(std::fabs(std::atan2(z3, range_h - r3) - upper.pitch),
                              std::fabs(std::atan2(z3, range_h + r3) - upper.pitch))
                   : kPi;
  const double pitch_tol = p_.led3_pitch_tol_rad + span;
  bool amb = false;
  double heading = 0.0;
  for (int k = 0; k < num_rays_; ++k) {
    if (k == led1 || k == led2 || used_[static_cast<size_t>(k)]) continue;
    if (led3_only >= 0 && k != led3_only) continue;
    const Ray& third = rays_[static_cast<size_t>(k)];
    if (std::fabs(third.pitch - upper.pitch) > pitch_tol) continue;
    double hk, res;
    bool ak;
    if (fit_led3(p1c, third.dir, &hk, &res, &ak) && res < h.score) {
      h.led3 = k;
      h.score = res;
      heading = hk;
      amb = ak;
    }
  }
  if (led3_only >= 0 && h.led3 < 0) {
    h.led1 = -1;
    return h;
  }
  // Without a separate LED3, LED1's blob may hold LED3 too: take the azimuth from LED2 alone.
  const double bearing = h.led3 >= 0 ? az : lower.azimuth;
  Candidate& cd = h.cand;
  cd.horizontal_m = range_h;
  cd.azimuth = az;
  cd.led1_pitch = upper.pitch;
  cd.heading = h.led3 >= 0 ? heading : 0.0;
  cd.heading_valid = h.led3 >= 0 && !amb;
  cd.blobs = h.led3 >= 0 ? 3 : 2;
  cd.position = cam_origin_ + Eigen::Vector3d(range_h * std::cos(bearing),
                                              range_h * std::sin(bearing), range_h * tan1);
  return h;
}

void Vision::parse(int64_t utime, int64_t tick) {
  LeaderEstimate& e = estimate_;
  e.utime = utime;
  e.tick = tick;
  e.seen = false;
  e.num_blobs = num_rays_;
  e.leaders.clear();
  const int n = num_rays_;
  for (int i = 0; i < n; ++i) order_[static_cast<size_t>(i)] = i;
  // Lowest first (largest pitch); ties broken by azimuth then index, so the order is total.
  std::sort(order_.begin(), order_.begin() + n, [this](int x, int y) {
    const Ray& a = rays_[static_cast<size_t>(x)];
    const Ray& b = rays_[static_cast<size_t>(y)];
    if (a.pitch != b.pitch) return a.pitch > b.pitch;
    if (a.azimuth != b.azimuth) return a.azimuth < b.azimuth;
    return x < y;
  });
  std::fill(used_.begin(), used_.begin() + n, 0);
  int num_candidates = 0;

  for (int oi = 0; oi < n; ++oi) {
    const int i = order_[static_cast<size_t>(oi)];
    if (used_[static_cast<size_t>(i)]) continue;
    // Hypotheses for the lowest unused blob i: it is LED2 under one of the nearest blobs above it
    // at about its azimuth (LED1), or, seen steeply from above, it is LED3 in front of such a
    // pair. The closest blob above with a fitting LED3 is taken at once (the paper's rule);
    // otherwise a hypothesis that explains a third LED beats one that does not (smallest fit
    // residual wins), and among two-LED hypotheses the closest blob above is LED1.
    Hypothesis best;
    int tried = 0;
    for (int oj = oi + 1; oj < n && tried < kMaxPartners; ++oj) {
      const int j = order_[static_cast<size_t>(oj)];
      if (!partner_above(i, j)) continue;
      ++tried;
      Hypothesis h = evaluate_pair(j, i, -1, num_candidates);
      if (h.led1 >= 0 && h.led3 < 0) h.score = 1e9 + tried;
      if (h.led1 >= 0 && h.score < best.score) best = h;
      if (h.reflection && best.led1 < 0) {
        best = h;
        break;
      }
      if (tried == 1 && h.led3 >= 0) break;  // the paper's rule holds: closest pair plus LED3
      // i as LED3 in front of the pair (j above l above it)?
      int tried_upper = 0;
      for (int ok = oj + 1; ok < n && tried_upper < kMaxPartners; ++ok) {
        const int k = order_[static_cast<size_t>(ok)];
        if (!partner_above(j, k)) continue;
        ++tried_upper;
        Hypothesis g = evaluate_pair(k, j, i, num_candidates);
        if (g.led1 >= 0 && g.led3 >= 0 && g.score < best.score) best = g;
      }
    }
    if (best.led1 < 0) continue;
    used_[static_cast<size_t>(best.led1)] = 1;
    used_[static_cast<size_t>(best.led2)] = 1;
    if (best.reflection) {
      ++stats_.reflections;
      continue;
    }
    if (best.led3 >= 0) used_[static_cast<size_t>(best.led3)] = 1;
    candidates_[static_cast<size_t>(num_candidates++)] = best.cand;
  }

  // Nearest first; ties by bearing so the order never depends on the input order.
  std::sort(candidates_.begin(), candidates_.begin() + num_candidates,
            [](const Candidate& a, const Candidate& b) {
              const double da = a.position.norm(), db = b.position.norm();
              if (da != db) return da < db;
              return bearing_of(a.position) < bearing_of(b.position);
            });
  const int m = std::min(num_candidates, p_.max_leaders);
  for (int s = 0; s < m; ++s) {
    const Candidate& c = candidates_[static_cast<size_t>(s)];
    LeaderObservation o;
    const double raw = c.position.norm();
    double dist = raw;
    double& hist = smoothed_[static_cast<size_t>(s)];
    if (p_.smoothing_alpha > 0.0 && hist >= 0.0) {
      dist = p_.smoothing_alpha * raw + (1.0 - p_.smoothing_alpha) * hist;
    }
    hist = p_.smoothing_alpha > 0.0 ? dist : -1.0;
    o.position_m = c.position * (dist / raw);  // keeps the position on the measured direction
    o.distance_m = dist;
    o.bearing_rad = bearing_of(o.position_m);
    o.pitch_rad = pitch_of(o.position_m);
    o.heading_rad = c.heading;
    o.distance_valid = true;
    o.heading_valid = c.heading_valid;
    o.num_blobs = c.blobs;
    e.leaders.push_back(o);
  }
  for (size_t s = static_cast<size_t>(m); s < smoothed_.size(); ++s) smoothed_[s] = -1.0;
  e.seen = m > 0;
}

}  // namespace shoal::vision
