// The vision core on images from the renderer (issue 5): its accuracy over a grid of relative poses
// on rendered images (hull occlusion, surface reflections, LED halo, background), against bounds
// derived from what limits it (below), and per distance band what is seen and how well: the
// fraction seen, with a range, as a lone blob (bearing only), and the errors' median and 90th
// percentile. Beyond about 1 m the LED1/LED2 pair merges in the image and no range is given: the
// test checks that the vision says so rather than giving a wrong one.
//
// Facts the bounds come from:
// - p: the lens's angular pixel pitch, at most its value at the image centre (OCamCalib model,
//   src/common/lens.cc, config/bluebot.yaml: 1.05 degrees per pixel at 256 x 192; the
//   polynomial gives less off axis).
// - eps = 0.5 px: a blob's centroid lies within half a pixel of its LED's image (the spot is a few
//   pixels wide and symmetric; thresholding it moves the centroid by less than half a pixel).
// - b = 86 mm: LED2 below LED1, and a = 86 mm: LED3 ahead of LED1 (BLUEBOT.md).
// A leader at range d and pitch phi shows its pair b cos(phi) / d apart; the separation's error
// is at most 2 eps p, so the range's relative error is at most 2 eps p d / (b cos(phi)) (it grows
// as d^2 in absolute terms). An azimuth error is an image error divided by cos(phi).
// Issue 5 asks for more than this worst case allows beyond about 0.25 m: ranges within 5 % up to
// 1 m (10 % beyond), headings within 10 degrees; where its figure is the tighter, it is checked.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "shoal/frames.h"
#include "shoal/lens.h"
#include "shoal/sim/renderer.h"
#include "shoal/vision/vision.h"

namespace shoal::sim {
namespace {

constexpr double kCentroidPx = 0.5;  // eps above
constexpr double kIssueHeadingRad = deg2rad(10.0);
double issue_range(double d) { return d <= 1.0 ? 0.05 : 0.10; }
// If each centroid's error is spread evenly within +-eps and the errors are independent, half
// the readings' errors (their difference or their mean) are within (1 - 1/sqrt(2)) of the worst
// case. A bias (a wrong lens or LED spacing) shows in the median before it reaches the worst case.
const double kMedianFraction = 1.0 - 1.0 / std::sqrt(2.0);

struct Band {
  explicit Band(double max) : max_d(max) {}
  double max_d;
  int poses = 0, seen = 0, ranged = 0, headed = 0, lone = 0, extra_leaders = 0;
  // Errors as they are (relative range, degrees) and relative to the reading's bound (0..1).
  std::vector<double> range_err, bearing_err, heading_err;
  std::vector<double> range_rel, bearing_rel, heading_rel;
};

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * static_cast<double>(v.size() - 1))];
}

// Angle between two pixels' rays one pixel apart at the image centre.
double pixel_pitch_rad(const LensParams& lp) {
  const FisheyeLens lens(lp);
  const double uc = 0.5 * (lens.width() - 1), vc = 0.5 * (lens.height() - 1);
  Eigen::Vector3d a, b;
  EXPECT_TRUE(lens.pixel_to_ray(uc, vc, &a) && lens.pixel_to_ray(uc + 1.0, vc, &b));
  return std::acos(std::clamp(a.dot(b), -1.0, 1.0));
}

// Whether LED1's and LED2's spots join above the blob threshold: the renderer draws each LED as a
// disc of its angular radius with a Gaussian halo of led_blur_deg beyond it and peak
// led_peak(d); at the midpoint between the two spots both halos add. Joined, the blob pass cuts
// them at their valley (each part holds some of the other's halo) or takes them as one blob: no
// range from them can be trusted.
bool pair_joins(const RenderParams& rp, int threshold, const Eigen::Vector3d& led1,
                const Eigen::Vector3d& led2) {
  const double d = led1.norm();
  const double apart = std::acos(std::clamp(led1.normalized().dot(led2.normalized()), -1.0, 1.0));
  const double disc = std::asin(std::min(1.0, rp.led_radius_m / d));
  const double f = std::min(1.0, rp.led_full_range_m / d);
  const double peak = rp.led_level * rp.exposure * f * f;
  const double x = std::max(0.0, 0.5 * apart - disc) / deg2rad(rp.led_blur_deg);
  return 2.0 * peak * std::exp(-0.5 * x * x) > threshold;
}

TEST(VisionOnRenderedImages, AccuracyOverGridOfPoses) {
  const BluebotModel model = load_bluebot_file(SHOAL_SOURCE_DIR "/config/bluebot.yaml");
  TankSpec tank;  // deep and wide: the walls and floor stay far, the surface mirrors far above
  tank.type = "cylinder";
  tank.diameter_m = 8.0;
  tank.depth_m = 6.0;
  const RenderParams rp;
  Renderer renderer(model, tank, rp, 1);
  vision::VisionParams vp;
  vp.smoothing_alpha = 0.0;
  const BluebotModel vision_model = model;  // the vision's robot model: the renderer's
  vision::Vision vision(vision_model, vp);

  const double p = pixel_pitch_rad(model.lens);
  const double spacing = (model.leds_m[1] - model.leds_m[0]).norm();  // b
  const Eigen::Vector3d led3_offset = model.leds_m[2] - model.leds_m[0];
  const double reach = led3_offset.norm();  // a
  const double eps = kCentroidPx * p;       // a centroid's error, rad
  std::printf("bounds from: pixel pitch %.3f deg, centroid within %.1f px, LED1-LED2 %.0f mm, "
              "LED1-LED3 %.0f mm\n", rad2deg(p), kCentroidPx, 1000 * spacing, 1000 * reach);

  const Eigen::Vector3d observer(0.0, 0.0, 3.0);
  std::vector<uint8_t> left(static_cast<size_t>(renderer.width() * renderer.height()));
  std::vector<uint8_t> right(left.size());
  std::vector<Band> bands{Band(0.5), Band(1.0), Band(1.5), Band(2.0)};
  // Every pose keeps the leader in a camera's view (bearings within 140 degrees of ahead; the
  // blind cone is the 5 degrees either side of straight behind) and below the Snell's-window edge
  // that bounds a lone blob (elevations up to 40 < 41.4 degrees), and no side of the hull hides
  // all its LEDs (LED1 and LED3 on top, LED2 below): the leader is seen in every pose.
  for (double d : {0.3, 0.5, 0.75, 1.0, 1.5, 2.0}) {
    Band& band =
        *std::find_if(bands.begin(), bands.end(), [d](const Band& b) { return d <= b.max_d; });
    for (double b : {0.0, 30.0, 60.0, 100.0, 140.0, -20.0, -60.0, -120.0}) {
      for (double pitch : {-40.0, -15.0, 0.0, 20.0, 45.0}) {
        for (double yaw : {-150.0, -60.0, 30.0, 120.0}) {
          const double br = deg2rad(b), pr = deg2rad(pitch), yr = deg2rad(yaw);
          const Eigen::Vector3d rel =
              d * Eigen::Vector3d(std::cos(pr) * std::cos(br), std::cos(pr) * std::sin(br),
                                  std::sin(pr));
          renderer.set_scene({RobotPose{0, observer, 0.0, false},
                              RobotPose{1, observer + rel, yr, true}});
          renderer.render(0, 0, left.data());
          renderer.render(0, 1, right.data());
          const LeaderEstimate& e = vision.process(left.data(), right.data(), 0, 0);
          ++band.poses;
          char where[96];
          std::snprintf(where, sizeof where, "d %.2f m, bearing %.0f, pitch %.0f, yaw %.0f deg",
                        d, b, pitch, yaw);
          EXPECT_TRUE(e.seen) << where;
          if (!e.seen) continue;
          ++band.seen;
          if (e.leaders.size() > 1) ++band.extra_leaders;
          const LeaderObservation& o = e.leaders[0];
          const double cos_pitch = std::cos(pr);
          const bool lone = o.num_blobs == 1;
          if (lone) {
            // A lone blob says it has neither range nor heading.
            ++band.lone;
            EXPECT_FALSE(o.distance_valid) << where;
            EXPECT_FALSE(o.heading_valid) << where;
            EXPECT_TRUE(std::isnan(o.heading_rad)) << where;
          }
          const Eigen::Vector3d led2 = rel + Eigen::Vector3d(0.0, 0.0, spacing);
          EXPECT_FALSE(pair_joins(rp, vp.threshold, rel, led2) && o.distance_valid)
              << where << ": a range from LED spots that join";

          // Bearing: with a range, the pair's centroids; without, the blob may hold LED3 too,
          // which pulls it by at most half LED3's angular offset from LED1.
          const double bearing_err = std::fabs(wrap_angle(o.bearing_rad - br));
          const double led3_pull = 0.5 * std::asin(std::min(1.0, reach / d));
          const double bearing_bound = (eps + (o.distance_valid ? 0.0 : led3_pull)) / cos_pitch;
          EXPECT_LE(bearing_err, bearing_bound) << where << ", blobs " << o.num_blobs;
          band.bearing_err.push_back(rad2deg(bearing_err));
          if (o.distance_valid) band.bearing_rel.push_back(bearing_err / (eps / cos_pitch));

          const double range_bound = 2.0 * eps * d / (spacing * cos_pitch);
          if (o.distance_valid) {
            ++band.ranged;
            const double range_err = std::fabs(o.distance_m - d) / d;
            EXPECT_LE(range_err, std::min(range_bound, issue_range(d))) << where;
            band.range_err.push_back(range_err);
            band.range_rel.push_back(range_err / range_bound);
          }
          if (o.heading_valid) {
            // LED3 at LED1 + Rz(yaw) * offset. Its direction turns by `rate` rad per rad of
            // heading; LED3's and LED1's centroids (2 eps) and LED1's range error (moving LED3's
            // predicted direction by up to range_bound * a / d) give the heading's error.
            ++band.headed;
            const Eigen::Vector3d x = rel + rot_z(yr) * led3_offset;
            const Eigen::Vector3d u = x.normalized();
            const double cy = std::cos(yr), sy = std::sin(yr);
            const Eigen::Vector3d dx(-led3_offset.x() * sy - led3_offset.y() * cy,
                                     led3_offset.x() * cy - led3_offset.y() * sy, 0.0);
            const double rate = (dx - u * u.dot(dx)).norm() / x.norm();
            const double heading_bound = (2.0 * eps + range_bound * reach / d) / rate;
            const double heading_err = std::fabs(wrap_angle(o.heading_rad - yr));
            EXPECT_LE(heading_err, std::min(heading_bound, kIssueHeadingRad)) << where;
            band.heading_err.push_back(rad2deg(heading_err));
            band.heading_rel.push_back(heading_err / heading_bound);
          }
        }
      }
    }
  }

  // Per band: the fraction of poses seen, given a range, seen as a lone blob, given a heading;
  // the errors' median and 90th percentile ("-": none given); the medians relative to the bounds.
  std::printf("rendered  poses  seen range  lone | range %%  med   p90 | bearing deg  med   p90 |"
              " heading   deg  med   p90 | median/bound: range bearing heading\n");
  auto pct = [](int k, int n) { return 100.0 * k / std::max(1, n); };
  auto cell = [](const std::vector<double>& v, double q, double scale) {
    char s[16];
    if (v.empty()) return std::string("    -");
    std::snprintf(s, sizeof s, "%5.2f", scale * quantile(v, q));
    return std::string(s);
  };
  for (const Band& band : bands) {
    std::printf("<= %.1f m %5d  %3.0f%%  %3.0f%%  %3.0f%% |        %s %s |       %s  %s |"
                "   %3.0f%%  %s %s |                %s   %s   %s\n",
                band.max_d, band.poses, pct(band.seen, band.poses), pct(band.ranged, band.poses),
                pct(band.lone, band.poses), cell(band.range_err, 0.5, 100).c_str(),
                cell(band.range_err, 0.9, 100).c_str(), cell(band.bearing_err, 0.5, 1).c_str(),
                cell(band.bearing_err, 0.9, 1).c_str(), pct(band.headed, band.poses),
                cell(band.heading_err, 0.5, 1).c_str(), cell(band.heading_err, 0.9, 1).c_str(),
                cell(band.range_rel, 0.5, 1).c_str(), cell(band.bearing_rel, 0.5, 1).c_str(),
                cell(band.heading_rel, 0.5, 1).c_str());
    EXPECT_EQ(band.extra_leaders, 0);  // the surface reflections and the hulls never add a leader
    // The errors' medians against the worst case (kMedianFraction); a band without ranges (the
    // pair joined: beyond about 1 m) has nothing to check here, and says so above.
    for (const std::vector<double>* rel : {&band.range_rel, &band.bearing_rel, &band.heading_rel}) {
      if (!rel->empty()) {
        EXPECT_LE(quantile(*rel, 0.5), kMedianFraction) << band.max_d;
      }
    }
  }
}

}  // namespace
}  // namespace shoal::sim
