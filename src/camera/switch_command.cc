#include "shoal/camera/switch_command.h"

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <time.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <chrono>
#include <cstring>

#include "shoal/camera/source.h"
#include "shoal/image_t.hpp"

extern char** environ;

namespace shoal::camera {

const char* side_name(Side s) { return s == Side::kLeft ? "left" : "right"; }

int camera_index(Side s) {
  return s == Side::kLeft ? image_t::CAMERA_LEFT : image_t::CAMERA_RIGHT;
}

SwitchCommand::SwitchCommand(std::string command, double timeout_s)
    : command_(std::move(command)), timeout_s_(timeout_s) {
  if (command_.empty()) throw CameraError("--switch needs a command");
  if (!(timeout_s_ > 0.0)) throw CameraError("the switch timeout must be positive");
}

void SwitchCommand::select(Side side) const {
  const std::string line = command_ + " " + side_name(side);
  const std::string what = "switch command '" + line + "'";
  // Its own process group, so that a timeout kills whatever the shell started too.
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);
  posix_spawnattr_setpgroup(&attr, 0);
  char sh[] = "/bin/sh", dash_c[] = "-c";
  std::string arg = line;
  char* argv[] = {sh, dash_c, arg.data(), nullptr};
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, "/bin/sh", nullptr, &attr, argv, environ);
  posix_spawnattr_destroy(&attr);
  if (rc != 0) throw CameraError(what + ": cannot start /bin/sh: " + std::strerror(rc));

  using Clock = std::chrono::steady_clock;
  const Clock::time_point deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(
                         std::chrono::duration<double>(timeout_s_));
  long sleep_ns = 100000;  // 0.1 ms, doubling to 5 ms: a quick switch costs little latency
  int status = 0;
  for (;;) {
    const pid_t r = ::waitpid(pid, &status, WNOHANG);
    if (r == pid) break;
    if (r < 0 && errno != EINTR) throw CameraError(what + ": waitpid: " + std::strerror(errno));
    if (Clock::now() >= deadline) {
      ::kill(-pid, SIGKILL);
      while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
      }
      char b[64];
      std::snprintf(b, sizeof b, " did not finish within %.1f s: killed", timeout_s_);
      throw CameraError(what + b);
    }
    const timespec ts{0, sleep_ns};
    ::nanosleep(&ts, nullptr);
    sleep_ns = std::min(sleep_ns * 2, 5000000L);
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return;
  if (WIFEXITED(status)) {
    throw CameraError(what + " failed: exit status " + std::to_string(WEXITSTATUS(status)));
  }
  throw CameraError(what + " failed: killed by signal " + std::to_string(WTERMSIG(status)));
}

}  // namespace shoal::camera
