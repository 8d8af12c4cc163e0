// In process: the engine runs each robot's vision and controller nodes directly, one robot at
// a time, with no bus between them.
#include "drivers.h"

#include <memory>
#include <stdexcept>
#include <vector>

#include "shoal/channels.h"
#include "shoal/controller/node.h"
#include "shoal/convert.h"
#include "shoal/node_transport.h"
#include "shoal/sim/engine.h"
#include "shoal/vision/node.h"

#include "driver_util.h"
#include "log_writer.h"
#include "outbox.h"

namespace shoal::sim {

RunStats run_in_process(const Scenario& s, const RunOptions& opt, PerceptionMode perception,
                        const std::function<void(Engine&)>& at_end) {
  RunStats st;
  Engine e(s, perception);
  std::unique_ptr<LogWriter> rec;
  if (!opt.log_path.empty()) rec = std::make_unique<LogWriter>(opt.log_path);
  Outbox out(nullptr, rec.get(), &st);
  out.set_log_images(opt.log_images);
  out.send(channels::kRunInfo, make_run_info(s, opt, perception), 0);

  // Each robot's vision and controller are the nodes the robot runs (shoal/vision/node.h,
  // shoal/controller/node.h), the cycle for cycle the processes run in lockstep; what they say
  // is held (HeldOutputs) and sent on below, in the robots' order.
  struct Robot {
    explicit Robot(bool blobs) : held(blobs) {}
    HeldOutputs held;
    std::unique_ptr<vision::VisionNode> vision;
    std::unique_ptr<controller::ControllerNode> controller;
  };
  const vision::VisionParams vp = vision::load_vision_params(ConfigNode(s.vision));
  std::vector<std::unique_ptr<Robot>> robots;
  for (const RobotSpec& r : s.robots) {
    robots.push_back(std::make_unique<Robot>(e.rendered() && out.active()));
    Robot& rb = *robots.back();
    if (r.role == Role::kFollower) {
      vision::VisionNodeOptions vo;
      vo.robot_id = r.id;
      vo.timing = vision::Timing::kZero;
      rb.vision = std::make_unique<vision::VisionNode>(s.robot, vp, vo, &rb.held);
    }
    rb.controller = std::make_unique<controller::ControllerNode>(
        s, r.id, controller::ControllerNodeOptions{}, &rb.held);
  }
  // Rendered: each follower's vision runs on the render thread that made its images, right
  // after them (Engine::on_images), so the visions of a stop share the render threads; its
  // estimate is published in the robots' order below, as before. Its time is in "render".
  if (e.rendered()) {
    e.on_images([&](int id, const uint8_t* left, const uint8_t* right) {
      robots[static_cast<size_t>(id)]->vision->on_frames(e.time_us(), e.tick(), left, right);
    });
  }
  Scratch sc;
  Progress progress(opt.progress, s.duration_s);
  const LoopClock loop(opt);
  while (true) {
    {
      StageTimer t(&st, "physics");
      if (!e.next_stop()) break;
    }
    if (opt.should_stop && opt.should_stop()) {
      st.interrupted = true;
      break;
    }
    for (int id : e.due()) {
      send_sensors(e, id, out, sc, &st);
      Robot& r = *robots[static_cast<size_t>(id)];
      {
        StageTimer t(&st, "controller");
        r.controller->on_depth(sc.depth, 0.0);  // a leader's cycle; a follower's waits
      }
      if (r.vision) {
        {
          StageTimer t(&st, "vision");
          // Rendered: the same two images the vision process would pair, left and right of
          // this tick, seen on the render thread (send_sensors rendered them).
          if (!e.rendered()) {
            const auto& rays = e.led_rays(id);
            r.vision->on_rays(rays.data(), static_cast<int>(rays.size()), e.time_us(), e.tick());
          }
          if (r.held.estimate == nullptr) {
            throw std::logic_error("in-process vision: no estimate this stop");
          }
          out.send(channels::leader(id), *r.held.estimate, e.time_us());
          if (r.held.blobs) out.send(channels::blobs(id), *r.held.blobs, e.time_us());
        }
        ++st.cycles[proc_name("vision", id)];
        StageTimer t(&st, "controller");
        r.controller->on_estimate(*r.held.estimate, 0.0);
      }
      if (!r.held.has_fins) throw std::logic_error("in-process controller: no command this stop");
      out.send(channels::fins(id), r.held.fins, e.time_us());
      e.set_command(id, from_message(r.held.fins));
      r.held.clear();
      ++st.cycles[proc_name("controller", id)];
    }
    e.fill_truth(&sc.truth);
    out.send(channels::kTruth, sc.truth, e.time_us());
    ++st.ticks;
    progress.update(static_cast<double>(e.time_us()) * 1e-6);
  }
  st.sim_time_s = static_cast<double>(e.time_us()) * 1e-6;
  loop.finish(&st);
  st.clamped = e.world().clamped_commands();
  st.final_hash = e.world().state_hash();
  out.send(channels::kRunSummary, make_summary(s, st, e.time_us()), e.time_us());
  if (rec) rec->finish();
  if (at_end) at_end(e);
  return st;
}

}  // namespace shoal::sim
