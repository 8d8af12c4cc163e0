#include "shoal/analysis/tools.h"

#include <sys/stat.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <regex>
#include <sstream>

#include "shoal/channels.h"
#include "shoal/controller/controller.h"
#include "shoal/convert.h"
#include "shoal/depth_t.hpp"
#include "shoal/fin_cmd_t.hpp"
#include "shoal/image_t.hpp"
#include "shoal/led_rays_t.hpp"
#include "shoal/leader_estimate_t.hpp"
#include "shoal/truth_t.hpp"
#include "shoal/vision/vision.h"

namespace shoal::analysis {
namespace {

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// Robot id of a per-robot channel SHOAL_R<id>_KIND, or -1.
int robot_of(const std::string& ch) {
  if (ch.rfind("SHOAL_R", 0) != 0) return -1;
  char* end = nullptr;
  const long id = std::strtol(ch.c_str() + 7, &end, 10);
  return (end && *end == '_') ? static_cast<int>(id) : -1;
}

// Bytes of a message with its wall-clock fields cleared.
std::vector<uint8_t> normalized(const LogEvent& ev) {
  if (ends_with(ev.channel, "_LEADER")) {
    leader_estimate_t m;
    if (decode_event(ev, &m)) {
      m.processing_ms = 0.0f;
      std::vector<uint8_t> b(static_cast<size_t>(m.getEncodedSize()));
      m.encode(b.data(), 0, static_cast<int>(b.size()));
      return b;
    }
  }
  return ev.data;
}

std::string describe(const LogEvent& ev) {
  std::ostringstream o;
  o << ev.channel << " message at log offset " << ev.offset << " (log time " << ev.timestamp
    << " us)";
  return o.str();
}

}  // namespace

CompareResult compare_logs(const LogContents& a, const LogContents& b,
                           const std::string& channel_regex) {
  const std::regex re(channel_regex);
  const bool all = channel_regex == ".*";
  auto group = [&](const LogContents& log) {
    std::map<std::string, std::vector<const LogEvent*>> g;
    for (const LogEvent& ev : log.events) {
      if (!std::regex_match(ev.channel, re)) continue;
      if (all && (ev.channel == channels::kHello || ev.channel == channels::kRunSummary)) continue;
      g[ev.channel].push_back(&ev);
    }
    return g;
  };
  const auto ga = group(a), gb = group(b);
  CompareResult r;
  for (const auto& [ch, _] : gb) {
    if (!ga.count(ch)) {
      r.identical = false;
      r.first_difference = "channel " + ch + " is only in the second log";
      return r;
    }
  }
  for (const auto& [ch, ea] : ga) {
    const auto it = gb.find(ch);
    if (it == gb.end()) {
      r.identical = false;
      r.first_difference = "channel " + ch + " is only in the first log";
      return r;
    }
    const auto& eb = it->second;
    const size_t n = std::min(ea.size(), eb.size());
    for (size_t i = 0; i < n; ++i) {
      ++r.messages_compared;
      if (normalized(*ea[i]) != normalized(*eb[i])) {
        r.identical = false;
        r.first_difference = "message " + std::to_string(i) + " of " + ch + " differs: " +
                             describe(*ea[i]) + " vs " + describe(*eb[i]);
        return r;
      }
    }
    if (ea.size() != eb.size()) {
      r.identical = false;
      r.first_difference = ch + ": " + std::to_string(ea.size()) + " messages vs " +
                           std::to_string(eb.size());
      return r;
    }
  }
  return r;
}

size_t export_csv(const LogContents& log, const std::string& dir) {
  mkdir(dir.c_str(), 0755);
  std::ofstream truth(dir + "/truth.csv"), fins(dir + "/fins.csv"), depth(dir + "/depth.csv"),
      est(dir + "/estimates.csv");
  if (!truth || !fins || !depth || !est) throw std::runtime_error("cannot write CSV files in " + dir);
  truth.precision(17);
  fins.precision(17);
  depth.precision(17);
  est.precision(17);
  truth << "utime,tick,id,x_m,y_m,z_m,yaw_rad,vx_mps,vy_mps,vz_mps,yaw_rate_rps,leds_on\n";
  fins << "utime,tick,id,caudal_hz,pectoral_left_hz,pectoral_right_hz,dorsal_hz\n";
  depth << "utime,tick,id,depth_m\n";
  est << "utime,tick,id,seen,num_blobs,rank,bearing_rad,pitch_rad,distance_m,heading_rad,"
         "x_m,y_m,z_m,distance_valid,heading_valid\n";
  size_t rows = 0;
  for (const LogEvent& ev : log.events) {
    if (ev.channel == channels::kTruth) {
      truth_t t;
      if (!decode_event(ev, &t)) continue;
      for (const robot_truth_t& r : t.robots) {
        truth << t.utime << ',' << t.tick << ',' << r.id << ',' << r.position[0] << ','
              << r.position[1] << ',' << r.position[2] << ',' << r.yaw << ',' << r.velocity[0]
              << ',' << r.velocity[1] << ',' << r.velocity[2] << ',' << r.yaw_rate << ','
              << (r.leds_on ? 1 : 0) << '\n';
        ++rows;
      }
    } else if (ends_with(ev.channel, "_FINS")) {
      fin_cmd_t m;
      if (!decode_event(ev, &m)) continue;
      fins << m.utime << ',' << m.tick << ',' << m.robot_id << ',' << m.caudal_hz << ','
           << m.pectoral_left_hz << ',' << m.pectoral_right_hz << ',' << m.dorsal_hz << '\n';
      ++rows;
    } else if (ends_with(ev.channel, "_DEPTH")) {
      depth_t m;
      if (!decode_event(ev, &m)) continue;
      depth << m.utime << ',' << m.tick << ',' << m.robot_id << ',' << m.depth_m << '\n';
      ++rows;
    } else if (ends_with(ev.channel, "_LEADER")) {
      leader_estimate_t m;
      if (!decode_event(ev, &m)) continue;
      if (m.leaders.empty()) {
        est << m.utime << ',' << m.tick << ',' << m.robot_id << ",0," << m.num_blobs
            << ",-1,,,,,,,,0,0\n";
        ++rows;
      }
      for (size_t i = 0; i < m.leaders.size(); ++i) {
        const leader_obs_t& o = m.leaders[i];
        est << m.utime << ',' << m.tick << ',' << m.robot_id << ',' << (m.seen ? 1 : 0) << ','
            << m.num_blobs << ',' << i << ',' << o.bearing_rad << ',' << o.pitch_rad << ','
            << o.distance_m << ',' << o.heading_rad << ',' << o.position_m[0] << ','
            << o.position_m[1] << ',' << o.position_m[2] << ',' << (o.distance_valid ? 1 : 0)
            << ',' << (o.heading_valid ? 1 : 0) << '\n';
        ++rows;
      }
    }
  }
  return rows;
}

ReplayResult replay_log(const LogContents& log, const Scenario& s) {
  struct TickInputs {
    int64_t utime = 0;
    const LogEvent* left = nullptr;
    const LogEvent* right = nullptr;
    const LogEvent* rays = nullptr;
    const LogEvent* depth = nullptr;
    const LogEvent* estimate = nullptr;
    const LogEvent* fins = nullptr;
  };
  const int n = static_cast<int>(s.robots.size());
  std::vector<std::map<int64_t, TickInputs>> ticks(static_cast<size_t>(n));
  auto tick_of = [](const LogEvent& ev, int64_t* tick, int64_t* utime) {
    // Every per-robot message starts with utime, then tick (int64, big-endian), after the hash.
    if (ev.data.size() < 24) return false;
    auto be = [&](size_t off) {
      uint64_t v = 0;
      for (size_t i = 0; i < 8; ++i) v = (v << 8) | ev.data[off + i];
      return static_cast<int64_t>(v);
    };
    *utime = be(8);
    *tick = be(16);
    return true;
  };
  for (const LogEvent& ev : log.events) {
    const int id = robot_of(ev.channel);
    if (id < 0 || id >= n) continue;
    int64_t tick = 0, utime = 0;
    if (!tick_of(ev, &tick, &utime)) continue;
    TickInputs& t = ticks[static_cast<size_t>(id)][tick];
    t.utime = utime;
    if (ends_with(ev.channel, "_CAM_LEFT")) t.left = &ev;
    else if (ends_with(ev.channel, "_CAM_RIGHT")) t.right = &ev;
    else if (ends_with(ev.channel, "_LED_RAYS")) t.rays = &ev;
    else if (ends_with(ev.channel, "_DEPTH")) t.depth = &ev;
    else if (ends_with(ev.channel, "_LEADER")) t.estimate = &ev;
    else if (ends_with(ev.channel, "_FINS")) t.fins = &ev;
  }

  ReplayResult r;
  const vision::VisionParams vp = vision::load_vision_params(ConfigNode(s.vision));
  for (const RobotSpec& spec : s.robots) {
    const int id = spec.id;
    std::unique_ptr<vision::Vision> vis;
    if (spec.role == Role::kFollower) vis = std::make_unique<vision::Vision>(s.robot, vp);
    controller::Controller ctrl = controller::Controller::from_scenario(s, id);
    image_t left, right;
    led_rays_t rays;
    std::vector<Eigen::Vector3d> ray_vec;
    leader_estimate_t replayed, logged;
    for (const auto& [tick, in] : ticks[static_cast<size_t>(id)]) {
      if (!in.depth) continue;  // not a perception tick of this robot
      const std::string where = "robot " + std::to_string(id) + ", tick " + std::to_string(tick) +
                                " (t = " + std::to_string(static_cast<double>(in.utime) * 1e-6) + " s)";
      const LeaderEstimate* est = nullptr;
      if (vis) {
        if (in.rays) {
          decode_event(*in.rays, &rays);
          ray_vec.resize(rays.rays.size());
          for (size_t i = 0; i < rays.rays.size(); ++i) {
            ray_vec[i] = Eigen::Vector3d(rays.rays[i][0], rays.rays[i][1], rays.rays[i][2]);
          }
          est = &vis->process_rays(ray_vec.data(), static_cast<int>(ray_vec.size()), in.utime, tick);
        } else if (in.left || in.right) {
          const bool has_l = in.left && decode_event(*in.left, &left);
          const bool has_r = in.right && decode_event(*in.right, &right);
          est = &vis->process(has_l ? left.data.data() : nullptr, has_r ? right.data.data() : nullptr,
                              in.utime, tick);
        }
        if (est && in.estimate && decode_event(*in.estimate, &logged)) {
          to_message(*est, &replayed);
          replayed.robot_id = logged.robot_id;
          replayed.processing_ms = logged.processing_ms = 0.0f;
          ++r.estimates_compared;
          if (replayed.getEncodedSize() != logged.getEncodedSize() ||
              [&] {
                std::vector<uint8_t> a(static_cast<size_t>(replayed.getEncodedSize())),
                    b(static_cast<size_t>(logged.getEncodedSize()));
                replayed.encode(a.data(), 0, static_cast<int>(a.size()));
                logged.encode(b.data(), 0, static_cast<int>(b.size()));
                return a != b;
              }()) {
            r.identical = false;
            std::ostringstream o;
            o.precision(9);
            o << where << ": the leader estimate differs: logged seen=" << logged.seen << " leaders="
              << logged.num_leaders;
            if (!logged.leaders.empty()) o << " distance=" << logged.leaders[0].distance_m;
            o << ", replayed seen=" << replayed.seen << " leaders=" << replayed.num_leaders;
            if (!replayed.leaders.empty()) o << " distance=" << replayed.leaders[0].distance_m;
            r.first_difference = o.str();
            return r;
          }
        }
      }
      depth_t d;
      decode_event(*in.depth, &d);
      controller::ControllerInputs ci;
      ci.utime = in.utime;
      ci.estimate = est;
      ci.has_depth = true;
      ci.depth_m = d.depth_m;
      const FinCommand& cmd = ctrl.step(ci);
      if (in.fins) {
        fin_cmd_t f;
        decode_event(*in.fins, &f);
        ++r.commands_compared;
        if (!(from_message(f) == cmd)) {
          r.identical = false;
          std::ostringstream o;
          o.precision(9);
          o << where << ": the fin command differs: logged (" << f.caudal_hz << ", "
            << f.pectoral_left_hz << ", " << f.pectoral_right_hz << ", " << f.dorsal_hz
            << ") Hz, replayed (" << cmd.hz[0] << ", " << cmd.hz[1] << ", " << cmd.hz[2] << ", "
            << cmd.hz[3] << ") Hz";
          r.first_difference = o.str();
          return r;
        }
      }
    }
  }
  return r;
}

}  // namespace shoal::analysis
