// The vision core: two camera images (or LED directions) in, the leaders' bearing, pitch, distance,
// position and heading out. Pure: no bus, no files, no clocks (processing_ms is informational).
//
// Pipeline per cycle: threshold and blob pass per camera, on each raw frame read as its upright
// view (the camera modules are mounted upside down) -> centroids back-projected through the
// shared lens into robot-frame rays -> duplicates from the front overlap merged -> LED parsing as
// model fitting: every vertical pair (LED1 above LED2 at one azimuth) gives the range in closed
// form, every further blob is tried as LED3 (heading fitted in 1-D), and "LED3 merged with LED1 or
// hidden" is a hypothesis too; hypotheses are scored by their angular residuals in units of the
// ray noise plus penalties for blobs left unexplained between or below the pair (blobs above are
// allowed: reflections, lamps) and taken best first; pairs straight above an accepted leader are
// rejected (its surface reflection, lamps) -> nearest first -> optional moving average on distance.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "shoal/bluebot.h"
#include "shoal/config.h"
#include "shoal/lens.h"
#include "shoal/perception.h"
#include "shoal/vision/blobs.h"

namespace shoal::vision {

// How exact rays (analytic perception) are read: kFit, the model fit below, the same as for
// images; kPitchOrder, the authors' simulator's rule (pitch_order.h), which takes the rays in
// consecutive groups of three, one leader each, as the sim's `visibility: reference` sends them.
enum class RayParse { kFit, kPitchOrder };

// What a cycle with blobs but no LED pair reports. kIgnore: nothing (the leader is unseen).
// kBearing: the lowest blob below the Snell's-window edge as a leader with a bearing and pitch
// but no range or heading. Beyond about 1.5 m the 86 mm LED1/LED2 pair merges into one blob at
// 256 x 192, so a far leader is one blob; reflections sit above it and lamps shine through
// Snell's window (elevations above 41.4 degrees), hence the lowest blob below that edge.
enum class LoneBlob { kIgnore, kBearing };

struct VisionParams {
  // Blob pass.
  int threshold = 40;              // 0..254: a pixel is bright when its value exceeds this
  int min_blob_px = 1;             // blobs with fewer pixels are noise
  int max_blob_px = 1500;          // larger blobs are lamps or glare, not LEDs
  int max_blobs_per_camera = 32;   // storage; further blobs are counted as overflow and ignored
  double rim_margin_px = 2.0;      // a blob this close to the fisheye circle's rim, in a direction
                                   // the other camera also sees, is left to that camera (the lens
                                   // model is least accurate there and the rim cuts the spot)
  // Rays and LED parsing.
  double duplicate_tol_rad = 0.0262;     // 1.5 deg: a left and a right ray closer than this are one LED
  double pair_azimuth_tol_rad = 0.0873;  // 5 deg: LED1 and LED2 azimuths agree within this
  double led3_pitch_tol_rad = 0.1047;    // 6 deg: LED3's pitch matches LED1's within this (paper)
  double led3_max_residual_rad = 0.0349; // 2 deg: LED3's ray must pass this close to where an
                                         // LED 86 mm from LED1 (at some heading) would be seen
  double heading_margin_rad = 0.0052;    // 0.3 deg: the front/back heading candidates must differ
                                         // this much in fit, else the heading is ambiguous
  double heading_agree_rad = 0.1745;     // 10 deg: ambiguous candidates this close count as one
  double min_distance_m = 0.05;          // pairs solving to a range outside [min, max] are rejected
  double max_distance_m = 5.0;
  double reflection_range_tol = 0.2;     // pairs straight above an accepted leader are rejected;
                                         // those within this fraction of its horizontal range are
                                         // counted as its reflection (stats), the rest as clutter
  double ray_noise_rad = 0.0035;         // 0.2 deg: centroid noise, the unit of the fit residuals
  double led_merge_rad = 0.0175;         // 1 deg: LED3 this close to LED1 shares its blob (images)
                                         // or would (exact rays): heading invalid
  double heading_max_sigma_rad = 0.0873; // 5 deg: heading invalid when LED3 moves so little with
                                         // the heading that ray noise gives more than this
  double blob_merge_rad = 0.0436;        // 2.5 deg: LEDs closer than this in view can share a blob
  double merged_max_range_error = 0.04;  // a two-blob reading whose LED3 could hide in LED1's or
                                         // LED2's blob, biasing the range by more than this
                                         // fraction, is reported with distance_valid = false
  double led_radius_m = 0.005;           // an LED and its glow, for the merge radius up close
  double pair_min_area_frac = 0.25;      // images: a pair read at range d whose smaller blob has
                                         // fewer pixels than this fraction of the disc an LED of
                                         // led_radius_m covers at d is not a pair (a far leader's
                                         // merged LEDs under their faint surface reflection read
                                         // as a leader 0.1 m away); 0 = off
  double min_pair_separation_rad = 0.0349;  // 2 deg: a tighter LED1/LED2 pair (images) is at the
                                            // resolution limit and not read as a pair
  double missing_led3_cost = 16.0;       // cost of explaining no LED3, in squared noise units
  double unexplained_cost = 25.0;        // per blob left between or below a pair at its azimuth
  RayParse ray_parse = RayParse::kFit;  // YAML ray_parse: fit | pitch_order
  LoneBlob lone_blob = LoneBlob::kBearing;  // YAML lone_blob: ignore | bearing (fit only)
  double lone_max_elevation_rad = 0.7227;   // 41.4 deg: lone blobs higher than this are lamps
  // Output.
  // EMA weight of the new distance; 0 = off (the default: at the paper's 0.5 s cycles the robots'
  // alpha 0.3 lags the leader by seconds and the follower weaves, docs/VALIDATION.md).
  double smoothing_alpha = 0.0;
  int max_leaders = 4;           // leaders reported per cycle, nearest first

  // Empty when valid, else "field: problem" for the first violated bound.
  std::string check() const;
};

// Reads a `vision:` mapping (angles in degrees: *_deg keys); calls node.finish(). Throws
// ConfigError naming file, line and key.
VisionParams load_vision_params(ConfigNode node);

// Per-cycle counters the shell reports.
struct VisionStats {
  int blobs_left = 0, blobs_right = 0;  // after size filtering
  int duplicates = 0;                   // merged across cameras
  int overflow = 0;                     // blobs that did not fit in storage
  int reflections = 0;                  // pairs rejected as reflections
  int range_ambiguous = 0;              // leaders reported with distance_valid = false
  int lone_blobs = 0;                   // leaders reported from one blob (bearing only)
};

// What the vision made of one blob in a cycle (Vision::blob_debug()), for viewers. The values
// are vision_blob_t's ROLE_* and REASON_* constants.
enum class BlobRole : uint8_t {
  kUnused = 0,      // found, but part of no accepted leader and no rejected pair
  kLed1 = 1,        // LED1, LED2 or LED3 of the accepted leader `leader`
  kLed2 = 2,
  kLed3 = 3,
  kReflection = 4,  // straight above accepted LEDs: their surface reflection, or a lamp
  kDuplicate = 5,   // the LED `twin` shows in the other camera, merged into that blob's ray
  kRejected = 6,    // left out for `reason`
  kLone = 7,        // the one blob of a bearing-only leader (LoneBlob::kBearing)
};
enum class BlobReject : uint8_t {
  kNone = 0,
  kTooSmall = 1,      // fewer pixels than min_blob_px
  kTooBig = 2,        // more pixels than max_blob_px
  kOverflow = 3,      // beyond max_blobs_per_camera
  kOutsideView = 4,   // its centroid lies outside the lens's field of view
  kRim = 5,           // within rim_margin_px of the rim: left to the other camera
  kTwoLeds = 6,       // holds two LEDs the other camera resolves: dropped
  kAboveSnell = 7,    // no pair, and higher than lone_max_elevation_rad: not a lone leader
  kPairTooSmall = 8,  // otherwise unused, and refused in a pair by pair_min_area_frac
  kNotPublished = 9,  // an LED of an accepted reading beyond max_leaders
};
struct BlobDebug {
  int camera = 0;                // 0 left, 1 right
  // Centroid in that camera's upright image (the lens model's pixels), not in the raw frame:
  // raw (row, col) = (height - 1 - v_px, width - 1 - u_px). Pixel centres at integers.
  double u_px = 0.0, v_px = 0.0;
  int pixels = 0;
  BlobRole role = BlobRole::kUnused;
  BlobReject reason = BlobReject::kNone;
  int leader = -1;  // kLed1..3, kLone: index into estimate().leaders; kReflection: the leader it
                    // lies above (-1 when that reading is not published); else -1
  int twin = -1;    // index into blob_debug() of the same LED in the other camera (both ways)
};

class Vision {
 public:
  // Precomputes everything; throws std::invalid_argument on invalid params or a model the
  // parsing cannot handle (LED2 not directly below LED1). No allocation after construction.
  Vision(const BluebotModel& robot, const VisionParams& p);

  // Full pipeline. left/right: the cameras' raw frames as image_t carries them, width*height
  // 8-bit grayscale, row-major, turned by 180 degrees (nullptr = that camera missing this
  // cycle). The blob pass reads them as their upright views, in place: the estimate is the one
  // the upright images give, bit for bit.
  const LeaderEstimate& process(const uint8_t* left, const uint8_t* right, int64_t utime,
                                int64_t tick);
  // Stages 3-6 only: LED directions in the robot frame (unit vectors from the cameras' point),
  // each LED once (no merging is done here). At most 2 * max_blobs_per_camera are used.
  const LeaderEstimate& process_rays(const Eigen::Vector3d* rays_robot, int n, int64_t utime,
                                     int64_t tick);
  void reset();  // clears the smoothing state

  void set_robot_id(int id) { estimate_.robot_id = id; }
  const LeaderEstimate& estimate() const { return estimate_; }
  const VisionStats& stats() const { return stats_; }
  // The last process() cycle's blobs: the kept ones of the left camera, then of the right, in
  // the blob pass's order, then those the blob pass dropped (left, right). Empty after
  // process_rays(), which has no images.
  const std::vector<BlobDebug>& blob_debug() const { return blob_debug_; }
  const VisionParams& params() const { return p_; }
  const FisheyeLens& lens() const { return lens_; }

 private:
  struct Ray {
    Eigen::Vector3d dir;  // unit, robot frame
    double azimuth, pitch;
    int pixels;
    double across_px2;  // the blob's variance across azimuth, px^2 (largest over cameras; 0 for
                        // exact rays): at most ~0.3 for one LED, more when a second LED merged
                        // into it sits beside it
    double along_px2;   // the variance along the vertical (the rest of the trace), px^2
    bool split;         // a part of a blob cut at a valley: its centroid holds some of its
                        // neighbour's halo, so a range from it is not trusted (bearing is)
  };
  // A vertical pair: LED1 (upper) and LED2 (lower), range in closed form.
  struct Pair {
    int led1, led2;
    double range_h;    // horizontal range from the cameras' point
    double azimuth;    // mean of the two rays'
    double tan1;       // tan(pitch) of LED1
    double residual;   // angle between the two rays' azimuths at their pitch, rad
    bool tight;        // closer than the image resolves: range and heading not trusted
  };
  // One reading of a pair: with a blob as LED3 (led3 >= 0) or with LED3 merged or hidden.
  struct Hypothesis {
    int pair, led3;
    double cost;       // fit residuals in squared noise units, plus the missing-LED3 cost
    double heading;
    bool heading_valid;
  };
  struct Candidate {
    double horizontal_m;       // horizontal range of the pair from the cameras' point
    double azimuth;            // of the pair, for the reflection test
    double led1_pitch;         // for the reflection test
    double heading;
    bool heading_valid;
    bool distance_valid;
    int blobs;
    Eigen::Vector3d position;  // LED1, robot frame
    int id;                    // order of acceptance, for the blob record (not sorted on)
  };
  // What parse() made of a ray, for the blob record.
  struct RayUse {
    BlobRole role;
    BlobReject reason;
    int candidate;       // acceptance order of the reading it belongs to or lies above, or -1;
                         // replaced by the published leader index at the end of parse()
    bool refused_small;  // refused in a pair by pair_min_area_frac
  };
  // Camera `cam`'s rays from its raw frame, read as its upright view. Also appends the camera's
  // kept blobs to blob_debug_ (cam_ray_blob_ maps its rays to them) and its dropped ones to
  // dropped_debug_.
  int rays_from_camera(int cam, const uint8_t* raw, Ray* out);
  // A blob at pixel (u, v), camera-frame ray r, within rim_margin_px of the fisheye circle's rim
  // in a direction the other camera also sees.
  bool near_rim(int cam, const Eigen::Vector3d& r, double u, double v) const;
  // The parse of one cycle's rays and its stages, in order (vision.cc).
  void parse(int64_t utime, int64_t tick);
  void order_rays();
  void find_pairs();
  int accept_readings();
  bool above_accepted(const Pair& pr, int num_candidates);
  bool led3_swap_fits(const Hypothesis& h) const;
  void take_reflections(const Hypothesis& h, int candidate);
  int rank_readings(int num_candidates);
  void report_readings(int published);
  void report_lone_blob();
  void close_blob_record();
  void parse_groups(const Eigen::Vector3d* rays_robot, int n, int64_t utime, int64_t tick);
  void add_hypotheses(int pair_index);
  double hypothesis_cost(const Hypothesis& h) const;
  Candidate make_candidate(const Hypothesis& h) const;
  // Best heading for LED3 seen along `ray` given LED1 at p1: false when no heading fits within
  // led3_max_residual. Reports the fit residual and whether the heading is trustworthy (one
  // clear optimum, well conditioned, LED3 apart from LED1).
  bool fit_led3(const Eigen::Vector3d& p1, const Eigen::Vector3d& ray, double* heading,
                double* residual, bool* valid) const;

  VisionParams p_;
  BluebotModel model_;
  FisheyeLens lens_;
  std::array<Eigen::Matrix3d, 2> cam_to_robot_;
  Eigen::Vector3d cam_origin_;  // the cameras' common point in the robot frame
  double led2_drop_m_;          // LED2 below LED1
  Eigen::Vector3d led3_offset_; // LED3 - LED1 in the leader's frame
  double led3_reach_m_ = 0.0;   // LED3's horizontal distance from LED1
  double rad_per_px_ = 0.0;     // the lens's angular pixel pitch at the image centre
  BlobDetector detector_;
  std::vector<Ray> rays_, cam_rays_[2];
  std::vector<int> order_;
  std::vector<uint8_t> used_;
  std::vector<Pair> pairs_;
  std::vector<Hypothesis> hyps_;
  int num_pairs_ = 0, num_hyps_ = 0;
  std::vector<Candidate> candidates_;
  std::vector<double> smoothed_;  // per slot (nearest first); < 0 = no history
  // The blob record: sized at construction, never reallocated.
  std::vector<BlobDebug> blob_debug_, dropped_debug_;
  std::vector<int> cam_ray_blob_[2];  // per camera ray: its blob in blob_debug_
  std::vector<int> ray_blob_;         // per ray: its (left, if merged) blob in blob_debug_
  std::vector<RayUse> ray_use_;
  std::vector<int> candidate_rank_;   // acceptance order -> index after sorting
  LeaderEstimate estimate_;
  VisionStats stats_;
  int num_rays_ = 0;
  double merge_radius_rad_ = 0.0;  // blob_merge_rad for images, 0 for exact rays
};

}  // namespace shoal::vision
