// shoal-robot: one robot's processes on board, as the systemd unit shoal-robot@ID.service starts
// them: for a follower shoal-camera, shoal-vision and shoal-controller, for a leader
// shoal-controller alone, with the id, bus, scenario and cameras of /etc/shoal/robot-ID.yaml.
// Their output is ours (the journal). When one exits, the others are stopped and shoal-robot
// exits non-zero naming it, so that systemd restarts the robot's loop as a whole.
#include <unistd.h>

#include <cstdio>
#include <string>
#include <vector>

#include "app_util.h"
#include "shoal/launch/robot_config.h"
#include "shoal/launch/robot_processes.h"
#include "shoal/launch/supervisor.h"
#include "shoal/scenario.h"

namespace {

using namespace shoal::launch;

const char* kUsage =
    "usage: shoal-robot --config FILE [--robot ID]\n"
    "Runs one robot's loop on board: shoal-camera, shoal-vision and shoal-controller for a\n"
    "follower, shoal-controller for a leader, as FILE (/etc/shoal/robot-ID.yaml) says: its id,\n"
    "the bus, the scenario and the cameras (a follower without a camera: section takes its\n"
    "images from the bus, as from a simulator in the loop). --robot ID, when given (the unit's\n"
    "instance), must be the file's. Stops them all on SIGTERM; when one exits, stops the others\n"
    "and exits 1.\n";

ProcessSpec camera_process(const RobotConfig& c, const std::string& bin_dir) {
  ProcessSpec p("shoal-camera R" + std::to_string(c.robot), ProcessRole::kVision,
                {bin_dir + "/shoal-camera", "--robot", std::to_string(c.robot), "--left",
                 c.camera.left, "--right", c.camera.right, "--scenario", c.scenario,
                 "--robot-bus", shoal::robot_bus_name(c.robot_bus), "--lcm-url", c.lcm_url});
  if (c.camera.period_s > 0) p.argv.insert(p.argv.end(), {"--period", std::to_string(c.camera.period_s)});
  if (!c.camera.switch_cmd.empty()) p.argv.insert(p.argv.end(), {"--switch", c.camera.switch_cmd});
  return p;
}

int run(int argc, char** argv) {
  shoal::app::Flags f(argc, argv, {{"config", true}, {"robot", true}}, kUsage);
  if (!f.has("config")) throw shoal::app::UsageError("--config FILE is required");
  const RobotConfig c = load_robot_config(f.get("config"));
  if (f.has("robot") && f.get_int("robot", -1) != c.robot) {
    throw shoal::app::UsageError("--robot " + f.get("robot") + " but " + c.file + " is robot " +
                                 std::to_string(c.robot) + "'s");
  }
  const shoal::Scenario s = shoal::load_scenario_file(c.scenario);
  const shoal::RobotSpec* me = nullptr;
  for (const shoal::RobotSpec& r : s.robots) {
    if (r.id == c.robot) me = &r;
  }
  if (!me) {
    throw shoal::app::UsageError(c.file + ": robot " + std::to_string(c.robot) + " is not in " +
                                 c.scenario);
  }
  const bool follower = me->role == shoal::Role::kFollower;
  const bool cameras = follower && !c.camera.left.empty();
  if (follower && !cameras) {
    std::printf("shoal-robot: %s names no cameras: robot %d's images come from the bus (a "
                "simulator in the loop)\n", c.file.c_str(), c.robot);
  }

  RobotProcessConfig rc;
  rc.bin_dir = c.bin_dir.empty() ? shoal::app::executable_dir() : c.bin_dir;
  rc.scenario_path = c.scenario;
  rc.scenario_for_env = c.scenario;
  rc.url = c.lcm_url;
  rc.robot_bus = c.robot_bus;
  rc.seed = s.seed;
  std::vector<ProcessSpec> specs;
  if (cameras) specs.push_back(camera_process(c, rc.bin_dir));
  if (follower) specs.push_back(vision_process(rc, c.robot, ""));
  specs.push_back(controller_process(rc, c.robot, ""));

  shoal::app::install_stop_handlers();
  Supervisor sv;
  for (ProcessSpec& p : specs) {
    p.log_path.clear();  // the journal
    std::printf("shoal-robot: starting %s\n", p.name.c_str());
    sv.start(std::move(p));
  }
  std::fflush(stdout);
  for (;;) {
    sv.reap();
    for (const Process& p : sv.processes()) {
      if (!p.done) continue;
      std::printf("shoal-robot: %s %s; stopping robot %d's other processes\n", p.spec.name.c_str(),
                  Supervisor::describe_status(p.status).c_str(), c.robot);
      sv.stop_all(2.0);
      return 1;
    }
    if (shoal::app::stop_requested()) {
      std::printf("shoal-robot: stopping robot %d\n", c.robot);
      sv.stop_all(2.0);
      return 0;
    }
    usleep(100000);
  }
}

}  // namespace

int main(int argc, char** argv) {
  return shoal::app::run_main("shoal-robot", [&] { return run(argc, argv); });
}
