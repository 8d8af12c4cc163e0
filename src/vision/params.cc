#include <cmath>
#include <limits>
#include <vector>
#include <string>

#include "shoal/frames.h"
#include "shoal/vision/vision.h"

namespace shoal::vision {
namespace {

// Every numeric parameter once: its YAML key, where it lives, whether the YAML gives it in
// degrees (the struct holds radians), and its range (in the YAML's unit). Both the loader and
// VisionParams::check() read this table, so a file and a program are held to the same bounds.
struct Field {
  const char* key;
  double VisionParams::*real;  // or
  int VisionParams::*integer;
  bool degrees;
  Range range;
};

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr Range kPositive{0.0, kInf, true, false};
constexpr Range kNonNegative{0.0, kInf, false, false};
constexpr Range closed(double lo, double hi) { return {lo, hi, false, false}; }
constexpr Range open_low(double lo, double hi) { return {lo, hi, true, false}; }

Field real(const char* key, double VisionParams::*m, Range r) { return {key, m, nullptr, false, r}; }
Field deg(const char* key, double VisionParams::*m, Range r) { return {key, m, nullptr, true, r}; }
Field integer(const char* key, int VisionParams::*m, Range r) { return {key, nullptr, m, false, r}; }

const std::vector<Field>& fields() {
  using P = VisionParams;
  static const std::vector<Field> f = {
      integer("threshold", &P::threshold, closed(0, 254)),
      integer("min_blob_px", &P::min_blob_px, closed(1, 1e9)),
      integer("max_blob_px", &P::max_blob_px, closed(1, 1e9)),
      integer("max_blobs_per_camera", &P::max_blobs_per_camera, closed(1, 1024)),
      deg("duplicate_tol_deg", &P::duplicate_tol_rad, closed(0, 30)),
      deg("pair_azimuth_tol_deg", &P::pair_azimuth_tol_rad, open_low(0, 45)),
      deg("led3_pitch_tol_deg", &P::led3_pitch_tol_rad, open_low(0, 45)),
      deg("led3_max_residual_deg", &P::led3_max_residual_rad, open_low(0, 45)),
      deg("heading_margin_deg", &P::heading_margin_rad, closed(0, 45)),
      deg("heading_agree_deg", &P::heading_agree_rad, closed(0, 180)),
      real("min_distance_m", &P::min_distance_m, kPositive),
      real("max_distance_m", &P::max_distance_m, kPositive),
      real("reflection_range_tol", &P::reflection_range_tol, kNonNegative),
      deg("ray_noise_deg", &P::ray_noise_rad, open_low(0, 10)),
      deg("led_merge_deg", &P::led_merge_rad, closed(0, 30)),
      deg("heading_max_sigma_deg", &P::heading_max_sigma_rad, open_low(0, 180)),
      deg("blob_merge_deg", &P::blob_merge_rad, closed(0, 30)),
      real("merged_max_range_error", &P::merged_max_range_error, kPositive),
      real("led_radius_m", &P::led_radius_m, kNonNegative),
      real("pair_min_area_frac", &P::pair_min_area_frac, closed(0, 1)),
      real("rim_margin_px", &P::rim_margin_px, kNonNegative),
      deg("min_pair_separation_deg", &P::min_pair_separation_rad, closed(0, 30)),
      real("missing_led3_cost", &P::missing_led3_cost, kNonNegative),
      real("unexplained_cost", &P::unexplained_cost, kNonNegative),
      real("smoothing_alpha", &P::smoothing_alpha, closed(0, 1)),
      deg("lone_max_elevation_deg", &P::lone_max_elevation_rad, closed(0, 90)),
      integer("max_leaders", &P::max_leaders, closed(1, 64)),
  };
  return f;
}

// The range in the struct's unit (radians for a degree key).
Range stored_range(const Field& f) {
  if (!f.degrees) return f.range;
  Range r = f.range;
  r.lo = deg2rad(r.lo);
  r.hi = std::isfinite(r.hi) ? deg2rad(r.hi) : r.hi;
  return r;
}

// The bounds between parameters: "" or the key that breaks one, with its problem.
std::string relation_error(const VisionParams& p, std::string* key) {
  if (p.max_blob_px < p.min_blob_px) {
    *key = "max_blob_px";
    return "must be >= min_blob_px";
  }
  if (!(p.max_distance_m > p.min_distance_m)) {
    *key = "max_distance_m";
    return "must be > min_distance_m";
  }
  return "";
}

}  // namespace

std::string VisionParams::check() const {
  for (const Field& f : fields()) {
    const double v = f.real ? this->*f.real : static_cast<double>(this->*f.integer);
    const Range r = stored_range(f);
    if (!std::isfinite(v) || !r.contains(v)) {
      return std::string(f.key) + ": must be " + f.range.describe() +
             (f.degrees ? " degrees" : "");
    }
  }
  std::string key;
  const std::string problem = relation_error(*this, &key);
  return problem.empty() ? "" : key + ": " + problem;
}

VisionParams load_vision_params(ConfigNode node) {
  VisionParams p;
  for (const Field& f : fields()) {
    if (f.integer) {
      node.get(f.key, &(p.*f.integer), f.range);
    } else if (f.degrees) {
      node.get_deg(f.key, &(p.*f.real), f.range);
    } else {
      node.get(f.key, &(p.*f.real), f.range);
    }
  }
  node.get_enum("ray_parse", &p.ray_parse,
                {{"fit", RayParse::kFit}, {"pitch_order", RayParse::kPitchOrder}});
  node.get_enum("lone_blob", &p.lone_blob,
                {{"ignore", LoneBlob::kIgnore}, {"bearing", LoneBlob::kBearing}});
  node.finish();
  std::string key;
  if (const std::string problem = relation_error(p, &key); !problem.empty()) node.fail(key, problem);
  return p;
}

}  // namespace shoal::vision
