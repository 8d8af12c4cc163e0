#include "shoal/node_protocol.h"

#include <unistd.h>

#include <chrono>

#include "shoal/version.h"

namespace shoal {

NodeProtocol::NodeProtocol(NodeRole role, int robot_id, const std::string& listen_url,
                           NodeTransport* out)
    : out_(out) {
  hello_.role = static_cast<int8_t>(role);
  hello_.robot_id = robot_id;
  hello_.pid = static_cast<int32_t>(getpid());
  hello_.version = kVersion;
  hello_.robot_bus_url = listen_url;
}

void NodeProtocol::start(double now_s) { say_hello(now_s); }

void NodeProtocol::on_hello(const hello_t& h, double now_s) {
  if (h.role != hello_t::ROLE_SIM || runs_.count(h.run_id)) return;
  runs_.insert(h.run_id);
  hello_.run_id = h.run_id;
  say_hello(now_s);
}

void NodeProtocol::on_tick(const tick_t& t, double now_s) {
  if (t.final_tick && final_tick_ < 0) {
    final_tick_ = t.tick;
    final_wall_s_ = now_s;
  }
}

bool NodeProtocol::receive_hello(const void* data, int size, double now_s) {
  if (heard_.decode(data, 0, size) != size) return false;
  on_hello(heard_, now_s);
  return true;
}

bool NodeProtocol::receive_tick(const void* data, int size, double now_s, tick_t* t) {
  if (t->decode(data, 0, size) != size) return false;
  on_tick(*t, now_s);
  return true;
}

void NodeProtocol::on_wall(double now_s) {
  if (now_s >= next_deadline_s()) say_hello(now_s);
}

void NodeProtocol::say_hello(double now_s) {
  using namespace std::chrono;
  // Informational: the sim reads role, robot, pid, run id and bus, never the time.
  hello_.utime = duration_cast<microseconds>(system_clock::now().time_since_epoch()).count();
  out_->send_hello(hello_);
  last_hello_s_ = now_s;
  ++hellos_sent_;
}

}  // namespace shoal
