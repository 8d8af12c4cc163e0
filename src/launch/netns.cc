#include "shoal/launch/netns.h"

#include <fcntl.h>
#include <sched.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <string>
#include <vector>

namespace shoal::launch {
namespace {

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

// Runs a command with its output discarded; its exit status (1 if it could not run).
int run_quiet(const std::vector<std::string>& args) {
  const pid_t pid = fork();
  if (pid < 0) return 1;
  if (pid == 0) {
    const int fd = open("/dev/null", O_WRONLY);
    if (fd >= 0) {
      dup2(fd, 1);
      dup2(fd, 2);
    }
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  int st = 0;
  waitpid(pid, &st, 0);
  return WIFEXITED(st) ? WEXITSTATUS(st) : 1;
}

}  // namespace

std::string isolate_network() {
  const std::string ip = find_ip();
  if (ip.empty()) return "";
  const uid_t uid = getuid();
  const gid_t gid = getgid();
  std::string how = "a private network namespace";
  if (unshare(CLONE_NEWNET) != 0) {
    // Unprivileged: a user namespace that maps us to root, then the network namespace.
    if (unshare(CLONE_NEWUSER | CLONE_NEWNET) != 0) return "";
    write_file("/proc/self/setgroups", "deny");
    if (!write_file("/proc/self/uid_map", "0 " + std::to_string(uid) + " 1\n") ||
        !write_file("/proc/self/gid_map", "0 " + std::to_string(gid) + " 1\n")) {
      return "";
    }
    how = "a private user and network namespace";
  }
  if (run_quiet({ip, "link", "set", "lo", "up"}) != 0) return "";
  if (run_quiet({ip, "route", "add", "224.0.0.0/4", "dev", "lo"}) != 0) return "";
  setenv(kInNetnsVar, "1", 1);
  return how;
}

}  // namespace shoal::launch
