// The run report: what a sim says about its run to the program that started it (shoal-sim
// --report FILE; shoal-run keeps it as OUT/<run>.procs/sim.report), and what benchmarks and
// studies read instead of the sim's human-readable summary. A JSON object, written at the end
// of the run and also after an error:
//   "format": 1
//   "error": ""                    why the sim stopped, when it failed ("" otherwise)
//   "interrupted": false           stopped before the scenario's end (Ctrl-C, SIGTERM)
//   "events": [TEXT, ...]          timeouts, rejoins, failures, in order
//   "failed": [NAME, ...]          processes that stopped answering
//   "sim_time_s", "loop_wall_s"    simulated time and the loop's wall time, s
//   "loop_cpu_s"                   the sim's CPU time over the loop, all its threads, s
//   "real_time_factor"             sim_time_s / loop_wall_s
//   "ticks", "sent", "received", "dropped", "late", "missing", "stale", "clamped"   counts
//   "stage_s": {STAGE: S, ...}     the loop's wall time by stage (physics, render, vision, ...)
//   "cycles": {PROCESS: N, ...}    cycles per robot-side process ("vision R1", ...)
//   "final_hash": "HEX"            the final physical state's hash
//   "drain": {"s": S, "end": "robots-gone"|"full-time"}   over LCM: the bus's drain into the
//                                  log after the final tick; null in process
// Numbers are in full precision.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace shoal::launch {

struct RunReport {
  std::string error;
  bool interrupted = false;
  std::vector<std::string> events, failed;
  double sim_time_s = 0.0, loop_wall_s = 0.0, loop_cpu_s = 0.0, real_time_factor = 0.0;
  int64_t ticks = 0;
  uint64_t sent = 0, received = 0, dropped = 0, late = 0, missing = 0, stale = 0, clamped = 0;
  std::map<std::string, double> stage_s;
  std::map<std::string, uint64_t> cycles;
  uint64_t final_hash = 0;
  bool has_drain = false;
  double drain_s = 0.0;
  std::string drain_end;  // "robots-gone" or "full-time"
};

std::string to_json(const RunReport& r);
// Writes to_json(r) to `path`; false (and a message on stderr) when it cannot.
bool write_run_report(const std::string& path, const RunReport& r);
// Reads a report; throws std::runtime_error naming the file and what is wrong with it.
RunReport read_run_report(const std::string& path);

}  // namespace shoal::launch
