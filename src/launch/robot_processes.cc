#include "shoal/launch/robot_processes.h"

#include <unistd.h>

#include <yaml-cpp/yaml.h>

#include <cstdlib>
#include <fstream>
#include <stdexcept>

#include "shoal/config.h"

namespace shoal::launch {

Env robot_env(const RobotProcessConfig& c, int id) {
  return Env{{"SHOAL_ROBOT_ID", std::to_string(id)},
             {"SHOAL_LCM_URL", c.url},
             {"SHOAL_ROBOT_BUS_URL", robot_bus_url(c.url, id, c.robot_bus)},
             {"SHOAL_CAMERA_BUS_URL", camera_bus_url(c.url, id, c.robot_bus)},
             {"SHOAL_SCENARIO", c.scenario_for_env},
             {"SHOAL_ROBOT_BUS", robot_bus_name(c.robot_bus)},
             {"SHOAL_SEED", std::to_string(c.seed)}};
}

Env python_env(const std::string& bin_dir) {
  Env env;
  const std::string venv_bin = bin_dir + "/../venv/bin", py_path = bin_dir + "/../python";
  if (access((venv_bin + "/python3").c_str(), X_OK) == 0) {
    const char* path = std::getenv("PATH");
    env.emplace_back("PATH", venv_bin + (path ? std::string(":") + path : ""));
  }
  if (access(py_path.c_str(), R_OK) == 0) {
    const char* pp = std::getenv("PYTHONPATH");
    env.emplace_back("PYTHONPATH", py_path + (pp && *pp ? std::string(":") + pp : ""));
  }
  return env;
}

std::string own_process_name(const char* role, int id, const std::string& cmd) {
  return std::string(role) + " R" + std::to_string(id) + " (" + cmd + ")";
}

namespace {

// A command of one's own in robot `id`'s place.
ProcessSpec own_process(const RobotProcessConfig& c, ProcessRole role, const char* what, int id,
                        const std::string& cmd) {
  ProcessSpec p;
  p.name = own_process_name(what, id, cmd);
  p.role = role;
  p.argv = {"/bin/sh", "-c", cmd};
  p.env = robot_env(c, id);
  p.env.insert(p.env.end(), c.python_env.begin(), c.python_env.end());
  p.log_path = c.proc_dir + "/" + what + "_R" + std::to_string(id) + ".log";
  return p;
}

// The robot-side program's command line: from robot_bin (emulated where it must be), else bin_dir.
std::vector<std::string> robot_command(const RobotProcessConfig& c, const std::string& program,
                                       std::vector<std::string> args) {
  std::vector<std::string> argv = c.robot_bin.dir.empty()
                                      ? std::vector<std::string>{c.bin_dir + "/" + program}
                                      : c.robot_bin.command(program);
  argv.insert(argv.end(), args.begin(), args.end());
  return argv;
}

ProcessSpec ours(const RobotProcessConfig& c, ProcessRole role, const std::string& program, int id,
                 std::vector<std::string> args) {
  ProcessSpec p;
  std::vector<std::string> argv = robot_command(c, program, std::move(args));
  p.name = program + " R" + std::to_string(id);
  p.role = role;
  argv.insert(argv.end(), c.override_args.begin(), c.override_args.end());
  p.argv = std::move(argv);
  p.env = robot_env(c, id);
  p.log_path = c.proc_dir + "/" + program + "_R" + std::to_string(id) + ".log";
  return p;
}

}  // namespace

ProcessSpec vision_process(const RobotProcessConfig& c, int id, const std::string& own_cmd) {
  if (!own_cmd.empty()) return own_process(c, ProcessRole::kVision, "vision", id, own_cmd);
  return ours(c, ProcessRole::kVision, "shoal-vision", id,
              {"--robot", std::to_string(id), "--config",
               c.scenario_path, "--lcm-url", c.url, "--robot-bus", robot_bus_name(c.robot_bus)});
}

ProcessSpec controller_process(const RobotProcessConfig& c, int id, const std::string& own_cmd) {
  if (!own_cmd.empty()) return own_process(c, ProcessRole::kController, "controller", id, own_cmd);
  return ours(c, ProcessRole::kController, "shoal-controller", id,
              {"--robot", std::to_string(id), "--scenario",
               c.scenario_path, "--lcm-url", c.url, "--robot-bus", robot_bus_name(c.robot_bus),
               "--seed", std::to_string(c.seed)});
}

std::string write_resolved_scenario(const Scenario& s, const std::string& dir) {
  const std::string model = dir + "/robot_model.yaml";
  const std::string path = dir + "/scenario.yaml";
  YAML::Node root = YAML::Load(s.text);
  root["robot_model"] = "robot_model.yaml";
  std::ofstream(model) << s.robot_model_text;
  std::ofstream out(path);
  out << "# " << s.file << " with the run's --profile and --set applied (written by shoal-run)\n"
      << emit_yaml(root) << "\n";
  if (!out) throw std::runtime_error("cannot write " + path);
  return path;
}

std::map<int, std::string> parse_replacements(const std::vector<std::string>& values,
                                              const std::string& flag, const Scenario& s,
                                              bool followers_only) {
  std::map<int, std::string> out;
  std::string every;
  for (const std::string& v : values) {
    const size_t eq = v.find('=');
    const std::string id = eq == std::string::npos ? "" : v.substr(0, eq);
    const std::string cmd = eq == std::string::npos ? "" : v.substr(eq + 1);
    if (id.empty() || cmd.find_first_not_of(" \t") == std::string::npos) {
      throw std::invalid_argument("--" + flag + " takes ID=CMD (a robot id or *, then the " +
                                  "command), not '" + v + "'");
    }
    if (id == "*") {
      every = cmd;
      continue;
    }
    char* end = nullptr;
    const long n = std::strtol(id.c_str(), &end, 10);
    if (*end != '\0' || n < 0 || n >= static_cast<long>(s.robots.size())) {
      throw std::invalid_argument("--" + flag + " " + v + ": " + s.file + " has robots 0 to " +
                                  std::to_string(s.robots.size() - 1));
    }
    if (followers_only && s.robots[static_cast<size_t>(n)].role != Role::kFollower) {
      throw std::invalid_argument("--" + flag + " " + v + ": robot " + id +
                                  " is a leader, which has no vision");
    }
    out[static_cast<int>(n)] = cmd;
  }
  if (!every.empty()) {
    for (const RobotSpec& r : s.robots) {
      if (!followers_only || r.role == Role::kFollower) out.emplace(r.id, every);
    }
  }
  return out;
}

}  // namespace shoal::launch
