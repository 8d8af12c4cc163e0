// The run report: what the sim writes reads back as it was; a file that is not one is named.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>

#include "shoal/launch/robot_processes.h"
#include "shoal/launch/run_report.h"

namespace shoal::launch {
namespace {

std::string temp_path(const char* name) { return std::string("/tmp/shoal-report-") + name; }

TEST(RunReport, ReadsBackWhatWasWritten) {
  RunReport r;
  r.error = "a \"quoted\" error\nover two lines\t";
  r.events = {"controller R1 timed out at t = 3.2 s", "vision R2 rejoined"};
  r.failed = {"controller R1"};
  r.sim_time_s = 60.0;
  r.loop_wall_s = 0.123456789012345;
  r.loop_cpu_s = 0.2;
  r.real_time_factor = 60.0 / 0.123456789012345;
  r.ticks = 301;
  r.sent = 1234;
  r.dropped = 2;
  r.late = 1;
  r.stage_s = {{"physics", 0.05}, {"analytic rays", 0.01}};
  r.cycles = {{"vision R1", 300}, {"controller R0", 301}};
  r.final_hash = 0xef5900f498c360ffULL;
  r.has_drain = true;
  r.drain_s = 0.007;
  r.drain_end = "robots-gone";
  const std::string p = temp_path("roundtrip.json");
  ASSERT_TRUE(write_run_report(p, r));
  const RunReport b = read_run_report(p);
  EXPECT_EQ(b.error, r.error);
  EXPECT_EQ(b.events, r.events);
  EXPECT_EQ(b.failed, r.failed);
  EXPECT_EQ(b.loop_wall_s, r.loop_wall_s);  // full precision
  EXPECT_EQ(b.real_time_factor, r.real_time_factor);
  EXPECT_EQ(b.ticks, 301);
  EXPECT_EQ(b.sent, 1234u);
  EXPECT_EQ(b.dropped, 2u);
  EXPECT_EQ(b.late, 1u);
  EXPECT_EQ(b.stage_s, r.stage_s);
  EXPECT_EQ(b.cycles, r.cycles);
  EXPECT_EQ(b.final_hash, r.final_hash);
  EXPECT_TRUE(b.has_drain);
  EXPECT_EQ(b.drain_end, "robots-gone");
  EXPECT_DOUBLE_EQ(b.drain_s, 0.007);
}

TEST(RunReport, InProcessHasNoDrain) {
  RunReport r;
  r.real_time_factor = NAN;  // written as null, read as 0
  const std::string p = temp_path("nodrain.json");
  ASSERT_TRUE(write_run_report(p, r));
  const RunReport b = read_run_report(p);
  EXPECT_FALSE(b.has_drain);
  EXPECT_EQ(b.real_time_factor, 0.0);
}

TEST(RunReport, AFileThatIsNoReportIsNamed) {
  const std::string p = temp_path("bad.json");
  std::ofstream(p) << "event controller R1 timed out\n";
  try {
    read_run_report(p);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(p), std::string::npos);
  }
  EXPECT_THROW(read_run_report(temp_path("missing.json")), std::runtime_error);
}

TEST(Replacements, AStarStandsForEveryRobotAndAnIdBeatsIt) {
  const Scenario s = load_scenario_file(SHOAL_SOURCE_DIR "/config/scenarios/4_3_two_followers.yaml");
  const auto m = parse_replacements({"*=my-ctrl", "1=other"}, "controller", s, false);
  ASSERT_EQ(m.size(), s.robots.size());
  EXPECT_EQ(m.at(0), "my-ctrl");
  EXPECT_EQ(m.at(1), "other");
  const auto v = parse_replacements({"*=my-vision"}, "vision", s, true);
  EXPECT_EQ(v.count(0), 0u);  // the leader has no vision
  EXPECT_THROW(parse_replacements({"0=x"}, "vision", s, true), std::invalid_argument);
  EXPECT_THROW(parse_replacements({"9=x"}, "controller", s, false), std::invalid_argument);
  EXPECT_THROW(parse_replacements({"1="}, "controller", s, false), std::invalid_argument);
}

}  // namespace
}  // namespace shoal::launch
