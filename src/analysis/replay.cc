// shoal-log replay: a log's recorded inputs fed through the robots' own vision and controller
// nodes (the ones shoal-vision, shoal-controller and the in-process driver run), their outputs
// compared with the recorded ones.
#include <limits>
#include <map>
#include <memory>
#include <sstream>

#include "shoal/analysis/tools.h"
#include "shoal/channels.h"
#include "shoal/controller/node.h"
#include "shoal/convert.h"
#include "shoal/depth_t.hpp"
#include "shoal/fin_cmd_t.hpp"
#include "shoal/leader_estimate_t.hpp"
#include "shoal/led_rays_t.hpp"
#include "shoal/node_transport.h"
#include "shoal/vision/node.h"

namespace shoal::analysis {
namespace {

// A robot's recorded messages of one tick.
struct TickInputs {
  int64_t utime = 0;
  const LogEvent* left = nullptr;
  const LogEvent* right = nullptr;
  const LogEvent* rays = nullptr;
  const LogEvent* depth = nullptr;
  const LogEvent* estimate = nullptr;
  const LogEvent* fins = nullptr;
};

// A recorded message's utime and tick, decoded as its channel's type; false for a kind replay
// does not read, or a message that does not decode (it is then left out).
bool stamp_of(const std::string& kind, const LogEvent& ev, int64_t* utime, int64_t* tick) {
  auto stamp = [&](auto msg) {
    if (!decode_event(ev, &msg)) return false;
    *utime = msg.utime;
    *tick = msg.tick;
    return true;
  };
  if (kind == "CAM_LEFT" || kind == "CAM_RIGHT") {
    vision::ImageView img;
    if (!vision::read_image(ev.data.data(), static_cast<int>(ev.data.size()), &img)) return false;
    *utime = img.header.utime;
    *tick = img.header.tick;
    return true;
  }
  if (kind == "LED_RAYS") return stamp(led_rays_t{});
  if (kind == "DEPTH") return stamp(depth_t{});
  if (kind == "LEADER") return stamp(leader_estimate_t{});
  if (kind == "FINS") return stamp(fin_cmd_t{});
  return false;
}

const LogEvent** slot_in(TickInputs& t, const std::string& kind) {
  if (kind == "CAM_LEFT") return &t.left;
  if (kind == "CAM_RIGHT") return &t.right;
  if (kind == "LED_RAYS") return &t.rays;
  if (kind == "DEPTH") return &t.depth;
  if (kind == "LEADER") return &t.estimate;
  if (kind == "FINS") return &t.fins;
  return nullptr;
}

std::vector<uint8_t> encoded(const leader_estimate_t& m) {
  std::vector<uint8_t> b(static_cast<size_t>(m.getEncodedSize()));
  m.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}

bool feed(vision::VisionNode& v, vision::VisionNode::Input in, const LogEvent* ev) {
  return ev && v.receive(in, ev->data.data(), static_cast<int>(ev->data.size()), 0.0);
}

}  // namespace

ReplayResult replay_log(const LogContents& log, const Scenario& s) {
  const int n = static_cast<int>(s.robots.size());
  std::vector<std::map<int64_t, TickInputs>> ticks(static_cast<size_t>(n));
  std::string kind;
  for (const LogEvent& ev : log.events) {
    const int id = channels::robot_of(ev.channel, &kind);
    if (id < 0 || id >= n) continue;
    int64_t tick = 0, utime = 0;
    if (!stamp_of(kind, ev, &utime, &tick)) continue;
    TickInputs& t = ticks[static_cast<size_t>(id)][tick];
    t.utime = utime;
    *slot_in(t, kind) = &ev;
  }

  ReplayResult r;
  const vision::VisionParams vp = vision::load_vision_params(ConfigNode(s.vision));
  for (const RobotSpec& spec : s.robots) {
    const int id = spec.id;
    HeldOutputs held(false);
    std::unique_ptr<vision::VisionNode> vis;
    if (spec.role == Role::kFollower) {
      vision::VisionNodeOptions vo;
      vo.robot_id = id;
      vo.timing = vision::Timing::kZero;
      vis = std::make_unique<vision::VisionNode>(s.robot, vp, vo, &held);
    }
    controller::ControllerNode ctrl(s, id, controller::ControllerNodeOptions{}, &held);
    leader_estimate_t replayed, logged;
    for (const auto& [tick, in] : ticks[static_cast<size_t>(id)]) {
      if (!in.depth) continue;  // not a perception tick of this robot
      const std::string where = "robot " + std::to_string(id) + ", tick " + std::to_string(tick) +
                                " (t = " + std::to_string(static_cast<double>(in.utime) * 1e-6) + " s)";
      held.clear();
      ctrl.receive(controller::ControllerNode::Input::kDepth, in.depth->data.data(),
                   static_cast<int>(in.depth->data.size()), 0.0);
      if (vis) {
        if (in.rays) {
          feed(*vis, vision::VisionNode::Input::kLedRays, in.rays);
        } else if (in.left || in.right) {
          feed(*vis, vision::VisionNode::Input::kCamLeft, in.left);
          feed(*vis, vision::VisionNode::Input::kCamRight, in.right);
          tick_t t{};
          t.tick = tick;
          vis->on_tick(t, 0.0);  // a cycle with one camera's image is processed alone
        }
        if (held.estimate && in.estimate && decode_event(*in.estimate, &logged)) {
          replayed = *held.estimate;
          replayed.robot_id = logged.robot_id;
          replayed.processing_ms = logged.processing_ms = 0.0f;
          ++r.estimates_compared;
          if (encoded(replayed) != encoded(logged)) {
            r.identical = false;
            std::ostringstream o;
            o.precision(9);
            o << where << ": the leader estimate differs: logged seen=" << logged.seen << " leaders="
              << logged.num_leaders;
            if (!logged.leaders.empty()) o << " distance=" << logged.leaders[0].distance_m;
            o << ", replayed seen=" << replayed.seen << " leaders=" << replayed.num_leaders;
            if (!replayed.leaders.empty()) o << " distance=" << replayed.leaders[0].distance_m;
            r.first_difference = o.str();
            return r;
          }
        }
        // Without an estimate the controller steps as it does when its estimate times out.
        if (held.estimate) {
          ctrl.on_estimate(*held.estimate, 0.0);
        } else {
          ctrl.on_wall(std::numeric_limits<double>::infinity());
        }
      }
      fin_cmd_t f;
      if (in.fins && decode_event(*in.fins, &f)) {
        ++r.commands_compared;
        if (!held.has_fins || !(from_message(held.fins) == from_message(f))) {
          r.identical = false;
          std::ostringstream o;
          o.precision(9);
          o << where << ": the fin command differs: logged (" << f.caudal_hz << ", "
            << f.pectoral_left_hz << ", " << f.pectoral_right_hz << ", " << f.dorsal_hz << ") Hz, ";
          if (held.has_fins) {
            o << "replayed (" << held.fins.caudal_hz << ", " << held.fins.pectoral_left_hz << ", "
              << held.fins.pectoral_right_hz << ", " << held.fins.dorsal_hz << ") Hz";
          } else {
            o << "none replayed";
          }
          r.first_difference = o.str();
          return r;
        }
      }
    }
  }
  return r;
}

}  // namespace shoal::analysis
