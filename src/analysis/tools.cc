#include "shoal/analysis/tools.h"

#include <sys/stat.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>

#include "shoal/channels.h"
#include "shoal/convert.h"
#include "shoal/depth_t.hpp"
#include "shoal/fin_cmd_t.hpp"
#include "shoal/leader_estimate_t.hpp"
#include "shoal/truth_t.hpp"

namespace shoal::analysis {
namespace {

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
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

std::vector<PatternAlternative> pattern_alternatives(const std::string& re) {
  struct Group {
    size_t begin, end;  // its content: [begin, end)
    int parent;
    bool checked;              // plain or (?:...), and not inside a lookahead
    std::vector<size_t> bars;  // its own '|', not those of groups inside it
  };
  std::vector<Group> groups{{0, re.size(), -1, true, {}}};
  std::vector<int> open{0};
  for (size_t i = 0; i < re.size(); ++i) {
    const char c = re[i];
    if (c == '\\') {
      ++i;
    } else if (c == '[') {  // a bracket expression: '|' and parentheses are literal in it
      for (++i; i < re.size() && re[i] != ']'; ++i) {
        if (re[i] == '\\') ++i;
      }
    } else if (c == '(') {
      size_t begin = i + 1;
      bool plain = true;
      if (begin < re.size() && re[begin] == '?') {
        plain = begin + 1 < re.size() && re[begin + 1] == ':';
        begin = std::min(begin + 2, re.size());
      }
      const int parent = open.back();
      groups.push_back({begin, re.size(), parent, plain && groups[parent].checked, {}});
      open.push_back(static_cast<int>(groups.size()) - 1);
      i = begin - 1;
    } else if (c == ')' && open.size() > 1) {
      groups[open.back()].end = i;
      open.pop_back();
    } else if (c == '|') {
      groups[open.back()].bars.push_back(i);
    }
  }
  // The k-th alternative of group g as [lo, hi).
  auto span = [&](int g, size_t k) {
    const Group& G = groups[g];
    return std::pair{k == 0 ? G.begin : G.bars[k - 1] + 1, k == G.bars.size() ? G.end : G.bars[k]};
  };
  std::vector<PatternAlternative> out;
  for (int g = 0; g < static_cast<int>(groups.size()); ++g) {
    if (!groups[g].checked || groups[g].bars.empty()) continue;
    for (size_t k = 0; k <= groups[g].bars.size(); ++k) {
      std::vector<bool> keep(re.size(), true);
      auto restrict_to = [&](int group, std::pair<size_t, size_t> alt) {
        for (size_t j = groups[group].begin; j < groups[group].end; ++j) {
          if (j < alt.first || j >= alt.second) keep[j] = false;
        }
      };
      const auto alt = span(g, k);
      restrict_to(g, alt);
      // Around it, only the alternatives it is part of.
      for (int child = g, p = groups[g].parent; p >= 0; child = p, p = groups[p].parent) {
        for (size_t m = 0; m <= groups[p].bars.size(); ++m) {
          const auto outer = span(p, m);
          if (groups[child].begin >= outer.first && groups[child].begin <= outer.second) {
            restrict_to(p, outer);
            break;
          }
        }
      }
      PatternAlternative a;
      a.text = re.substr(alt.first, alt.second - alt.first);
      for (size_t j = 0; j < re.size(); ++j) {
        if (keep[j]) a.pattern += re[j];
      }
      out.push_back(std::move(a));
    }
  }
  return out;
}

CompareResult compare_logs(const LogContents& a, const LogContents& b,
                           const std::string& channel_regex) {
  std::regex re;
  try {
    re = std::regex(channel_regex);
  } catch (const std::regex_error& e) {
    throw std::invalid_argument("the channel pattern '" + channel_regex +
                                "' is not a regular expression (ECMAScript): " + e.what());
  }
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
  // What the logs hold, for a message about a pattern that matches none of it.
  auto logs_channels = [&] {
    std::set<std::string> names;
    for (const LogContents* log : {&a, &b}) {
      for (const LogEvent& ev : log->events) names.insert(ev.channel);
    }
    std::string list;
    size_t n = 0;
    for (const std::string& name : names) {
      if (++n > 12) {
        list += ", ... (" + std::to_string(names.size()) + " channels)";
        break;
      }
      list += (list.empty() ? "" : ", ") + name;
    }
    return names.empty() ? std::string("the logs hold no messages")
                         : "the logs' channels: " + list;
  };
  if (ga.empty() && gb.empty()) {
    r.identical = false;
    r.unmatched = channel_regex;
    r.first_difference = "no channel of either log matches the pattern '" + channel_regex +
                         "', so nothing was compared (" + logs_channels() + ")";
    return r;
  }
  for (const PatternAlternative& alt : pattern_alternatives(channel_regex)) {
    std::regex alone;
    try {
      alone = std::regex(alt.pattern);
    } catch (const std::regex_error&) {
      continue;  // a reduction that is no regular expression of its own: not checked
    }
    auto matches = [&](const auto& g) {
      for (const auto& [ch, _] : g) {
        if (std::regex_match(ch, alone)) return true;
      }
      return false;
    };
    if (!matches(ga) && !matches(gb)) {
      r.identical = false;
      r.unmatched = alt.text;
      r.first_difference = "the alternative '" + alt.text + "' of the pattern '" + channel_regex +
                           "' matches no channel of either log (the pattern with it alone: '" +
                           alt.pattern + "'; " + logs_channels() + ")";
      return r;
    }
  }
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
    r.channels.emplace_back(ch, n);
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

}  // namespace shoal::analysis
