// shoal-log: what to do with a run's log: metrics, CSV, the paper's figures, replay, compare.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#include "app_util.h"
#include "shoal/analysis/logfile.h"
#include "shoal/analysis/metrics.h"
#include "shoal/analysis/tools.h"
#include "shoal/scenario.h"

namespace {

const char* kUsage =
    "usage: shoal-log metrics LOG [--json] [--from S] [--threshold M] [--converge-by S]\n"
    "                             [--scenario FILE]\n"
    "       shoal-log csv LOG [-o DIR]            (--out DIR; default LOG.csv/)\n"
    "       shoal-log plot LOG [LOG ...] --out FILE.png [--from S]\n"
    "       shoal-log replay LOG [--scenario FILE]\n"
    "       shoal-log compare LOG_A LOG_B [--channels REGEX]  (fails when REGEX, or any\n"
    "                             alternative of it, matches no channel of either log)\n";

using shoal::analysis::LogContents;

// Reads a log; a cut-short log is reported (with the offset) and what came before is used.
LogContents load(const std::string& path, bool* cut) {
  LogContents log = shoal::analysis::read_log(path);
  if (!log.complete()) {
    std::fprintf(stderr, "shoal-log: %s: %s at byte offset %llu; using the %zu events before it\n",
                 path.c_str(), log.error.c_str(), static_cast<unsigned long long>(log.error_offset),
                 log.events.size());
    if (cut) *cut = true;
  }
  return log;
}

shoal::Scenario scenario_for(const LogContents& log, const shoal::app::Flags& f) {
  if (f.has("scenario")) return shoal::load_scenario_file(f.get("scenario"));
  return shoal::analysis::scenario_from_log(log);
}

int run(int argc, char** argv) {
  // Accept -o as the short form of --out.
  std::vector<char*> args(argv, argv + argc);
  std::string out_flag = "--out";
  for (char*& a : args) {
    if (std::string(a) == "-o") a = out_flag.data();
  }
  const shoal::app::Flags f(static_cast<int>(args.size()), args.data(),
                            {{"json", false}, {"from", true}, {"threshold", true},
                             {"converge-by", true},
                             {"scenario", true}, {"out", true}, {"channels", true}},
                            kUsage);
  const auto& pos = f.positional();
  if (f.has("help")) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  if (pos.size() < 2) throw shoal::app::UsageError(kUsage);
  const std::string cmd = pos[0];
  bool cut = false;

  if (cmd == "metrics") {
    const LogContents log = load(pos[1], &cut);
    shoal::analysis::MetricsOptions opt;
    opt.from_s = f.get_double("from", -1.0);
    opt.converge_threshold_m = f.get_double("threshold", opt.converge_threshold_m);
    opt.converge_by_s = f.get_double("converge-by", -1.0);
    const auto m = shoal::analysis::compute_metrics(log, scenario_for(log, f), opt);
    std::fputs((f.has("json") ? shoal::analysis::metrics_json(m) : shoal::analysis::metrics_text(m)).c_str(),
               stdout);
    return cut ? 3 : 0;
  }
  if (cmd == "csv") {
    const LogContents log = load(pos[1], &cut);
    const std::string dir = f.get("out", pos[1] + ".csv");
    const size_t rows = shoal::analysis::export_csv(log, dir);
    std::printf("shoal-log: wrote %zu rows to %s/{truth,fins,depth,estimates}.csv\n", rows, dir.c_str());
    return cut ? 3 : 0;
  }
  if (cmd == "replay") {
    const LogContents log = load(pos[1], &cut);
    const auto r = shoal::analysis::replay_log(log, scenario_for(log, f));
    if (r.identical) {
      std::printf("shoal-log replay: identical: %zu leader estimates and %zu fin commands "
                  "reproduced bit for bit\n", r.estimates_compared, r.commands_compared);
      return cut ? 3 : 0;
    }
    std::printf("shoal-log replay: DIFFERENT: %s\n", r.first_difference.c_str());
    return 1;
  }
  if (cmd == "compare") {
    if (pos.size() < 3) throw shoal::app::UsageError(kUsage);
    const LogContents a = load(pos[1], &cut), b = load(pos[2], &cut);
    shoal::analysis::CompareResult r;
    try {
      r = shoal::analysis::compare_logs(a, b, f.get("channels", ".*"));
    } catch (const std::invalid_argument& e) {
      throw shoal::app::UsageError(std::string("--channels: ") + e.what());
    }
    if (r.identical) {
      std::printf("shoal-log compare: identical (%zu messages compared on %zu channel%s, "
                  "wall-clock fields ignored)\n", r.messages_compared, r.channels.size(),
                  r.channels.size() == 1 ? "" : "s");
      for (const auto& [channel, n] : r.channels) {
        std::printf("  %s: %zu message%s\n", channel.c_str(), n, n == 1 ? "" : "s");
      }
      return cut ? 3 : 0;
    }
    if (!r.unmatched.empty()) {
      std::printf("shoal-log compare: NOTHING COMPARED for '%s': %s\n", r.unmatched.c_str(),
                  r.first_difference.c_str());
      return 1;
    }
    std::printf("shoal-log compare: DIFFERENT: %s\n", r.first_difference.c_str());
    return 1;
  }
  if (cmd == "plot") {
    if (!f.has("out")) throw shoal::app::UsageError("plot needs --out FILE.png\n" + std::string(kUsage));
    // Export each log to CSV with its metrics (slots, names), then draw with matplotlib.
    // Debian's python3 is the one install-deps.sh gives matplotlib; prefer it over another
    // python3 earlier on PATH.
    const std::string python = access("/usr/bin/python3", X_OK) == 0 ? "/usr/bin/python3" : "python3";
    std::vector<std::string> py = {python, shoal::app::executable_dir() + "/../share/shoal/shoal_plot.py", "--out",
                                   f.get("out")};
    if (f.has("from")) py.insert(py.end(), {"--from", f.get("from")});
    char tmpl[] = "/tmp/shoal-plot-XXXXXX";
    const char* tmp = mkdtemp(tmpl);
    if (!tmp) throw std::runtime_error("cannot create a temporary directory");
    for (size_t i = 1; i < pos.size(); ++i) {
      const LogContents log = load(pos[i], &cut);
      const std::string dir = std::string(tmp) + "/run" + std::to_string(i);
      shoal::analysis::export_csv(log, dir);
      shoal::analysis::MetricsOptions opt;
      opt.from_s = f.get_double("from", -1.0);
      const auto m = shoal::analysis::compute_metrics(log, scenario_for(log, f), opt);
      FILE* j = std::fopen((dir + "/metrics.json").c_str(), "w");
      if (!j) throw std::runtime_error("cannot write " + dir + "/metrics.json");
      std::fputs(shoal::analysis::metrics_json(m).c_str(), j);
      std::fclose(j);
      py.push_back(dir);
    }
    std::vector<char*> pargv;
    for (auto& s : py) pargv.push_back(s.data());
    pargv.push_back(nullptr);
    const pid_t pid = fork();
    if (pid == 0) {
      execvp(pargv[0], pargv.data());
      _exit(127);
    }
    int st = 0;
    waitpid(pid, &st, 0);
    const std::string rm = std::string("rm -rf ") + tmp;
    if (std::system(rm.c_str()) != 0) std::fprintf(stderr, "shoal-log: could not remove %s\n", tmp);
    if (!WIFEXITED(st) || WEXITSTATUS(st) != 0) {
      throw std::runtime_error("the plotting script failed (python3 with matplotlib is needed: "
                               "scripts/install-deps.sh installs it)");
    }
    std::printf("shoal-log: wrote %s\n", f.get("out").c_str());
    return 0;
  }
  throw shoal::app::UsageError("unknown command '" + cmd + "'\n" + kUsage);
}

}  // namespace

int main(int argc, char** argv) {
  return shoal::app::run_main("shoal-log", [&] { return run(argc, argv); });
}
