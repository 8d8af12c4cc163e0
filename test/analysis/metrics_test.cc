// Metrics against hand-computed values on a small synthetic log, and logs cut short.
#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "shoal/analysis/logfile.h"
#include "shoal/analysis/metrics.h"
#include "shoal/analysis/tools.h"
#include "shoal/channels.h"
#include "shoal/leader_estimate_t.hpp"
#include "shoal/run_info_t.hpp"
#include "shoal/truth_t.hpp"

namespace shoal::analysis {
namespace {

const std::string kScenario = std::string("robot_model: ") + SHOAL_SOURCE_DIR +
                              "/config/bluebot.yaml\n"
                              "name: synthetic\n"
                              "tank: {type: cylinder, diameter_m: 6.0, depth_m: 2.0}\n"
                              "leaders: [{start: {position_m: [0, 0, 0.3]}}]\n"
                              "followers:\n"
                              "  - start: {position_m: [0, 0.5, 0.4]}\n"
                              "    controller: {slot: {alpha_deg: 90, lateral_m: 0.2}}\n"
                              "  - start: {position_m: [2, 0, 0.3]}\n"
                              "    controller: {slot: {alpha_deg: -90, lateral_m: 0.3}}\n";

template <class M>
void write(lcm::LogFile& log, const std::string& ch, const M& m, int64_t t) {
  std::vector<uint8_t> buf(static_cast<size_t>(m.getEncodedSize()));
  m.encode(buf.data(), 0, static_cast<int>(buf.size()));
  lcm::LogEvent ev;
  ev.timestamp = t;
  ev.channel = ch;
  ev.datalen = static_cast<int32_t>(buf.size());
  ev.data = buf.data();
  log.writeEvent(&ev);
}

robot_truth_t robot(int id, double x, double y, double z, double yaw) {
  robot_truth_t r{};
  r.id = id;
  r.position[0] = x;
  r.position[1] = y;
  r.position[2] = z;
  r.yaw = yaw;
  return r;
}

// 21 samples, t = 0..20 s. Leader along +x at 0.1 m/s, heading 0, depth 0.3. Follower 1 sits
// 0.2 m to the leader's right (its slot) plus an offset e(t) in y: 0.5 m for t < 10 s, then
// alternating +-0.04 m; 0.1 m deeper. Follower 2 drives through follower 1 once at t = 15 s.
std::string make_log() {
  const std::string path = "/tmp/shoal-metrics-test-" + std::to_string(getpid()) + ".lcmlog";
  lcm::LogFile log(path, "w");
  run_info_t info{};
  info.scenario_yaml = kScenario;
  info.scenario_path = "synthetic.yaml";
  info.scenario_name = "synthetic";
  info.seed = 1;
  write(log, channels::kRunInfo, info, 0);
  for (int i = 0; i <= 20; ++i) {
    const double t = i, xl = 0.1 * t;
    const double e = i < 10 ? 0.5 : (i % 2 ? 0.04 : -0.04);
    truth_t m{};
    m.utime = static_cast<int64_t>(i) * 1000000;
    m.tick = i;
    m.robots = {robot(0, xl, 0.0, 0.3, 0.0), robot(1, xl, 0.2 + e, 0.4, 0.0),
                robot(2, i == 15 ? xl : xl + 3.0, 0.2 + e, 0.4, 0.0)};
    m.num_robots = 3;
    write(log, channels::kTruth, m, m.utime);
    // Follower 1's vision: distance 10 % long, bearing 1 degree off, heading valid.
    leader_estimate_t est{};
    est.utime = m.utime;
    est.tick = i;
    est.robot_id = 1;
    est.seen = true;
    leader_obs_t o{};
    const double dy = -(0.2 + e), dz = -0.1, range = std::sqrt(dy * dy + dz * dz);
    o.distance_m = 1.1 * range;
    o.bearing_rad = std::atan2(dy, 0.0) + M_PI / 180.0;
    o.heading_rad = 0.0;
    o.distance_valid = true;
    o.heading_valid = true;
    est.leaders = {o};
    est.num_leaders = 1;
    write(log, channels::leader(1), est, m.utime);
  }
  return path;
}

TEST(Metrics, MatchHandComputedValues) {
  const std::string path = make_log();
  const LogContents log = read_log(path);
  ASSERT_TRUE(log.complete());
  MetricsOptions opt;
  opt.from_s = 10.0;  // steady window: samples 10..20 (11 samples)
  opt.converge_threshold_m = 0.13;
  const RunMetrics m = compute_metrics(log, scenario_from_log(log), opt);
  ASSERT_EQ(m.followers.size(), 2u);
  const FollowerMetrics& f = m.followers[0];
  EXPECT_EQ(f.samples, 11);
  EXPECT_EQ(f.leader_id, 0);
  EXPECT_NEAR(f.dist_slot_mean_m, 0.04, 1e-12);  // |e| = 0.04 throughout the window
  EXPECT_NEAR(f.dist_slot_std_m, 0.0, 1e-12);
  // Distance to the leader: sqrt((0.2 + e)^2 + 0.1^2), e = -0.04 six times, +0.04 five times.
  const double a = std::hypot(0.16, 0.1), b = std::hypot(0.24, 0.1);
  const double mean = (6 * a + 5 * b) / 11;
  EXPECT_NEAR(f.dist_leader_mean_m, mean, 1e-12);
  EXPECT_NEAR(f.dist_leader_std_m,
              std::sqrt((6 * (a - mean) * (a - mean) + 5 * (b - mean) * (b - mean)) / 11), 1e-12);
  EXPECT_NEAR(f.depth_offset_mean_m, 0.1, 1e-12);
  EXPECT_EQ(f.converge_time_s, 9.0);  // last sample farther than 0.13 m from the slot
  EXPECT_TRUE(f.converged);
  EXPECT_EQ(f.collisions, 1);         // follower 2 passes through it once
  EXPECT_EQ(m.followers[1].collisions, 1);
  ASSERT_EQ(m.vision.size(), 1u);
  EXPECT_EQ(m.vision[0].cycles, 21);
  EXPECT_EQ(m.vision[0].seen_ratio, 1.0);
  EXPECT_NEAR(m.vision[0].distance_err_median_rel, 0.1, 1e-9);
  EXPECT_NEAR(m.vision[0].bearing_err_median_deg, 1.0, 1e-9);
  EXPECT_NEAR(m.vision[0].heading_err_median_deg, 0.0, 1e-9);
  std::remove(path.c_str());
}

TEST(Metrics, TruncatedLogNamesOffsetAndKeepsWhatCameBefore) {
  const std::string path = make_log();
  const LogContents whole = read_log(path);
  const uint64_t cut_at = whole.events[30].offset + 10;  // inside event 30's header
  {
    std::ifstream in(path, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(cut_at));
  }
  const LogContents cut = read_log(path);
  EXPECT_FALSE(cut.complete());
  EXPECT_EQ(cut.error_offset, whole.events[30].offset);
  EXPECT_EQ(cut.events.size(), 30u);
  EXPECT_NE(cut.error.find("truncated"), std::string::npos);
  // Metrics still come from what was read.
  EXPECT_NO_THROW(compute_metrics(cut, scenario_from_log(cut), MetricsOptions{}));
  std::remove(path.c_str());
}

TEST(Metrics, CorruptEventIsNamedByOffset) {
  const std::string path = make_log();
  const LogContents whole = read_log(path);
  {
    std::fstream f(path, std::ios::binary | std::ios::in | std::ios::out);
    f.seekp(static_cast<std::streamoff>(whole.events[5].offset));
    f.write("XXXX", 4);  // break the sync word
  }
  const LogContents bad = read_log(path);
  EXPECT_EQ(bad.events.size(), 5u);
  EXPECT_EQ(bad.error_offset, whole.events[5].offset);
  EXPECT_NE(bad.error.find("sync"), std::string::npos);
  std::remove(path.c_str());
}

TEST(Metrics, NegativeCountIsMalformedNotFatal) {
  truth_t m{};
  m.utime = 1;
  m.robots = {robot(0, 0.0, 0.0, 0.3, 0.0)};
  m.num_robots = 1;
  std::vector<uint8_t> buf(static_cast<size_t>(m.getEncodedSize()));
  m.encode(buf.data(), 0, static_cast<int>(buf.size()));
  // num_robots follows the 8-byte fingerprint and the utime and tick: make it -1.
  for (int i = 24; i < 28; ++i) buf[static_cast<size_t>(i)] = 0xff;
  LogEvent ev;
  ev.channel = channels::kTruth;
  ev.data = buf;
  truth_t out;
  EXPECT_FALSE(decode_event(ev, &out));
}

TEST(Compare, IdenticalLogsAndFirstDifference) {
  const std::string path = make_log();
  const LogContents a = read_log(path);
  LogContents b = a;
  EXPECT_TRUE(compare_logs(a, b).identical);
  b.events[7].data.back() ^= 1;
  const CompareResult r = compare_logs(a, b);
  EXPECT_FALSE(r.identical);
  EXPECT_NE(r.first_difference.find(b.events[7].channel), std::string::npos);
  std::remove(path.c_str());
}

TEST(Compare, PatternMatchingNoChannelComparesNothingAndFails) {
  const std::string path = make_log();
  const LogContents a = read_log(path);
  const CompareResult r = compare_logs(a, a, "SHOAL_TRUTHX");
  EXPECT_FALSE(r.identical);
  EXPECT_EQ(r.messages_compared, 0u);
  EXPECT_EQ(r.unmatched, "SHOAL_TRUTHX");
  EXPECT_NE(r.first_difference.find("'SHOAL_TRUTHX'"), std::string::npos);
  EXPECT_NE(r.first_difference.find(channels::leader(1)), std::string::npos);  // what there is
  // Two empty logs: nothing to compare either.
  EXPECT_FALSE(compare_logs(LogContents{}, LogContents{}).identical);
  EXPECT_THROW(compare_logs(a, a, "SHOAL_(TRUTH"), std::invalid_argument);
  std::remove(path.c_str());
}

TEST(Compare, AlternativeMatchingNoChannelIsNamed) {
  const std::string path = make_log();
  const LogContents a = read_log(path);
  CompareResult r = compare_logs(a, a, "SHOAL_TRUTH|SHOAL_R1_LEADERX");
  EXPECT_FALSE(r.identical);
  EXPECT_EQ(r.unmatched, "SHOAL_R1_LEADERX");
  EXPECT_NE(r.first_difference.find("'SHOAL_R1_LEADERX'"), std::string::npos);
  // Inside a group: the log has estimates but no fin commands.
  r = compare_logs(a, a, "SHOAL_R[0-9]+_(LEADER|FINS)");
  EXPECT_FALSE(r.identical);
  EXPECT_EQ(r.unmatched, "FINS");
  EXPECT_NE(r.first_difference.find("'SHOAL_R[0-9]+_(FINS)'"), std::string::npos);
  // Within brackets, escaped, or in a lookahead, '|' separates no alternatives to check.
  EXPECT_TRUE(compare_logs(a, a, "SHOAL_TRUTH|SHOAL_R[1|7]_LEADER").identical);
  EXPECT_TRUE(compare_logs(a, a, "SHOAL_TRUTH|SHOAL_R1_LEADER\\|?").identical);
  EXPECT_TRUE(compare_logs(a, a, "SHOAL_(?!TICK|HELLO).*").identical);
  EXPECT_TRUE(compare_logs(a, a, "SHOAL_(TRUTH|R1_(?:LEADER|LEADER))").identical);
  std::remove(path.c_str());
}

TEST(Compare, PatternAlternativesReduceTheirGroups) {
  const auto alts = pattern_alternatives("SHOAL_TRUTH|SHOAL_R[0-9|]+_(FINS|(?:LEAD|DEPTH)X)");
  ASSERT_EQ(alts.size(), 6u);
  EXPECT_EQ(alts[0].text, "SHOAL_TRUTH");
  EXPECT_EQ(alts[0].pattern, "SHOAL_TRUTH");
  EXPECT_EQ(alts[1].text, "SHOAL_R[0-9|]+_(FINS|(?:LEAD|DEPTH)X)");
  EXPECT_EQ(alts[1].pattern, alts[1].text);
  EXPECT_EQ(alts[2].text, "FINS");
  EXPECT_EQ(alts[2].pattern, "SHOAL_R[0-9|]+_(FINS)");
  EXPECT_EQ(alts[3].pattern, "SHOAL_R[0-9|]+_((?:LEAD|DEPTH)X)");
  EXPECT_EQ(alts[4].text, "LEAD");
  EXPECT_EQ(alts[4].pattern, "SHOAL_R[0-9|]+_((?:LEAD)X)");
  EXPECT_EQ(alts[5].pattern, "SHOAL_R[0-9|]+_((?:DEPTH)X)");
  EXPECT_TRUE(pattern_alternatives("SHOAL_R1_\\(FINS\\|LEADER\\)").empty());
}

TEST(Compare, CountsTheMessagesOfEachChannel) {
  const std::string path = make_log();
  const LogContents a = read_log(path);
  CompareResult r = compare_logs(a, a);
  ASSERT_TRUE(r.identical) << r.first_difference;
  EXPECT_TRUE(r.unmatched.empty());
  // make_log: one run info, 21 truth messages, 21 estimates of robot 1 (channels by name).
  std::map<std::string, size_t> want = {
      {channels::kRunInfo, 1}, {channels::kTruth, 21}, {channels::leader(1), 21}};
  EXPECT_EQ(r.channels, (std::vector<std::pair<std::string, size_t>>(want.begin(), want.end())));
  EXPECT_EQ(r.messages_compared, 43u);
  r = compare_logs(a, a, channels::kTruth);
  EXPECT_EQ(r.channels, (std::vector<std::pair<std::string, size_t>>{{channels::kTruth, 21}}));
  std::remove(path.c_str());
}

}  // namespace
}  // namespace shoal::analysis
