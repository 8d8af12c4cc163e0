#include "app_util.h"

#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <stdexcept>

#include "shoal/bus.h"
#include "shoal/config.h"

namespace shoal::app {

Flags::Flags(int argc, char** argv, const std::map<std::string, FlagSpec>& spec,
             const std::string& usage)
    : usage_(usage) {
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "-h" || a == "--help") {
      values_["help"] = "";
      continue;
    }
    if (a.rfind("--", 0) != 0) {
      positional_.push_back(a);
      continue;
    }
    std::string name = a.substr(2), value;
    bool has_value = false;
    if (const auto eq = name.find('='); eq != std::string::npos) {
      value = name.substr(eq + 1);
      name = name.substr(0, eq);
      has_value = true;
    }
    const auto it = spec.find(name);
    if (it == spec.end()) throw UsageError("unknown flag --" + name + "\n" + usage_);
    const bool takes_value = it->second.arg != Arg::kNone;
    if (takes_value && !has_value) {
      if (i + 1 >= argc) throw UsageError("flag --" + name + " needs a value\n" + usage_);
      value = argv[++i];
    } else if (!takes_value && has_value) {
      throw UsageError("flag --" + name + " takes no value\n" + usage_);
    }
    values_[name] = value;
    if (it->second.arg == Arg::kRepeated) repeated_[name].push_back(value);
  }
}

std::string Flags::get(const std::string& name, const std::string& fallback) const {
  const auto it = values_.find(name);
  return it == values_.end() ? fallback : it->second;
}

std::vector<std::string> Flags::get_all(const std::string& name) const {
  const auto it = repeated_.find(name);
  return it == repeated_.end() ? std::vector<std::string>{} : it->second;
}

Overrides overrides_from(const Flags& f) {
  Overrides o;
  o.profile = f.get(kProfileFlag);
  if (f.has(kProfileFlag) && o.profile.empty()) throw UsageError("--profile needs a NAME or FILE");
  o.sets = f.get_all(kSetFlag);
  return o;
}

int robot_id_from(const Flags& f) {
  f.require("robot");
  const int id = f.get_int("robot", -1);
  if (id < 0) throw UsageError("--robot must be a non-negative id, got '" + f.get("robot") + "'");
  return id;
}

RobotBus robot_bus_from(const Flags& f) {
  try {
    return parse_robot_bus(f.get("robot-bus", "per-robot"));
  } catch (const BusError& e) {
    throw UsageError(std::string("--robot-bus: ") + e.what());
  }
}

std::vector<std::string> override_args(const Overrides& o) {
  std::vector<std::string> out;
  if (!o.profile.empty()) out.insert(out.end(), {"--profile", o.profile});
  for (const std::string& s : o.sets) out.insert(out.end(), {"--set", s});
  return out;
}

std::string Flags::require(const std::string& name) const {
  if (!has(name)) throw UsageError("missing required flag --" + name + "\n" + usage_);
  return get(name);
}

int Flags::get_int(const std::string& name, int fallback) const {
  if (!has(name)) return fallback;
  try {
    size_t used = 0;
    const int v = std::stoi(get(name), &used);
    if (used != get(name).size()) throw std::invalid_argument("trailing characters");
    return v;
  } catch (const std::exception&) {
    throw UsageError("flag --" + name + " expects an integer, got '" + get(name) + "'");
  }
}

double Flags::get_double(const std::string& name, double fallback) const {
  if (!has(name)) return fallback;
  try {
    size_t used = 0;
    const double v = std::stod(get(name), &used);
    if (used != get(name).size()) throw std::invalid_argument("trailing characters");
    return v;
  } catch (const std::exception&) {
    throw UsageError("flag --" + name + " expects a number, got '" + get(name) + "'");
  }
}

int run_main(const char* program, const std::function<int()>& body) {
  try {
    return body();
  } catch (const UsageError& e) {
    std::fprintf(stderr, "%s: %s\n", program, e.what());
    return 2;
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "%s: config error: %s\n", program, e.what());
    return 1;
  } catch (const BusError& e) {
    std::fprintf(stderr, "%s: bus error: %s\n", program, e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: error: %s\n", program, e.what());
    return 1;
  }
}

std::string executable_dir() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return ".";
  buf[n] = 0;
  const std::string p(buf);
  return p.substr(0, p.find_last_of('/'));
}

namespace {
volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }
}  // namespace

void install_stop_handlers() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
}

bool stop_requested() { return g_stop != 0; }

}  // namespace shoal::app
