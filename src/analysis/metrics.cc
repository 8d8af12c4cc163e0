#include "shoal/analysis/metrics.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "shoal/channels.h"
#include "shoal/controller/controller.h"
#include "shoal/frames.h"
#include "shoal/json.h"
#include "shoal/leader_estimate_t.hpp"
#include "shoal/run_info_t.hpp"
#include "shoal/run_summary_t.hpp"

namespace shoal::analysis {
namespace {

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const size_t i = static_cast<size_t>(pos);
  const double f = pos - static_cast<double>(i);
  return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
}

double dist3(const robot_truth_t& a, const robot_truth_t& b) {
  return std::sqrt(std::pow(a.position[0] - b.position[0], 2) +
                   std::pow(a.position[1] - b.position[1], 2) +
                   std::pow(a.position[2] - b.position[2], 2));
}


// Contact: the two hulls (yawed boxes) overlap in depth and, horizontally, no separating axis
// of the two rectangles shows a gap of more than 5 mm.
bool hulls_touch(const robot_truth_t& a, const robot_truth_t& b, const BluebotModel& m) {
  const Eigen::Vector3d ca =
      Eigen::Vector3d(a.position[0], a.position[1], a.position[2]) + rot_z(a.yaw) * m.hull_center_m;
  const Eigen::Vector3d cb =
      Eigen::Vector3d(b.position[0], b.position[1], b.position[2]) + rot_z(b.yaw) * m.hull_center_m;
  constexpr double kGap = 0.005;
  if (std::fabs(ca.z() - cb.z()) > m.hull_height_m + kGap) return false;
  const Eigen::Vector2d d = (cb - ca).head<2>();
  const double hl = 0.5 * m.hull_length_m, hw = 0.5 * m.hull_width_m;
  const Eigen::Vector2d axes[4] = {{std::cos(a.yaw), std::sin(a.yaw)},
                                   {-std::sin(a.yaw), std::cos(a.yaw)},
                                   {std::cos(b.yaw), std::sin(b.yaw)},
                                   {-std::sin(b.yaw), std::cos(b.yaw)}};
  for (const Eigen::Vector2d& n : axes) {
    const double ra = hl * std::fabs(n.dot(axes[0])) + hw * std::fabs(n.dot(axes[1]));
    const double rb = hl * std::fabs(n.dot(axes[2])) + hw * std::fabs(n.dot(axes[3]));
    if (std::fabs(n.dot(d)) > ra + rb + kGap) return false;
  }
  return true;
}

}  // namespace

Scenario scenario_from_log(const LogContents& log) {
  for (const LogEvent& ev : log.events) {
    if (ev.channel != channels::kRunInfo) continue;
    run_info_t info;
    if (!decode_event(ev, &info)) continue;
    // The robot model recorded beside the scenario, so the log explains itself anywhere.
    return load_scenario_text(info.scenario_yaml, info.scenario_path, info.seed,
                              info.robot_model_yaml.empty() ? nullptr : &info.robot_model_yaml);
  }
  throw std::runtime_error("the log holds no SHOAL_RUN_INFO (pass --scenario FILE)");
}

std::vector<truth_t> truth_samples(const LogContents& log) {
  std::vector<truth_t> out;
  for (const LogEvent& ev : log.events) {
    if (ev.channel != channels::kTruth) continue;
    truth_t t;
    if (decode_event(ev, &t)) out.push_back(std::move(t));
  }
  return out;
}

void slot_position(const robot_truth_t& leader, double alpha_rad, double lateral_m, double* x,
                   double* y) {
  *x = leader.position[0] + lateral_m * std::cos(leader.yaw + alpha_rad);
  *y = leader.position[1] + lateral_m * std::sin(leader.yaw + alpha_rad);
}

RunMetrics compute_metrics(const LogContents& log, const Scenario& s, const MetricsOptions& opt) {
  RunMetrics m;
  m.scenario = s.name;
  m.seed = s.seed;
  m.profile = s.applied_profile;
  m.overrides = s.applied_sets;
  m.log_error = log.error;
  m.converge_threshold_m = opt.converge_threshold_m;
  for (const LogEvent& ev : log.events) {
    if (ev.channel == channels::kRunInfo) {
      run_info_t info;
      if (decode_event(ev, &info)) {
        m.version = info.version;
        m.mode = info.mode;
        m.perception = info.perception;
      }
    } else if (ev.channel == channels::kRunSummary) {
      run_summary_t r;
      if (decode_event(ev, &r)) {
        m.wall_time_s = r.wall_time_s;
        m.real_time_factor = r.real_time_factor;
        m.dropped = r.dropped;
        m.late = r.late;
        m.missing = r.missing;
        m.events = r.events;
      }
    }
  }
  const std::vector<truth_t> truth = truth_samples(log);
  if (truth.empty()) throw std::runtime_error("the log holds no SHOAL_TRUTH samples");
  m.sim_time_s = static_cast<double>(truth.back().utime) * 1e-6;
  m.steady_from_s = opt.from_s >= 0 ? opt.from_s : 0.4 * m.sim_time_s;
  m.converge_by_s = opt.converge_by_s >= 0 ? opt.converge_by_s : 0.5 * m.sim_time_s;

  std::vector<int> leaders;
  for (const RobotSpec& r : s.robots) {
    if (r.role == Role::kLeader) leaders.push_back(r.id);
  }
  const BluebotModel& model = s.robot;
  for (const RobotSpec& r : s.robots) {
    if (r.role != Role::kFollower || leaders.empty()) continue;
    const controller::ControllerParams cp =
        controller::load_controller_params(ConfigNode(r.controller), model, r.role);
    FollowerMetrics f;
    f.id = r.id;
    f.name = r.name;
    f.slot_alpha_deg = rad2deg(cp.follower.slot.alpha_rad);
    f.slot_lateral_m = cp.follower.slot.lateral_m;
    std::vector<double> dl, ds, dz;
    std::map<int, int> nearest_count;
    bool in_contact = false;
    double last_far = 0.0;
    for (const truth_t& t : truth) {
      if (r.id >= t.num_robots) continue;
      const robot_truth_t& me = t.robots[static_cast<size_t>(r.id)];
      int best = leaders.front();
      for (int l : leaders) {
        if (l < t.num_robots && dist3(me, t.robots[static_cast<size_t>(l)]) <
                                    dist3(me, t.robots[static_cast<size_t>(best)])) {
          best = l;
        }
      }
      const robot_truth_t& ld = t.robots[static_cast<size_t>(best)];
      double sx, sy;
      slot_position(ld, cp.follower.slot.alpha_rad, cp.follower.slot.lateral_m, &sx, &sy);
      const double d_slot = std::hypot(me.position[0] - sx, me.position[1] - sy);
      const double d_lead = dist3(me, ld);
      const double time_s = static_cast<double>(t.utime) * 1e-6;
      if (d_slot > opt.converge_threshold_m) last_far = time_s;
      f.final_dist_slot_m = d_slot;
      f.final_dist_leader_m = d_lead;
      const Eigen::Vector3d rel =
          rot_z(ld.yaw).transpose() * Eigen::Vector3d(me.position[0] - ld.position[0],
                                                       me.position[1] - ld.position[1],
                                                       me.position[2] - ld.position[2]);
      f.final_ahead_m = rel.x();
      f.final_right_m = rel.y();
      f.final_below_m = rel.z();
      bool contact = false;
      for (int k = 0; k < t.num_robots && !contact; ++k) {
        if (k != r.id) contact = hulls_touch(me, t.robots[static_cast<size_t>(k)], model);
      }
      if (contact && !in_contact) ++f.collisions;
      in_contact = contact;
      if (time_s < m.steady_from_s) continue;
      ++nearest_count[best];
      dl.push_back(d_lead);
      ds.push_back(d_slot);
      dz.push_back(me.position[2] - ld.position[2]);
    }
    auto mean_std = [](const std::vector<double>& v, double* mean, double* sd) {
      if (v.empty()) return;
      double s1 = 0, s2 = 0;
      for (double x : v) s1 += x;
      *mean = s1 / static_cast<double>(v.size());
      for (double x : v) s2 += (x - *mean) * (x - *mean);
      *sd = std::sqrt(s2 / static_cast<double>(v.size()));
    };
    double unused = 0;
    mean_std(dl, &f.dist_leader_mean_m, &f.dist_leader_std_m);
    mean_std(ds, &f.dist_slot_mean_m, &f.dist_slot_std_m);
    mean_std(dz, &f.depth_offset_mean_m, &unused);
    f.samples = static_cast<int>(ds.size());
    f.converge_time_s = last_far;
    f.converged = f.converge_time_s <= m.converge_by_s;
    int best_n = -1;
    for (const auto& [id, n] : nearest_count) {
      if (n > best_n) {
        best_n = n;
        f.leader_id = id;
      }
    }
    m.followers.push_back(f);
  }

  // Vision against truth: each estimate is matched with the truth sample of its tick.
  std::map<int64_t, size_t> truth_at;
  for (size_t i = 0; i < truth.size(); ++i) truth_at[truth[i].utime] = i;
  std::map<int, std::vector<const LogEvent*>> est_events;
  for (const LogEvent& ev : log.events) {
    if (ev.channel.rfind("SHOAL_R", 0) == 0 && ev.channel.size() > 7 &&
        ev.channel.compare(ev.channel.size() - 7, 7, "_LEADER") == 0) {
      est_events[std::atoi(ev.channel.c_str() + 7)].push_back(&ev);
    }
  }
  for (const auto& [id, evs] : est_events) {
    VisionMetrics v;
    v.id = id;
    std::vector<double> eb, ed, eh;
    int seen = 0, visible = 0, heading_valid = 0;
    for (const LogEvent* ev : evs) {
      leader_estimate_t e;
      if (!decode_event(*ev, &e)) continue;
      const auto it = truth_at.find(e.utime);
      if (it == truth_at.end()) continue;
      const truth_t& t = truth[it->second];
      if (id >= t.num_robots) continue;
      ++v.cycles;
      const robot_truth_t& me = t.robots[static_cast<size_t>(id)];
      int best = -1;
      for (int l : leaders) {
        if (l < t.num_robots &&
            (best < 0 || dist3(me, t.robots[static_cast<size_t>(l)]) <
                             dist3(me, t.robots[static_cast<size_t>(best)]))) {
          best = l;
        }
      }
      if (best < 0) continue;
      const robot_truth_t& ld = t.robots[static_cast<size_t>(best)];
      if (ld.leds_on) ++visible;
      if (!e.seen || e.leaders.empty()) continue;
      ++seen;
      const Eigen::Vector3d rel = rot_z(me.yaw).transpose() *
                                  Eigen::Vector3d(ld.position[0] - me.position[0],
                                                  ld.position[1] - me.position[1],
                                                  ld.position[2] - me.position[2]);
      const leader_obs_t& o = e.leaders.front();
      eb.push_back(std::fabs(rad2deg(wrap_angle(o.bearing_rad - bearing_of(rel)))));
      if (o.distance_valid) ed.push_back(std::fabs(o.distance_m - rel.norm()) / rel.norm());
      if (o.heading_valid) {
        ++heading_valid;
        eh.push_back(std::fabs(rad2deg(wrap_angle(o.heading_rad - (ld.yaw - me.yaw)))));
      }
    }
    if (v.cycles > 0) {
      v.seen_ratio = static_cast<double>(seen) / v.cycles;
      v.truth_visible_ratio = static_cast<double>(visible) / v.cycles;
    }
    if (seen > 0) v.heading_valid_ratio = static_cast<double>(heading_valid) / seen;
    v.bearing_err_median_deg = quantile(eb, 0.5);
    v.bearing_err_p90_deg = quantile(eb, 0.9);
    v.distance_err_median_rel = quantile(ed, 0.5);
    v.distance_err_p90_rel = quantile(ed, 0.9);
    v.heading_err_median_deg = quantile(eh, 0.5);
    v.heading_err_p90_deg = quantile(eh, 0.9);
    m.vision.push_back(v);
  }
  return m;
}

std::string metrics_json(const RunMetrics& m) {
  std::ostringstream o;
  o.precision(6);
  o << "{\n  \"scenario\": \"" << json_escape(m.scenario) << "\", \"seed\": " << m.seed
    << ", \"version\": \"" << json_escape(m.version) << "\", \"mode\": \"" << m.mode
    << "\", \"perception\": \"" << m.perception << "\",\n";
  o << "  \"sim_time_s\": " << m.sim_time_s << ", \"wall_time_s\": " << m.wall_time_s
    << ", \"real_time_factor\": " << m.real_time_factor << ",\n";
  o << "  \"dropped\": " << m.dropped << ", \"late\": " << m.late << ", \"missing\": " << m.missing
    << ", \"steady_from_s\": " << m.steady_from_s
    << ", \"converge_threshold_m\": " << m.converge_threshold_m
    << ", \"converge_by_s\": " << m.converge_by_s << ",\n";
  o << "  \"log_error\": \"" << json_escape(m.log_error) << "\",\n";
  o << "  \"profile\": \"" << json_escape(m.profile) << "\", \"overrides\": [";
  for (size_t i = 0; i < m.overrides.size(); ++i) {
    o << (i ? ", " : "") << "\"" << json_escape(m.overrides[i]) << "\"";
  }
  o << "],\n  \"followers\": [";
  for (size_t i = 0; i < m.followers.size(); ++i) {
    const FollowerMetrics& f = m.followers[i];
    o << (i ? "," : "") << "\n    {\"id\": " << f.id << ", \"name\": \"" << json_escape(f.name)
      << "\", \"leader_id\": " << f.leader_id << ", \"slot_alpha_deg\": " << f.slot_alpha_deg
      << ", \"slot_lateral_m\": " << f.slot_lateral_m << ", \"samples\": " << f.samples
      << ", \"dist_leader_mean_m\": " << f.dist_leader_mean_m
      << ", \"dist_leader_std_m\": " << f.dist_leader_std_m
      << ", \"dist_slot_mean_m\": " << f.dist_slot_mean_m
      << ", \"dist_slot_std_m\": " << f.dist_slot_std_m
      << ", \"depth_offset_mean_m\": " << f.depth_offset_mean_m
      << ", \"converge_time_s\": " << f.converge_time_s
      << ", \"converged\": " << (f.converged ? "true" : "false")
      << ", \"final_dist_slot_m\": " << f.final_dist_slot_m
      << ", \"final_dist_leader_m\": " << f.final_dist_leader_m
      << ", \"final_ahead_m\": " << f.final_ahead_m << ", \"final_right_m\": " << f.final_right_m
      << ", \"final_below_m\": " << f.final_below_m
      << ", \"collisions\": " << f.collisions << "}";
  }
  o << "\n  ],\n  \"vision\": [";
  for (size_t i = 0; i < m.vision.size(); ++i) {
    const VisionMetrics& v = m.vision[i];
    o << (i ? "," : "") << "\n    {\"id\": " << v.id << ", \"cycles\": " << v.cycles
      << ", \"seen_ratio\": " << v.seen_ratio << ", \"truth_visible_ratio\": " << v.truth_visible_ratio
      << ", \"bearing_err_median_deg\": " << v.bearing_err_median_deg
      << ", \"bearing_err_p90_deg\": " << v.bearing_err_p90_deg
      << ", \"distance_err_median_rel\": " << v.distance_err_median_rel
      << ", \"distance_err_p90_rel\": " << v.distance_err_p90_rel
      << ", \"heading_err_median_deg\": " << v.heading_err_median_deg
      << ", \"heading_err_p90_deg\": " << v.heading_err_p90_deg
      << ", \"heading_valid_ratio\": " << v.heading_valid_ratio << "}";
  }
  o << "\n  ],\n  \"events\": [";
  for (size_t i = 0; i < m.events.size(); ++i) {
    o << (i ? ", " : "") << "\"" << json_escape(m.events[i]) << "\"";
  }
  o << "]\n}\n";
  return o.str();
}

std::string metrics_text(const RunMetrics& m) {
  std::ostringstream o;
  char b[512];
  std::snprintf(b, sizeof b, "formation (%s, seed %lld) from SHOAL_TRUTH, steady window from %.0f s "
                "to %.0f s:\n", m.scenario.c_str(), static_cast<long long>(m.seed), m.steady_from_s,
                m.sim_time_s);
  o << b;
  if (!m.profile.empty()) o << "  profile " << m.profile << "\n";
  for (const std::string& set : m.overrides) o << "  --set " << set << "\n";
  for (const FollowerMetrics& f : m.followers) {
    std::snprintf(b, sizeof b,
                  "  %-10s slot %+.0f deg at %.3f m of R%d: to slot %.3f +- %.3f m (end %.3f m), "
                  "to leader %.3f +- %.3f m, depth offset %+.3f m, %s, %d collision(s)\n",
                  f.name.c_str(), f.slot_alpha_deg, f.slot_lateral_m, f.leader_id,
                  f.dist_slot_mean_m, f.dist_slot_std_m, f.final_dist_slot_m,
                  f.dist_leader_mean_m, f.dist_leader_std_m, f.depth_offset_mean_m,
                  f.converged ? ("converged at " + std::to_string(static_cast<int>(f.converge_time_s)) + " s").c_str()
                              : "not converged",
                  f.collisions);
    o << b;
  }
  for (const VisionMetrics& v : m.vision) {
    std::snprintf(b, sizeof b,
                  "  vision R%d: %d cycles, seen %.0f %% (LEDs on %.0f %%), bearing error median "
                  "%.2f deg, distance error median %.1f %%, heading error median %.1f deg (valid "
                  "%.0f %%)\n",
                  v.id, v.cycles, 100 * v.seen_ratio, 100 * v.truth_visible_ratio,
                  v.bearing_err_median_deg, 100 * v.distance_err_median_rel,
                  v.heading_err_median_deg, 100 * v.heading_valid_ratio);
    o << b;
  }
  if (m.real_time_factor > 0) {
    std::snprintf(b, sizeof b, "  run: %.1f s simulated, %.1fx real time, %lld dropped, %lld late, %lld missing\n",
                  m.sim_time_s, m.real_time_factor, static_cast<long long>(m.dropped),
                  static_cast<long long>(m.late), static_cast<long long>(m.missing));
    o << b;
  }
  if (!m.log_error.empty()) o << "  log cut short: " << m.log_error << "\n";
  return o.str();
}

}  // namespace shoal::analysis
