// shoal-run: one scenario end to end as separate processes: shoal-sim, one shoal-vision per
// follower and one shoal-controller per robot, on a private bus, recorded to an LCM log.
#include <fcntl.h>
#include <poll.h>
#include <sched.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <string>
#include <utility>
#include <thread>
#include <vector>

#include "app_util.h"
#include <yaml-cpp/yaml.h>

#include "shoal/bus.h"
#include "shoal/cpu.h"
#include "shoal/overrides.h"
#include "shoal/scenario.h"
#include "shoal/shm_images.h"

namespace {

const char* kUsage =
    "usage: shoal-run --scenario FILE [--seed N] [--duration S] [--perception analytic|rendered]\n"
    "                 [--realtime [--rate X]] [--log FILE] [--out DIR] [--lcm-url URL]\n"
    "                 [--robot-bus per-robot|shared] [--metrics] [--quiet] [--no-log-images]\n"
    "                 [--image-transport shm|udp]\n"
    "                 [--profile NAME|FILE] [--set PATH=VALUE ...]\n"
    "                 [--controller ID=CMD ...] [--vision ID=CMD ...]\n"
    "                 [--handshake-timeout S] [--response-timeout S] [--view [--view-port P]]\n"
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
    "--view starts the live viewer (shoal-view live) beside the run, at http://127.0.0.1:P\n"
    "(default 9090); the bus then stays on this host's loopback rather than in a namespace.\n";

// What a child is to the run: its CPU time is reported by role.
enum class Role { kSim, kVision, kController, kViewer };

struct Child {
  std::string name;
  std::string log;  // where its output goes ("" = inherited)
  Role role = Role::kController;
  pid_t pid = -1;
  bool done = false;
  int status = 0;
  // s, it and its children when the sim's loop started and ended (< 0: not read), and at its
  // exit with the children it reaped (wait4): the loop's end is its exit when it left first.
  double cpu_at_loop_start = -1.0, cpu_at_loop_end = -1.0, cpu_at_exit = 0.0;
};

using Env = std::vector<std::pair<std::string, std::string>>;

// `keep_fd` (>= 0): a descriptor the child inherits (every other one of ours is close-on-exec).
pid_t spawn(const std::vector<std::string>& args, const std::string& log_path, const Env& env = {},
            int keep_fd = -1) {
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error(std::string("fork failed: ") + std::strerror(errno));
  if (pid == 0) {
    if (keep_fd >= 0) fcntl(keep_fd, F_SETFD, 0);
    for (const auto& [k, v] : env) setenv(k.c_str(), v.c_str(), 1);
    if (!log_path.empty()) {
      const int fd = open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd >= 0) {
        dup2(fd, 1);
        dup2(fd, 2);
        close(fd);
      }
    }
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    std::fprintf(stderr, "shoal-run: cannot start %s: %s\n", args[0].c_str(), std::strerror(errno));
    _exit(127);
  }
  return pid;
}

int run_quiet(const std::vector<std::string>& args) {
  const pid_t pid = spawn(args, "/dev/null");
  int st = 0;
  waitpid(pid, &st, 0);
  return WIFEXITED(st) ? WEXITSTATUS(st) : 1;
}

std::string find_ip() {
  for (const char* p : {"/usr/sbin/ip", "/sbin/ip", "/usr/bin/ip", "/bin/ip"}) {
    if (access(p, X_OK) == 0) return p;
  }
  return "";
}

bool write_file(const char* path, const std::string& text) {
  std::ofstream f(path);
  f << text;
  return static_cast<bool>(f);
}

// Moves this process (and so every child) into a private network namespace with multicast routed
// on loopback. Returns a description of what was done, or "" when it could not.
std::string isolate_network() {
  const std::string ip = find_ip();
  if (ip.empty()) return "";
  const uid_t uid = getuid();
  const gid_t gid = getgid();
  bool ok = unshare(CLONE_NEWNET) == 0;
  std::string how = "a private network namespace";
  if (!ok) {
    // Unprivileged: a user namespace that maps us to root, then the network namespace.
    if (unshare(CLONE_NEWUSER | CLONE_NEWNET) != 0) return "";
    write_file("/proc/self/setgroups", "deny");
    ok = write_file("/proc/self/uid_map", "0 " + std::to_string(uid) + " 1\n") &&
         write_file("/proc/self/gid_map", "0 " + std::to_string(gid) + " 1\n");
    if (!ok) return "";
    how = "a private user and network namespace";
  }
  if (run_quiet({ip, "link", "set", "lo", "up"}) != 0) return "";
  if (run_quiet({ip, "route", "add", "224.0.0.0/4", "dev", "lo"}) != 0) return "";
  return how;
}

std::string describe_status(int st) {
  if (WIFEXITED(st)) return "exited with status " + std::to_string(WEXITSTATUS(st));
  if (WIFSIGNALED(st)) return std::string("was killed by signal ") + strsignal(WTERMSIG(st));
  return "stopped";
}

std::string tail_of(const std::string& path, int lines) {
  std::ifstream f(path);
  std::vector<std::string> all;
  for (std::string l; std::getline(f, l);) all.push_back(l);
  std::string out;
  for (size_t i = all.size() > static_cast<size_t>(lines) ? all.size() - lines : 0; i < all.size(); ++i) {
    out += "    " + all[i] + "\n";
  }
  return out;
}

void reap(std::vector<Child>& kids) {
  for (Child& c : kids) {
    if (c.done) continue;
    int st = 0;
    struct rusage ru {};
    if (wait4(c.pid, &st, WNOHANG, &ru) == c.pid) {
      c.done = true;
      c.status = st;
      c.cpu_at_exit = shoal::rusage_cpu_s(ru);
    }
  }
}

void stop_all(std::vector<Child>& kids, double grace_s) {
  using namespace std::chrono;
  for (int sig : {SIGTERM, SIGKILL}) {
    for (Child& c : kids) {
      if (!c.done) kill(c.pid, sig);
    }
    const auto t0 = steady_clock::now();
    while (duration<double>(steady_clock::now() - t0).count() < grace_s) {
      reap(kids);
      bool all = true;
      for (const Child& c : kids) all = all && c.done;
      if (all) return;
      std::this_thread::sleep_for(milliseconds(20));
    }
  }
}

// --controller ID=CMD / --vision ID=CMD: robot id (or -1 for *) -> command.
std::map<int, std::string> parse_replacements(const shoal::app::Flags& f, const char* flag,
                                              const shoal::Scenario& s, bool followers_only) {
  std::map<int, std::string> out;
  std::string every;
  for (const std::string& v : f.get_all(flag)) {
    const size_t eq = v.find('=');
    const std::string id = eq == std::string::npos ? "" : v.substr(0, eq);
    const std::string cmd = eq == std::string::npos ? "" : v.substr(eq + 1);
    if (id.empty() || cmd.find_first_not_of(" \t") == std::string::npos) {
      throw shoal::app::UsageError(std::string("--") + flag + " takes ID=CMD (a robot id or *, " +
                                   "then the command), not '" + v + "'");
    }
    if (id == "*") {
      every = cmd;
      continue;
    }
    char* end = nullptr;
    const long n = std::strtol(id.c_str(), &end, 10);
    if (*end != '\0' || n < 0 || n >= static_cast<long>(s.robots.size())) {
      throw shoal::app::UsageError(std::string("--") + flag + " " + v + ": " + s.file + " has robots 0 to " +
                                   std::to_string(s.robots.size() - 1));
    }
    if (followers_only && s.robots[static_cast<size_t>(n)].role != shoal::Role::kFollower) {
      throw shoal::app::UsageError(std::string("--") + flag + " " + v + ": robot " + id +
                                   " is a leader, which has no vision");
    }
    out[static_cast<int>(n)] = cmd;
  }
  if (!every.empty()) {
    for (const shoal::RobotSpec& r : s.robots) {
      if (!followers_only || r.role == shoal::Role::kFollower) out.emplace(r.id, every);
    }
  }
  return out;
}

// The scenario as the processes see it, --profile and --set applied, with its robot model beside
// it: what SHOAL_SCENARIO names for a process of one's own, which takes no overrides.
std::string write_resolved_scenario(const shoal::Scenario& s, const std::string& dir) {
  const std::string model = dir + "/robot_model.yaml";
  const std::string path = dir + "/scenario.yaml";
  YAML::Node root = YAML::Load(s.text);
  root["robot_model"] = "robot_model.yaml";
  std::ofstream(model) << s.robot_model_text;
  std::ofstream out(path);
  out << "# " << s.file << " with the run's --profile and --set applied (written by shoal-run)\n"
      << shoal::emit_yaml(root) << "\n";
  if (!out) throw std::runtime_error("cannot write " + path);
  return path;
}

// What shoal-sim --report wrote: its events, the processes that stopped answering, its error.
struct SimReport {
  std::vector<std::string> events, failed;
  std::string error;
  double loop_wall_s = 0.0, loop_cpu_s = 0.0;  // its loop's wall time and its own CPU time
};

SimReport read_report(const std::string& path) {
  SimReport r;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    const size_t sp = line.find(' ');
    const std::string kind = line.substr(0, sp);
    const std::string text = sp == std::string::npos ? "" : line.substr(sp + 1);
    if (kind == "event") r.events.push_back(text);
    if (kind == "failed") r.failed.push_back(text);
    if (kind == "error") r.error = text;
    if (kind == "loop") std::sscanf(text.c_str(), "%lf %lf", &r.loop_wall_s, &r.loop_cpu_s);
  }
  return r;
}

// Where the loop's CPU time went: the sim's own (its report) and each robot-side process's from
// the loop's start to its end (or its exit, if it left first), with the processes it started
// (a command of one's own run by `sh -c`). One line on stdout; a line per process in `tsv`.
void report_loop_cpu(const std::vector<Child>& kids, const SimReport& rep, const std::string& tsv) {
  std::ofstream out(tsv);
  auto cell = [](std::string s) {  // a command of one's own may hold tabs and newlines
    for (char& ch : s) {
      if (ch == '\t' || ch == '\n' || ch == '\r') ch = ' ';
    }
    return s;
  };
  out << "process\trole\tcpu_s\n";
  out << "shoal-sim\tsim\t" << rep.loop_cpu_s << "\n";
  double vision_s = 0.0, controller_s = 0.0;
  int visions = 0, controllers = 0, unmeasured = 0;
  for (const Child& c : kids) {
    if (c.role != Role::kVision && c.role != Role::kController) continue;
    if (!c.done || c.cpu_at_loop_start < 0) {
      ++unmeasured;
      continue;
    }
    const double end = c.cpu_at_loop_end >= 0 ? c.cpu_at_loop_end : c.cpu_at_exit;
    const double cpu = end - c.cpu_at_loop_start;
    const bool vision = c.role == Role::kVision;
    (vision ? vision_s : controller_s) += cpu;
    ++(vision ? visions : controllers);
    out << cell(c.name) << "\t" << (vision ? "vision" : "controller") << "\t" << cpu << "\n";
  }
  const int cores = shoal::usable_cores();
  const double total = rep.loop_cpu_s + vision_s + controller_s;
  std::printf("shoal-run: CPU time in the loop (%.3f s wall, %d cores): shoal-sim %.3f s, %d "
              "visions %.3f s, %d controllers %.3f s; %.2f of %d cores busy%s (per process: %s)\n",
              rep.loop_wall_s, cores, rep.loop_cpu_s, visions, vision_s, controllers,
              controller_s, total / rep.loop_wall_s, cores,
              unmeasured ? (", " + std::to_string(unmeasured) + " processes not measured").c_str() : "",
              tsv.c_str());
}

int run(int argc, char** argv) {
  using shoal::app::Flags;
  const Flags f(argc, argv,
                {{"scenario", true}, {"seed", true}, {"duration", true}, {"perception", true},
                 {"realtime", false}, {"rate", true}, {"log", true}, {"out", true},
                 {"lcm-url", true}, {"robot-bus", true}, {"metrics", false}, {"quiet", false},
                 {"no-log-images", false}, {"handshake-timeout", true}, {"view", false},
                 {"view-port", true}, {"image-transport", true},
                 {"response-timeout", true},
                 {"controller", shoal::app::Arg::kRepeated},
                 {"vision", shoal::app::Arg::kRepeated},
                 {shoal::app::kSetFlag, shoal::app::Arg::kRepeated},
                 {shoal::app::kProfileFlag, true}},
                kUsage);
  if (f.has("help")) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  const std::string scenario_path = f.require("scenario");
  // Loaded here first so that a bad override stops the run before any process starts.
  const shoal::Overrides overrides = shoal::app::overrides_from(f);
  const shoal::Scenario s = shoal::load_scenario_file(scenario_path, f.get_int("seed", -1), overrides);
  const std::vector<std::string> override_args = shoal::app::override_args(overrides);
  const std::map<int, std::string> own_controllers = parse_replacements(f, "controller", s, false);
  const std::map<int, std::string> own_visions = parse_replacements(f, "vision", s, true);
  auto with_overrides = [&](std::vector<std::string> args) {
    args.insert(args.end(), override_args.begin(), override_args.end());
    return args;
  };
  const std::string bin = shoal::app::executable_dir();
  const std::string out_dir = f.get("out", "out");
  mkdir(out_dir.c_str(), 0755);
  const std::string tag = s.name + "-seed" + std::to_string(s.seed);
  const std::string log = f.get("log", out_dir + "/" + tag + ".lcmlog");
  const std::string proc_dir = out_dir + "/" + tag + ".procs";
  mkdir(proc_dir.c_str(), 0755);

  std::string url = f.get("lcm-url");
  // The viewer serves a browser on this host's 127.0.0.1: a private network namespace would hide
  // it, so a viewed run stays on the host's loopback (ttl=0 keeps the bus on the host).
  const bool view = f.has("view");
  if (url.empty() && view) {
    url = shoal::kSimBusUrl;
    std::printf("shoal-run: --view: bus %s on this host (ttl=0 keeps it here), not in a private "
                "network namespace, so that the browser reaches the viewer\n", url.c_str());
  } else if (url.empty()) {
    const std::string how = isolate_network();
    url = shoal::kSimBusUrl;
    if (!how.empty()) {
      std::printf("shoal-run: bus %s inside %s\n", url.c_str(), how.c_str());
    } else {
      std::printf("shoal-run: no rights for a private network namespace; using %s (ttl=0 keeps "
                  "it on this host, port 7668 is not the robots' port)\n", url.c_str());
    }
  } else {
    std::printf("shoal-run: using the bus %s as it is\n", url.c_str());
  }
  setenv("LCM_DEFAULT_URL", url.c_str(), 1);
  const shoal::RobotBus robot_bus_mode = shoal::parse_robot_bus(f.get("robot-bus", "per-robot"));
  const std::string robot_bus = shoal::robot_bus_name(robot_bus_mode);
  const std::string scenario_for_env =
      overrides.empty() ? scenario_path : write_resolved_scenario(s, proc_dir);
  const std::string report = proc_dir + "/sim.report";
  std::remove(report.c_str());
  // A process of one's own finds the project's Python first: build/venv's python3 (LCM's wheel)
  // and the package shoal (message types, shoal.node) in build/python.
  Env python_env;
  const std::string venv_bin = bin + "/../venv/bin", py_path = bin + "/../python";
  if (access((venv_bin + "/python3").c_str(), X_OK) == 0) {
    const char* path = std::getenv("PATH");
    python_env.emplace_back("PATH", venv_bin + (path ? std::string(":") + path : ""));
  }
  if (access(py_path.c_str(), R_OK) == 0) {
    const char* pp = std::getenv("PYTHONPATH");
    python_env.emplace_back("PYTHONPATH", py_path + (pp && *pp ? std::string(":") + pp : ""));
  }
  auto robot_env = [&](int id) {
    return Env{{"SHOAL_ROBOT_ID", std::to_string(id)},
               {"SHOAL_LCM_URL", url},
               {"SHOAL_ROBOT_BUS_URL", shoal::robot_bus_url(url, id, robot_bus_mode)},
               {"SHOAL_CAMERA_BUS_URL", shoal::camera_bus_url(url, id, robot_bus_mode)},
               {"SHOAL_SCENARIO", scenario_for_env},
               {"SHOAL_ROBOT_BUS", robot_bus},
               {"SHOAL_SEED", std::to_string(s.seed)}};
  };
  auto with_python = [&](Env env) {
    env.insert(env.end(), python_env.begin(), python_env.end());
    return env;
  };
  // A process of one's own is named by its robot, its role and its command.
  auto own_name = [](const char* role, int id, const std::string& cmd) {
    return std::string(role) + " R" + std::to_string(id) + " (" + cmd + ")";
  };

  std::vector<std::string> sim = {bin + "/shoal-sim", "--scenario", scenario_path, "--lcm-url", url,
                                  "--robot-bus", robot_bus, "--log", log,
                                  "--seed", std::to_string(s.seed)};
  if (f.has("realtime")) {
    sim.push_back("--realtime");
    if (f.has("rate")) sim.insert(sim.end(), {"--rate", f.get("rate")});
  } else {
    sim.push_back("--lockstep");
  }
  if (f.has("duration")) sim.insert(sim.end(), {"--duration", f.get("duration")});
  if (f.has("perception")) sim.insert(sim.end(), {"--perception", f.get("perception")});
  if (f.has("quiet")) sim.push_back("--quiet");
  if (f.has("no-log-images")) sim.push_back("--no-log-images");
  const std::string transport = f.get("image-transport", "shm");
  try {
    shoal::parse_image_transport(transport);
  } catch (const std::invalid_argument& e) {
    throw shoal::app::UsageError(std::string("--image-transport: ") + e.what());
  }
  sim.insert(sim.end(), {"--image-transport", transport});
  for (const char* flag : {"handshake-timeout", "response-timeout"}) {
    if (f.has(flag)) sim.insert(sim.end(), {std::string("--") + flag, f.get(flag)});
  }
  sim.insert(sim.end(), {"--report", report});
  for (const auto& [id, cmd] : own_controllers) {
    sim.insert(sim.end(), {"--controller-name", std::to_string(id) + "=" + own_name("controller", id, cmd)});
  }
  for (const auto& [id, cmd] : own_visions) {
    sim.insert(sim.end(), {"--vision-name", std::to_string(id) + "=" + own_name("vision", id, cmd)});
  }
  sim = with_overrides(sim);

  shoal::app::install_stop_handlers();
  std::vector<Child> kids;
  auto start = [&](Role role, const std::string& name, const std::string& log_name,
                   const std::vector<std::string>& args, const Env& env, int keep_fd = -1) {
    Child c;
    c.name = name;
    c.role = role;
    c.log = log_name.empty() ? "" : proc_dir + "/" + log_name + ".log";
    c.pid = spawn(args, c.log, env, keep_fd);
    kids.push_back(c);
  };
  // Robot-side processes first, so that they are listening when the sim announces itself.
  for (const shoal::RobotSpec& r : s.robots) {
    const std::string id = std::to_string(r.id);
    if (r.role == shoal::Role::kFollower) {
      const auto own = own_visions.find(r.id);
      if (own != own_visions.end()) {
        start(Role::kVision, own_name("vision", r.id, own->second), "vision_R" + id, {"/bin/sh", "-c", own->second},
              with_python(robot_env(r.id)));
      } else {
        start(Role::kVision, "shoal-vision R" + id, "shoal-vision_R" + id,
              with_overrides({bin + "/shoal-vision", "--robot", id, "--config", scenario_path,
                              "--lcm-url", url, "--robot-bus", robot_bus}),
              robot_env(r.id));
      }
    }
    const auto own = own_controllers.find(r.id);
    if (own != own_controllers.end()) {
      start(Role::kController, own_name("controller", r.id, own->second), "controller_R" + id,
            {"/bin/sh", "-c", own->second}, with_python(robot_env(r.id)));
    } else {
      start(Role::kController, "shoal-controller R" + id, "shoal-controller_R" + id,
            with_overrides({bin + "/shoal-controller", "--robot", id, "--scenario", scenario_path,
                            "--lcm-url", url, "--robot-bus", robot_bus, "--seed",
                            std::to_string(s.seed)}),
            robot_env(r.id));
    }
  }
  // The viewer only listens: the run neither waits for it nor stops when it fails.
  size_t viewer_index = static_cast<size_t>(-1);
  if (view) {
    viewer_index = kids.size();
    const std::string port = f.get("view-port", "9090");
    std::vector<std::string> args = {bin + "/shoal-view", "live", "--lcm-url", url, "--robot-bus",
                                     robot_bus, "--port", port, "--stats", proc_dir + "/viewer.json"};
    if (f.has("realtime") && f.has("rate")) args.insert(args.end(), {"--rate", f.get("rate")});
    start(Role::kViewer, "shoal-view", "shoal-view", args, {});
    std::printf("shoal-run: viewer at http://127.0.0.1:%s (output in %s/shoal-view.log)\n",
                port.c_str(), proc_dir.c_str());
    std::fflush(stdout);
  }
  // The sim says when its loop starts (after the handshake) and ends: the robots' CPU clocks are
  // read then, so that what they report is the loop's, not their start-up's or exit's.
  int loop_sock[2] = {-1, -1};
  if (socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, loop_sock) != 0) {
    throw std::runtime_error(std::string("socketpair failed: ") + std::strerror(errno));
  }
  sim.insert(sim.end(), {"--loop-fd", std::to_string(loop_sock[1])});
  start(Role::kSim, "shoal-sim", "", sim, {}, loop_sock[1]);
  close(loop_sock[1]);
  const size_t sim_index = kids.size() - 1;
  bool loop_started = false, loop_ended = false;
  std::string notices;
  auto wait_for_loop_notice = [&](int ms) {
    if (loop_sock[0] < 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(ms));
      return;
    }
    pollfd p{loop_sock[0], POLLIN, 0};
    if (poll(&p, 1, ms) <= 0) return;
    char buf[64];
    const ssize_t n = read(loop_sock[0], buf, sizeof buf);
    if (n <= 0) {  // the sim has closed it (its loop ended, or it has gone)
      close(loop_sock[0]);
      loop_sock[0] = -1;
      return;
    }
    notices.append(buf, static_cast<size_t>(n));
    for (size_t eol; (eol = notices.find('\n')) != std::string::npos; notices.erase(0, eol + 1)) {
      const std::string what = notices.substr(0, eol);
      const bool start = what == "start";
      if (!start && what != "end") continue;
      (start ? loop_started : loop_ended) = true;
      for (Child& c : kids) {
        if (c.role != Role::kVision && c.role != Role::kController) continue;
        (start ? c.cpu_at_loop_start : c.cpu_at_loop_end) =
            c.done ? -1.0 : shoal::process_tree_cpu_s(c.pid).value_or(-1.0);
      }
      (void)!send(loop_sock[0], "ok\n", 3, MSG_NOSIGNAL);  // read: the sim goes on
    }
  };

  // After the loop's end the robot-side processes leave on the final tick; once all have gone,
  // the sim's drain of the bus into the log need not wait its full time.
  bool gone_said = false;
  auto robots_gone = [&] {
    for (const Child& c : kids) {
      if ((c.role == Role::kVision || c.role == Role::kController) && !c.done) return false;
    }
    return true;
  };
  bool interrupted = false;
  bool aborted = false;
  while (!kids[sim_index].done) {
    reap(kids);
    if (loop_ended && !gone_said && loop_sock[0] >= 0 && robots_gone()) {
      (void)!send(loop_sock[0], "gone\n", 5, MSG_NOSIGNAL);
      gone_said = true;
    }
    if (shoal::app::stop_requested()) {
      interrupted = true;
      break;
    }
    // A robot-side process that exits with an error (bad flags or config) cannot rejoin: stop
    // the run now rather than let the sim wait for it. One killed by a signal may be restarted
    // by hand; the sim carries on without it and reports it.
    for (size_t i = 0; i < kids.size() && !aborted; ++i) {
      const Child& c = kids[i];
      if (i != sim_index && i != viewer_index && c.done && WIFEXITED(c.status) &&
          WEXITSTATUS(c.status) != 0) {
        std::printf("shoal-run: %s exited with status %d; stopping the run\n", c.name.c_str(),
                    WEXITSTATUS(c.status));
        aborted = true;
      }
    }
    if (aborted) break;
    // Watching for the robots' exits closely while the sim drains.
    wait_for_loop_notice(loop_ended && !gone_said ? 2 : 20);
  }
  wait_for_loop_notice(0);  // an end said just before the sim left
  if (loop_sock[0] >= 0) close(loop_sock[0]);
  if (aborted) stop_all(kids, 2.0);
  if (interrupted) {
    std::printf("shoal-run: interrupted; stopping every process\n");
    stop_all(kids, 2.0);
  } else if (!aborted) {
    // The robot-side processes leave on the sim's final tick; give them a moment.
    const auto t0 = std::chrono::steady_clock::now();
    while (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < 3.0) {
      reap(kids);
      bool all = true;
      for (size_t i = 0; i < kids.size(); ++i) all = all && (kids[i].done || i == viewer_index);
      if (all) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    stop_all(kids, 3.0);
  }

  int failures = 0;
  for (const Child& c : kids) {
    const bool ok = WIFEXITED(c.status) && WEXITSTATUS(c.status) == 0;
    const bool stopped_by_us = WIFSIGNALED(c.status) && WTERMSIG(c.status) == SIGTERM;
    if (ok || (stopped_by_us && !interrupted && &c != &kids[sim_index])) continue;
    if (aborted && stopped_by_us) continue;
    // Stopped by us, the sim finishes its log and says it was interrupted.
    if (aborted && &c == &kids[sim_index] && WIFEXITED(c.status) && WEXITSTATUS(c.status) == 130) {
      continue;
    }
    if (interrupted) continue;
    if (static_cast<size_t>(&c - kids.data()) == viewer_index) {
      std::printf("shoal-run: the viewer stopped: it %s (the run is not affected)\n",
                  describe_status(c.status).c_str());
      std::printf("  last lines of %s:\n%s", c.log.c_str(), tail_of(c.log, 5).c_str());
      continue;
    }
    ++failures;
    std::printf("shoal-run: %s failed: it %s\n", c.name.c_str(), describe_status(c.status).c_str());
    if (!c.log.empty()) std::printf("  last lines of %s:\n%s", c.log.c_str(), tail_of(c.log, 5).c_str());
  }
  // What the sim saw: a process that never announced itself, stopped answering or answered the
  // wrong tick is named here, whoever started it.
  const SimReport rep = read_report(report);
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
  if (loop_started && loop_ended && rep.loop_wall_s > 0 && !interrupted && !aborted) {
    report_loop_cpu(kids, rep, proc_dir + "/cpu.tsv");
  }
  std::printf("shoal-run: log %s (lcm-logplayer, lcm-spy, shoal-log); process output in %s/\n",
              log.c_str(), proc_dir.c_str());
  if (interrupted) return 130;
  if (failures == 0 && f.has("metrics") && access((bin + "/shoal-log").c_str(), X_OK) == 0) {
    const pid_t p = spawn({bin + "/shoal-log", "metrics", log}, "");
    int st = 0;
    waitpid(p, &st, 0);
  }
  return failures == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  return shoal::app::run_main("shoal-run", [&] { return run(argc, argv); });
}
