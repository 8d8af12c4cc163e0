// run_scenario picks a driver (drivers.h); snapshots and the summary text.
#include "shoal/sim/run.h"

#include <cstdio>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "drivers.h"
#include "shoal/cpu.h"
#include "shoal/sim/engine.h"
#include "shoal/sim/renderer.h"

namespace shoal::sim {

const char* run_mode_name(RunMode m) {
  switch (m) {
    case RunMode::kLockstep: return "lockstep";
    case RunMode::kRealtime: return "realtime";
    case RunMode::kInProcess: return "in-process";
  }
  return "unknown";
}

const char* drain_end_name(DrainEnd d) {
  switch (d) {
    case DrainEnd::kNone: return "none";
    case DrainEnd::kFullTime: return "full-time";
    case DrainEnd::kRobotsGone: return "robots-gone";
  }
  return "unknown";
}

RunStats run_scenario(const Scenario& s_in, const RunOptions& opt) {
  Scenario s = s_in;
  if (opt.duration_s > 0) s.duration_s = opt.duration_s;
  const PerceptionMode perception = opt.perception.value_or(s.perception.mode);
  if (opt.mode == RunMode::kInProcess) return run_in_process(s, opt, perception);
  if (!(opt.rate > 0.0)) throw std::runtime_error("--rate must be > 0");
  return run_on_bus(s, opt, perception);
}

void write_scenario_snapshots(const Scenario& s_in, const RunOptions& opt, double at_s,
                              const std::string& dir) {
  Scenario s = s_in;
  s.duration_s = at_s;
  const PerceptionMode perception = opt.perception.value_or(s.perception.mode);
  RunOptions o = opt;
  o.log_path.clear();
  run_in_process(s, o, perception, [&](Engine& e) {
    std::vector<RobotPose> poses;
    for (int i = 0; i < e.world().num_robots(); ++i) {
      const RobotState st = e.world().state(i);
      poses.push_back({i, st.position_m, st.yaw_rad, e.leds_on(i)});
    }
    if (e.renderer()) {
      write_snapshots(*e.renderer(), poses, dir);
    } else {
      Renderer r = Renderer::from_scenario(s);
      write_snapshots(r, poses, dir);
    }
  });
}

std::string format_summary(const Scenario& s, const RunOptions& opt, const RunStats& st) {
  std::ostringstream o;
  char b[256];
  std::snprintf(b, sizeof b, "shoal-sim summary: %s (seed %lld), %s, %s perception\n",
                s.name.c_str(), static_cast<long long>(s.seed), run_mode_name(opt.mode),
                perception_name(opt.perception.value_or(s.perception.mode)));
  o << b;
  std::snprintf(b, sizeof b,
                "  simulated %.1f s in %.3f s wall: %.1fx real time, %lld ticks\n", st.sim_time_s,
                st.wall_time_s, st.real_time_factor(), static_cast<long long>(st.ticks));
  o << b;
  if (st.wall_time_s > 0) {
    const int cores = usable_cores();
    std::snprintf(b, sizeof b,
                  "  CPU time in the loop: %.3f s, this process's threads: %.2f of %d cores busy%s\n",
                  st.cpu_s, st.cpu_s / st.wall_time_s, cores,
                  opt.mode == RunMode::kInProcess ? "" : " (the robots' processes not counted)");
    o << b;
  }
  std::snprintf(b, sizeof b,
                "  messages: %llu sent, %llu received, %llu dropped; fin commands: %llu late, "
                "%llu missing; %llu fin values clamped\n",
                static_cast<unsigned long long>(st.sent), static_cast<unsigned long long>(st.received),
                static_cast<unsigned long long>(st.dropped), static_cast<unsigned long long>(st.late),
                static_cast<unsigned long long>(st.missing),
                static_cast<unsigned long long>(st.clamped));
  o << b;
  o << "  wall time by stage:";
  for (const auto& [stage, sec] : st.stage_s) {
    std::snprintf(b, sizeof b, " %s %.3f s (%.0f %%);", stage.c_str(), sec,
                  st.wall_time_s > 0 ? 100.0 * sec / st.wall_time_s : 0.0);
    o << b;
  }
  o << "\n  cycles:";
  for (const auto& [name, n] : st.cycles) o << " " << name << "=" << n;
  o << "\n";
  if (st.interrupted) o << "  interrupted before the scenario's end\n";
  for (const auto& e : st.events) o << "  event: " << e << "\n";
  if (!st.failed.empty()) {
    o << "  processes that stopped answering:";
    for (const auto& f : st.failed) o << " [" << f << "]";
    o << "\n";
  }
  std::snprintf(b, sizeof b, "  final state hash %016llx\n",
                static_cast<unsigned long long>(st.final_hash));
  o << b;
  return o.str();
}

}  // namespace shoal::sim
