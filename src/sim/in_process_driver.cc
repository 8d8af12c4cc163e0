// In process: the engine calls the vision and controller cores directly, one robot at a time.
#include "drivers.h"


#include <lcm/lcm-cpp.hpp>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "shoal/bus.h"
#include "shoal/channels.h"
#include "shoal/controller/controller.h"
#include "shoal/convert.h"
#include "shoal/depth_t.hpp"
#include "shoal/fin_cmd_t.hpp"
#include "shoal/hello_t.hpp"
#include "shoal/image_t.hpp"
#include "shoal/led_rays_t.hpp"
#include "shoal/leader_estimate_t.hpp"
#include "shoal/run_info_t.hpp"
#include "shoal/run_summary_t.hpp"
#include "shoal/sim/engine.h"
#include "shoal/sim/renderer.h"
#include "shoal/tick_t.hpp"
#include "shoal/truth_t.hpp"
#include "shoal/version.h"
#include "shoal/vision/blobs_message.h"
#include "shoal/vision/vision.h"
#include "shoal/vision_blobs_t.hpp"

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

  const vision::VisionParams vp = vision::load_vision_params(ConfigNode(s.vision));
  std::vector<std::unique_ptr<vision::Vision>> visions(s.robots.size());
  std::vector<controller::Controller> ctrls;
  for (const RobotSpec& r : s.robots) {
    if (r.role == Role::kFollower) visions[static_cast<size_t>(r.id)] = std::make_unique<vision::Vision>(s.robot, vp);
    ctrls.push_back(controller::Controller::from_scenario(s, r.id));
  }
  // Rendered: each follower's vision runs on the render thread that made its images, right
  // after them (Engine::on_images), so the visions of a stop share the render threads; its
  // estimate is published in the robots' order below, as before. Its time is in "render".
  std::vector<const LeaderEstimate*> estimates(s.robots.size(), nullptr);
  if (e.rendered()) {
    e.on_images([&](int id, const uint8_t* left, const uint8_t* right) {
      estimates[static_cast<size_t>(id)] =
          &visions[static_cast<size_t>(id)]->process(left, right, e.time_us(), e.tick());
    });
  }
  Scratch sc;
  vision_blobs_t blobs_msg;  // as shoal-vision publishes after each image cycle's estimate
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
      const double depth = send_sensors(e, id, out, sc, &st);
      const LeaderEstimate* est = nullptr;
      if (e.is_follower(id)) {
        vision::Vision& v = *visions[static_cast<size_t>(id)];
        StageTimer t(&st, "vision");
        if (e.rendered()) {
          // The same two images the vision process would pair, left and right of this tick,
          // seen on the render thread (send_sensors rendered them).
          est = estimates[static_cast<size_t>(id)];
          estimates[static_cast<size_t>(id)] = nullptr;
          if (est == nullptr) throw std::logic_error("in-process vision: no estimate this stop");
        } else {
          const auto& rays = e.led_rays(id);
          est = &v.process_rays(rays.data(), static_cast<int>(rays.size()), e.time_us(), e.tick());
        }
        to_message(*est, &sc.estimate);
        sc.estimate.robot_id = id;
        sc.estimate.processing_ms = 0.0f;
        out.send(channels::leader(id), sc.estimate, e.time_us());
        if (e.rendered() && out.active()) {
          vision::to_message(v, &blobs_msg);
          blobs_msg.robot_id = id;
          out.send(channels::blobs(id), blobs_msg, e.time_us());
        }
        ++st.cycles[proc_name("vision", id)];
      }
      controller::ControllerInputs in;
      in.utime = e.time_us();
      in.estimate = est;
      in.has_depth = true;
      in.depth_m = depth;
      const FinCommand& cmd = [&]() -> const FinCommand& {
        StageTimer t(&st, "controller");
        return ctrls[static_cast<size_t>(id)].step(in);
      }();
      out.send(channels::fins(id), to_message(cmd, e.time_us(), e.tick(), id), e.time_us());
      e.set_command(id, cmd);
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
