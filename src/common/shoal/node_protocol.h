// The handshake and liveness rules every robot-side node follows, in one place (README,
// "Lockstep protocol"):
//   - it announces itself on SHOAL_HELLO when it starts and every kHelloPeriodS after, naming
//     its role, robot, pid, version and the bus it listens on;
//   - it answers every sim hello that carries a run id it has not answered yet, at once, with
//     that run id: a sim that starts (or restarts) after the node is answered without waiting
//     for the next announcement, and a node that restarts is taken back (rejoins) the same way;
//   - it records the sim's final tick (SHOAL_TICK with final_tick set) and when it came, from
//     which each node decides when to leave.
// Pure logic over a monotonic wall time the caller passes; what it says goes to a NodeTransport.
#pragma once

#include <cstdint>
#include <set>
#include <string>

#include "shoal/hello_t.hpp"
#include "shoal/node_transport.h"
#include "shoal/protocol.h"
#include "shoal/tick_t.hpp"

namespace shoal {

enum class NodeRole : int8_t {
  kVision = hello_t::ROLE_VISION,
  kController = hello_t::ROLE_CONTROLLER,
};

class NodeProtocol {
 public:
  static constexpr double kHelloPeriodS = protocol::kHelloPeriodS;

  // `listen_url`: the bus the node reads its inputs from (the sim names a mismatch).
  NodeProtocol(NodeRole role, int robot_id, const std::string& listen_url, NodeTransport* out);

  // Announces the node now (at start); on_wall repeats it every kHelloPeriodS.
  void start(double now_s);
  void on_hello(const hello_t& h, double now_s);
  void on_tick(const tick_t& t, double now_s);
  // The same from a message's bytes: false when they are not one whole message of the type.
  // receive_tick also gives the tick to the caller (*t).
  bool receive_hello(const void* data, int size, double now_s);
  bool receive_tick(const void* data, int size, double now_s, tick_t* t);
  void on_wall(double now_s);
  // When on_wall next has something to do.
  double next_deadline_s() const { return last_hello_s_ + kHelloPeriodS; }

  bool final_tick_seen() const { return final_tick_ >= 0; }
  int64_t final_tick() const { return final_tick_; }         // -1 before it comes
  double final_tick_wall_s() const { return final_wall_s_; }  // when it came
  uint64_t hellos_sent() const { return hellos_sent_; }
  const std::set<std::string>& runs_answered() const { return runs_; }

 private:
  void say_hello(double now_s);

  NodeTransport* out_;
  hello_t hello_;
  hello_t heard_;  // the last hello decoded
  std::set<std::string> runs_;
  double last_hello_s_ = -1e300;
  int64_t final_tick_ = -1;
  double final_wall_s_ = 0.0;
  uint64_t hellos_sent_ = 0;
};

}  // namespace shoal
