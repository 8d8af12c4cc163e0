#include "shoal/controller/node.h"

#include <algorithm>
#include <cstdio>

#include "shoal/channels.h"
#include "shoal/convert.h"

namespace shoal::controller {

ControllerNode::ControllerNode(const Scenario& s, int robot_id, const ControllerNodeOptions& opt,
                               NodeTransport* out)
    : id_(robot_id),
      follower_(s.robot_by_id(robot_id).role == Role::kFollower),
      timeout_s_(opt.estimate_timeout_s),
      out_(out),
      protocol_(NodeRole::kController, robot_id, opt.listen_url, out),
      controller_(Controller::from_scenario(s, robot_id)),
      pairer_(follower_, opt.estimate_timeout_s) {
  estimate_.leaders.reserve(8);
  estimate_msg_.leaders.reserve(8);
}

std::vector<std::pair<std::string, ControllerNode::Input>> ControllerNode::inputs() const {
  std::vector<std::pair<std::string, Input>> in = {{channels::depth(id_), Input::kDepth}};
  if (follower_) in.emplace_back(channels::leader(id_), Input::kLeader);
  in.emplace_back(channels::kTick, Input::kTick);
  in.emplace_back(channels::kHello, Input::kHello);
  return in;
}

bool ControllerNode::receive(Input input, const void* data, int size, double now_s) {
  switch (input) {
    case Input::kDepth:
      if (depth_msg_.decode(data, 0, size) != size) return false;
      on_depth(depth_msg_, now_s);
      return true;
    case Input::kLeader:
      if (estimate_msg_.decode(data, 0, size) != size) return false;
      on_estimate(estimate_msg_, now_s);
      return true;
    case Input::kHello: return protocol_.receive_hello(data, size, now_s);
    case Input::kTick: return protocol_.receive_tick(data, size, now_s, &tick_msg_);
  }
  return false;
}

void ControllerNode::on_depth(const depth_t& d, double now_s) {
  Cycle c;
  if (pairer_.on_depth(d.utime, d.tick, d.depth_m, now_s, &c)) step(c);
}

void ControllerNode::on_estimate(const leader_estimate_t& m, double now_s) {
  if (!follower_) return;
  if (!from_message(m, &estimate_)) {
    ++bad_estimates_;
    return;
  }
  Cycle c;
  if (pairer_.on_estimate(estimate_.utime, estimate_.tick, now_s, &c)) step(c);
}

void ControllerNode::on_wall(double now_s) {
  Cycle c;
  if (pairer_.on_wall(now_s, &c)) step(c);
  protocol_.on_wall(now_s);
}

double ControllerNode::next_deadline_s() const {
  double until = std::min(pairer_.next_timeout_s(), protocol_.next_deadline_s());
  if (protocol_.final_tick_seen()) {
    until = std::min(until, protocol_.final_tick_wall_s() + timeout_s_ + 0.5);
  }
  return until;
}

bool ControllerNode::finished(double now_s) const {
  if (!protocol_.final_tick_seen()) return false;
  return pairer_.last_tick() >= protocol_.final_tick() || !pairer_.waiting() ||
         now_s - protocol_.final_tick_wall_s() > timeout_s_ + 0.5;
}

void ControllerNode::step(const Cycle& c) {
  if (!started_) {
    started_ = true;
    if (c.tick < 0) controller_.set_time_origin(c.utime);  // hardware: utime is wall time
  }
  ControllerInputs in;
  in.utime = c.utime;
  in.estimate = c.with_estimate ? &estimate_ : nullptr;
  in.has_depth = c.has_depth;
  in.depth_m = c.depth_m;
  out_->send_fins(to_message(controller_.step(in), c.utime, c.tick, id_));
}

std::string ControllerNode::summary(const BusStats& bs, double now_s) const {
  auto ull = [](uint64_t v) { return static_cast<unsigned long long>(v); };
  const ControllerStats& st = controller_.stats();
  char left[64] = "";
  // A cycle still waiting holds the process up to its timeout after the final tick.
  if (protocol_.final_tick_seen()) {
    std::snprintf(left, sizeof left, ", left %.3f s after the final tick",
                  now_s - protocol_.final_tick_wall_s());
  }
  char b[512];
  std::snprintf(b, sizeof b,
                "robot %d (%s): %llu cycles, %llu lost, %llu clamps, %llu mirrored headings, "
                "%llu estimate timeouts, %llu late inputs, %llu bad messages, %llu lost (receive "
                "buffer full)%s",
                id_, follower_ ? "follower" : "leader", ull(st.cycles), ull(st.lost_cycles),
                ull(st.clamps), ull(st.heading_mirrored), ull(pairer_.timeouts()),
                ull(pairer_.dropped()), ull(bs.decode_errors + bs.bad_packets + bad_estimates_),
                ull(bs.kernel_drops + bs.incomplete), left);
  return b;
}

}  // namespace shoal::controller
