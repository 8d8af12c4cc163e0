// Drivers that run an Engine against the robot-side cores: in process (the cores called
// directly), or over LCM in lockstep or real time with separately running processes.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "shoal/bus.h"
#include "shoal/scenario.h"
#include "shoal/shm_images.h"

namespace shoal::sim {

// How a run drives the robot-side code: over LCM in lockstep or paced to the wall clock, or in
// process (shoal-sim --lockstep | --realtime | --in-process).
enum class RunMode { kLockstep, kRealtime, kInProcess };
const char* run_mode_name(RunMode m);  // "lockstep", "realtime", "in-process"

// The two ends of a run's loop, where its wall and CPU time are measured from and to.
enum class LoopEdge { kStart, kEnd };

// Over LCM, how the drain of the bus into the log after the final tick ended: at its limit, or
// once the robots' processes had gone and the bus was quiet (RunOptions::robots_gone).
enum class DrainEnd { kNone, kFullTime, kRobotsGone };
const char* drain_end_name(DrainEnd d);  // "none", "full-time", "robots-gone"

struct RunOptions {
  RunMode mode = RunMode::kLockstep;
  std::optional<PerceptionMode> perception;  // empty: the scenario's
  double rate = 1.0;               // real time only: simulated seconds per wall second
  double duration_s = -1.0;        // < 0: the scenario's
  std::string lcm_url;             // resolved URL (not used in process)
  RobotBus robot_bus = RobotBus::kPerRobot;  // see RobotBus in bus.h
  // Rendered, over LCM with per-robot buses: how a follower's frames reach its vision (see
  // shm_images.h). kSharedMemory applies to the robots whose vision is ours (not in
  // vision_names); the others get image_t messages.
  ImageTransport image_transport = ImageTransport::kUdp;
  std::string log_path;            // LCM log to write; empty: none
  bool log_images = true;          // false: camera images are not logged (they still go out)
  double handshake_timeout_s = 30.0;  // lockstep: wait this long for every process to announce
  double response_timeout_s = 5.0;    // lockstep: wait this long for a tick's fin commands
  bool progress = true;               // a progress line on stderr
  std::function<bool()> should_stop;  // polled each tick (e.g. Ctrl-C); the run ends cleanly
  // Called when the loop starts (after the handshake, before the first stop) and when it ends
  // (after the final tick): shoal-run reads its processes' CPU clocks then (shoal-sim --loop-fd).
  std::function<void(LoopEdge)> on_loop;
  // Over LCM, after the final tick the sim reads the bus into the log for up to 0.2 s, so that
  // what the robots' processes sent last is not lost. When set (shoal-run, through shoal-sim
  // --loop-fd), this waits up to timeout_ms for word that every robot-side process has exited
  // and returns true once it has: the drain then ends as soon as the bus has been quiet for
  // 5 ms.
  std::function<bool(int timeout_ms)> robots_gone;
  // What the messages call robot id's controller or vision when it is not ours (shoal-run
  // --controller ID=CMD); absent: "shoal-controller --robot ID", "shoal-vision --robot ID".
  std::map<int, std::string> controller_names, vision_names;
};

struct RunStats {
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
  double cpu_s = 0.0;  // this process's CPU time over the loop's wall time, all its threads
  int64_t ticks = 0;
  uint64_t sent = 0, received = 0, dropped = 0;  // messages; dropped = did not decode or were lost (BusStats::dropped)
  uint64_t late = 0, missing = 0, stale = 0;     // fin commands
  uint64_t clamped = 0;                          // fin values outside the hardware range
  std::map<std::string, uint64_t> cycles;        // per process: "vision R1", "controller R0", ...
  std::map<std::string, double> stage_s;         // wall time per stage: physics, render, ...
  std::vector<std::string> events;               // timeouts, rejoins, failures, in order
  std::vector<std::string> failed;               // processes that stopped answering
  uint64_t final_hash = 0;                       // World::state_hash() at the end
  bool interrupted = false;                      // stopped before the scenario's end
  DrainEnd drain_end = DrainEnd::kNone;          // over LCM: how the final drain ended
  double drain_s = 0.0;                          // and how long it took
  double real_time_factor() const { return wall_time_s > 0 ? sim_time_s / wall_time_s : 0.0; }
};

// Runs the scenario to its end. Throws ConfigError / BusError / std::runtime_error on bad input
// or an unrecoverable start (e.g. a missing process at the handshake, named).
RunStats run_scenario(const Scenario& s, const RunOptions& opt);

// Runs the scenario in process up to `at_s`, then writes DIR/R<id>_left.png and
// DIR/R<id>_right.png for every robot.
void write_scenario_snapshots(const Scenario& s, const RunOptions& opt, double at_s,
                              const std::string& dir);

// A human-readable summary of a run, several lines.
std::string format_summary(const Scenario& s, const RunOptions& opt, const RunStats& st);

}  // namespace shoal::sim
