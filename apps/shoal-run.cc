// shoal-run: one scenario end to end as separate processes: shoal-sim, one shoal-vision per
// follower and one shoal-controller per robot, on a private bus, recorded to an LCM log. A shell
// over the launch library (src/launch/): the Supervisor starts and watches the processes, the
// sim's run report (shoal/launch/run_report.h) says what it saw.
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "app_util.h"
#include "shoal/bus.h"
#include "shoal/launch/loop_channel.h"
#include "shoal/launch/netns.h"
#include "shoal/launch/robot_processes.h"
#include "shoal/launch/run_report.h"
#include "shoal/launch/supervisor.h"
#include "shoal/overrides.h"
#include "shoal/scenario.h"
#include "shoal/shm_images.h"

namespace {

using namespace shoal::launch;

const char* kUsage =
    "usage: shoal-run --scenario FILE [--seed N] [--duration S] [--perception analytic|rendered]\n"
    "                 [--realtime [--rate X]] [--log FILE] [--out DIR] [--lcm-url URL]\n"
    "                 [--robot-bus per-robot|shared] [--metrics] [--quiet] [--no-log-images]\n"
    "                 [--image-transport shm|udp]\n"
    "                 [--profile NAME|FILE] [--set PATH=VALUE ...]\n"
    "                 [--controller ID=CMD ...] [--vision ID=CMD ...]\n"
    "                 [--handshake-timeout S] [--response-timeout S] [--view [--view-port P]]\n"
    "                 [--robot-bin DIR [--robot-sysroot PATH]]\n"
    "Starts shoal-sim, one shoal-vision per follower and one shoal-controller per robot, records\n"
    "the bus to an LCM log (default DIR/<scenario>-seed<N>.lcmlog, DIR = out), stops them all on\n"
    "exit or Ctrl-C and exits non-zero naming any process that failed. Without --lcm-url the bus\n"
    "is isolated in a private network namespace when the rights allow it. --profile and --set\n"
    "(repeatable, the last word wins) overlay the scenario; every process gets the same ones.\n"
    "--controller ID=CMD and --vision ID=CMD (repeatable; ID a robot id, or * for every robot\n"
    "that has one; an id beats *) start `sh -c CMD` in that robot's place, with SHOAL_ROBOT_ID,\n"
    "SHOAL_LCM_URL, SHOAL_ROBOT_BUS_URL, SHOAL_CAMERA_BUS_URL, SHOAL_SCENARIO (with --profile\n"
    "and --set applied), SHOAL_ROBOT_BUS and SHOAL_SEED in its environment.\n"
    "--image-transport: how the sim's camera frames reach the shoal-visions it starts: shm\n"
    "(default: shared memory on this host, with per-robot buses) or udp (image_t messages on\n"
    "each camera bus); a --vision ID=CMD robot always gets image_t messages.\n"
    "--robot-bin DIR: every shoal-vision and shoal-controller from DIR (a robot build's bin/,\n"
    "e.g. build-robot-arm64/bin) instead of this build's; programs of another architecture run\n"
    "under its qemu-user emulator on DIR/../sysroot, or on --robot-sysroot PATH.\n"
    "--view starts the live viewer (shoal-view live) beside the run, at http://127.0.0.1:P\n"
    "(default 9090); the bus then stays on this host's loopback rather than in a namespace.\n";

// The bus: as given, else the sim's bus in a private network namespace where the rights allow
// (a viewed run stays on this host's loopback, where the browser reaches the viewer).
std::string choose_bus(const std::string& given, bool view) {
  if (!given.empty()) {
    std::printf("shoal-run: using the bus %s as it is\n", given.c_str());
    return given;
  }
  const std::string url = shoal::kSimBusUrl;
  if (view) {
    std::printf("shoal-run: --view: bus %s on this host (ttl=0 keeps it here), not in a private "
                "network namespace, so that the browser reaches the viewer\n", url.c_str());
  } else if (const std::string how = isolate_network(); !how.empty()) {
    std::printf("shoal-run: bus %s inside %s\n", url.c_str(), how.c_str());
  } else {
    std::printf("shoal-run: no rights for a private network namespace; using %s (ttl=0 keeps "
                "it on this host, port 7668 is not the robots' port)\n", url.c_str());
  }
  return url;
}

int run(int argc, char** argv) {
  using shoal::app::Flags;
  const Flags f(argc, argv,
                {{"scenario", true}, {"seed", true}, {"duration", true}, {"perception", true},
                 {"realtime", false}, {"rate", true}, {"log", true}, {"out", true},
                 {"lcm-url", true}, {"robot-bus", true}, {"metrics", false}, {"quiet", false},
                 {"no-log-images", false}, {"handshake-timeout", true}, {"view", false},
                 {"view-port", true}, {"image-transport", true}, {"response-timeout", true},
                 {"controller", shoal::app::Arg::kRepeated}, {"vision", shoal::app::Arg::kRepeated},
                 {"robot-bin", true}, {"robot-sysroot", true},
                 {shoal::app::kSetFlag, shoal::app::Arg::kRepeated}, {shoal::app::kProfileFlag, true}},
                kUsage);
  if (f.has("help")) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  const std::string scenario_path = f.require("scenario");
  // Loaded here first so that a bad override stops the run before any process starts.
  const shoal::Overrides overrides = shoal::app::overrides_from(f);
  const shoal::Scenario s = shoal::load_scenario_file(scenario_path, f.get_int("seed", -1), overrides);
  std::map<int, std::string> own_controllers, own_visions;
  try {
    own_controllers = parse_replacements(f.get_all("controller"), "controller", s, false);
    own_visions = parse_replacements(f.get_all("vision"), "vision", s, true);
    shoal::parse_image_transport(f.get("image-transport", "shm"));
  } catch (const std::invalid_argument& e) {
    throw shoal::app::UsageError(e.what());
  }
  RobotProcessConfig rc;
  rc.bin_dir = shoal::app::executable_dir();
  if (f.has("robot-sysroot") && !f.has("robot-bin")) {
    throw shoal::app::UsageError("--robot-sysroot goes with --robot-bin");
  }
  if (f.has("robot-bin")) {
    rc.robot_bin = find_robot_binaries(f.get("robot-bin"), f.get("robot-sysroot"));
    std::printf("shoal-run: robot programs from %s (%s%s)\n", rc.robot_bin.dir.c_str(),
                elf_machine_name(rc.robot_bin.machine),
                rc.robot_bin.emulator.empty()
                    ? ""
                    : (", under " + rc.robot_bin.emulator[0] + " on " + rc.robot_bin.sysroot).c_str());
  }
  rc.scenario_path = scenario_path;
  rc.override_args = shoal::app::override_args(overrides);
  rc.seed = s.seed;
  const std::string out_dir = f.get("out", "out");
  mkdir(out_dir.c_str(), 0755);
  const std::string tag = s.name + "-seed" + std::to_string(s.seed);
  const std::string log = f.get("log", out_dir + "/" + tag + ".lcmlog");
  rc.proc_dir = out_dir + "/" + tag + ".procs";
  mkdir(rc.proc_dir.c_str(), 0755);
  const bool view = f.has("view");
  rc.url = choose_bus(f.get("lcm-url"), view);
  setenv("LCM_DEFAULT_URL", rc.url.c_str(), 1);
  rc.robot_bus = shoal::parse_robot_bus(f.get("robot-bus", "per-robot"));
  const std::string robot_bus = shoal::robot_bus_name(rc.robot_bus);
  rc.scenario_for_env = overrides.empty() ? scenario_path : write_resolved_scenario(s, rc.proc_dir);
  rc.python_env = python_env(rc.bin_dir);
  const std::string report = rc.proc_dir + "/sim.report";
  std::remove(report.c_str());

  ProcessSpec sim{"shoal-sim", ProcessRole::kSim,
                  {rc.bin_dir + "/shoal-sim", "--scenario", scenario_path, "--lcm-url", rc.url,
                   "--robot-bus", robot_bus, "--log", log, "--seed", std::to_string(s.seed)}};
  std::vector<std::string>& a = sim.argv;
  if (f.has("realtime")) {
    a.push_back("--realtime");
    if (f.has("rate")) a.insert(a.end(), {"--rate", f.get("rate")});
  } else {
    a.push_back("--lockstep");
  }
  for (const char* flag : {"duration", "perception", "handshake-timeout", "response-timeout"}) {
    if (f.has(flag)) a.insert(a.end(), {std::string("--") + flag, f.get(flag)});
  }
  if (f.has("quiet")) a.push_back("--quiet");
  if (f.has("no-log-images")) a.push_back("--no-log-images");
  std::string transport = f.get("image-transport", "shm");
  if (transport == "shm" && !rc.robot_bin.dir.empty() && !rc.robot_bin.shares_frames()) {
    if (f.has("image-transport")) {
      throw shoal::app::UsageError("--image-transport shm: the " +
                                   std::string(elf_machine_name(rc.robot_bin.machine)) +
                                   " programs of --robot-bin cannot share frames; use udp");
    }
    transport = "udp";
    std::printf("shoal-run: images as image_t messages (udp): the %s programs cannot share "
                "frames in memory\n", elf_machine_name(rc.robot_bin.machine));
  }
  a.insert(a.end(), {"--image-transport", transport, "--report", report});
  for (const auto& [id, cmd] : own_controllers) {
    a.insert(a.end(), {"--controller-name", std::to_string(id) + "=" + own_process_name("controller", id, cmd)});
  }
  for (const auto& [id, cmd] : own_visions) {
    a.insert(a.end(), {"--vision-name", std::to_string(id) + "=" + own_process_name("vision", id, cmd)});
  }
  a.insert(a.end(), rc.override_args.begin(), rc.override_args.end());

  shoal::app::install_stop_handlers();
  Supervisor sv;
  auto own = [](const std::map<int, std::string>& m, int id) {
    const auto it = m.find(id);
    return it == m.end() ? std::string() : it->second;
  };
  // Robot-side processes first, so that they are listening when the sim announces itself.
  for (const shoal::RobotSpec& r : s.robots) {
    if (r.role == shoal::Role::kFollower) sv.start(vision_process(rc, r.id, own(own_visions, r.id)));
    sv.start(controller_process(rc, r.id, own(own_controllers, r.id)));
  }
  // The viewer only listens: the run neither waits for it nor stops when it fails.
  if (view) {
    const std::string port = f.get("view-port", "9090");
    ProcessSpec v{"shoal-view", ProcessRole::kViewer,
                  {rc.bin_dir + "/shoal-view", "live", "--lcm-url", rc.url, "--robot-bus", robot_bus,
                   "--port", port, "--stats", rc.proc_dir + "/viewer.json"}};
    if (f.has("realtime") && f.has("rate")) v.argv.insert(v.argv.end(), {"--rate", f.get("rate")});
    v.log_path = rc.proc_dir + "/shoal-view.log";
    sv.start(v);
    std::printf("shoal-run: viewer at http://127.0.0.1:%s (output in %s/shoal-view.log)\n",
                port.c_str(), rc.proc_dir.c_str());
    std::fflush(stdout);
  }
  // The sim says when its loop starts (after the handshake) and ends: the robots' CPU clocks are
  // read then, so that what they report is the loop's, not their start-up's or exit's.
  int loop_sock[2] = {-1, -1};
  if (socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, loop_sock) != 0) {
    throw std::runtime_error("socketpair failed");
  }
  LoopChannel loop(loop_sock[0]);
  a.insert(a.end(), {"--loop-fd", std::to_string(loop_sock[1])});
  sim.keep_fd = loop_sock[1];
  const size_t sim_index = sv.start(sim);
  close(loop_sock[1]);
  const RunEnd end = sv.watch(sim_index, &loop, shoal::app::stop_requested, [](const Process& p) {
    std::printf("shoal-run: %s exited with status %d; stopping the run\n", p.spec.name.c_str(),
                WEXITSTATUS(p.status));
  });
  if (end == RunEnd::kInterrupted) std::printf("shoal-run: interrupted; stopping every process\n");
  // The robot-side processes leave on the sim's final tick; give them a moment.
  if (end == RunEnd::kFinished) sv.wait_for_exit(3.0);
  sv.stop_all(end == RunEnd::kFinished ? 3.0 : 2.0);

  for (const Failure& v : sv.viewer_stops(end)) {
    std::printf("shoal-run: the viewer stopped: it %s (the run is not affected)\n", v.what.c_str());
    std::printf("  last lines of %s:\n%s", sv.at(v.index).spec.log_path.c_str(),
                Supervisor::tail_of(sv.at(v.index).spec.log_path, 5).c_str());
  }
  int failures = 0;
  for (const Failure& fl : sv.failures(sim_index, end)) {
    const Process& p = sv.at(fl.index);
    ++failures;
    std::printf("shoal-run: %s failed: it %s\n", p.spec.name.c_str(), fl.what.c_str());
    if (!p.spec.log_path.empty()) {
      std::printf("  last lines of %s:\n%s", p.spec.log_path.c_str(),
                  Supervisor::tail_of(p.spec.log_path, 5).c_str());
    }
  }
  // What the sim saw: a process that never announced itself, stopped answering or answered the
  // wrong tick is named here, whoever started it.
  RunReport rep;
  try {
    rep = read_run_report(report);
  } catch (const std::runtime_error& e) {
    if (end != RunEnd::kInterrupted && failures == 0) std::printf("shoal-run: %s\n", e.what());
  }
  const bool interrupted = end == RunEnd::kInterrupted;
  if (!rep.error.empty() && !interrupted) {
    std::printf("shoal-run: the simulator stopped: %s\n", rep.error.c_str());
  }
  for (const std::string& name : rep.failed) {
    if (interrupted) break;
    ++failures;
    std::printf("shoal-run: %s stopped answering:\n", name.c_str());
    for (const std::string& e : rep.events) {
      if (e.compare(0, name.size(), name) == 0) std::printf("    %s\n", e.c_str());
    }
  }
  if (sv.loop_started() && sv.loop_ended() && rep.loop_wall_s > 0 && end == RunEnd::kFinished) {
    std::printf("shoal-run: %s\n",
                sv.cpu_report(rep.loop_cpu_s, rep.loop_wall_s, rc.proc_dir + "/cpu.tsv").c_str());
  }
  std::printf("shoal-run: log %s (lcm-logplayer, lcm-spy, shoal-log); process output in %s/\n",
              log.c_str(), rc.proc_dir.c_str());
  if (interrupted) return 130;
  if (failures == 0 && f.has("metrics") && access((rc.bin_dir + "/shoal-log").c_str(), X_OK) == 0) {
    Supervisor metrics;
    metrics.wait(metrics.start({"shoal-log metrics", ProcessRole::kSim,
                                {rc.bin_dir + "/shoal-log", "metrics", log}}));
  }
  return failures == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  return shoal::app::run_main("shoal-run", [&] { return run(argc, argv); });
}
