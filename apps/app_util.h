// Small helpers every executable shares: flag parsing and the error boundary of main().
#pragma once

#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "shoal/bus.h"
#include "shoal/overrides.h"

namespace shoal::app {

// What a flag takes: nothing (a switch), one value (the last given wins), or a value each time
// it is repeated (kept in order).
enum class Arg { kNone, kOne, kRepeated };

struct FlagSpec {
  FlagSpec(bool takes_value) : arg(takes_value ? Arg::kOne : Arg::kNone) {}  // NOLINT: implicit
  FlagSpec(Arg a) : arg(a) {}                                                 // NOLINT: implicit
  Arg arg;
};

// Long flags only: --name VALUE, --name=VALUE, or a bare --switch. Unknown flags are an error.
class Flags {
 public:
  // `spec`: flag name -> what it takes (true: one value). Throws UsageError on a bad command line.
  Flags(int argc, char** argv, const std::map<std::string, FlagSpec>& spec,
        const std::string& usage);
  bool has(const std::string& name) const { return values_.count(name) > 0; }
  std::string get(const std::string& name, const std::string& fallback = "") const;
  // Every value of a repeated flag, in command-line order (empty when not given).
  std::vector<std::string> get_all(const std::string& name) const;
  std::string require(const std::string& name) const;
  int get_int(const std::string& name, int fallback) const;
  double get_double(const std::string& name, double fallback) const;
  const std::vector<std::string>& positional() const { return positional_; }
  const std::string& usage() const { return usage_; }

 private:
  std::map<std::string, std::string> values_;
  std::map<std::string, std::vector<std::string>> repeated_;
  std::vector<std::string> positional_;
  std::string usage_;
};

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The overlay flags every process that loads a scenario takes, for a Flags spec.
inline constexpr const char* kSetFlag = "set";
inline constexpr const char* kProfileFlag = "profile";
// `--set PATH=VALUE` (repeated) and `--profile NAME|FILE` from the command line.
Overrides overrides_from(const Flags& f);
// The same as arguments, to pass on to a child process.
std::vector<std::string> override_args(const Overrides& o);

// The robot a robot-side program serves: `--robot ID`, required, a non-negative integer.
int robot_id_from(const Flags& f);
// `--robot-bus per-robot|shared` (default per-robot), which bus its inputs arrive on.
RobotBus robot_bus_from(const Flags& f);

// Runs body(); prints any exception as "PROGRAM: error: ..." and returns the exit code
// (2 for usage errors, 1 for other errors). Never lets an exception escape main.
int run_main(const char* program, const std::function<int()>& body);

// Directory of the running executable (build/bin), where the sibling programs are.
std::string executable_dir();

// Installs SIGINT/SIGTERM handlers that set the flag returned by stop_requested().
void install_stop_handlers();
bool stop_requested();

}  // namespace shoal::app
