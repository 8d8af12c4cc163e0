// CPU clocks (shoal/cpu.h): this process's, a child's while it runs and once it has exited.
#include "shoal/cpu.h"

#include <gtest/gtest.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <string>

namespace shoal {
namespace {

// Burns about `s` seconds of CPU time on this thread.
void burn(double s) {
  const double until = process_cpu_s() + s;
  volatile double x = 0.0;
  while (process_cpu_s() < until) {
    for (int i = 0; i < 10000; ++i) x = x + 1.0;
  }
}

TEST(Cpu, OwnClockCountsWorkNotSleep) {
  const double t0 = process_cpu_s();
  burn(0.05);
  const double t1 = process_cpu_s();
  EXPECT_GE(t1 - t0, 0.05);
  EXPECT_LT(t1 - t0, 0.5);
  timespec nap{0, 100 * 1000 * 1000};
  nanosleep(&nap, nullptr);
  EXPECT_LT(process_cpu_s() - t1, 0.02) << "100 ms asleep counted as CPU time";
}

TEST(Cpu, ReadsAnotherProcessAndItsExit) {
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    burn(0.2);
    pause();  // until killed
    _exit(0);
  }
  // Its clock while it runs: it grows to its 0.2 s of work and stays there.
  std::optional<double> seen;
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - t0 < std::chrono::seconds(20)) {
    seen = process_cpu_s(pid);
    ASSERT_TRUE(seen.has_value());
    if (*seen >= 0.2) break;
  }
  ASSERT_TRUE(seen.has_value());
  EXPECT_GE(*seen, 0.2);
  EXPECT_LT(*seen, 0.6);
  kill(pid, SIGKILL);
  int st = 0;
  rusage ru{};
  ASSERT_EQ(wait4(pid, &st, 0, &ru), pid);
  // What wait4 reports is the same clock, to its microseconds.
  EXPECT_NEAR(rusage_cpu_s(ru), *seen, 0.05);
  EXPECT_GE(rusage_cpu_s(ru), 0.2 - 1e-6);
  // Reaped: there is no clock left to read.
  EXPECT_FALSE(process_cpu_s(pid).has_value());
}

TEST(Cpu, TreeCountsWhatAShellStarted) {
  // A child that only waits for its own child, which works (as `sh -c CMD` runs CMD).
  int ready[2];
  ASSERT_EQ(pipe(ready), 0);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const pid_t worker = fork();
    if (worker == 0) {
      burn(0.2);
      (void)!write(ready[1], "w", 1);
      pause();
      _exit(0);
    }
    pause();  // until killed, its worker with it (below)
    _exit(0);
  }
  char c;
  ASSERT_EQ(read(ready[0], &c, 1), 1);
  const std::optional<double> own = process_cpu_s(pid), tree = process_tree_cpu_s(pid);
  ASSERT_TRUE(own.has_value());
  ASSERT_TRUE(tree.has_value());
  EXPECT_LT(*own, 0.1) << "the waiting parent did not work";
  EXPECT_GE(*tree, 0.2) << "its worker's CPU time is not in the tree's";
  // The worker is the child's only child: /proc/PID/task/PID/children names it.
  std::ifstream f("/proc/" + std::to_string(pid) + "/task/" + std::to_string(pid) + "/children");
  pid_t worker = 0;
  f >> worker;
  ASSERT_GT(worker, 0);
  kill(worker, SIGKILL);
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  close(ready[0]);
  close(ready[1]);
  EXPECT_FALSE(process_tree_cpu_s(pid).has_value());
}

TEST(Cpu, UsableCoresIsTheAffinityMask) {
  cpu_set_t set;
  CPU_ZERO(&set);
  ASSERT_EQ(sched_getaffinity(0, sizeof set, &set), 0);
  EXPECT_EQ(usable_cores(), CPU_COUNT(&set));
  EXPECT_GE(usable_cores(), 1);
  // One CPU only (the first allowed): one usable core.
  int first = 0;
  while (!CPU_ISSET(first, &set)) ++first;
  cpu_set_t one;
  CPU_ZERO(&one);
  CPU_SET(first, &one);
  ASSERT_EQ(sched_setaffinity(0, sizeof one, &one), 0);
  EXPECT_EQ(usable_cores(), 1);
  ASSERT_EQ(sched_setaffinity(0, sizeof set, &set), 0);
}

}  // namespace
}  // namespace shoal
