// The processes of one run, started and watched: spawning (output to a log file, an environment
// of their own, a descriptor they keep), reaping, the CPU time each robot-side process spends in
// the sim's loop, stopping them all, and why each one failed. shoal-run is a shell over it.
#pragma once

#include <sys/types.h>

#include <cstddef>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "shoal/launch/loop_channel.h"

namespace shoal::launch {

using Env = std::vector<std::pair<std::string, std::string>>;

// What a process is to the run: the sim is waited for; a robot-side process (vision,
// controller) that exits with an error stops the run and its CPU time is counted; the viewer only
// listens: the run neither waits for it nor fails with it.
enum class ProcessRole { kSim, kVision, kController, kViewer };

struct ProcessSpec {
  ProcessSpec() = default;
  ProcessSpec(std::string n, ProcessRole r, std::vector<std::string> args)
      : name(std::move(n)), role(r), argv(std::move(args)) {}

  std::string name;             // as messages name it: "shoal-vision R1", "controller R2 (CMD)"
  ProcessRole role = ProcessRole::kController;
  std::vector<std::string> argv;  // argv[0] a path (no PATH search)
  Env env;                      // set on top of ours
  std::string log_path;         // its stdout and stderr; "" = ours
  int keep_fd = -1;             // a descriptor it inherits (ours are close-on-exec)
};

struct Process {
  ProcessSpec spec;
  pid_t pid = -1;
  bool done = false;
  int status = 0;  // waitpid's
  // Its CPU time (s, with its children) when the sim's loop started and ended (< 0: not read),
  // and at its exit with the children it reaped: the loop's end is its exit when it left first.
  double cpu_at_loop_start = -1.0, cpu_at_loop_end = -1.0, cpu_at_exit = 0.0;
  bool robot_side() const {
    return spec.role == ProcessRole::kVision || spec.role == ProcessRole::kController;
  }
};

// How the run ended, as the supervisor saw it.
enum class RunEnd {
  kFinished,     // the sim exited by itself
  kInterrupted,  // a stop was asked for (Ctrl-C, SIGTERM)
  kAborted,      // a robot-side process exited with an error: it cannot rejoin
};

// One process that failed, and how.
struct Failure {
  size_t index;
  std::string what;  // "exited with status 1", "was killed by signal Killed"
};

// Where the robot-side processes' CPU time in the loop went.
struct LoopCpu {
  double vision_s = 0.0, controller_s = 0.0;
  int visions = 0, controllers = 0, unmeasured = 0;
  std::vector<std::pair<size_t, double>> per_process;  // index, CPU s
};

class Supervisor {
 public:
  Supervisor() = default;
  Supervisor(const Supervisor&) = delete;
  Supervisor& operator=(const Supervisor&) = delete;
  ~Supervisor();  // stops whatever still runs (SIGTERM, then SIGKILL)

  // Starts a process; returns its index. Throws std::runtime_error if fork fails (a program
  // that cannot be executed exits with status 127 and a message in its log).
  size_t start(ProcessSpec spec);
  const std::vector<Process>& processes() const { return procs_; }
  const Process& at(size_t i) const { return procs_[i]; }

  // Collects the processes that have exited (never blocks).
  void reap();
  bool robots_gone() const;  // every robot-side process has exited
  // Reads the robot-side processes' CPU clocks at the loop's start or end.
  void read_loop_cpu(LoopNotice edge);
  LoopCpu loop_cpu() const;
  // Where the loop's CPU time went, as one line: the sim's own (`sim_cpu_s`, from its report)
  // and the robot-side processes' from the loop's start to its end (or their exit, if they left
  // first), with the processes they started. Writes a line per process to the TSV file `tsv`.
  std::string cpu_report(double sim_cpu_s, double loop_wall_s, const std::string& tsv) const;

  // Watches the run until process `sim` exits, a stop is asked for, or a robot-side process exits
  // with an error. With a loop channel it answers the sim's loop notices (reading the CPU clocks
  // first) and says `gone` once, after the loop's end, when every robot-side process has exited.
  // `on_abort` is told which process made the run stop.
  RunEnd watch(size_t sim, LoopChannel* loop, const std::function<bool()>& stop_requested,
               const std::function<void(const Process&)>& on_abort);
  bool loop_started() const { return loop_started_; }
  bool loop_ended() const { return loop_ended_; }
  // Waits for process i to exit; its waitpid status.
  int wait(size_t i);
  // Waits up to timeout_s for every process but the viewers to exit by itself.
  void wait_for_exit(double timeout_s);
  // SIGTERM, then after grace_s SIGKILL, to every process still running.
  void stop_all(double grace_s);

  // The processes that failed, given how the run ended: the sim and robot-side processes that
  // did not exit with status 0, except what we stopped ourselves (SIGTERM after the run, or the
  // sim's status 130 when we aborted). After an interrupt nothing counts as failed. Viewers are
  // never failures: viewer_stops() names those that stopped by themselves (not after an
  // interrupt).
  std::vector<Failure> failures(size_t sim, RunEnd end) const;
  std::vector<Failure> viewer_stops(RunEnd end) const;

  static std::string describe_status(int status);
  // The last `lines` lines of a file, each indented by four spaces.
  static std::string tail_of(const std::string& path, int lines);

 private:
  void on_notice(LoopNotice n, LoopChannel* loop);

  std::vector<Process> procs_;
  bool loop_started_ = false, loop_ended_ = false, gone_said_ = false;
};

}  // namespace shoal::launch
