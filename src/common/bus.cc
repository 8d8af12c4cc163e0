#include "shoal/bus.h"

#include <cstdio>
#include <cstdlib>
#include <exception>

namespace shoal {

struct Subscription::Handler {
  Bus* bus;
  Bus::RawHandler fn;
  static void on_message(const lcm::ReceiveBuffer* rbuf, const std::string& ch, Handler* self) {
    self->bus->dispatch(self, rbuf, ch);
  }
};

Subscription::Subscription(Subscription&& o) noexcept
    : bus_(o.bus_), sub_(o.sub_), handler_(std::move(o.handler_)) {
  o.bus_ = nullptr;
  o.sub_ = nullptr;
}

Subscription& Subscription::operator=(Subscription&& o) noexcept {
  if (this != &o) {
    if (bus_ && sub_) bus_->lcm_.unsubscribe(sub_);
    bus_ = o.bus_;
    sub_ = o.sub_;
    handler_ = std::move(o.handler_);
    o.bus_ = nullptr;
    o.sub_ = nullptr;
  }
  return *this;
}

Subscription::~Subscription() {
  if (bus_ && sub_) bus_->lcm_.unsubscribe(sub_);
}

std::string Bus::resolve_url(const std::string& flag_value) {
  if (!flag_value.empty()) return flag_value;
  const char* env = std::getenv("LCM_DEFAULT_URL");
  if (env && *env) return env;
  return kSimBusUrl;
}

RobotBus parse_robot_bus(const std::string& name) {
  if (name == "per-robot") return RobotBus::kPerRobot;
  if (name == "shared") return RobotBus::kShared;
  throw BusError("robot bus '" + name + "': use per-robot or shared");
}

const char* robot_bus_name(RobotBus b) { return b == RobotBus::kShared ? "shared" : "per-robot"; }

namespace {

// The main bus's group and options on its port + offset + robot_id.
std::string per_robot_url(const std::string& main_url, int robot_id, int offset, RobotBus b) {
  const std::string scheme = "udpm://";
  if (b == RobotBus::kShared || main_url.rfind(scheme, 0) != 0) return main_url;
  if (robot_id < 0 || robot_id >= kRobotPortOffset) {
    throw BusError("robot " + std::to_string(robot_id) + ": a bus per robot is for ids 0 to " +
                   std::to_string(kRobotPortOffset - 1) + "; use --robot-bus shared");
  }
  const size_t q = main_url.find('?');
  const std::string address = main_url.substr(scheme.size(), q == std::string::npos
                                                                  ? std::string::npos
                                                                  : q - scheme.size());
  const std::string query = q == std::string::npos ? "" : main_url.substr(q);
  const size_t colon = address.rfind(':');
  const std::string group = colon == std::string::npos ? address : address.substr(0, colon);
  long port = kLcmDefaultPort;
  if (colon != std::string::npos) {
    const std::string digits = address.substr(colon + 1);
    char* end = nullptr;
    port = std::strtol(digits.c_str(), &end, 10);
    if (digits.empty() || *end != '\0' || port <= 0 || port > 65535) {
      throw BusError("cannot read the port of the LCM URL '" + main_url + "'");
    }
  }
  if (group.empty()) {
    throw BusError("the LCM URL '" + main_url + "' names no multicast group; a bus per robot "
                   "needs one (e.g. udpm://239.255.76.67:7668)");
  }
  const long cam_port = port + offset + robot_id;
  if (cam_port > 65535) {
    throw BusError("robot " + std::to_string(robot_id) + "'s bus would need port " +
                   std::to_string(cam_port) + " (main bus port + " + std::to_string(offset) +
                   " + robot id): use a lower main port or --robot-bus shared");
  }
  return scheme + group + ":" + std::to_string(cam_port) + query;
}

}  // namespace

std::string robot_bus_url(const std::string& main_url, int robot_id, RobotBus b) {
  return per_robot_url(main_url, robot_id, kRobotPortOffset, b);
}

std::string camera_bus_url(const std::string& main_url, int robot_id, RobotBus b) {
  return per_robot_url(main_url, robot_id, kCameraPortOffset, b);
}

Bus::Bus(const std::string& url) : url_(url), lcm_(url) {
  if (!lcm_.good()) {
    std::string msg = "cannot open the LCM bus '" + url + "'.";
    if (url.rfind("udpm://", 0) == 0) {
      msg +=
          " Multicast needs a route, even on one host. Fix: add one on loopback with\n"
          "  sudo ip route add 224.0.0.0/4 dev lo\n"
          "or run inside a private network namespace:\n"
          "  unshare --net sh -c 'ip link set lo up; ip route add 224.0.0.0/4 dev lo; exec CMD'\n"
          "or use an in-process bus for a single process: --lcm-url memq://";
    } else if (url.rfind("file://", 0) == 0) {
      msg += " Check that the log file exists and is readable (mode=r) or writable (mode=w).";
    } else {
      msg += " Check the URL (udpm://GROUP:PORT?ttl=0, memq://, file:///PATH?mode=r).";
    }
    throw BusError(msg);
  }
}

void Bus::publish_raw(const std::string& channel, const void* data, int size) {
  lcm_.publish(channel, data, static_cast<unsigned int>(size));
  ++stats_.published;
}

Subscription Bus::subscribe_raw(const std::string& channel, RawHandler fn, int queue_capacity) {
  Subscription s;
  s.bus_ = this;
  s.handler_ = std::make_unique<Subscription::Handler>(Subscription::Handler{this, std::move(fn)});
  s.sub_ = lcm_.subscribeFunction(channel, &Subscription::Handler::on_message, s.handler_.get());
  if (!s.sub_) throw BusError("cannot subscribe to channel '" + channel + "'");
  s.sub_->setQueueCapacity(queue_capacity);
  return s;
}

void Bus::dispatch(Subscription::Handler* h, const lcm::ReceiveBuffer* rbuf,
                   const std::string& ch) {
  ++stats_.received;
  try {
    if (!h->fn(ch, rbuf->data, static_cast<int>(rbuf->data_size))) ++stats_.decode_errors;
  } catch (const std::exception& e) {
    // A decode that runs out of memory on a corrupt length, or a handler that rejects input.
    ++stats_.handler_errors;
    if (stats_.handler_errors <= 10) {
      std::fprintf(stderr, "shoal: dropped a message on %s: %s\n", ch.c_str(), e.what());
    }
  }
}

int Bus::handle(int timeout_ms) {
  int n = 0;
  // Drain what is already queued without blocking, then wait once if nothing was there.
  while (lcm_.handleTimeout(0) > 0) ++n;
  if (n == 0 && timeout_ms > 0) {
    if (lcm_.handleTimeout(timeout_ms) > 0) {
      ++n;
      while (lcm_.handleTimeout(0) > 0) ++n;
    }
  }
  return n;
}

}  // namespace shoal
