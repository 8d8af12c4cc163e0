#include "shoal/launch/supervisor.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <thread>

#include "shoal/cpu.h"

namespace shoal::launch {
namespace {

double now_s() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

}  // namespace

Supervisor::~Supervisor() { stop_all(1.0); }

size_t Supervisor::start(ProcessSpec spec) {
  // What we printed so far goes out first, and not again from the child.
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error(std::string("fork failed: ") + std::strerror(errno));
  if (pid == 0) {
    if (spec.keep_fd >= 0) fcntl(spec.keep_fd, F_SETFD, 0);
    for (const auto& [k, v] : spec.env) setenv(k.c_str(), v.c_str(), 1);
    if (!spec.log_path.empty()) {
      const int fd = open(spec.log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd >= 0) {
        dup2(fd, 1);
        dup2(fd, 2);
        close(fd);
      }
    }
    std::vector<char*> argv;
    for (const auto& a : spec.argv) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    std::fprintf(stderr, "cannot start %s: %s\n", spec.argv[0].c_str(), std::strerror(errno));
    _exit(127);
  }
  Process p;
  p.spec = std::move(spec);
  p.pid = pid;
  procs_.push_back(std::move(p));
  return procs_.size() - 1;
}

void Supervisor::reap() {
  for (Process& p : procs_) {
    if (p.done) continue;
    int st = 0;
    struct rusage ru {};
    if (wait4(p.pid, &st, WNOHANG, &ru) == p.pid) {
      p.done = true;
      p.status = st;
      p.cpu_at_exit = rusage_cpu_s(ru);
    }
  }
}

bool Supervisor::robots_gone() const {
  for (const Process& p : procs_) {
    if (p.robot_side() && !p.done) return false;
  }
  return true;
}

void Supervisor::read_loop_cpu(LoopNotice edge) {
  const bool start = edge == LoopNotice::kStart;
  for (Process& p : procs_) {
    if (!p.robot_side()) continue;
    (start ? p.cpu_at_loop_start : p.cpu_at_loop_end) =
        p.done ? -1.0 : process_tree_cpu_s(p.pid).value_or(-1.0);
  }
}

LoopCpu Supervisor::loop_cpu() const {
  LoopCpu c;
  for (size_t i = 0; i < procs_.size(); ++i) {
    const Process& p = procs_[i];
    if (!p.robot_side()) continue;
    if (!p.done || p.cpu_at_loop_start < 0) {
      ++c.unmeasured;
      continue;
    }
    const double end = p.cpu_at_loop_end >= 0 ? p.cpu_at_loop_end : p.cpu_at_exit;
    const double cpu = end - p.cpu_at_loop_start;
    const bool vision = p.spec.role == ProcessRole::kVision;
    (vision ? c.vision_s : c.controller_s) += cpu;
    ++(vision ? c.visions : c.controllers);
    c.per_process.emplace_back(i, cpu);
  }
  return c;
}

std::string Supervisor::cpu_report(double sim_cpu_s, double loop_wall_s,
                                   const std::string& tsv) const {
  std::ofstream out(tsv);
  auto cell = [](std::string s) {  // a command of one's own may hold tabs and newlines
    for (char& ch : s) {
      if (ch == '\t' || ch == '\n' || ch == '\r') ch = ' ';
    }
    return s;
  };
  const LoopCpu c = loop_cpu();
  out << "process\trole\tcpu_s\n" << "shoal-sim\tsim\t" << sim_cpu_s << "\n";
  for (const auto& [i, cpu] : c.per_process) {
    const bool vision = procs_[i].spec.role == ProcessRole::kVision;
    out << cell(procs_[i].spec.name) << "\t" << (vision ? "vision" : "controller") << "\t" << cpu
        << "\n";
  }
  const int cores = usable_cores();
  const double total = sim_cpu_s + c.vision_s + c.controller_s;
  char line[512];
  std::snprintf(line, sizeof line,
                "CPU time in the loop (%.3f s wall, %d cores): shoal-sim %.3f s, %d visions %.3f s, "
                "%d controllers %.3f s; %.2f of %d cores busy%s (per process: %s)",
                loop_wall_s, cores, sim_cpu_s, c.visions, c.vision_s, c.controllers, c.controller_s,
                total / loop_wall_s, cores,
                c.unmeasured ? (", " + std::to_string(c.unmeasured) + " processes not measured").c_str()
                             : "",
                tsv.c_str());
  return line;
}

int Supervisor::wait(size_t i) {
  Process& p = procs_[i];
  if (!p.done) {
    int st = 0;
    struct rusage ru {};
    while (wait4(p.pid, &st, 0, &ru) < 0 && errno == EINTR) {
    }
    p.done = true;
    p.status = st;
    p.cpu_at_exit = rusage_cpu_s(ru);
  }
  return p.status;
}

void Supervisor::on_notice(LoopNotice n, LoopChannel* loop) {
  if (n != LoopNotice::kStart && n != LoopNotice::kEnd) return;
  (n == LoopNotice::kStart ? loop_started_ : loop_ended_) = true;
  read_loop_cpu(n);
  loop->say(LoopNotice::kOk);  // read: the sim goes on
}

RunEnd Supervisor::watch(size_t sim, LoopChannel* loop,
                         const std::function<bool()>& stop_requested,
                         const std::function<void(const Process&)>& on_abort) {
  while (!procs_[sim].done) {
    reap();
    if (loop && loop_ended_ && !gone_said_ && !loop->closed() && robots_gone()) {
      loop->say(LoopNotice::kGone);
      gone_said_ = true;
    }
    if (stop_requested()) return RunEnd::kInterrupted;
    // A robot-side process that exits with an error (bad flags or config) cannot rejoin: stop
    // the run now rather than let the sim wait for it. One killed by a signal may be restarted
    // by hand; the sim carries on without it and reports it.
    for (const Process& p : procs_) {
      if (p.robot_side() && p.done && WIFEXITED(p.status) && WEXITSTATUS(p.status) != 0) {
        if (on_abort) on_abort(p);
        return RunEnd::kAborted;
      }
    }
    // Watching for the robots' exits closely while the sim drains.
    const int wait_ms = loop_ended_ && !gone_said_ ? 2 : 20;
    if (loop && !loop->closed()) {
      if (const auto n = loop->next(wait_ms)) on_notice(*n, loop);
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(wait_ms));
    }
  }
  // An end said just before the sim left.
  if (loop) {
    while (const auto n = loop->next(0)) on_notice(*n, loop);
  }
  return RunEnd::kFinished;
}

void Supervisor::wait_for_exit(double timeout_s) {
  const double t0 = now_s();
  while (now_s() - t0 < timeout_s) {
    reap();
    bool all = true;
    for (const Process& p : procs_) all = all && (p.done || p.spec.role == ProcessRole::kViewer);
    if (all) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

void Supervisor::stop_all(double grace_s) {
  for (int sig : {SIGTERM, SIGKILL}) {
    bool any = false;
    for (Process& p : procs_) {
      if (!p.done) {
        kill(p.pid, sig);
        any = true;
      }
    }
    if (!any) return;
    const double t0 = now_s();
    while (now_s() - t0 < grace_s) {
      reap();
      bool all = true;
      for (const Process& p : procs_) all = all && p.done;
      if (all) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
}

std::vector<Failure> Supervisor::failures(size_t sim, RunEnd end) const {
  std::vector<Failure> out;
  if (end == RunEnd::kInterrupted) return out;
  for (size_t i = 0; i < procs_.size(); ++i) {
    const Process& p = procs_[i];
    if (p.spec.role == ProcessRole::kViewer) continue;
    const bool ok = WIFEXITED(p.status) && WEXITSTATUS(p.status) == 0;
    const bool stopped_by_us = WIFSIGNALED(p.status) && WTERMSIG(p.status) == SIGTERM;
    if (ok || (stopped_by_us && i != sim)) continue;
    if (end == RunEnd::kAborted) {
      if (stopped_by_us) continue;
      // Stopped by us, the sim finishes its log and says it was interrupted.
      if (i == sim && WIFEXITED(p.status) && WEXITSTATUS(p.status) == 130) continue;
    }
    out.push_back({i, describe_status(p.status)});
  }
  return out;
}

std::vector<Failure> Supervisor::viewer_stops(RunEnd end) const {
  std::vector<Failure> out;
  if (end == RunEnd::kInterrupted) return out;
  for (size_t i = 0; i < procs_.size(); ++i) {
    const Process& p = procs_[i];
    if (p.spec.role != ProcessRole::kViewer) continue;
    const bool ok = WIFEXITED(p.status) && WEXITSTATUS(p.status) == 0;
    const bool stopped_by_us = WIFSIGNALED(p.status) && WTERMSIG(p.status) == SIGTERM;
    if (!ok && !stopped_by_us) out.push_back({i, describe_status(p.status)});
  }
  return out;
}

std::string Supervisor::describe_status(int st) {
  if (WIFEXITED(st)) return "exited with status " + std::to_string(WEXITSTATUS(st));
  if (WIFSIGNALED(st)) return std::string("was killed by signal ") + strsignal(WTERMSIG(st));
  return "stopped";
}

std::string Supervisor::tail_of(const std::string& path, int lines) {
  std::ifstream f(path);
  std::vector<std::string> all;
  for (std::string l; std::getline(f, l);) all.push_back(l);
  std::string out;
  const size_t n = static_cast<size_t>(lines);
  for (size_t i = all.size() > n ? all.size() - n : 0; i < all.size(); ++i) {
    out += "    " + all[i] + "\n";
  }
  return out;
}

}  // namespace shoal::launch
