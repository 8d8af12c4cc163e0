// One robot's controller as a node: depth readings and leader estimates in, one fin command per
// control cycle out (through a NodeTransport), stamped with its inputs' utime and tick, with the
// handshake and liveness rules of NodeProtocol. Cycles are formed by InputPairer (lockstep.h):
// in lockstep one per tick, once its depth (leaders) or its depth and estimate (followers) are
// in, or without the estimate `estimate_timeout_s` after the depth; on hardware on every new
// input. The same node runs in shoal-controller (run_on_bus), in the simulator's in-process
// driver and in `shoal-log replay`.
//
// It leaves after the sim's final tick: at once when no cycle waits, else once the waiting one
// has been answered or has timed out.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "shoal/bus.h"
#include "shoal/controller/controller.h"
#include "shoal/controller/lockstep.h"
#include "shoal/depth_t.hpp"
#include "shoal/leader_estimate_t.hpp"
#include "shoal/node_protocol.h"
#include "shoal/node_transport.h"
#include "shoal/scenario.h"

namespace shoal::controller {

struct ControllerNodeOptions {
  std::string listen_url;           // announced in its hello
  double estimate_timeout_s = 1.0;  // a follower's depth waits this long for its estimate
};

class ControllerNode {
 public:
  enum class Input { kDepth, kLeader, kHello, kTick };

  ControllerNode(const Scenario& s, int robot_id, const ControllerNodeOptions& opt,
                 NodeTransport* out);

  // The channels it reads (a leader reads no estimates), each with the input it is.
  std::vector<std::pair<std::string, Input>> inputs() const;
  // Decodes one message of `input` and handles it; false when the bytes are not that input's
  // message whole. An estimate that decodes but is inconsistent is counted and dropped.
  bool receive(Input input, const void* data, int size, double now_s);

  void start(double now_s) { protocol_.start(now_s); }
  void on_depth(const depth_t& d, double now_s);
  void on_estimate(const leader_estimate_t& m, double now_s);
  void on_hello(const hello_t& h, double now_s) { protocol_.on_hello(h, now_s); }
  void on_tick(const tick_t& t, double now_s) { protocol_.on_tick(t, now_s); }
  // Timeouts (a depth whose estimate did not come) and announcements.
  void on_wall(double now_s);
  double next_deadline_s() const;
  bool finished(double now_s) const;

  bool follower() const { return follower_; }
  const Controller& controller() const { return controller_; }
  const InputPairer& pairing() const { return pairer_; }
  uint64_t bad_estimates() const { return bad_estimates_; }
  // The end-of-run line.
  std::string summary(const BusStats& bus, double now_s) const;

 private:
  void step(const Cycle& c);

  int id_;
  bool follower_;
  double timeout_s_;
  NodeTransport* out_;
  NodeProtocol protocol_;
  Controller controller_;
  InputPairer pairer_;
  bool started_ = false;
  uint64_t bad_estimates_ = 0;
  // Reused on every message: no allocation once the estimate's storage has grown.
  depth_t depth_msg_{};
  leader_estimate_t estimate_msg_{};
  tick_t tick_msg_{};
  LeaderEstimate estimate_;
};

}  // namespace shoal::controller
