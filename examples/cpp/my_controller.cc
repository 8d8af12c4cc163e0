// my_controller: a controller process of one's own, in a robot's place. Built against the
// installed shoal package (shoal::Bus, the message types, shoal::controller), it speaks the
// lockstep protocol of apps/shoal-controller.cc:
//   - announce on SHOAL_HELLO (ROLE_CONTROLLER, robot id, pid, version, the sim's run id, the
//     URL it listens on), every 0.5 s and on each new run id heard from the sim;
//   - receive SHOAL_R<id>_DEPTH and SHOAL_R<id>_LEADER on the robot's bus, pair them by tick
//     (shoal::controller::InputPairer) and answer each tick once on the main bus with
//     SHOAL_R<id>_FINS, stamped with the inputs' utime and tick;
//   - exit once the final SHOAL_TICK has been answered (or has timed out).
// The control law is shoal's (the scenario's `controller:` block); my_law() below is where one's
// own goes. Settings come from the environment, as shoal-run sets them (see README.md).
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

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

constexpr double kEstimateTimeoutS = 1.0;  // a follower steps without an estimate after this
constexpr double kHelloPeriodS = 0.5;
constexpr double kMaxCaudalHz = 2.0;  // my_law's cap

// ---- One's own law ----------------------------------------------------------------------------
// Called once per control cycle with shoal's command for this cycle; returns the command sent.
// Here: never beat the tail faster than kMaxCaudalHz (a gentler follower than the paper's 3 Hz).
// `estimate` is this cycle's leader estimate (nullptr when none came: the lost-leader policy).
shoal::FinCommand my_law(shoal::FinCommand cmd, const shoal::LeaderEstimate* /*estimate*/) {
  cmd.hz[shoal::kCaudal] = std::min(cmd.hz[shoal::kCaudal], kMaxCaudalHz);
  return cmd;
}
// -----------------------------------------------------------------------------------------------

volatile std::sig_atomic_t g_stop = 0;

double wall_s() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

int64_t wall_utime() {
  using namespace std::chrono;
  return duration_cast<microseconds>(system_clock::now().time_since_epoch()).count();
}

// $NAME, or `fallback` when unset or empty; throws when required and missing.
std::string env(const char* name, const char* fallback = nullptr) {
  const char* v = std::getenv(name);
  if (v && *v) return v;
  if (fallback) return fallback;
  throw std::runtime_error(std::string("$") + name + " is not set (shoal-run sets it; by hand: " +
                           name + "=VALUE my_controller; see examples/cpp/README.md)");
}

class MyController {
 public:
  MyController(const shoal::Scenario& s, int id, const std::string& url, const std::string& in_url)
      : id_(id),
        follower_(s.robot_by_id(id).role == shoal::Role::kFollower),
        controller_(shoal::controller::Controller::from_scenario(s, id)),
        pairer_(follower_, kEstimateTimeoutS),
        bus_(url),
        own_in_(in_url != bus_.url() ? std::make_unique<shoal::Bus>(in_url) : nullptr),
        in_(own_in_ ? *own_in_ : bus_) {
    hello_.role = shoal::hello_t::ROLE_CONTROLLER;
    hello_.robot_id = id;
    hello_.pid = static_cast<int32_t>(getpid());
    hello_.version = shoal::kVersion;
    hello_.robot_bus_url = in_.url();
    subs_.push_back(in_.subscribe<shoal::depth_t>(
        shoal::channels::depth(id), [this](const std::string&, const shoal::depth_t& m) {
          shoal::controller::Cycle c;
          if (pairer_.on_depth(m.utime, m.tick, m.depth_m, wall_s(), &c)) step(c);
        }));
    if (follower_) {
      subs_.push_back(in_.subscribe<shoal::leader_estimate_t>(
          shoal::channels::leader(id),
          [this](const std::string&, const shoal::leader_estimate_t& m) {
            if (!shoal::from_message(m, &estimate_)) return;  // malformed: dropped
            shoal::controller::Cycle c;
            if (pairer_.on_estimate(estimate_.utime, estimate_.tick, wall_s(), &c)) step(c);
          }));
    }
    subs_.push_back(in_.subscribe<shoal::tick_t>(
        shoal::channels::kTick, [this](const std::string&, const shoal::tick_t& t) {
          if (t.final_tick) {
            final_tick_ = t.tick;
            final_wall_s_ = wall_s();
          }
        }));
    subs_.push_back(in_.subscribe<shoal::hello_t>(
        shoal::channels::kHello, [this](const std::string&, const shoal::hello_t& h) {
          if (h.role == shoal::hello_t::ROLE_SIM && run_ids_.insert(h.run_id).second) {
            hello_.run_id = h.run_id;
            say_hello();
          }
        }));
  }

  int run() {
    say_hello();
    while (!g_stop) {
      in_.handle(20);
      const double now = wall_s();
      shoal::controller::Cycle c;
      if (pairer_.on_wall(now, &c)) step(c);  // a follower's estimate that did not come
      if (now - last_hello_s_ >= kHelloPeriodS) say_hello();
      if (final_tick_ >= 0 && (pairer_.last_tick() >= final_tick_ ||
                               now - final_wall_s_ > kEstimateTimeoutS + 0.5)) {
        break;
      }
    }
    std::fprintf(stderr, "my_controller: robot %d (%s): %llu cycles, %llu changed by my_law\n", id_,
                 follower_ ? "follower" : "leader",
                 static_cast<unsigned long long>(controller_.stats().cycles),
                 static_cast<unsigned long long>(changed_));
    return 0;
  }

 private:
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
    const shoal::FinCommand& theirs = controller_.step(in);
    const shoal::FinCommand mine = my_law(theirs, in.estimate);
    if (!(mine == theirs)) ++changed_;
    bus_.publish(shoal::channels::fins(id_), shoal::to_message(mine, c.utime, c.tick, id_));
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
  shoal::Bus bus_;                      // the main bus: publishes only
  std::unique_ptr<shoal::Bus> own_in_;  // the robot's bus, when it is not the main bus
  shoal::Bus& in_;                      // where the inputs arrive
  std::vector<shoal::Subscription> subs_;
  shoal::LeaderEstimate estimate_;
  shoal::hello_t hello_{};
  std::set<std::string> run_ids_;
  double last_hello_s_ = 0.0;
  int64_t final_tick_ = -1;
  double final_wall_s_ = 0.0;
  bool started_ = false;
  uint64_t changed_ = 0;  // cycles where my_law changed shoal's command
};

}  // namespace

int main() {
  try {
    const std::string id_text = env("SHOAL_ROBOT_ID");
    char* end = nullptr;
    const long id = std::strtol(id_text.c_str(), &end, 10);
    if (*end || id < 0) throw std::runtime_error("$SHOAL_ROBOT_ID must be 0, 1, ...: " + id_text);
    const std::string url = env("SHOAL_LCM_URL");
    // Where the inputs arrive: robot N's own bus (the main bus's port + 100 + N) or, with
    // SHOAL_ROBOT_BUS=shared, the main bus. A controller reads no images: SHOAL_CAMERA_BUS_URL
    // is its vision's.
    std::string in_url = env("SHOAL_ROBOT_BUS_URL", "");
    if (in_url.empty()) {
      in_url = shoal::robot_bus_url(url, static_cast<int>(id),
                                    shoal::parse_robot_bus(env("SHOAL_ROBOT_BUS", "per-robot")));
    }
    const shoal::Scenario scenario = shoal::load_scenario_file(env("SHOAL_SCENARIO"));
    std::signal(SIGINT, [](int) { g_stop = 1; });
    std::signal(SIGTERM, [](int) { g_stop = 1; });
    MyController process(scenario, static_cast<int>(id), url, in_url);
    return process.run();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "my_controller: error: %s\n", e.what());
    return 1;
  }
}
