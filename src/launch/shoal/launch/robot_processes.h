// A robot's processes as a launcher starts them: shoal-vision and shoal-controller, or a
// command of one's own in their place (`sh -c CMD`, told where it runs by SHOAL_* variables).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "shoal/bus.h"
#include "shoal/launch/robot_binaries.h"
#include "shoal/launch/supervisor.h"
#include "shoal/scenario.h"

namespace shoal::launch {

struct RobotProcessConfig {
  std::string bin_dir;                     // this build's programs (and venv, python beside it)
  RobotBinaries robot_bin;                 // shoal-vision and shoal-controller; bin_dir's when
                                           // its dir is empty
  std::string scenario_path;               // as given: our processes apply the overrides
  std::vector<std::string> override_args;  // --profile and --set, passed on
  std::string scenario_for_env;            // SHOAL_SCENARIO: the overrides applied
  std::string url;                         // the main bus
  RobotBus robot_bus = RobotBus::kPerRobot;
  int64_t seed = 0;
  std::string proc_dir;                    // their logs go here
  Env python_env;                          // for commands of one's own (python_env())
};

// SHOAL_ROBOT_ID, SHOAL_LCM_URL, SHOAL_ROBOT_BUS_URL, SHOAL_CAMERA_BUS_URL, SHOAL_SCENARIO,
// SHOAL_ROBOT_BUS and SHOAL_SEED for robot `id`.
Env robot_env(const RobotProcessConfig& c, int id);
// The project's Python first for a command of one's own: build/venv's python3 on PATH and the
// package shoal (build/python) on PYTHONPATH, where they exist beside `bin_dir`.
Env python_env(const std::string& bin_dir);
// "controller R2 (CMD)": a process of one's own, by role, robot and command.
std::string own_process_name(const char* role, int id, const std::string& cmd);
// Robot `id`'s vision / controller: ours when `own_cmd` is empty.
ProcessSpec vision_process(const RobotProcessConfig& c, int id, const std::string& own_cmd);
ProcessSpec controller_process(const RobotProcessConfig& c, int id, const std::string& own_cmd);

// The scenario as the processes see it, --profile and --set applied, written to
// DIR/scenario.yaml with its robot model beside it (DIR/robot_model.yaml): what SHOAL_SCENARIO
// names for a process of one's own, which takes no overrides. Returns the path; throws
// std::runtime_error when it cannot be written.
std::string write_resolved_scenario(const Scenario& s, const std::string& dir);

// The values of --controller ID=CMD (or --vision, `followers_only`) as robot id -> command; `*`
// stands for every robot that has one, and an id beats it. Throws std::invalid_argument naming
// the flag and the value.
std::map<int, std::string> parse_replacements(const std::vector<std::string>& values,
                                              const std::string& flag, const Scenario& s,
                                              bool followers_only);

}  // namespace shoal::launch
