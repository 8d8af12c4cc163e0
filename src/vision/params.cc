#include <sstream>

#include "shoal/frames.h"
#include "shoal/vision/vision.h"

namespace shoal::vision {

std::string VisionParams::check() const {
  auto bad = [](const char* field, const char* problem) { return std::string(field) + ": " + problem; };
  if (threshold < 0 || threshold > 254) return bad("threshold", "must be in [0, 254]");
  if (min_blob_px < 1) return bad("min_blob_px", "must be >= 1");
  if (max_blob_px < min_blob_px) return bad("max_blob_px", "must be >= min_blob_px");
  if (max_blobs_per_camera < 1 || max_blobs_per_camera > 1024)
    return bad("max_blobs_per_camera", "must be in [1, 1024]");
  if (!(duplicate_tol_rad >= 0.0)) return bad("duplicate_tol", "must be >= 0");
  if (!(pair_azimuth_tol_rad > 0.0)) return bad("pair_azimuth_tol", "must be > 0");
  if (!(led3_pitch_tol_rad > 0.0)) return bad("led3_pitch_tol", "must be > 0");
  if (!(led3_max_residual_rad > 0.0)) return bad("led3_max_residual", "must be > 0");
  if (!(heading_margin_rad >= 0.0)) return bad("heading_margin", "must be >= 0");
  if (!(heading_agree_rad >= 0.0)) return bad("heading_agree", "must be >= 0");
  if (!(min_distance_m > 0.0)) return bad("min_distance_m", "must be > 0");
  if (!(max_distance_m > min_distance_m)) return bad("max_distance_m", "must be > min_distance_m");
  if (!(reflection_range_tol >= 0.0)) return bad("reflection_range_tol", "must be >= 0");
  if (!(ray_noise_rad > 0.0)) return bad("ray_noise", "must be > 0");
  if (!(led_merge_rad >= 0.0)) return bad("led_merge", "must be >= 0");
  if (!(heading_max_sigma_rad > 0.0)) return bad("heading_max_sigma", "must be > 0");
  if (!(blob_merge_rad >= 0.0)) return bad("blob_merge", "must be >= 0");
  if (!(merged_max_range_error > 0.0)) return bad("merged_max_range_error", "must be > 0");
  if (!(led_radius_m >= 0.0)) return bad("led_radius_m", "must be >= 0");
  if (!(rim_margin_px >= 0.0)) return bad("rim_margin_px", "must be >= 0");
  if (!(min_pair_separation_rad >= 0.0)) return bad("min_pair_separation", "must be >= 0");
  if (!(missing_led3_cost >= 0.0)) return bad("missing_led3_cost", "must be >= 0");
  if (!(unexplained_cost >= 0.0)) return bad("unexplained_cost", "must be >= 0");
  if (!(smoothing_alpha >= 0.0 && smoothing_alpha <= 1.0))
    return bad("smoothing_alpha", "must be in [0, 1]");
  if (max_leaders < 1 || max_leaders > 64) return bad("max_leaders", "must be in [1, 64]");
  return {};
}

VisionParams load_vision_params(ConfigNode node) {
  VisionParams p;
  node.get("threshold", &p.threshold, Range::closed(0, 254));
  node.get("min_blob_px", &p.min_blob_px, Range::closed(1, 1e9));
  node.get("max_blob_px", &p.max_blob_px, Range::closed(1, 1e9));
  node.get("max_blobs_per_camera", &p.max_blobs_per_camera, Range::closed(1, 1024));
  node.get_deg("duplicate_tol_deg", &p.duplicate_tol_rad, Range::closed(0, 30));
  node.get_deg("pair_azimuth_tol_deg", &p.pair_azimuth_tol_rad, {0, 45, true, false});
  node.get_deg("led3_pitch_tol_deg", &p.led3_pitch_tol_rad, {0, 45, true, false});
  node.get_deg("led3_max_residual_deg", &p.led3_max_residual_rad, {0, 45, true, false});
  node.get_deg("heading_margin_deg", &p.heading_margin_rad, Range::closed(0, 45));
  node.get_deg("heading_agree_deg", &p.heading_agree_rad, Range::closed(0, 180));
  node.get("min_distance_m", &p.min_distance_m, Range::positive());
  node.get("max_distance_m", &p.max_distance_m, Range::positive());
  node.get("reflection_range_tol", &p.reflection_range_tol, Range::non_negative());
  node.get_deg("ray_noise_deg", &p.ray_noise_rad, {0, 10, true, false});
  node.get_deg("led_merge_deg", &p.led_merge_rad, Range::closed(0, 30));
  node.get_deg("heading_max_sigma_deg", &p.heading_max_sigma_rad, {0, 180, true, false});
  node.get_deg("blob_merge_deg", &p.blob_merge_rad, Range::closed(0, 30));
  node.get("merged_max_range_error", &p.merged_max_range_error, Range::positive());
  node.get("led_radius_m", &p.led_radius_m, Range::non_negative());
  node.get("pair_min_area_frac", &p.pair_min_area_frac, Range::closed(0, 1));
  node.get("rim_margin_px", &p.rim_margin_px, Range::non_negative());
  node.get_deg("min_pair_separation_deg", &p.min_pair_separation_rad, Range::closed(0, 30));
  node.get("missing_led3_cost", &p.missing_led3_cost, Range::non_negative());
  node.get("unexplained_cost", &p.unexplained_cost, Range::non_negative());
  node.get("smoothing_alpha", &p.smoothing_alpha, Range::closed(0, 1));
  std::string parse = "fit";
  node.get_enum("ray_parse", &parse, {"fit", "pitch_order"});
  p.ray_parse = parse == "pitch_order" ? RayParse::kPitchOrder : RayParse::kFit;
  std::string lone = "bearing";
  node.get_enum("lone_blob", &lone, {"ignore", "bearing"});
  p.lone_blob = lone == "ignore" ? LoneBlob::kIgnore : LoneBlob::kBearing;
  node.get_deg("lone_max_elevation_deg", &p.lone_max_elevation_rad, Range::closed(0, 90));
  node.get("max_leaders", &p.max_leaders, Range::closed(1, 64));
  node.finish();
  if (p.max_blob_px < p.min_blob_px) node.fail("max_blob_px", "must be >= min_blob_px");
  if (p.max_distance_m <= p.min_distance_m) node.fail("max_distance_m", "must be > min_distance_m");
  return p;
}

}  // namespace shoal::vision
