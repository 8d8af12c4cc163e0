// shoal-sim: the tank world, the cameras and the clock. Runs a scenario in lockstep with the
// robot-side processes (default), in real time (hardware in the loop), or in process.
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <utility>

#include "app_util.h"
#include "shoal/bus.h"
#include "shoal/scenario.h"
#include "shoal/shm_images.h"
#include "shoal/launch/loop_channel.h"
#include "shoal/launch/run_report.h"
#include "shoal/sim/run.h"

namespace {

const char* kUsage =
    "usage: shoal-sim --scenario FILE [--lockstep | --realtime [--rate X] | --in-process]\n"
    "                 [--duration S] [--seed N] [--perception analytic|rendered]\n"
    "                 [--lcm-url URL] [--robot-bus per-robot|shared] [--log FILE]\n"
    "                 [--no-log-images] [--image-transport udp|shm]\n"
    "                 [--handshake-timeout S]\n"
    "                 [--response-timeout S] [--quiet] [--report FILE] [--loop-fd FD]\n"
    "                 [--controller-name ID=TEXT ...] [--vision-name ID=TEXT ...]\n"
    "                 [--profile NAME|FILE] [--set PATH=VALUE ...]\n"
    "       shoal-sim --scenario FILE --snapshot DIR [--at S] [--seed N]\n"
    "  --no-log-images      keep the camera images out of the log (every other channel stays)\n"
    "  --image-transport T  how camera frames reach the visions on their camera buses: udp\n"
    "                       (default: image_t messages, any host, any listener) or shm (shared\n"
    "                       memory, for shoal-vision on this host; not for --vision-name robots)\n"
    "  --report FILE        at the end (also after an error): the run report, a JSON object (its\n"
    "                       events, the processes that stopped answering, the error, the loop's\n"
    "                       wall and CPU time, the stages, the counts, the drain of the bus into\n"
    "                       the log after the final tick; see shoal/launch/run_report.h)\n"
    "  --loop-fd FD         write `start` to the socket FD when the loop starts (after the handshake)\n"
    "                       and `end` when it ends (before the final tick), each time waiting up to\n"
    "                       1 s for the answer `ok` (shoal-run reads its processes' CPU clocks\n"
    "                       meanwhile); after the final tick, `gone` on FD (every robot-side\n"
    "                       process has exited) ends the bus's drain into the log once it is quiet\n"
    "  --controller-name ID=TEXT, --vision-name ID=TEXT\n"
    "                       what the messages call robot ID's process when it is not ours\n"
    "                       (shoal-run --controller and --vision set them)\n"
    "  --profile NAME|FILE  overlay config/profiles/NAME.yaml (or FILE) on the scenario\n"
    "  --set PATH=VALUE     set one scenario key, e.g. followers.*.controller.slot.lateral_m=0.3\n"
    "                       or robot.drag.heave_cd=10 (repeatable; the last word wins)\n";

// The run report of --report (shoal/launch/run_report.h) from the run's figures.
shoal::launch::RunReport make_report(const shoal::sim::RunStats& st, const std::string& error) {
  shoal::launch::RunReport r;
  r.error = error;
  r.interrupted = st.interrupted;
  r.events = st.events;
  r.failed = st.failed;
  r.sim_time_s = st.sim_time_s;
  r.loop_wall_s = st.wall_time_s;
  r.loop_cpu_s = st.cpu_s;
  r.real_time_factor = st.real_time_factor();
  r.ticks = st.ticks;
  r.sent = st.sent;
  r.received = st.received;
  r.dropped = st.dropped;
  r.late = st.late;
  r.missing = st.missing;
  r.stale = st.stale;
  r.clamped = st.clamped;
  r.stage_s = st.stage_s;
  r.cycles = st.cycles;
  r.final_hash = st.final_hash;
  r.has_drain = st.drain_end != shoal::sim::DrainEnd::kNone;
  r.drain_s = st.drain_s;
  if (r.has_drain) r.drain_end = shoal::sim::drain_end_name(st.drain_end);
  return r;
}

int run(int argc, char** argv) {
  using shoal::app::Flags;
  const Flags f(argc, argv,
                {{"scenario", true}, {"lockstep", false}, {"realtime", false}, {"rate", true},
                 {"in-process", false}, {"duration", true}, {"seed", true}, {"perception", true},
                 {"lcm-url", true}, {"robot-bus", true}, {"log", true}, {"snapshot", true}, {"at", true},
                 {"handshake-timeout", true}, {"response-timeout", true}, {"quiet", false},
                 {"no-log-images", false}, {"report", true}, {"loop-fd", true},
                 {"image-transport", true},
                 {"controller-name", shoal::app::Arg::kRepeated},
                 {"vision-name", shoal::app::Arg::kRepeated},
                 {shoal::app::kSetFlag, shoal::app::Arg::kRepeated},
                 {shoal::app::kProfileFlag, true}},
                kUsage);
  if (f.has("help")) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  const int modes = f.has("lockstep") + f.has("realtime") + f.has("in-process");
  if (modes > 1) throw shoal::app::UsageError("choose one of --lockstep, --realtime, --in-process");
  if (f.has("rate") && !f.has("realtime")) throw shoal::app::UsageError("--rate goes with --realtime");
  const int seed = f.get_int("seed", -1);
  const shoal::Scenario s =
      shoal::load_scenario_file(f.require("scenario"), seed, shoal::app::overrides_from(f));

  shoal::sim::RunOptions opt;
  opt.mode = f.has("realtime")     ? shoal::sim::RunMode::kRealtime
             : f.has("in-process") ? shoal::sim::RunMode::kInProcess
                                   : shoal::sim::RunMode::kLockstep;
  opt.rate = f.get_double("rate", 1.0);
  opt.duration_s = f.get_double("duration", -1.0);
  if (f.has("perception")) {
    const std::string p = f.get("perception");
    if (p != "analytic" && p != "rendered") {
      throw shoal::app::UsageError("--perception takes analytic or rendered");
    }
    opt.perception = shoal::parse_perception(p);
  }
  opt.lcm_url = shoal::Bus::resolve_url(f.get("lcm-url"));
  opt.robot_bus = shoal::parse_robot_bus(f.get("robot-bus", "per-robot"));
  try {
    opt.image_transport = shoal::parse_image_transport(f.get("image-transport", "udp"));
  } catch (const std::invalid_argument& e) {
    throw shoal::app::UsageError(std::string("--image-transport: ") + e.what());
  }
  opt.log_path = f.get("log");
  if (f.has("no-log-images") && opt.log_path.empty()) {
    throw shoal::app::UsageError("--no-log-images goes with --log");
  }
  opt.log_images = !f.has("no-log-images");
  opt.handshake_timeout_s = f.get_double("handshake-timeout", 30.0);
  opt.response_timeout_s = f.get_double("response-timeout", 5.0);
  opt.progress = !f.has("quiet");
  for (const auto& [flag, names] : {std::pair{"controller-name", &opt.controller_names},
                                    std::pair{"vision-name", &opt.vision_names}}) {
    for (const std::string& v : f.get_all(flag)) {
      const size_t eq = v.find('=');
      char* end = nullptr;
      const long id = eq == std::string::npos ? -1 : std::strtol(v.c_str(), &end, 10);
      if (eq == std::string::npos || end != v.c_str() + eq || id < 0 ||
          id >= static_cast<long>(s.robots.size())) {
        throw shoal::app::UsageError(std::string("--") + flag + " takes ID=TEXT with a robot id of " +
                                     "the scenario, not '" + v + "'");
      }
      (*names)[static_cast<int>(id)] = v.substr(eq + 1);
    }
  }

  if (f.has("snapshot")) {
    const double at = f.get_double("at", 0.0);
    shoal::sim::write_scenario_snapshots(s, opt, at, f.get("snapshot"));
    std::printf("shoal-sim: wrote snapshots of %zu robots at t = %.1f s to %s\n", s.robots.size(),
                at, f.get("snapshot").c_str());
    return 0;
  }
  shoal::app::install_stop_handlers();
  opt.should_stop = [] { return shoal::app::stop_requested(); };
  if (f.has("loop-fd")) {
    const int fd = f.get_int("loop-fd", -1);
    if (fd < 0 || fcntl(fd, F_GETFD) < 0) {
      throw shoal::app::UsageError("--loop-fd " + f.get("loop-fd") + " is not an open file descriptor");
    }
    // Each notice waits (up to 1 s) for the reader's answer, so that it has read the robots'
    // clocks before any of them goes on: the first stop's inputs, the final tick. The socket
    // stays open until this process exits.
    using shoal::launch::LoopNotice;
    auto loop = std::make_shared<shoal::launch::LoopChannel>(fd);
    opt.on_loop = [loop](shoal::sim::LoopEdge edge) {
      if (loop->say(edge == shoal::sim::LoopEdge::kStart ? LoopNotice::kStart : LoopNotice::kEnd)) {
        loop->wait_for(LoopNotice::kOk, 1000);
      }
    };
    opt.robots_gone = [loop](int timeout_ms) { return loop->wait_for(LoopNotice::kGone, timeout_ms); };
  }
  const std::string report = f.get("report");
  shoal::sim::RunStats st;
  try {
    st = shoal::sim::run_scenario(s, opt);
  } catch (const std::exception& e) {
    if (!report.empty()) shoal::launch::write_run_report(report, make_report(st, e.what()));
    throw;
  }
  if (!report.empty()) shoal::launch::write_run_report(report, make_report(st, ""));
  std::fputs(shoal::sim::format_summary(s, opt, st).c_str(), stdout);
  return st.interrupted ? 130 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  return shoal::app::run_main("shoal-sim", [&] { return run(argc, argv); });
}
