// The supervisor on real processes (sh -c ...): how a run ends, who failed and how, the loop
// notices and the CPU clocks they make it read.
#include <gtest/gtest.h>

#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <thread>

#include "shoal/launch/loop_channel.h"
#include "shoal/launch/supervisor.h"

namespace shoal::launch {
namespace {

ProcessSpec sh(const std::string& name, ProcessRole role, const std::string& script) {
  return ProcessSpec(name, role, {"/bin/sh", "-c", script});
}

bool never() { return false; }

TEST(Supervisor, ARunWhoseProcessesAllExitCleanlyHasNoFailures) {
  Supervisor sv;
  sv.start(sh("controller R0", ProcessRole::kController, "exit 0"));
  const size_t sim = sv.start(sh("shoal-sim", ProcessRole::kSim, "sleep 0.2"));
  EXPECT_EQ(sv.watch(sim, nullptr, never, nullptr), RunEnd::kFinished);
  sv.wait_for_exit(2.0);
  EXPECT_TRUE(sv.robots_gone());
  EXPECT_TRUE(sv.failures(sim, RunEnd::kFinished).empty());
}

TEST(Supervisor, ARobotProcessThatExitsWithAnErrorAbortsTheRunAndIsNamed) {
  Supervisor sv;
  const size_t bad = sv.start(sh("shoal-vision R1", ProcessRole::kVision, "exit 3"));
  const size_t sim = sv.start(sh("shoal-sim", ProcessRole::kSim, "exec sleep 30"));
  std::string told;
  const RunEnd end = sv.watch(sim, nullptr, never, [&](const Process& p) { told = p.spec.name; });
  EXPECT_EQ(end, RunEnd::kAborted);
  EXPECT_EQ(told, "shoal-vision R1");
  sv.stop_all(2.0);
  const auto f = sv.failures(sim, end);
  ASSERT_EQ(f.size(), 1u);  // the sim, stopped by us, is not a failure
  EXPECT_EQ(f[0].index, bad);
  EXPECT_EQ(f[0].what, "exited with status 3");
}

TEST(Supervisor, AKilledProcessIsAFailureButOneWeStoppedIsNot) {
  Supervisor sv;
  const size_t killed = sv.start(sh("controller R0", ProcessRole::kController, "kill -9 $$"));
  const size_t lingering = sv.start(sh("controller R1", ProcessRole::kController, "exec sleep 30"));
  const size_t sim = sv.start(sh("shoal-sim", ProcessRole::kSim, "sleep 0.3"));
  EXPECT_EQ(sv.watch(sim, nullptr, never, nullptr), RunEnd::kFinished);
  sv.stop_all(2.0);
  EXPECT_TRUE(WIFSIGNALED(sv.at(lingering).status));
  const auto f = sv.failures(sim, RunEnd::kFinished);
  ASSERT_EQ(f.size(), 1u);
  EXPECT_EQ(f[0].index, killed);
  EXPECT_EQ(f[0].what.rfind("was killed by signal", 0), 0u);
}

TEST(Supervisor, AfterAnInterruptNothingCountsAsFailed) {
  Supervisor sv;
  const size_t sim = sv.start(sh("shoal-sim", ProcessRole::kSim, "exec sleep 30"));
  sv.start(sh("controller R0", ProcessRole::kController, "exec sleep 30"));
  EXPECT_EQ(sv.watch(sim, nullptr, [] { return true; }, nullptr), RunEnd::kInterrupted);
  sv.stop_all(2.0);
  EXPECT_TRUE(sv.failures(sim, RunEnd::kInterrupted).empty());
}

TEST(Supervisor, AViewerNeverFailsTheRunButItsStopIsReported) {
  Supervisor sv;
  const size_t viewer = sv.start(sh("shoal-view", ProcessRole::kViewer, "exit 4"));
  const size_t sim = sv.start(sh("shoal-sim", ProcessRole::kSim, "sleep 0.2"));
  EXPECT_EQ(sv.watch(sim, nullptr, never, nullptr), RunEnd::kFinished);
  EXPECT_TRUE(sv.failures(sim, RunEnd::kFinished).empty());
  const auto v = sv.viewer_stops(RunEnd::kFinished);
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0].index, viewer);
}

TEST(Supervisor, ProcessesGetTheirEnvironmentAndLog) {
  char dir[] = "/tmp/shoal-supervisor-XXXXXX";
  ASSERT_NE(mkdtemp(dir), nullptr);
  ProcessSpec p = sh("controller R0", ProcessRole::kController, "echo id=$SHOAL_ROBOT_ID");
  p.env = {{"SHOAL_ROBOT_ID", "7"}};
  p.log_path = std::string(dir) + "/c.log";
  Supervisor sv;
  sv.wait(sv.start(p));
  EXPECT_EQ(Supervisor::tail_of(p.log_path, 5), "    id=7\n");
}

// The sim's side of the loop notices, in a thread: each notice waits for the answer.
TEST(Supervisor, AnswersTheLoopNoticesAfterReadingTheRobotsClocksAndSaysGone) {
  int fds[2];
  ASSERT_EQ(socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, fds), 0);
  LoopChannel launcher(fds[0]);
  Supervisor sv;
  // A controller that burns some CPU during the loop, then leaves.
  const size_t ctrl = sv.start(sh("controller R0", ProcessRole::kController,
                                  "sleep 0.2; i=0; while [ $i -lt 20000 ]; do i=$((i+1)); done"));
  const size_t sim = sv.start(sh("shoal-sim", ProcessRole::kSim, "exec sleep 3"));
  bool start_ok = false, end_ok = false, gone = false;
  std::thread sim_side([&] {
    LoopChannel s(fds[1]);
    start_ok = s.say(LoopNotice::kStart) && s.wait_for(LoopNotice::kOk, 2000);
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    end_ok = s.say(LoopNotice::kEnd) && s.wait_for(LoopNotice::kOk, 2000);
    gone = s.wait_for(LoopNotice::kGone, 5000);
  });
  // The sim "exits" after 3 s; by then the controller has gone and `gone` has been said.
  EXPECT_EQ(sv.watch(sim, &launcher, never, nullptr), RunEnd::kFinished);
  sim_side.join();
  EXPECT_TRUE(start_ok);
  EXPECT_TRUE(end_ok);
  EXPECT_TRUE(gone);
  EXPECT_TRUE(sv.loop_started());
  EXPECT_TRUE(sv.loop_ended());
  const Process& c = sv.at(ctrl);
  EXPECT_GE(c.cpu_at_loop_start, 0.0);
  const LoopCpu cpu = sv.loop_cpu();
  ASSERT_EQ(cpu.controllers, 1);
  EXPECT_GT(cpu.controller_s, 0.0);  // the loop after the start notice is counted
  EXPECT_EQ(cpu.unmeasured, 0);
}

TEST(LoopChannel, NoticesAreLinesAndOthersAreSkipped) {
  int fds[2];
  ASSERT_EQ(socketpair(AF_UNIX, SOCK_STREAM, 0, fds), 0);
  LoopChannel a(fds[0]);
  ASSERT_EQ(write(fds[1], "hello\nend\nok\n", 13), 13);
  EXPECT_TRUE(a.wait_for(LoopNotice::kOk, 100));  // taken out of order
  const auto n = a.next(100);
  ASSERT_TRUE(n.has_value());
  EXPECT_EQ(*n, LoopNotice::kEnd);
  EXPECT_FALSE(a.next(10).has_value());
  close(fds[1]);
  EXPECT_FALSE(a.wait_for(LoopNotice::kGone, 100));
  EXPECT_TRUE(a.closed());
}

}  // namespace
}  // namespace shoal::launch
