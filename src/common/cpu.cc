#include "shoal/cpu.h"

#include <dirent.h>
#include <sched.h>
#include <sys/resource.h>
#include <time.h>
#include <unistd.h>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace shoal {
namespace {

double seconds(const timespec& ts) {
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

}  // namespace

double process_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return seconds(ts);
}

std::optional<double> process_cpu_s(pid_t pid) {
  clockid_t clock;
  timespec ts{};
  if (clock_getcpuclockid(pid, &clock) != 0 || clock_gettime(clock, &ts) != 0) return std::nullopt;
  return seconds(ts);
}

namespace {

// The CPU time of the children `pid` has reaped (cutime + cstime of /proc/PID/stat), s.
double reaped_children_cpu_s(pid_t pid) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/stat");
  std::string stat((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  const size_t paren = stat.rfind(')');  // the command name may hold anything
  if (paren == std::string::npos) return 0.0;
  std::istringstream in(stat.substr(paren + 1));
  std::string field;
  double cutime = 0.0, cstime = 0.0;
  // After the name: state (field 3) ... cutime (16), cstime (17).
  for (int i = 3; i <= 17 && in >> field; ++i) {
    if (i == 16) cutime = std::stod(field);
    if (i == 17) cstime = std::stod(field);
  }
  return (cutime + cstime) / static_cast<double>(sysconf(_SC_CLK_TCK));
}

// The processes `pid`'s threads have started and not yet reaped.
std::vector<pid_t> children_of(pid_t pid) {
  std::vector<pid_t> out;
  const std::string tasks = "/proc/" + std::to_string(pid) + "/task";
  DIR* d = opendir(tasks.c_str());
  if (!d) return out;
  while (const dirent* e = readdir(d)) {
    if (e->d_name[0] == '.') continue;
    std::ifstream f(tasks + "/" + e->d_name + "/children");
    for (pid_t c; f >> c;) out.push_back(c);
  }
  closedir(d);
  return out;
}

}  // namespace

std::optional<double> process_tree_cpu_s(pid_t pid) {
  const std::optional<double> own = process_cpu_s(pid);
  if (!own) return std::nullopt;
  double total = *own + reaped_children_cpu_s(pid);
  for (pid_t c : children_of(pid)) total += process_tree_cpu_s(c).value_or(0.0);
  return total;
}

double rusage_cpu_s(const ::rusage& ru) {
  auto s = [](const timeval& tv) {
    return static_cast<double>(tv.tv_sec) + static_cast<double>(tv.tv_usec) * 1e-6;
  };
  return s(ru.ru_utime) + s(ru.ru_stime);
}

int usable_cores() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) != 0) return 1;
  return CPU_COUNT(&set);
}

}  // namespace shoal
