// The engine's analytic perception and clocks: exact LED rays with the field of view, the rear
// blind cone and hull occlusion from the geometry; per-robot clocks seeded from the scenario;
// LEDs switched at scripted times.
#include <gtest/gtest.h>

#include <lcm/lcm-cpp.hpp>

#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "shoal/frames.h"
#include "shoal/scenario.h"
#include "shoal/sim/engine.h"
#include "shoal/sim/run.h"

namespace shoal::sim {
namespace {

Scenario two_robots(const std::string& extra = "") {
  return load_scenario_text(
      "robot_model: " SHOAL_SOURCE_DIR "/config/bluebot.yaml\n"
      "name: t\n"
      "tank: {type: cylinder, diameter_m: 6.0, depth_m: 2.0}\n"
      "duration_s: 3\n" + extra +
      "leaders: [{start: {position_m: [0.5, 0.0, 0.5], yaw_deg: 90}, leds: {events: [{at_s: 1.0, on: false}]}}]\n"
      "followers: [{start: {position_m: [0.0, 0.0, 0.5], yaw_deg: 0}}]\n",
      "t.yaml");
}

std::vector<RobotState> states(const Eigen::Vector3d& leader, double leader_yaw,
                               const Eigen::Vector3d& follower, double follower_yaw) {
  RobotState l, f;
  l.id = 0;
  l.position_m = leader;
  l.yaw_rad = leader_yaw;
  f.id = 1;
  f.position_m = follower;
  f.yaw_rad = follower_yaw;
  return {l, f};
}

TEST(AnalyticRays, LedsAheadGiveExactDirections) {
  const Scenario s = two_robots();
  std::vector<Eigen::Vector3d> rays;
  const auto st = states({0.5, 0.0, 0.5}, kPi / 2, {0.0, 0.0, 0.5}, 0.0);
  analytic_led_rays(s, st, {true, false}, 1, &rays);
  ASSERT_EQ(rays.size(), 3u);
  // LED1 straight ahead at 0.5 m, LED2 86 mm below it, LED3 86 mm to the right of LED1.
  EXPECT_NEAR(rays[0].x(), 1.0, 1e-12);
  EXPECT_NEAR(rad2deg(pitch_of(rays[1])), rad2deg(std::atan2(0.086, 0.5)), 1e-9);
  EXPECT_NEAR(rad2deg(bearing_of(rays[2])), rad2deg(std::atan2(0.086, 0.5)), 1e-9);
}

TEST(AnalyticRays, NothingFromTheBlindConeBehind) {
  const Scenario s = two_robots();
  std::vector<Eigen::Vector3d> rays;
  // Leader 1 m straight behind: the two 190 degree lenses at +-80 degrees leave a cone of about
  // 5 degrees either side of straight back unseen.
  analytic_led_rays(s, states({-1.0, 0.0, 0.5}, 0.0, {0.0, 0.0, 0.5}, 0.0), {true, false}, 1, &rays);
  EXPECT_TRUE(rays.empty());
  // 20 degrees off straight back is seen.
  const double a = deg2rad(160.0);
  analytic_led_rays(s, states({std::cos(a), std::sin(a), 0.5}, 0.0, {0.0, 0.0, 0.5}, 0.0),
                    {true, false}, 1, &rays);
  EXPECT_EQ(rays.size(), 3u);
}

TEST(AnalyticRays, HullHidesLedsBehindIt) {
  Scenario s = load_scenario_text(
      "robot_model: " SHOAL_SOURCE_DIR "/config/bluebot.yaml\nname: t\n"
      "tank: {type: cylinder, diameter_m: 6.0, depth_m: 2.0}\n"
      "leaders: [{start: {position_m: [1.0, 0.0, 0.5], yaw_deg: 90}}]\n"
      "followers: [{start: {position_m: [0.0, 0.0, 0.5]}}, {start: {position_m: [0.5, 0.0, 0.45]}}]\n",
      "t.yaml");
  std::vector<RobotState> st = states({1.0, -0.05, 0.5}, kPi / 2, {0.0, 0.0, 0.5}, 0.0);
  RobotState blocker;
  blocker.id = 2;
  // A follower broadside between them, its hull (150 x 50 x 80 mm) across the line of sight.
  blocker.position_m = {0.5, -0.07, 0.48};
  blocker.yaw_rad = kPi / 2;
  st.push_back(blocker);
  std::vector<Eigen::Vector3d> rays;
  analytic_led_rays(s, st, {true, false, false}, 1, &rays);
  EXPECT_TRUE(rays.empty());
}

Scenario reference_visibility(int followers) {
  std::string f;
  for (int i = 0; i < followers; ++i) f += "{start: {position_m: [0.0, " + std::to_string(0.5 * i) + ", 0.5]}},";
  return load_scenario_text(
      "robot_model: " SHOAL_SOURCE_DIR "/config/bluebot.yaml\nname: t\n"
      "tank: {type: cylinder, diameter_m: 6.0, depth_m: 2.0}\n"
      "perception: {mode: analytic, visibility: reference}\n"
      "leaders: [{start: {position_m: [1.0, 0.0, 0.5]}}]\n"
      "followers: [" + f + "]\n",
      "t.yaml");
}

TEST(ReferenceVisibility, SeenWithTheSigmoidProbabilityOfDistance) {
  // p(d) = 1 / (1 + exp(5 / m * (d - 2 m))): 0.924 at 1.5 m, 0.5 at 2 m, 0.076 at 2.5 m.
  const Scenario s = reference_visibility(1);
  Rng rng(7);
  std::vector<Eigen::Vector3d> rays;
  for (const auto& [d, p] : {std::pair{1.5, 0.924}, {2.0, 0.5}, {2.5, 0.076}}) {
    int seen = 0;
    const int n = 4000;
    for (int i = 0; i < n; ++i) {
      analytic_led_rays(s, states({d, 0.0, 0.5}, 0.0, {0.0, 0.0, 0.5}, 0.0), {true, false}, 1,
                        &rays, &rng);
      if (!rays.empty()) {
        ASSERT_EQ(rays.size(), 3u);  // all three LEDs or none
        ++seen;
      }
    }
    EXPECT_NEAR(static_cast<double>(seen) / n, p, 0.03) << "at " << d << " m";
  }
}

TEST(ReferenceVisibility, NoCameraFieldOfViewButABlindStripBehind) {
  const Scenario s = reference_visibility(1);
  Rng rng(1);
  std::vector<Eigen::Vector3d> rays;
  // Straight behind at 0.5 m, 20 mm off the axis: inside the 50 mm strip. 30 mm off: seen
  // (the cameras' blind cone would hide both).
  analytic_led_rays(s, states({-0.5, 0.02, 0.5}, 0.0, {0.0, 0.0, 0.5}, 0.0), {true, false}, 1,
                    &rays, &rng);
  EXPECT_TRUE(rays.empty());
  analytic_led_rays(s, states({-0.5, 0.03, 0.5}, 0.0, {0.0, 0.0, 0.5}, 0.0), {true, false}, 1,
                    &rays, &rng);
  ASSERT_EQ(rays.size(), 3u);
  EXPECT_NEAR(rays[0].x(), -0.5 / std::hypot(0.5, 0.03), 1e-12);
  EXPECT_THROW(analytic_led_rays(s, states({1, 0, 0.5}, 0, {0, 0, 0.5}, 0), {true, false}, 1, &rays),
               std::invalid_argument);
}

TEST(ReferenceVisibility, ANearerRobotHidesAConeOfItsSphere) {
  // Observer at the origin, an unlit follower at 0.5 m: its 50 mm sphere hides directions within
  // atan(0.05 / 0.5) = 5.7 deg. The leader at 1 m, 4 deg off that line: hidden; 7 deg: seen.
  const Scenario s = reference_visibility(2);
  Rng rng(3);
  std::vector<Eigen::Vector3d> rays;
  for (const auto& [deg, seen] : {std::pair{4.0, false}, {7.0, true}}) {
    std::vector<RobotState> st = states({std::cos(deg2rad(deg)), std::sin(deg2rad(deg)), 0.5}, 0.0,
                                        {0.0, 0.0, 0.5}, 0.0);
    RobotState blocker;
    blocker.id = 2;
    blocker.position_m = {0.5, 0.0, 0.5};
    st.push_back(blocker);
    analytic_led_rays(s, st, {true, false, false}, 1, &rays, &rng);
    EXPECT_EQ(rays.size(), seen ? 3u : 0u) << deg << " deg";
  }
}

TEST(Engine, NormalJitterHasTheConfiguredSpread) {
  const Scenario s = two_robots("perception: {mode: analytic, period_s: 0.5, jitter_frac: 0.1, jitter: normal}\n");
  Scenario s2 = s;
  s2.duration_s = 2000.0;
  Engine e(s2, PerceptionMode::kAnalytic);
  std::vector<double> gaps;
  int64_t last = -1;
  while (e.next_stop()) {
    for (int id : e.due()) {
      if (id != 0) continue;
      if (last >= 0) gaps.push_back(static_cast<double>(e.time_us() - last) * 1e-6);
      last = e.time_us();
    }
  }
  ASSERT_GT(gaps.size(), 3000u);
  double mean = 0.0, var = 0.0;
  for (double g : gaps) mean += g / static_cast<double>(gaps.size());
  for (double g : gaps) var += (g - mean) * (g - mean) / static_cast<double>(gaps.size());
  EXPECT_NEAR(mean, 0.5, 0.005);             // stops on the 10 ms grid: a bias under 5 ms
  EXPECT_NEAR(std::sqrt(var), 0.05, 0.005);  // sd 10 % of the period (uniform +-10 %: 0.029 s)
}

RunOptions in_process_logged_to(const std::string& log_path) {
  RunOptions opt;
  opt.mode = RunMode::kInProcess;
  opt.perception = PerceptionMode::kAnalytic;
  opt.progress = false;
  opt.log_path = log_path;
  return opt;
}

TEST(Recorder, LogHoldsEveryTickInOrder) {
  const Scenario s = two_robots();
  const RunOptions opt = in_process_logged_to(::testing::TempDir() + "/shoal-recorder-test.lcmlog");
  const RunStats st = run_scenario(s, opt);
  lcm::LogFile log(opt.log_path, "r");
  ASSERT_TRUE(log.good());
  int64_t truths = 0, last = -1, events = 0;
  std::string first, final_channel;
  while (const lcm::LogEvent* ev = log.readNextEvent()) {
    if (events++ == 0) first = ev->channel;
    final_channel = ev->channel;
    EXPECT_GE(ev->timestamp, last) << ev->channel;  // sim time never goes back
    last = ev->timestamp;
    truths += ev->channel == "SHOAL_TRUTH";
  }
  EXPECT_EQ(truths, st.ticks);
  EXPECT_EQ(static_cast<uint64_t>(events), st.sent);
  EXPECT_EQ(first, "SHOAL_RUN_INFO");
  EXPECT_EQ(final_channel, "SHOAL_RUN_SUMMARY");
  std::remove(opt.log_path.c_str());
}

TEST(Recorder, AFailedWriteStopsTheRunNamingTheFile) {
  const Scenario s = two_robots();
  const RunOptions opt = in_process_logged_to("/dev/full");  // every write fails: disk full
  try {
    run_scenario(s, opt);
    FAIL() << "the run ended as if its log had been written";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("writing the log file '/dev/full' failed"),
              std::string::npos)
        << e.what();
  }
}

TEST(Engine, LedsSwitchAtScriptedTimeAndTruthFollows) {
  const Scenario s = two_robots();
  Engine e(s, PerceptionMode::kAnalytic);
  ASSERT_TRUE(e.next_stop());
  EXPECT_EQ(e.time_us(), 0);
  EXPECT_TRUE(e.leds_on(0));
  EXPECT_EQ(e.led_rays(1).size(), 3u);
  while (e.next_stop() && e.time_us() < 1000000) {
  }
  EXPECT_FALSE(e.leds_on(0));
  EXPECT_TRUE(e.led_rays(1).empty());
  truth_t t;
  e.fill_truth(&t);
  EXPECT_EQ(t.num_robots, 2);
  EXPECT_FALSE(t.robots[0].leds_on);
}

TEST(Engine, StopsEveryPeriodWithoutJitter) {
  const Scenario s = two_robots();
  Engine e(s, PerceptionMode::kAnalytic);
  int stops = 0;
  while (e.next_stop()) {
    EXPECT_EQ(e.time_us(), stops * 200000);
    EXPECT_EQ(e.due().size(), 2u);
    ++stops;
  }
  EXPECT_EQ(stops, 16);  // t = 0, 0.2, ..., 3.0 s
}

TEST(Engine, JitteredClocksAreSeededFromTheScenario) {
  const Scenario s = two_robots("perception: {period_s: 0.5, jitter_frac: 0.1, random_phase: true}\n");
  std::vector<int64_t> a, b;
  for (auto* out : {&a, &b}) {
    Engine e(s, PerceptionMode::kAnalytic);
    while (e.next_stop()) out->push_back(e.time_us() * 10 + e.due().front());
  }
  EXPECT_EQ(a, b);
  EXPECT_GT(a.size(), 8u);  // two robots on separate clocks stop apart
}

}  // namespace
}  // namespace shoal::sim
