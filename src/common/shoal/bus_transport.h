// A robot-side node on the LCM buses: BusTransport publishes what the node says (the robot's
// estimate to its own bus first, where its controller waits, then to the main bus; everything
// else to the main bus), and run_on_bus() subscribes the node's inputs on the bus it listens on
// and runs it until it has finished or a stop is asked for.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "shoal/bus.h"
#include "shoal/channels.h"
#include "shoal/node_transport.h"

namespace shoal {

// Seconds on a monotonic clock: the wall time nodes are driven with.
inline double monotonic_s() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

class BusTransport final : public NodeTransport {
 public:
  // `main_url`: where the node publishes; `listen_url`: where it reads (opened here when it is
  // another bus); `robot_url`: the robot's bus, which also gets its estimates ("" or main_url:
  // none of its own).
  BusTransport(int robot_id, const std::string& main_url, const std::string& listen_url,
               const std::string& robot_url = "");

  void send_hello(const hello_t& m) override { main_.publish(channels::kHello, m); }
  void send_estimate(const leader_estimate_t& m) override {
    if (robot_) robot_->publish(leader_channel_, m);
    main_.publish(leader_channel_, m);
  }
  void send_blobs(const vision_blobs_t& m) override { main_.publish(blobs_channel_, m); }
  void send_fins(const fin_cmd_t& m) override { main_.publish(fins_channel_, m); }

  Bus& main() { return main_; }
  // Where the inputs arrive.
  Bus& in() { return own_in_ ? *own_in_ : main_; }
  const Bus& in() const { return own_in_ ? *own_in_ : main_; }

 private:
  Bus main_;                      // publishes; also the inputs' bus when listen_url is it
  std::unique_ptr<Bus> own_in_;   // the robot's own (camera) bus, when it is not the main bus
  std::unique_ptr<Bus> robot_;    // the robot's bus, publish only
  std::string leader_channel_, blobs_channel_, fins_channel_;
};

// Subscribes every (channel, input) of node.inputs() on the bus the transport listens on, each
// message handed to node.receive (false when its bytes do not decode, which the bus counts).
template <class Node>
std::vector<Subscription> subscribe_node(Node& node, BusTransport& t) {
  std::vector<Subscription> subs;
  for (const auto& [channel, input] : node.inputs()) {
    const auto which = input;
    subs.push_back(t.in().subscribe_raw(channel, [&node, which](const std::string&,
                                                                 const void* data, int size) {
      return node.receive(which, data, size, monotonic_s());
    }));
  }
  return subs;
}

// Runs `node` on the transport's buses: subscribes its inputs, announces it, then hands it each
// message and its timers (node.on_wall), sleeping until a message comes or the node's next
// deadline, until node.finished() or stop_requested().
template <class Node>
void run_on_bus(Node& node, BusTransport& t, const std::function<bool()>& stop_requested) {
  const std::vector<Subscription> subs = subscribe_node(node, t);
  double now = monotonic_s();
  node.start(now);
  while (!node.finished(now) && !stop_requested()) {
    const double wait_ms = std::ceil((node.next_deadline_s() - now) * 1e3);
    t.in().handle(static_cast<int>(std::clamp(wait_ms, 0.0, 100.0)));
    now = monotonic_s();
    node.on_wall(now);
  }
}

}  // namespace shoal
