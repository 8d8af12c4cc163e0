// shoal-controller: one robot's controller as a process, a shell over
// shoal::controller::ControllerNode (see shoal/controller/node.h for when it steps and what it
// publishes). It listens only on the robot's bus (RobotBus in shoal/bus.h; --robot-bus shared
// for a real robot's bus) and publishes its fin commands and announcements on the main bus.
#include <cstdio>
#include <string>

#include "app_util.h"
#include "shoal/bus_transport.h"
#include "shoal/controller/node.h"
#include "shoal/scenario.h"

namespace {

constexpr const char* kUsage =
    "usage: shoal-controller --robot ID --scenario FILE [--lcm-url URL] [--seed N]\n"
    "                        [--robot-bus per-robot|shared]\n"
    "                        [--estimate-timeout-s S]\n"
    "                        [--profile NAME|FILE] [--set PATH=VALUE ...]\n"
    "  Runs robot ID's controller from the scenario's `controller:` block. Leaders step on\n"
    "  each depth reading; followers on each tick's depth and leader estimate, or without an\n"
    "  estimate (lost-leader policy) when none arrives within --estimate-timeout-s (1 s).\n"
    "  Inputs arrive on the robot's bus: per-robot (default: the main bus's port + 100 + ID, as\n"
    "  the simulator sends them) or shared (the main bus: a real robot's bus, lcm-logplayer).\n"
    "  --profile and --set overlay the scenario as they do for shoal-sim (give the same ones).";

int run(int argc, char** argv) {
  using namespace shoal;
  const app::Flags flags(argc, argv,
                         {{"robot", true},
                          {"scenario", true},
                          {"lcm-url", true},
                          {"robot-bus", true},
                          {"seed", true},
                          {"estimate-timeout-s", true},
                          {app::kSetFlag, app::Arg::kRepeated},
                          {app::kProfileFlag, true}},
                         kUsage);
  const int id = app::robot_id_from(flags);
  const Scenario scenario = load_scenario_file(
      flags.require("scenario"), flags.get_int("seed", -1), app::overrides_from(flags));
  controller::ControllerNodeOptions opt;
  opt.estimate_timeout_s = flags.get_double("estimate-timeout-s", 1.0);
  if (!(opt.estimate_timeout_s > 0.0)) {
    throw app::UsageError("--estimate-timeout-s must be > 0");
  }
  app::install_stop_handlers();
  const std::string url = Bus::resolve_url(flags.get("lcm-url"));
  opt.listen_url = robot_bus_url(url, id, app::robot_bus_from(flags));
  BusTransport bus(id, url, opt.listen_url);
  controller::ControllerNode node(scenario, id, opt, &bus);
  run_on_bus(node, bus, app::stop_requested);
  std::fprintf(stderr, "shoal-controller: %s\n",
               node.summary(bus.in().stats(), monotonic_s()).c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return shoal::app::run_main("shoal-controller", [&] { return run(argc, argv); });
}
