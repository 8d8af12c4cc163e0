#include "shoal/vision/vision.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "shoal/fmath.h"
#include "shoal/frames.h"
#include "shoal/vision/pitch_order.h"

namespace shoal::vision {
namespace {

constexpr int kHeadingSamples = 48;    // coarse scan of the LED3 heading fit
constexpr int kGoldenIterations = 28;  // refinement of each local optimum
constexpr int kMaxPartners = 4;        // LED1 candidates tried above each LED2 candidate
constexpr int kPairsPerRay = kMaxPartners;
constexpr int kHypsPerPair = 8;       // the no-LED3 reading plus up to 7 LED3 candidates
constexpr int kMergeSamples = 180;
// Widening across azimuth beyond one LED's spot (<= ~0.3 px^2): a merged neighbour >~1.2 px aside.
constexpr double kAcrossWideningPx2 = 0.35;
// Stretch along the vertical beyond across it: two LEDs stacked in one blob >~1.5 px apart.
constexpr double kStackedPx2 = 0.6;
constexpr double kStackedRatio = 1.9;  // ... and its along variance this many times its across     // headings tried when LED3 may hide in another LED's blob

double mean_azimuth(double a, double b) {
  return std::atan2(std::sin(a) + std::sin(b), std::cos(a) + std::cos(b));
}

BlobReject reject_of(BlobDrop why) {
  switch (why) {
    case BlobDrop::kTooSmall: return BlobReject::kTooSmall;
    case BlobDrop::kTooBig: return BlobReject::kTooBig;
    case BlobDrop::kOverflow: return BlobReject::kOverflow;
  }
  return BlobReject::kNone;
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
  if (shoal::hypot(o2.x(), o2.y()) > 1e-9 || !(o2.z() > 0.0)) {
    throw std::invalid_argument("vision: the LED parsing needs LED2 directly below LED1");
  }
  led2_drop_m_ = o2.z();
  led3_offset_ = robot.leds_m[2] - robot.leds_m[0];
  led3_reach_m_ = shoal::hypot(led3_offset_.x(), led3_offset_.y());
  if (shoal::hypot(led3_offset_.x(), led3_offset_.y()) < 1e-6) {
    throw std::invalid_argument("vision: LED3 must lie horizontally apart from LED1");
  }
  {
    Eigen::Vector3d a, b;
    const double uc = 0.5 * (lens_.width() - 1), vc = 0.5 * (lens_.height() - 1);
    if (lens_.pixel_to_ray(uc, vc, &a) && lens_.pixel_to_ray(uc + 1.0, vc, &b)) {
      rad_per_px_ = std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0));
    }
  }
  const size_t per_cam = static_cast<size_t>(p_.max_blobs_per_camera);
  cam_rays_[0].resize(per_cam);
  cam_rays_[1].resize(per_cam);
  rays_.resize(2 * per_cam);
  order_.resize(2 * per_cam);
  used_.resize(2 * per_cam);
  candidates_.resize(2 * per_cam);
  pairs_.resize(2 * per_cam * kPairsPerRay);
  hyps_.resize(pairs_.size() * kHypsPerPair);
  smoothed_.assign(static_cast<size_t>(p_.max_leaders), -1.0);
  // Per camera at most max_blobs_per_camera kept and as many dropped (see BlobDetector).
  const size_t per_detector = static_cast<size_t>(std::max(1, p_.max_blobs_per_camera));
  blob_debug_.reserve(4 * per_detector);
  dropped_debug_.reserve(2 * per_detector);
  cam_ray_blob_[0].resize(per_cam);
  cam_ray_blob_[1].resize(per_cam);
  ray_blob_.resize(2 * per_cam);
  ray_use_.resize(2 * per_cam);
  candidate_rank_.resize(2 * per_cam);
  estimate_.leaders.reserve(static_cast<size_t>(p_.max_leaders));
}

void Vision::reset() { std::fill(smoothed_.begin(), smoothed_.end(), -1.0); }

int Vision::rays_from_camera(int cam, const uint8_t* raw, Ray* out) {
  // The blob pass reads the raw frame as its upright view, where the lens model's pixels are.
  const int n = detector_.detect(raw, p_.threshold, p_.min_blob_px, p_.max_blob_px,
                                 BlobDetector::Orientation::kTurned180);
  stats_.overflow += detector_.overflow();
  int k = 0;
  for (int i = 0; i < detector_.num_dropped(); ++i) {
    const DroppedBlob& d = detector_.dropped()[i];
    dropped_debug_.push_back(
        BlobDebug{cam, d.u_px, d.v_px, d.pixels, BlobRole::kRejected, reject_of(d.why), -1, -1});
  }
  for (int i = 0; i < n; ++i) {
    const Blob& b = detector_.blobs()[i];
    const int di = static_cast<int>(blob_debug_.size());
    blob_debug_.push_back(
        BlobDebug{cam, b.u_px, b.v_px, b.pixels, BlobRole::kUnused, BlobReject::kNone, -1, -1});
    Eigen::Vector3d r;
    if (!lens_.pixel_to_ray(b.u_px, b.v_px, &r)) {  // outside the field of view
      blob_debug_.back().role = BlobRole::kRejected;
      blob_debug_.back().reason = BlobReject::kOutsideView;
      continue;
    }
    if (p_.rim_margin_px > 0.0 && near_rim(cam, r, b.u_px, b.v_px)) {
      blob_debug_.back().role = BlobRole::kRejected;
      blob_debug_.back().reason = BlobReject::kRim;
      continue;
    }
    cam_ray_blob_[cam][static_cast<size_t>(k)] = di;
    Ray& ray = out[k++];
    ray.dir = (cam_to_robot_[cam] * r).normalized();
    ray.azimuth = bearing_of(ray.dir);
    ray.pitch = pitch_of(ray.dir);
    ray.pixels = b.pixels;
    ray.split = b.split;
    // The image direction in which the azimuth grows, from a nearby ray.
    const Eigen::Vector3d t(-std::sin(ray.azimuth), std::cos(ray.azimuth), 0.0);
    double u2, v2;
    ray.across_px2 = 0.0;
    ray.along_px2 = 0.0;
    if (lens_.ray_to_pixel(r + 0.01 * (cam_to_robot_[cam].transpose() * t), &u2, &v2)) {
      const double eu = u2 - b.u_px, ev = v2 - b.v_px, en2 = eu * eu + ev * ev;
      if (en2 > 0.0) {
        ray.across_px2 = (eu * eu * b.cov_uu + 2.0 * eu * ev * b.cov_uv + ev * ev * b.cov_vv) / en2;
        ray.along_px2 = b.cov_uu + b.cov_vv - ray.across_px2;
      }
    }
  }
  return k;
}

bool Vision::near_rim(int cam, const Eigen::Vector3d& r, double u, double v) const {
  // The rim point at this blob's azimuth about the optical axis.
  const double rho = shoal::hypot(r.x(), r.y());
  if (!(rho > 0.0)) return false;
  const double rim = 0.5 * lens_.params().fov_rad - 1e-6;
  const Eigen::Vector3d edge(std::sin(rim) * r.x() / rho, std::sin(rim) * r.y() / rho, std::cos(rim));
  double ue, ve;
  if (!lens_.ray_to_pixel(edge, &ue, &ve)) return false;  // the rim lies outside the image here
  if (shoal::hypot(u - ue, v - ve) > p_.rim_margin_px) return false;
  // Only when the other camera sees this direction too.
  const Eigen::Vector3d robot = cam_to_robot_[cam] * r;
  double uo, vo;
  return lens_.ray_to_pixel(cam_to_robot_[1 - cam].transpose() * robot, &uo, &vo);
}

const LeaderEstimate& Vision::process(const uint8_t* left, const uint8_t* right, int64_t utime,
                                      int64_t tick) {
  const auto t0 = std::chrono::steady_clock::now();
  stats_ = VisionStats{};
  blob_debug_.clear();
  dropped_debug_.clear();
  const int nl = left ? rays_from_camera(0, left, cam_rays_[0].data()) : 0;
  const int nr = right ? rays_from_camera(1, right, cam_rays_[1].data()) : 0;
  stats_.blobs_left = nl;
  stats_.blobs_right = nr;
  // The front views overlap: an LED seen by both cameras becomes one ray (mean direction). A blob
  // near two blobs of the other camera holds two LEDs that camera resolves: it is dropped, so
  // neither LED's ray is pulled toward the other.
  const double cos_tol = std::cos(p_.duplicate_tol_rad);
  const double cos_merge = std::cos(p_.blob_merge_rad);
  const int per_cam = p_.max_blobs_per_camera;
  uint8_t* left_flag = used_.data();
  uint8_t* right_flag = used_.data() + per_cam;
  constexpr uint8_t kMatched = 1, kDropped = 2;
  std::fill(left_flag, left_flag + nl, 0);
  std::fill(right_flag, right_flag + nr, 0);
  // Only when this camera shows fewer blobs there than the other: two LEDs both cameras resolve
  // lie within the merge angle of each other and of their twins, and are kept.
  auto mark_merged = [cos_merge](const std::vector<Ray>& mine, int nm, const std::vector<Ray>& other,
                                 int no, uint8_t* flag) {
    for (int i = 0; i < nm; ++i) {
      const Eigen::Vector3d& d = mine[static_cast<size_t>(i)].dir;
      int near = 0, own = 1;
      for (int j = 0; j < no; ++j) near += d.dot(other[static_cast<size_t>(j)].dir) > cos_merge;
      if (near < 2) continue;
      for (int j = 0; j < nm; ++j) own += j != i && d.dot(mine[static_cast<size_t>(j)].dir) > cos_merge;
      if (own < near) flag[i] = kDropped;
    }
  };
  mark_merged(cam_rays_[0], nl, cam_rays_[1], nr, left_flag);
  mark_merged(cam_rays_[1], nr, cam_rays_[0], nl, right_flag);
  for (int cam = 0; cam < 2; ++cam) {
    const uint8_t* flag = cam == 0 ? left_flag : right_flag;
    for (int i = 0; i < (cam == 0 ? nl : nr); ++i) {
      if (flag[i] != kDropped) continue;
      BlobDebug& d = blob_debug_[static_cast<size_t>(cam_ray_blob_[cam][static_cast<size_t>(i)])];
      d.role = BlobRole::kRejected;
      d.reason = BlobReject::kTwoLeds;
    }
  }
  int n = 0;
  for (int i = 0; i < nl; ++i) {
    if (left_flag[i] == kDropped) continue;
    const Ray& a = cam_rays_[0][static_cast<size_t>(i)];
    int best = -1;
    double best_dot = cos_tol;
    for (int j = 0; j < nr; ++j) {
      const double d = a.dir.dot(cam_rays_[1][static_cast<size_t>(j)].dir);
      if (right_flag[j] == 0 && d > best_dot) {
        best_dot = d;
        best = j;
      }
    }
    const int left_blob = cam_ray_blob_[0][static_cast<size_t>(i)];
    ray_blob_[static_cast<size_t>(n)] = left_blob;
    Ray& out = rays_[static_cast<size_t>(n++)];
    out = a;
    if (best >= 0) {
      const Ray& b = cam_rays_[1][static_cast<size_t>(best)];
      right_flag[best] = kMatched;
      const int right_blob = cam_ray_blob_[1][static_cast<size_t>(best)];
      blob_debug_[static_cast<size_t>(right_blob)].role = BlobRole::kDuplicate;
      blob_debug_[static_cast<size_t>(right_blob)].twin = left_blob;
      blob_debug_[static_cast<size_t>(left_blob)].twin = right_blob;
      out.dir = (a.dir + b.dir).normalized();
      out.azimuth = bearing_of(out.dir);
      out.pitch = pitch_of(out.dir);
      out.pixels = std::max(a.pixels, b.pixels);
      out.across_px2 = std::max(a.across_px2, b.across_px2);
      out.along_px2 = std::max(a.along_px2, b.along_px2);
      out.split = a.split || b.split;
      ++stats_.duplicates;
    }
  }
  for (int j = 0; j < nr; ++j) {
    if (right_flag[j] != 0) continue;
    ray_blob_[static_cast<size_t>(n)] = cam_ray_blob_[1][static_cast<size_t>(j)];
    rays_[static_cast<size_t>(n++)] = cam_rays_[1][static_cast<size_t>(j)];
  }
  num_rays_ = n;
  merge_radius_rad_ = p_.blob_merge_rad;
  parse(utime, tick);
  for (int k = 0; k < n; ++k) {
    const RayUse& u = ray_use_[static_cast<size_t>(k)];
    BlobDebug& d = blob_debug_[static_cast<size_t>(ray_blob_[static_cast<size_t>(k)])];
    d.role = u.role;
    d.reason = u.reason;
    d.leader = u.candidate;
  }
  blob_debug_.insert(blob_debug_.end(), dropped_debug_.begin(), dropped_debug_.end());
  estimate_.processing_ms = std::chrono::duration<float, std::milli>(
                                std::chrono::steady_clock::now() - t0).count();
  return estimate_;
}

const LeaderEstimate& Vision::process_rays(const Eigen::Vector3d* rays_robot, int n,
                                           int64_t utime, int64_t tick) {
  const auto t0 = std::chrono::steady_clock::now();
  stats_ = VisionStats{};
  blob_debug_.clear();
  if (p_.ray_parse == RayParse::kPitchOrder) {
    parse_groups(rays_robot, n, utime, tick);
    estimate_.processing_ms = std::chrono::duration<float, std::milli>(
                                  std::chrono::steady_clock::now() - t0).count();
    return estimate_;
  }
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
    r.across_px2 = 0.0;
    r.along_px2 = 0.0;
    r.split = false;
  }
  num_rays_ = k;
  merge_radius_rad_ = 0.0;  // each LED once: a missing LED3 is hidden, never merged
  parse(utime, tick);
  estimate_.processing_ms = std::chrono::duration<float, std::milli>(
                                std::chrono::steady_clock::now() - t0).count();
  return estimate_;
}

void Vision::parse_groups(const Eigen::Vector3d* rays_robot, int n, int64_t utime,
                          int64_t tick) {
  LeaderEstimate& e = estimate_;
  e.utime = utime;
  e.tick = tick;
  e.num_blobs = n;
  e.leaders.clear();
  // A trailing incomplete group is not a leader (the sim sends whole groups).
  for (int g = 0; g + 3 <= n && static_cast<int>(e.leaders.size()) < p_.max_leaders; g += 3) {
    LeaderObservation o;
    if (parse_pitch_order(rays_robot + g, model_, &o)) e.leaders.push_back(o);
  }
  // Nearest first, ties by bearing (std::sort: stable_sort would allocate).
  std::sort(e.leaders.begin(), e.leaders.end(),
            [](const LeaderObservation& a, const LeaderObservation& b) {
              if (a.distance_m != b.distance_m) return a.distance_m < b.distance_m;
              return a.bearing_rad < b.bearing_rad;
            });
  e.seen = !e.leaders.empty();
}

bool Vision::fit_led3(const Eigen::Vector3d& p1, const Eigen::Vector3d& ray, double* heading,
                      double* residual, bool* valid) const {
  // LED3 sits at p1 + Rz(h) * offset for the unknown leader yaw h. Maximise the cosine between
  // the measured ray and that point's direction; there are usually two optima (LED3 nearer or
  // farther than LED1), which only the height of the view tells apart.
  const double reach = std::asin(std::min(1.0, led3_offset_.norm() / p1.norm()));
  const double cos_limit = std::cos(std::min(kPi, reach + p_.led3_max_residual_rad));
  if (ray.dot(p1.normalized()) < cos_limit) return false;
  const double a = led3_offset_.x(), b = led3_offset_.y(), c = led3_offset_.z();
  auto point = [&](double h) {
    const double ch = std::cos(h), sh = std::sin(h);
    return Eigen::Vector3d(p1.x() + a * ch - b * sh, p1.y() + a * sh + b * ch, p1.z() + c);
  };
  auto f = [&](double h) {
    const Eigen::Vector3d x = point(h);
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
  bool ok = true;
  // The other branch (mirror about the line of sight) fits about as well: ambiguous.
  if (best_f[1] > -1.5) {
    const double r1 = std::acos(std::min(1.0, best_f[1]));
    if (r1 - r0 < p_.heading_margin_rad &&
        std::fabs(wrap_angle(best_h[1] - best_h[0])) > p_.heading_agree_rad) {
      ok = false;
    }
  }
  // LED3 shares LED1's blob (or would, for exact rays).
  const Eigen::Vector3d x = point(best_h[0]);
  if (x.normalized().dot(p1.normalized()) > std::cos(p_.led_merge_rad)) ok = false;
  // Conditioning: how fast LED3's direction turns with the heading.
  const Eigen::Vector3d u = x.normalized();
  const double ch = std::cos(best_h[0]), sh = std::sin(best_h[0]);
  const Eigen::Vector3d dx(-a * sh - b * ch, a * ch - b * sh, 0.0);
  const double rate = (dx - u * u.dot(dx)).norm() / x.norm();  // rad of view per rad of heading
  if (!(rate * p_.heading_max_sigma_rad > p_.ray_noise_rad)) ok = false;
  *valid = ok;
  return true;
}

void Vision::add_hypotheses(int pi) {
  const Pair& pr = pairs_[static_cast<size_t>(pi)];
  const Ray& upper = rays_[static_cast<size_t>(pr.led1)];
  const double sigma = p_.ray_noise_rad;
  const double tight_cost = pr.tight ? p_.missing_led3_cost : 0.0;
  // LED3 merged with LED1 or hidden: LED1's azimuth may be pulled by up to the merge angle.
  {
    Hypothesis& h = hyps_[static_cast<size_t>(num_hyps_++)];
    const double r = std::max(0.0, pr.residual - p_.led_merge_rad);
    h = Hypothesis{pi, -1, (r / sigma) * (r / sigma) + p_.missing_led3_cost + tight_cost, 0.0,
                   false};
  }
  const double range_h = pr.range_h;
  const Eigen::Vector3d p1c(range_h * std::cos(pr.azimuth), range_h * std::sin(pr.azimuth),
                            range_h * pr.tan1);
  // LED3's pitch matches LED1's within the tolerance, beyond what its 86 mm can change it by.
  const double r3 = shoal::hypot(led3_offset_.x(), led3_offset_.y());
  const double z3 = p1c.z() + led3_offset_.z();
  const double span =
      range_h > r3 ? std::max(std::fabs(std::atan2(z3, range_h - r3) - upper.pitch),
                              std::fabs(std::atan2(z3, range_h + r3) - upper.pitch))
                   : kPi;
  const double pitch_tol = p_.led3_pitch_tol_rad + span;
  int added = 1;
  for (int k = 0; k < num_rays_ && added < kHypsPerPair; ++k) {
    if (k == pr.led1 || k == pr.led2) continue;
    const Ray& third = rays_[static_cast<size_t>(k)];
    if (std::fabs(third.pitch - upper.pitch) > pitch_tol) continue;
    double heading, res;
    bool valid;
    if (!fit_led3(p1c, third.dir, &heading, &res, &valid)) continue;
    const double cost =
        (pr.residual / sigma) * (pr.residual / sigma) + (res / sigma) * (res / sigma) + tight_cost;
    hyps_[static_cast<size_t>(num_hyps_++)] = Hypothesis{pi, k, cost, heading, valid && !pr.tight};
    ++added;
  }
}

double Vision::hypothesis_cost(const Hypothesis& h) const {
  const Pair& pr = pairs_[static_cast<size_t>(h.pair)];
  if (used_[static_cast<size_t>(pr.led1)] || used_[static_cast<size_t>(pr.led2)] ||
      (h.led3 >= 0 && used_[static_cast<size_t>(h.led3)])) {
    return std::numeric_limits<double>::infinity();
  }
  // A real leader's LEDs leave nothing at their azimuth below LED1: such a blob belongs to another
  // reading (this pair is a reflection, or a lamp paired with a real LED).
  const double upper_pitch = rays_[static_cast<size_t>(pr.led1)].pitch;
  double cost = h.cost;
  for (int k = 0; k < num_rays_; ++k) {
    if (used_[static_cast<size_t>(k)] || k == pr.led1 || k == pr.led2 || k == h.led3) continue;
    const Ray& r = rays_[static_cast<size_t>(k)];
    if (r.pitch > upper_pitch &&
        std::fabs(wrap_angle(r.azimuth - pr.azimuth)) <= p_.pair_azimuth_tol_rad) {
      cost += p_.unexplained_cost;
    }
  }
  // LED3 sits at LED1's height: below LED2 at the pair's azimuth it is the lower LED of another
  // reading (this pair is a reflection over a real LED, or a real LED under its reflection),
  // unless the pair is so far below that LED3 turned toward the observer can look lower than LED2.
  if (h.led3 >= 0) {
    const Ray& r3 = rays_[static_cast<size_t>(h.led3)];
    const double z1 = pr.range_h * pr.tan1, reach = pr.range_h - led3_reach_m_;
    const bool can_be_lower =
        reach <= 0.0 || (z1 + led3_offset_.z()) / reach > (z1 + led2_drop_m_) / pr.range_h;
    if (!can_be_lower && r3.pitch > rays_[static_cast<size_t>(pr.led2)].pitch &&
        std::fabs(wrap_angle(r3.azimuth - pr.azimuth)) <= p_.pair_azimuth_tol_rad) {
      cost += p_.unexplained_cost;
    }
  }
  return cost;
}

Vision::Candidate Vision::make_candidate(const Hypothesis& h) const {
  const Pair& pr = pairs_[static_cast<size_t>(h.pair)];
  // Without a separate LED3 one blob may hold two LEDs. One stretched along the vertical holds
  // LED1 and LED2 (the other blob is LED3): its azimuth is the leader's. Else LED1's blob may hold
  // LED3, which pulls its azimuth: take LED2's, unless LED2's is the one widened across azimuth.
  const Ray& r1 = rays_[static_cast<size_t>(pr.led1)];
  const Ray& r2 = rays_[static_cast<size_t>(pr.led2)];
  // Stacked: stretched along the vertical, and clearly more than across it (a neighbour seen
  // diagonally stretches a blob both ways about equally).
  auto stacked = [](const Ray& r) {
    return r.along_px2 - r.across_px2 > kStackedPx2 && r.along_px2 > kStackedRatio * r.across_px2;
  };
  double bearing = pr.azimuth;
  bool stacked_pair = false;
  if (h.led3 < 0) {
    if (stacked(r1) != stacked(r2)) {
      bearing = stacked(r1) ? r1.azimuth : r2.azimuth;
      stacked_pair = true;
    } else {
      bearing = r2.across_px2 > r1.across_px2 + kAcrossWideningPx2 ? r1.azimuth : r2.azimuth;
    }
  }
  Candidate cd;
  cd.horizontal_m = pr.range_h;
  cd.azimuth = pr.azimuth;
  cd.led1_pitch = rays_[static_cast<size_t>(pr.led1)].pitch;
  cd.heading = h.led3 >= 0 ? h.heading : std::numeric_limits<double>::quiet_NaN();
  cd.heading_valid = h.led3 >= 0 && h.heading_valid;
  if (h.led3 < 0 && !stacked_pair && bearing == r2.azimuth && merge_radius_rad_ > 0.0) {
    // LED3 hidden in LED1's blob (seen from behind or ahead, within ~15 deg of the leader's
    // axis) pulls the blob's centroid halfway toward itself, away from LED2's azimuth, which is
    // LED1's: LED3 sits about twice that shift aside. Its distance along the line of sight is
    // unknown (nearer or farther), so the guess takes the leader as heading away, and the heading
    // stays invalid: heading_rad holds the guess for a controller that wants one.
    const double shift = wrap_angle(r1.azimuth - r2.azimuth);
    const double a = led3_reach_m_;
    const double s = std::clamp(2.0 * shift * (pr.range_h + a) / a, -1.0, 1.0);
    cd.heading = wrap_angle(r2.azimuth + std::asin(s));
  }
  cd.blobs = h.led3 >= 0 ? 3 : 2;
  cd.position = cam_origin_ + Eigen::Vector3d(pr.range_h * std::cos(bearing),
                                              pr.range_h * std::sin(bearing), pr.range_h * pr.tan1);
  // Else the range is not LED1 to LED2's, or is pulled by a neighbour's halo.
  cd.distance_valid = !stacked_pair && !pr.tight && !r1.split && !r2.split;
  if (merge_radius_rad_ > 0.0) {
    // LED3 close to LED1 or LED2 in view shares (or bleeds into) that blob and pulls its
    // centroid's pitch toward its own, weighted by its apparent size (1 / range^2). Unseen, it
    // may sit at any heading that puts it within the merge radius: take the worst such case.
    // Relative to the pair's pitch difference this bounds the range error; beyond the bound the
    // range is ambiguous (also the mirror reading where LED3 and LED1 swap roles).
    const Eigen::Vector3d p1(pr.range_h * std::cos(pr.azimuth), pr.range_h * std::sin(pr.azimuth),
                             pr.range_h * pr.tan1);
    const Eigen::Vector3d p2 = p1 + Eigen::Vector3d(0.0, 0.0, led2_drop_m_);
    const Eigen::Vector3d u1 = p1.normalized(), u2 = p2.normalized();
    const double pitch1 = pitch_of(p1), pitch2 = pitch_of(p2);
    const double w1 = 1.0 / p1.squaredNorm(), w2 = 1.0 / p2.squaredNorm();
    // Near LEDs look bigger: their apparent radii add to the blob pass's reach.
    const double cos_merge = std::cos(merge_radius_rad_ + 2.0 * p_.led_radius_m / p1.norm());
    double worst = 0.0;
    // A separately seen LED3 only bleeds into a neighbour it nearly touches.
    const double cos_near = std::cos(std::min(merge_radius_rad_, p_.min_pair_separation_rad));
    auto consider = [&](const Eigen::Vector3d& u, double pitch3, double w3, double cos_merge) {
      if (u.dot(u1) > cos_merge) worst = std::max(worst, std::fabs(pitch3 - pitch1) * w3 / (w1 + w3));
      if (u.dot(u2) > cos_merge) worst = std::max(worst, std::fabs(pitch3 - pitch2) * w3 / (w2 + w3));
    };
    if (h.led3 >= 0) {
      const Ray& r3 = rays_[static_cast<size_t>(h.led3)];
      consider(r3.dir, r3.pitch, w1, cos_near);
    } else {
      for (int k = 0; k < kMergeSamples; ++k) {
        const double psi = -kPi + (2.0 * kPi * k) / kMergeSamples;
        const Eigen::Vector3d x = p1 + rot_z(psi) * led3_offset_;
        consider(x.normalized(), pitch_of(x), 1.0 / x.squaredNorm(), cos_merge);
      }
    }
    if (worst > p_.merged_max_range_error * (pitch2 - pitch1)) cd.distance_valid = false;
  }
  return cd;
}

// The parse of one cycle's rays, stage by stage (each below): order the rays, form every
// vertical pair and its LED3 hypotheses, accept readings best first, rank them nearest first,
// report them (smoothed), fall back to a lone blob, and close the blob record.
void Vision::parse(int64_t utime, int64_t tick) {
  LeaderEstimate& e = estimate_;
  e.utime = utime;
  e.tick = tick;
  e.seen = false;
  e.num_blobs = num_rays_;
  e.leaders.clear();
  order_rays();
  find_pairs();
  const int accepted = accept_readings();
  const int published = rank_readings(accepted);
  report_readings(published);
  if (published == 0 && p_.lone_blob == LoneBlob::kBearing) report_lone_blob();
  close_blob_record();
  e.seen = !e.leaders.empty();
}

void Vision::order_rays() {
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
  for (int i = 0; i < n; ++i) {
    ray_use_[static_cast<size_t>(i)] = RayUse{BlobRole::kUnused, BlobReject::kNone, -1, false};
  }
}

// Vertical pairs: each blob as LED2 under the nearest few blobs above it at its azimuth.
void Vision::find_pairs() {
  const int n = num_rays_;
  num_pairs_ = 0;
  num_hyps_ = 0;
  for (int oi = 0; oi < n; ++oi) {
    const int lo = order_[static_cast<size_t>(oi)];
    const Ray& lower = rays_[static_cast<size_t>(lo)];
    int partners = 0;
    for (int oj = oi + 1; oj < n && partners < kMaxPartners; ++oj) {
      const int up = order_[static_cast<size_t>(oj)];
      const Ray& upper = rays_[static_cast<size_t>(up)];
      const double daz = wrap_angle(upper.azimuth - lower.azimuth);
      if (std::fabs(daz) > p_.pair_azimuth_tol_rad) continue;
      const double tan1 = std::tan(upper.pitch), tan2 = std::tan(lower.pitch);
      if (!(tan2 > tan1)) continue;
      ++partners;
      // Both LEDs at the same horizontal range R: R (tan(pitch2) - tan(pitch1)) = LED spacing.
      const double range_h = led2_drop_m_ / (tan2 - tan1);
      const double dist = range_h * std::sqrt(1.0 + tan1 * tan1);
      if (!(dist >= p_.min_distance_m && dist <= p_.max_distance_m)) continue;
      // Up close an LED is a large blob; two small ones that solve to a short range are not a
      // pair (a far leader's merged LEDs and their reflection above, or two clutter blobs).
      if (merge_radius_rad_ > 0.0 && p_.pair_min_area_frac > 0.0 && rad_per_px_ > 0.0) {
        const double r_px = std::asin(std::min(1.0, p_.led_radius_m / dist)) / rad_per_px_;
        const double need = p_.pair_min_area_frac * kPi * r_px * r_px;
        if (std::min(upper.pixels, lower.pixels) < need) {
          ray_use_[static_cast<size_t>(up)].refused_small = true;
          ray_use_[static_cast<size_t>(lo)].refused_small = true;
          continue;
        }
      }
      // Tighter than the image resolves (images only): the centroids bleed into each other, or in
      // the front overlap the two cameras' views pair up wrongly. Kept for its bearing only, and
      // costed so that any resolved reading of the same blobs wins.
      const bool tight = merge_radius_rad_ > 0.0 &&
                         upper.dir.dot(lower.dir) > std::cos(p_.min_pair_separation_rad);
      const double mean_pitch = 0.5 * (upper.pitch + lower.pitch);
      pairs_[static_cast<size_t>(num_pairs_)] =
          Pair{up, lo, range_h, mean_azimuth(upper.azimuth, lower.azimuth), tan1,
               std::fabs(daz) * std::cos(mean_pitch), tight};
      add_hypotheses(num_pairs_++);
    }
  }
}

// Best reading first; its blobs are then taken, and the rest re-scored. Returns how many were
// accepted (candidates_[0, n), in acceptance order).
int Vision::accept_readings() {
  int num_candidates = 0;
  const int cap = static_cast<int>(candidates_.size());
  while (num_candidates < cap) {
    int best = -1;
    double best_cost = std::numeric_limits<double>::infinity();
    for (int k = 0; k < num_hyps_; ++k) {
      const double c = hypothesis_cost(hyps_[static_cast<size_t>(k)]);
      if (c < best_cost) {  // strict: ties keep the earlier (lower) pair, so the order is total
        best_cost = c;
        best = k;
      }
    }
    if (best < 0) break;
    const Hypothesis& h = hyps_[static_cast<size_t>(best)];
    const Pair& pr = pairs_[static_cast<size_t>(h.pair)];
    used_[static_cast<size_t>(pr.led1)] = 1;
    used_[static_cast<size_t>(pr.led2)] = 1;
    if (above_accepted(pr, num_candidates)) continue;
    if (h.led3 >= 0) used_[static_cast<size_t>(h.led3)] = 1;
    Candidate cd = make_candidate(h);
    if (led3_swap_fits(h)) {
      cd.distance_valid = false;
      cd.heading_valid = false;
    }
    cd.id = num_candidates;
    const BlobRole roles[3] = {BlobRole::kLed1, BlobRole::kLed2, BlobRole::kLed3};
    const int leds[3] = {pr.led1, pr.led2, h.led3};
    for (int i = 0; i < 3; ++i) {
      if (leds[i] < 0) continue;
      RayUse& u = ray_use_[static_cast<size_t>(leds[i])];
      u.role = roles[i];
      u.candidate = cd.id;
    }
    candidates_[static_cast<size_t>(num_candidates++)] = cd;
    take_reflections(h, cd.id);
  }
  return num_candidates;
}

// A pair straight above an accepted leader is its surface reflection, or a lamp: marked so in
// the blob record (and counted as a reflection when at the leader's range).
bool Vision::above_accepted(const Pair& pr, int num_candidates) {
  bool above = false;
  for (int c = 0; c < num_candidates && !above; ++c) {
    const Candidate& acc = candidates_[static_cast<size_t>(c)];
    if (std::fabs(wrap_angle(pr.azimuth - acc.azimuth)) < p_.pair_azimuth_tol_rad &&
        rays_[static_cast<size_t>(pr.led2)].pitch < acc.led1_pitch) {
      above = true;
      for (int led : {pr.led1, pr.led2}) {
        RayUse& u = ray_use_[static_cast<size_t>(led)];
        u.role = BlobRole::kReflection;
        u.candidate = c;
      }
      if (std::fabs(pr.range_h - acc.horizontal_m) <= p_.reflection_range_tol * acc.horizontal_m) {
        ++stats_.reflections;
      }
    }
  }
  return above;
}

// LED1 and LED3 swapped (LED3 at the pair's azimuth, seen along the line of sight) may fit nearly
// as well: then neither the range nor the heading can be told.
bool Vision::led3_swap_fits(const Hypothesis& h) const {
  if (h.led3 < 0 || merge_radius_rad_ <= 0.0) return false;
  const Pair& pr = pairs_[static_cast<size_t>(h.pair)];
  bool fits = false;
  for (int k = 0; k < num_hyps_; ++k) {
    const Hypothesis& g = hyps_[static_cast<size_t>(k)];
    const Pair& gp = pairs_[static_cast<size_t>(g.pair)];
    if (gp.led1 == h.led3 && gp.led2 == pr.led2 && g.led3 == pr.led1 &&
        g.cost - h.cost < p_.missing_led3_cost) {
      fits = true;
    }
  }
  return fits;
}

// What lies straight above the accepted LEDs is their surface reflection (or a lamp): taken, so
// it can neither form a second leader nor be mixed into another reading.
void Vision::take_reflections(const Hypothesis& h, int candidate) {
  const Pair& pr = pairs_[static_cast<size_t>(h.pair)];
  const double led1_pitch = rays_[static_cast<size_t>(pr.led1)].pitch;
  for (int k = 0; k < num_rays_; ++k) {
    const Ray& r = rays_[static_cast<size_t>(k)];
    if (used_[static_cast<size_t>(k)]) continue;
    bool mirror = r.pitch < led1_pitch &&
                  std::fabs(wrap_angle(r.azimuth - pr.azimuth)) <= p_.pair_azimuth_tol_rad;
    if (h.led3 >= 0) {
      const Ray& r3 = rays_[static_cast<size_t>(h.led3)];
      mirror = mirror || (r.pitch < r3.pitch &&
                          std::fabs(wrap_angle(r.azimuth - r3.azimuth)) <= p_.duplicate_tol_rad);
    }
    if (mirror) {
      used_[static_cast<size_t>(k)] = 1;
      ray_use_[static_cast<size_t>(k)].role = BlobRole::kReflection;
      ray_use_[static_cast<size_t>(k)].candidate = candidate;
    }
  }
}

// Nearest first; ties by bearing so the order never depends on the input order. Returns how many
// are published (at most max_leaders); the blob record's readings become ranks, and the blobs of
// readings not published are marked so.
int Vision::rank_readings(int num_candidates) {
  std::sort(candidates_.begin(), candidates_.begin() + num_candidates,
            [](const Candidate& a, const Candidate& b) {
              if (a.distance_valid != b.distance_valid) return a.distance_valid;
              const double da = a.position.norm(), db = b.position.norm();
              if (da != db) return da < db;
              return bearing_of(a.position) < bearing_of(b.position);
            });
  const int m = std::min(num_candidates, p_.max_leaders);
  for (int s = 0; s < num_candidates; ++s) {
    candidate_rank_[static_cast<size_t>(candidates_[static_cast<size_t>(s)].id)] = s;
  }
  for (int k = 0; k < num_rays_; ++k) {
    RayUse& u = ray_use_[static_cast<size_t>(k)];
    if (u.candidate < 0) continue;
    const int rank = candidate_rank_[static_cast<size_t>(u.candidate)];
    u.candidate = rank < m ? rank : -1;
    if (rank >= m && u.role != BlobRole::kReflection) {
      u.role = BlobRole::kRejected;
      u.reason = BlobReject::kNotPublished;
    }
  }
  return m;
}

// The first m readings as observations, each distance smoothed by rank where smoothing is on.
void Vision::report_readings(int m) {
  for (int s = 0; s < m; ++s) {
    const Candidate& c = candidates_[static_cast<size_t>(s)];
    LeaderObservation o;
    const double raw = c.position.norm();
    double dist = raw;
    double& hist = smoothed_[static_cast<size_t>(s)];
    if (c.distance_valid && p_.smoothing_alpha > 0.0 && hist >= 0.0) {
      dist = p_.smoothing_alpha * raw + (1.0 - p_.smoothing_alpha) * hist;
    }
    if (c.distance_valid) hist = p_.smoothing_alpha > 0.0 ? dist : -1.0;
    if (!c.distance_valid) ++stats_.range_ambiguous;
    o.position_m = c.position * (dist / raw);  // keeps the position on the measured direction
    o.distance_m = dist;
    o.bearing_rad = bearing_of(o.position_m);
    o.pitch_rad = pitch_of(o.position_m);
    o.heading_rad = c.heading;
    o.distance_valid = c.distance_valid;
    o.heading_valid = c.heading_valid;
    o.num_blobs = c.blobs;
    estimate_.leaders.push_back(o);
  }
  for (size_t s = static_cast<size_t>(m); s < smoothed_.size(); ++s) smoothed_[s] = -1.0;
}

// No pair: the lowest blob below Snell's window is a leader too far for its LEDs to resolve.
void Vision::report_lone_blob() {
  const int n = num_rays_;
  // order_ runs lowest first; pitch is positive below, so elevation = -pitch.
  const Ray* lowest = n > 0 ? &rays_[static_cast<size_t>(order_[0])] : nullptr;
  if (lowest && -lowest->pitch <= p_.lone_max_elevation_rad) {
    const Ray& r = *lowest;
    LeaderObservation o;
    o.bearing_rad = r.azimuth;
    o.pitch_rad = r.pitch;
    o.distance_m = 0.0;  // no range: distance_valid is false and position_m stays zero
    o.heading_rad = std::numeric_limits<double>::quiet_NaN();  // no guess either
    o.num_blobs = 1;
    estimate_.leaders.push_back(o);
    ++stats_.lone_blobs;
    RayUse& u = ray_use_[static_cast<size_t>(order_[0])];
    u.role = BlobRole::kLone;
    u.candidate = 0;
  } else {
    // The lowest is above the edge, so all are.
    for (int k = 0; k < n; ++k) {
      RayUse& u = ray_use_[static_cast<size_t>(k)];
      u.role = BlobRole::kRejected;
      u.reason = BlobReject::kAboveSnell;
    }
  }
}

// Blobs left unused only because their pair was too small say so in the blob record.
void Vision::close_blob_record() {
  for (int k = 0; k < num_rays_; ++k) {
    RayUse& u = ray_use_[static_cast<size_t>(k)];
    if (u.role == BlobRole::kUnused && u.refused_small) {
      u.role = BlobRole::kRejected;
      u.reason = BlobReject::kPairTooSmall;
    }
  }
}

}  // namespace shoal::vision
