// The LCM bus every shoal process uses. Handlers receive decoded messages; a message that does
// not decode (foreign type, truncated, corrupt) is counted and dropped, and an exception thrown
// by a handler is counted and reported, never propagated through LCM's C callbacks.
//
// Sending is LCM's. Receiving on a udpm:// URL is shoal's own UdpmReceiver (shoal/udpm.h): the
// same packets, read on the thread that calls handle(), without LCM's receive thread and its
// hand-off per message. Other URLs (memq://, file://) receive through LCM.
#pragma once

#include <lcm/lcm-cpp.hpp>

#include <cstdint>
#include <functional>
#include <memory>
#include <regex>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

#include "shoal/protocol.h"

namespace shoal {

class UdpmReceiver;

class BusError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The simulator's bus: a port the robots (LCM's default 7667) never use, ttl=0 so that nothing
// leaves the host, and a receive buffer large enough for bursts of camera images.
constexpr const char* kSimBusUrl = protocol::kSimBusUrl;

// Robot buses. On one bus shared by the swarm every process wakes for every message, and each
// 49 KB camera image is copied into every process's socket (the kernel copies a multicast
// datagram into every socket bound to its group and port). So each robot process listens on a
// bus that carries only what it reads, in the order the sim sends it:
//   robot N's bus (its controller):  DEPTH and LEADER of robot N, copies of the final
//                                    SHOAL_TICK and of the sim's SHOAL_HELLO
//   robot N's camera bus (its vision): CAM_LEFT, CAM_RIGHT, LED_RAYS of robot N, copies of
//                                    SHOAL_TICK and SHOAL_HELLO
// The processes publish on the main bus (FINS, LEADER, HELLO; the vision sends LEADER to the
// robot's bus too), where the sim and the tools listen; the sim sends DEPTH there as well, so the
// main bus carries everything but the images.
//   kPerRobot: the main bus's group and options on port + kRobotPortOffset + N (robot bus) and
//              port + kCameraPortOffset + N (camera bus), for N < kRobotPortOffset; a main bus
//              that is not udpm:// has no such variant: the main bus is used
//   kShared:   everything on the main bus (a real robot's bus, or lcm-logplayer replaying a log)
enum class RobotBus { kPerRobot, kShared };
constexpr int kRobotPortOffset = protocol::kRobotPortOffset;
constexpr int kCameraPortOffset = protocol::kCameraPortOffset;
constexpr int kLcmDefaultPort = protocol::kLcmDefaultPort;  // when a udpm:// URL names none

// "per-robot" or "shared"; throws BusError naming the accepted values.
RobotBus parse_robot_bus(const std::string& name);
const char* robot_bus_name(RobotBus b);
// The URLs of robot `robot_id`'s bus and camera bus, given the main bus URL. Throw BusError for
// a udpm:// URL they cannot read, a port past 65535 or a robot id past kRobotPortOffset - 1.
std::string robot_bus_url(const std::string& main_url, int robot_id, RobotBus b);
std::string camera_bus_url(const std::string& main_url, int robot_id, RobotBus b);

struct BusStats {
  uint64_t published = 0;
  uint64_t received = 0;
  uint64_t decode_errors = 0;   // dropped: did not decode as the subscribed type
  uint64_t handler_errors = 0;  // a handler threw; the message was dropped
  // udpm:// only (shoal's receiver):
  uint64_t bad_packets = 0;     // datagrams that are not LCM packets
  uint64_t kernel_drops = 0;    // datagrams the kernel dropped: the receive buffer was full
  uint64_t incomplete = 0;      // fragmented messages that never completed
  // Everything that arrived, or began to, and reached no handler whole.
  uint64_t dropped() const {
    return decode_errors + handler_errors + bad_packets + kernel_drops + incomplete;
  }
};

// Who reads a udpm:// bus's socket: shoal's receiver on the calling thread (kDirect), or LCM's
// own receive thread (kLcmThread; for comparison in tests and benchmarks).
enum class Receiver { kDirect, kLcmThread };

class Bus;

// Owns one subscription; unsubscribes when destroyed.
class Subscription {
 public:
  Subscription();
  Subscription(Subscription&&) noexcept;
  Subscription& operator=(Subscription&&) noexcept;
  Subscription(const Subscription&) = delete;
  Subscription& operator=(const Subscription&) = delete;
  ~Subscription();

 private:
  friend class Bus;
  struct Handler;
  Bus* bus_ = nullptr;
  lcm::Subscription* sub_ = nullptr;
  std::unique_ptr<Handler> handler_;
};

class Bus {
 public:
  // The URL a process uses: the --lcm-url value if given, else $LCM_DEFAULT_URL, else kSimBusUrl.
  static std::string resolve_url(const std::string& flag_value);

  // Opens the bus; throws BusError saying why and how to fix it (e.g. no multicast route).
  // A udpm:// bus opens its receive socket at the first subscription.
  explicit Bus(const std::string& url, Receiver receiver = Receiver::kDirect);
  Bus(const Bus&) = delete;
  Bus& operator=(const Bus&) = delete;
  ~Bus();

  const std::string& url() const { return url_; }

  template <class Msg>
  void publish(const std::string& channel, const Msg& msg) {
    const int size = msg.getEncodedSize();
    scratch_.resize(static_cast<size_t>(size));
    msg.encode(scratch_.data(), 0, size);
    publish_raw(channel, scratch_.data(), size);
  }
  void publish_raw(const std::string& channel, const void* data, int size);

  // Subscribes to a channel (a regular expression, anchored as LCM does: "^" + channel + "$")
  // with a typed handler. Throws BusError for a pattern that does not compile.
  template <class Msg>
  Subscription subscribe(const std::string& channel,
                         std::function<void(const std::string& channel, const Msg& msg)> fn) {
    auto decode = [fn = std::move(fn)](const std::string& ch, const void* data, int size) {
      Msg msg;
      if (msg.decode(data, 0, size) != size) return false;
      fn(ch, msg);
      return true;
    };
    return subscribe_raw(channel, std::move(decode));
  }

  // Raw handler: returns false when the bytes are not a valid message (counted as a decode error).
  using RawHandler = std::function<bool(const std::string& channel, const void* data, int size)>;
  Subscription subscribe_raw(const std::string& channel, RawHandler fn);

  // Dispatches every message already waiting; if none is waiting, waits up to timeout_ms for one.
  // Returns the number of messages dispatched.
  int handle(int timeout_ms);

  // The descriptor to poll for incoming messages (-1 for a udpm:// bus with no subscription).
  int fileno();
  const BusStats& stats() const;

 private:
  friend class Subscription;
  friend struct Subscription::Handler;
  void dispatch(Subscription::Handler* h, const void* data, int size, const std::string& ch);
  void deliver(const char* channel, const uint8_t* data, int size);
  void unsubscribe(Subscription& s);

  std::string url_;
  lcm::LCM lcm_;
  mutable BusStats stats_;
  std::vector<uint8_t> scratch_;
  // kDirect on udpm://: the receiver, its subscriptions and which of them each channel seen
  // so far matches.
  bool direct_ = false;
  std::unique_ptr<UdpmReceiver> receiver_;
  std::vector<Subscription::Handler*> handlers_;
  std::unordered_map<std::string, std::vector<Subscription::Handler*>> matches_;
  std::string channel_;
  std::vector<Subscription::Handler*> dispatching_;
};

}  // namespace shoal
