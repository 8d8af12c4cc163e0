// shoal-vision: one robot's vision process, a shell over shoal::vision::VisionNode (see
// shoal/vision/node.h for what it reads, pairs and publishes).
//
// --config FILE is either a scenario file (its `vision:` block and robot model are used; the
// robot id must exist in it) or a YAML file whose only key is a `vision:` mapping. Without it the
// built-in defaults apply. The robot model: --robot-model FILE, else the scenario's, else
// config/bluebot.yaml next to the build or install tree, else the built-in defaults.
//
// Frames arrive as image_t messages (CAM_LEFT, CAM_RIGHT, paired by tick) or, from a sim on this
// host run with --image-transport shm, in shared memory (CAMS_SHM: both frames, read in place);
// it takes either without being told. It listens only on the robot's camera bus (RobotBus in
// shoal/bus.h): by default the robot's own (--robot-bus per-robot), or the main bus (--robot-bus
// shared: a real robot, or lcm-logplayer). It publishes its estimates and announcements on the
// main bus, the estimates on the robot's bus too (for its controller), and each image cycle's
// blob record (SHOAL_R<id>_BLOBS) on the main bus, for viewers.
#include <cstdio>
#include <stdexcept>
#include <string>

#include "app_util.h"
#include "shoal/bus_transport.h"
#include "shoal/vision/node.h"

namespace {

constexpr const char* kUsage =
    "usage: shoal-vision --robot ID [--config FILE] [--robot-model FILE] [--lcm-url URL]\n"
    "                    [--robot-bus per-robot|shared] [--profile NAME|FILE] [--set PATH=VALUE ...]\n"
    "  --config FILE       a scenario file, or a YAML file with a `vision:` mapping\n"
    "  --robot-model FILE  robot model YAML (default: config/bluebot.yaml)\n"
    "  --robot-bus B       per-robot (default: images arrive on the main bus's port + 200 + ID\n"
    "                      and estimates also go to port + 100 + ID, as the simulator expects)\n"
    "                      or shared (everything on the main bus: a real robot, lcm-logplayer)\n"
    "  --profile, --set    overlay the scenario given with --config, as for shoal-sim";

int run(int argc, char** argv) {
  using namespace shoal;
  const app::Flags flags(argc, argv,
                         {{"robot", true}, {"config", true}, {"robot-model", true},
                          {"lcm-url", true}, {"robot-bus", true},
                          {app::kSetFlag, app::Arg::kRepeated}, {app::kProfileFlag, true}},
                         kUsage);
  if (flags.has("help")) {
    std::puts(kUsage);
    return 0;
  }
  const int robot_id = app::robot_id_from(flags);

  vision::VisionNodeConfig config;
  std::string note;
  try {
    config = vision::load_vision_node_config(flags.get("config"), flags.get("robot-model"),
                                             app::overrides_from(flags), robot_id,
                                             app::executable_dir(), &note);
  } catch (const std::invalid_argument& e) {
    throw app::UsageError(e.what());
  }
  if (!note.empty()) std::fprintf(stderr, "shoal-vision: %s\n", note.c_str());

  const std::string url = Bus::resolve_url(flags.get("lcm-url"));
  const RobotBus mode = app::robot_bus_from(flags);
  vision::VisionNodeOptions opt;
  opt.robot_id = robot_id;
  opt.listen_url = camera_bus_url(url, robot_id, mode);
  BusTransport bus(robot_id, url, opt.listen_url, robot_bus_url(url, robot_id, mode));
  vision::VisionNode node(config.model, config.params, opt, &bus);

  // What went wrong, on stderr every 10 s when it changed.
  double next_report_s = monotonic_s() + 10.0;
  uint64_t reported = 0;
  auto stop_or_report = [&] {
    const double now = monotonic_s();
    if (now >= next_report_s) {
      next_report_s = now + 10.0;
      const uint64_t problems = node.problems(bus.in().stats());
      if (problems != reported) {
        reported = problems;
        std::fprintf(stderr, "shoal-vision: %s\n", node.problem_report(bus.in().stats()).c_str());
      }
    }
    return app::stop_requested();
  };
  app::install_stop_handlers();
  run_on_bus(node, bus, stop_or_report);
  node.finish();
  std::printf("shoal-vision: %s\n", node.summary(bus.in().stats()).c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return shoal::app::run_main("shoal-vision", [&] { return run(argc, argv); });
}
