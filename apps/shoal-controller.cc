// shoal-controller: one robot's controller as a process. Subscribes to the robot's depth (and,
// for a follower, its leader estimate), steps the controller once per perception tick (lockstep
// with the simulator) or on every new input (hardware, tick -1), and publishes fin commands
// stamped with the inputs' utime and tick. See src/controller/shoal/controller/lockstep.h.
//
// It listens only on the robot's bus (see RobotBus in shoal/bus.h; --robot-bus shared for a real
// robot's bus) and publishes its fin commands and announcements on the main bus.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <set>
#include <string>

#include "app_util.h"
#include "shoal/bus.h"
#include "shoal/channels.h"
#include "shoal/controller/controller.h"
#include "shoal/controller/lockstep.h"
#include "shoal/convert.h"
#include "shoal/depth_t.hpp"
#include "shoal/hello_t.hpp"
#include "shoal/leader_estimate_t.hpp"
#include "shoal/scenario.h"
#include "shoal/tick_t.hpp"
#include "shoal/version.h"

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

double wall_s() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

int64_t wall_utime() {
  using namespace std::chrono;
  return duration_cast<microseconds>(system_clock::now().time_since_epoch()).count();
}

class ControllerProcess {
 public:
  ControllerProcess(const shoal::Scenario& s, int id, const std::string& url,
                    const std::string& in_url, double timeout_s)
      : id_(id),
        follower_(s.robot_by_id(id).role == shoal::Role::kFollower),
        controller_(shoal::controller::Controller::from_scenario(s, id)),
        pairer_(follower_, timeout_s),
        timeout_s_(timeout_s),
        bus_(url),
        own_in_(in_url != bus_.url() ? std::make_unique<shoal::Bus>(in_url) : nullptr),
        in_(own_in_ ? *own_in_ : bus_),
        fins_channel_(shoal::channels::fins(id)) {
    hello_.robot_bus_url = in_.url();
    estimate_.leaders.reserve(8);
    estimate_msg_.leaders.reserve(8);
    hello_.role = shoal::hello_t::ROLE_CONTROLLER;
    hello_.robot_id = id;
    hello_.pid = static_cast<int32_t>(getpid());
    hello_.version = shoal::kVersion;
    subs_.push_back(in_.subscribe_raw(
        shoal::channels::depth(id),
        [this](const std::string&, const void* data, int size) {
          if (depth_msg_.decode(data, 0, size) != size) return false;
          on_depth();
          return true;
        }));
    if (follower_) {
      subs_.push_back(in_.subscribe_raw(
          shoal::channels::leader(id),
          [this](const std::string&, const void* data, int size) {
            if (estimate_msg_.decode(data, 0, size) != size) return false;
            on_estimate();
            return true;
          }));
    }
    subs_.push_back(in_.subscribe<shoal::tick_t>(
        shoal::channels::kTick,
        [this](const std::string&, const shoal::tick_t& t) {
          if (t.final_tick) {
            final_tick_ = t.tick;
            final_wall_s_ = wall_s();
          }
        }));
    subs_.push_back(in_.subscribe<shoal::hello_t>(
        shoal::channels::kHello,
        [this](const std::string&, const shoal::hello_t& h) {
          if (h.role == shoal::hello_t::ROLE_SIM && !run_ids_.count(h.run_id)) {
            run_ids_.insert(h.run_id);
            hello_.run_id = h.run_id;
            say_hello();
          }
        }));
  }

  int run() {
    say_hello();
    while (!shoal::app::stop_requested()) {
      // Sleeps until a message comes or the next thing to do is due (an estimate's timeout, an
      // announcement, the end of the run): an idle controller does not wake on a timer.
      double until = std::min(pairer_.next_timeout_s(), last_hello_s_ + 0.5);
      if (final_tick_ >= 0) until = std::min(until, final_wall_s_ + timeout_s_ + 0.5);
      in_.handle(static_cast<int>(std::clamp(std::ceil((until - wall_s()) * 1e3), 0.0, 100.0)));
      const double now = wall_s();
      shoal::controller::Cycle c;
      if (pairer_.on_wall(now, &c)) step(c);
      if (now - last_hello_s_ >= 0.5) say_hello();
      // After the final tick: at once when no cycle waits (a depth still waiting for its
      // estimate, in real time, gets its estimate's timeout).
      if (final_tick_ >= 0 && (pairer_.last_tick() >= final_tick_ || !pairer_.waiting() ||
                               now - final_wall_s_ > timeout_s_ + 0.5)) {
        break;
      }
    }
    const shoal::controller::ControllerStats& st = controller_.stats();
    std::fprintf(stderr,
                 "shoal-controller: robot %d (%s): %llu cycles, %llu lost, %llu clamps, "
                 "%llu mirrored headings, %llu estimate timeouts, %llu late inputs, %llu bad messages, "
                 "%llu lost (receive buffer full)%s\n",
                 id_, follower_ ? "follower" : "leader",
                 static_cast<unsigned long long>(st.cycles),
                 static_cast<unsigned long long>(st.lost_cycles),
                 static_cast<unsigned long long>(st.clamps),
                 static_cast<unsigned long long>(st.heading_mirrored),
                 static_cast<unsigned long long>(pairer_.timeouts()),
                 static_cast<unsigned long long>(pairer_.dropped()),
                 static_cast<unsigned long long>(in_.stats().decode_errors + in_.stats().bad_packets +
                                                 bad_estimates_),
                 static_cast<unsigned long long>(in_.stats().kernel_drops + in_.stats().incomplete),
                 left_after_final().c_str());
    return 0;
  }

 private:
  // ", left 0.001 s after the final tick" (a cycle still waiting holds it up to its timeout).
  std::string left_after_final() const {
    if (final_tick_ < 0) return "";
    char b[64];
    std::snprintf(b, sizeof b, ", left %.3f s after the final tick", wall_s() - final_wall_s_);
    return b;
  }

  void on_depth() {
    shoal::controller::Cycle c;
    if (pairer_.on_depth(depth_msg_.utime, depth_msg_.tick, depth_msg_.depth_m, wall_s(), &c)) {
      step(c);
    }
  }

  void on_estimate() {
    if (!shoal::from_message(estimate_msg_, &estimate_)) {
      ++bad_estimates_;
      return;
    }
    shoal::controller::Cycle c;
    if (pairer_.on_estimate(estimate_.utime, estimate_.tick, wall_s(), &c)) step(c);
  }

  void step(const shoal::controller::Cycle& c) {
    if (!started_) {
      started_ = true;
      if (c.tick < 0) controller_.set_time_origin(c.utime);  // hardware: utime is wall time
    }
    shoal::controller::ControllerInputs in;
    in.utime = c.utime;
    in.estimate = c.with_estimate ? &estimate_ : nullptr;
    in.has_depth = c.has_depth;
    in.depth_m = c.depth_m;
    const shoal::FinCommand& cmd = controller_.step(in);
    bus_.publish(fins_channel_, shoal::to_message(cmd, c.utime, c.tick, id_));
  }

  void say_hello() {
    hello_.utime = wall_utime();
    bus_.publish(shoal::channels::kHello, hello_);
    last_hello_s_ = wall_s();
  }

  int id_;
  bool follower_;
  shoal::controller::Controller controller_;
  shoal::controller::InputPairer pairer_;
  double timeout_s_;
  shoal::Bus bus_;                      // publishes only
  std::unique_ptr<shoal::Bus> own_in_;  // the robot's own bus, when it is not the main bus
  shoal::Bus& in_;                      // where the inputs arrive
  std::string fins_channel_;
  std::vector<shoal::Subscription> subs_;
  // Reused on every message: no allocation once the estimate's storage has grown.
  shoal::depth_t depth_msg_{};
  shoal::leader_estimate_t estimate_msg_{};
  shoal::LeaderEstimate estimate_;
  shoal::hello_t hello_{};
  std::set<std::string> run_ids_;
  double last_hello_s_ = 0.0;
  int64_t final_tick_ = -1;
  double final_wall_s_ = 0.0;
  bool started_ = false;
  uint64_t bad_estimates_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  return shoal::app::run_main("shoal-controller", [&] {
    const shoal::app::Flags flags(argc, argv,
                                  {{"robot", true},
                                   {"scenario", true},
                                   {"lcm-url", true},
                                   {"robot-bus", true},
                                   {"seed", true},
                                   {"estimate-timeout-s", true},
                                   {shoal::app::kSetFlag, shoal::app::Arg::kRepeated},
                                   {shoal::app::kProfileFlag, true}},
                                  kUsage);
    const int id = flags.get_int("robot", -1);
    if (id < 0) throw shoal::app::UsageError("--robot ID is required (0, 1, ...)");
    const shoal::Scenario scenario =
        shoal::load_scenario_file(flags.require("scenario"), flags.get_int("seed", -1),
                                  shoal::app::overrides_from(flags));
    const double timeout_s = flags.get_double("estimate-timeout-s", 1.0);
    if (!(timeout_s > 0.0)) throw shoal::app::UsageError("--estimate-timeout-s must be > 0");
    shoal::app::install_stop_handlers();
    const std::string url = shoal::Bus::resolve_url(flags.get("lcm-url"));
    const std::string in_url = shoal::robot_bus_url(
        url, id, shoal::parse_robot_bus(flags.get("robot-bus", "per-robot")));
    ControllerProcess process(scenario, id, url, in_url, timeout_s);
    return process.run();
  });
}
