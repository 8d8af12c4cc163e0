// Formation and vision metrics of a run, from its log: ground truth (SHOAL_TRUTH), never a
// robot's own estimate, except where the estimate itself is measured against the truth.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "shoal/analysis/logfile.h"
#include "shoal/scenario.h"
#include "shoal/truth_t.hpp"

namespace shoal::analysis {

// The definitions, shared with the validation (src/python/shoal/validation/formation.py):
// docs/METRICS.md.
struct MetricsOptions {
  double from_s = -1.0;             // start of the steady window; < 0: 0.4 of the run
  double converge_threshold_m = 0.4;  // the slot distance "converged" keeps within, m
  double converge_by_s = -1.0;      // converged: within the threshold after this; < 0: half the run
};

struct FollowerMetrics {
  int id = 0;
  std::string name;
  int leader_id = -1;               // the leader nearest most of the steady window
  double slot_alpha_deg = 0.0, slot_lateral_m = 0.0;
  int samples = 0;                  // truth samples in the steady window
  double dist_leader_mean_m = 0.0, dist_leader_std_m = 0.0;  // 3D, LED1 to LED1
  double dist_slot_mean_m = 0.0, dist_slot_std_m = 0.0;      // horizontal, to the slot
  double depth_offset_mean_m = 0.0;  // follower depth - leader depth (positive: deeper)
  double converge_time_s = 0.0;      // last time the slot distance exceeded the threshold
  bool converged = false;            // converge_time_s <= converge_by_s
  int collisions = 0;                // contacts with any other robot (episodes)
  double final_dist_slot_m = 0.0, final_dist_leader_m = 0.0;
  // Where the follower ends in its leader's frame (x ahead, y right, z below), m.
  double final_ahead_m = 0.0, final_right_m = 0.0, final_below_m = 0.0;
};

struct VisionMetrics {
  int id = 0;
  int cycles = 0;
  double seen_ratio = 0.0;             // cycles with a leader reported / cycles
  double truth_visible_ratio = 0.0;    // cycles whose nearest leader had its LEDs on
  double bearing_err_median_deg = 0.0, bearing_err_p90_deg = 0.0;
  double distance_err_median_rel = 0.0, distance_err_p90_rel = 0.0;
  double heading_err_median_deg = 0.0, heading_err_p90_deg = 0.0;
  double heading_valid_ratio = 0.0;    // of the seen cycles
};

struct RunMetrics {
  std::string scenario, version, mode, perception;
  int64_t seed = 0;
  double sim_time_s = 0.0;
  double wall_time_s = -1.0, real_time_factor = -1.0;  // -1 when the log holds no summary
  int64_t dropped = 0, late = 0, missing = 0;
  double steady_from_s = 0.0;
  double converge_threshold_m = 0.0;
  double converge_by_s = 0.0;
  std::vector<FollowerMetrics> followers;
  std::vector<VisionMetrics> vision;
  std::vector<std::string> events;
  std::string log_error;  // non-empty when the log was cut short
  std::string profile;                 // the profile the run applied ("" = none)
  std::vector<std::string> overrides;  // its --set PATH=VALUE texts, in order
};

// The scenario recorded in the log (SHOAL_RUN_INFO); throws when there is none.
Scenario scenario_from_log(const LogContents& log);

// Ground-truth samples in log order.
std::vector<truth_t> truth_samples(const LogContents& log);

// Slot of a follower in the world, horizontal plane: leader + lateral * Rz(alpha) * heading.
void slot_position(const robot_truth_t& leader, double alpha_rad, double lateral_m, double* x,
                   double* y);

RunMetrics compute_metrics(const LogContents& log, const Scenario& s, const MetricsOptions& opt);

std::string metrics_json(const RunMetrics& m);
std::string metrics_text(const RunMetrics& m);

}  // namespace shoal::analysis
