#include "shoal/bus.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "shoal/udpm.h"

namespace shoal {

struct Subscription::Handler {
  Bus* bus;
  Bus::RawHandler fn;
  std::regex pattern;  // kDirect only
  static void on_message(const lcm::ReceiveBuffer* rbuf, const std::string& ch, Handler* self) {
    self->bus->dispatch(self, rbuf->data, static_cast<int>(rbuf->data_size), ch);
  }
};

Subscription::Subscription() = default;

Subscription::Subscription(Subscription&& o) noexcept
    : bus_(o.bus_), sub_(o.sub_), handler_(std::move(o.handler_)) {
  o.bus_ = nullptr;
  o.sub_ = nullptr;
}

Subscription& Subscription::operator=(Subscription&& o) noexcept {
  if (this != &o) {
    if (bus_) bus_->unsubscribe(*this);
    bus_ = o.bus_;
    sub_ = o.sub_;
    handler_ = std::move(o.handler_);
    o.bus_ = nullptr;
    o.sub_ = nullptr;
  }
  return *this;
}

Subscription::~Subscription() {
  if (bus_) bus_->unsubscribe(*this);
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
  if (group.empty()) {
    throw BusError("the LCM URL '" + main_url + "' names no multicast group; a bus per robot "
                   "needs one (e.g. udpm://239.255.76.67:7668)");
  }
  // The port as LCM reads it (and shoal's receiver, which reads it the same way), so that the
  // robots' buses are offsets of the port the main bus is really on (0x1df4 is 7668).
  const long port = parse_udpm_url(main_url).port;
  if (port <= 0) throw BusError("cannot read the port of the LCM URL '" + main_url + "'");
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

Bus::Bus(const std::string& url, Receiver receiver)
    : url_(url), lcm_(url), direct_(receiver == Receiver::kDirect && url.rfind("udpm://", 0) == 0) {
  if (!lcm_.good()) {
    std::string msg = "cannot open the LCM bus '" + url + "'.";
    if (url.rfind("udpm://", 0) == 0) {
      msg += " " + multicast_route_advice() +
             "\nor use an in-process bus for a single process: --lcm-url memq://";
    } else if (url.rfind("file://", 0) == 0) {
      msg += " Check that the log file exists and is readable (mode=r) or writable (mode=w).";
    } else {
      msg += " Check the URL (udpm://GROUP:PORT?ttl=0, memq://, file:///PATH?mode=r).";
    }
    throw BusError(msg);
  }
}

Bus::~Bus() = default;

void Bus::publish_raw(const std::string& channel, const void* data, int size) {
  lcm_.publish(channel, data, static_cast<unsigned int>(size));
  ++stats_.published;
}

Subscription Bus::subscribe_raw(const std::string& channel, RawHandler fn) {
  Subscription s;
  s.bus_ = this;
  s.handler_ = std::make_unique<Subscription::Handler>(Subscription::Handler{this, std::move(fn), {}});
  if (direct_) {
    try {
      // LCM's anchoring, in ECMAScript syntax (which has the lookaheads shoal's patterns use).
      s.handler_->pattern = std::regex("^" + channel + "$", std::regex::ECMAScript | std::regex::optimize);
    } catch (const std::regex_error& e) {
      throw BusError("cannot subscribe to channel '" + channel + "': not a regular expression (" +
                     e.what() + ")");
    }
    if (!receiver_) receiver_ = std::make_unique<UdpmReceiver>(parse_udpm_url(url_));
    handlers_.push_back(s.handler_.get());
    matches_.clear();
    return s;
  }
  s.sub_ = lcm_.subscribeFunction(channel, &Subscription::Handler::on_message, s.handler_.get());
  if (!s.sub_) throw BusError("cannot subscribe to channel '" + channel + "'");
  return s;
}

void Bus::unsubscribe(Subscription& s) {
  if (s.sub_) {
    lcm_.unsubscribe(s.sub_);
    s.sub_ = nullptr;
  }
  if (s.handler_) {
    auto it = std::find(handlers_.begin(), handlers_.end(), s.handler_.get());
    if (it != handlers_.end()) {
      handlers_.erase(it);
      matches_.clear();
    }
  }
}

void Bus::dispatch(Subscription::Handler* h, const void* data, int size, const std::string& ch) {
  ++stats_.received;
  try {
    if (!h->fn(ch, data, size)) ++stats_.decode_errors;
  } catch (const std::exception& e) {
    // A decode that runs out of memory on a corrupt length, or a handler that rejects input.
    ++stats_.handler_errors;
    if (stats_.handler_errors <= 10) {
      std::fprintf(stderr, "shoal: dropped a message on %s: %s\n", ch.c_str(), e.what());
    }
  }
}

void Bus::deliver(const char* channel, const uint8_t* data, int size) {
  channel_.assign(channel);
  auto it = matches_.find(channel_);
  if (it == matches_.end()) {
    // A channel not seen since the subscriptions last changed; foreign traffic may bring any
    // number of names, so the table is bounded.
    if (matches_.size() >= 4096) matches_.clear();
    std::vector<Subscription::Handler*> m;
    for (Subscription::Handler* h : handlers_) {
      if (std::regex_match(channel_, h->pattern)) m.push_back(h);
    }
    it = matches_.emplace(channel_, std::move(m)).first;
  }
  if (it->second.empty()) return;
  // A handler may end a subscription: each one is checked before it is called.
  dispatching_ = it->second;
  for (Subscription::Handler* h : dispatching_) {
    if (std::find(handlers_.begin(), handlers_.end(), h) == handlers_.end()) continue;
    dispatch(h, data, size, channel_);
  }
}

int Bus::handle(int timeout_ms) {
  if (direct_) {
    if (!receiver_) {
      // Nothing subscribed: nothing can arrive.
      return 0;
    }
    auto deliver = [this](const char* ch, const uint8_t* d, int n) { this->deliver(ch, d, n); };
    const uint64_t before = stats_.received;
    receiver_->drain(deliver);
    if (stats_.received == before && timeout_ms > 0 && receiver_->wait(timeout_ms)) {
      receiver_->drain(deliver);
    }
    return static_cast<int>(stats_.received - before);
  }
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

int Bus::fileno() {
  if (direct_) return receiver_ ? receiver_->fd() : -1;
  return lcm_.getFileno();
}

const BusStats& Bus::stats() const {
  if (receiver_) {
    const UdpmStats& u = receiver_->stats();
    stats_.bad_packets = u.bad_packets;
    stats_.kernel_drops = u.kernel_drops;
    stats_.incomplete = u.incomplete;
  }
  return stats_;
}

}  // namespace shoal
