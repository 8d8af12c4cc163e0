// What users do with a log after a run: compare two runs, export CSV, replay the robot-side
// cores against what they logged.
#pragma once

#include <string>

#include "shoal/analysis/logfile.h"
#include "shoal/scenario.h"

namespace shoal::analysis {

struct CompareResult {
  bool identical = true;
  std::string first_difference;  // empty when identical
  size_t messages_compared = 0;
};

// Compares two logs channel by channel, message by message, for the channels matching
// `channel_regex`. Wall-clock fields do not count: SHOAL_HELLO and SHOAL_RUN_SUMMARY are skipped
// unless named, and leader estimates' processing_ms is ignored.
CompareResult compare_logs(const LogContents& a, const LogContents& b,
                           const std::string& channel_regex = ".*");

// Writes truth.csv, fins.csv, depth.csv and estimates.csv (tidy: one row per robot, fin or
// observation) into `dir`. Returns the number of rows written.
size_t export_csv(const LogContents& log, const std::string& dir);

struct ReplayResult {
  bool identical = true;
  std::string first_difference;
  size_t estimates_compared = 0;
  size_t commands_compared = 0;
};

// Feeds the logged camera images (or LED rays) and depths through the vision and controller
// cores, tick by tick per robot, and compares their outputs with the logged estimates and fin
// commands.
ReplayResult replay_log(const LogContents& log, const Scenario& s);

}  // namespace shoal::analysis
