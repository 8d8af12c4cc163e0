// What users do with a log after a run: compare two runs, export CSV, replay the robot-side
// cores against what they logged.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "shoal/analysis/logfile.h"
#include "shoal/scenario.h"

namespace shoal::analysis {

struct CompareResult {
  bool identical = true;
  std::string first_difference;  // empty when identical
  size_t messages_compared = 0;
  // Messages compared per channel, by channel name (complete when identical).
  std::vector<std::pair<std::string, size_t>> channels;
  // The pattern, or the alternative of it, that matches no channel of either log (then
  // identical is false and first_difference says so); empty otherwise.
  std::string unmatched;
};

// The alternatives of a channel pattern that must each match a channel: every alternative of
// the pattern's top level and of its groups, `(...)` and `(?:...)` (not lookaheads), split at `|`
// outside brackets, with backslash escapes honoured. `pattern` is the whole pattern reduced to
// `text`: the other alternatives of its group, and of each group around it, left out.
struct PatternAlternative {
  std::string text;
  std::string pattern;
};
std::vector<PatternAlternative> pattern_alternatives(const std::string& channel_regex);

// Compares two logs channel by channel, message by message, for the channels matching
// `channel_regex` (ECMAScript, whole channel name). Wall-clock fields do not count: SHOAL_HELLO
// and SHOAL_RUN_SUMMARY are skipped unless named, and leader estimates' processing_ms is
// ignored. Not identical when the pattern, or any of its alternatives (pattern_alternatives),
// matches no channel of either log: a misspelt or renamed channel is not "nothing differs".
// Throws std::invalid_argument for a pattern that is not a regular expression.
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
