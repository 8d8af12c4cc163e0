// The in-process run, stop by stop: see shoal/sim/session.h.
#include "shoal/sim/session.h"

#include <stdexcept>
#include <string>

#include "shoal/channels.h"
#include "shoal/controller/node.h"
#include "shoal/convert.h"
#include "shoal/node_transport.h"
#include "shoal/vision/node.h"

#include "driver_util.h"
#include "log_writer.h"
#include "outbox.h"

namespace shoal::sim {

// Each robot's vision and controller are the nodes the robot runs, cycle for cycle as the
// processes run them in lockstep; what they say is held (HeldOutputs) and sent on in the
// robots' order.
struct Session::Robot {
  explicit Robot(bool blobs) : held(blobs) {}
  HeldOutputs held;
  std::unique_ptr<vision::VisionNode> vision;
  std::unique_ptr<controller::ControllerNode> controller;
};

// The run's log and what writes to it.
struct Session::Log {
  Log(const RunOptions& opt, RunStats* st)
      : rec(opt.log_path.empty() ? nullptr : std::make_unique<LogWriter>(opt.log_path)),
        out(nullptr, rec.get(), st) {
    out.set_log_images(opt.log_images);
  }
  std::unique_ptr<LogWriter> rec;
  Outbox out;
  Scratch sc;
};

Session::Session(const Scenario& s, const RunOptions& opt, PerceptionMode perception,
                 const std::vector<int>& external, RunStats* st)
    : engine_(s, perception), st_(st), log_(std::make_unique<Log>(opt, st)),
      external_(s.robots.size(), false), depth_(s.robots.size()) {
  for (int id : external) {
    if (id < 0 || id >= static_cast<int>(s.robots.size())) {
      throw std::invalid_argument("external robot " + std::to_string(id) + ": the scenario has " +
                                  std::to_string(s.robots.size()) + " robots");
    }
    external_[static_cast<size_t>(id)] = true;
  }
  log_->out.send(channels::kRunInfo, make_run_info(s, opt, perception), 0);
  const vision::VisionParams vp = vision::load_vision_params(ConfigNode(s.vision));
  for (const RobotSpec& r : s.robots) {
    robots_.push_back(std::make_unique<Robot>(engine_.rendered() && log_->out.active()));
    if (external_[static_cast<size_t>(r.id)]) continue;
    Robot& rb = *robots_.back();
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
  // estimate is published in the robots' order in serve(). Its time is in "render".
  if (engine_.rendered()) {
    engine_.on_images([this](int id, const uint8_t* left, const uint8_t* right) {
      Robot& r = *robots_[static_cast<size_t>(id)];
      if (r.vision) r.vision->on_frames(engine_.time_us(), engine_.tick(), left, right);
    });
  }
}

Session::~Session() = default;

bool Session::next_stop() {
  StageTimer t(st_, "physics");
  return engine_.next_stop();
}

void Session::serve() {
  Outbox& out = log_->out;
  Scratch& sc = log_->sc;
  external_due_.clear();
  for (int id : engine_.due()) {
    send_sensors(engine_, id, out, sc, st_);
    Robot& r = *robots_[static_cast<size_t>(id)];
    if (!r.controller) {
      depth_[static_cast<size_t>(id)] = sc.depth;
      external_due_.push_back(id);
      continue;
    }
    {
      StageTimer t(st_, "controller");
      r.controller->on_depth(sc.depth, 0.0);  // a leader's cycle; a follower's waits
    }
    if (r.vision) {
      {
        StageTimer t(st_, "vision");
        // Rendered: the same two images the vision process would pair, left and right of this
        // tick, seen on the render thread (send_sensors rendered them).
        if (!engine_.rendered()) {
          const auto& rays = engine_.led_rays(id);
          r.vision->on_rays(rays.data(), static_cast<int>(rays.size()), engine_.time_us(),
                            engine_.tick());
        }
        if (r.held.estimate == nullptr) {
          throw std::logic_error("in-process vision: no estimate this stop");
        }
        out.send(channels::leader(id), *r.held.estimate, engine_.time_us());
        if (r.held.blobs) out.send(channels::blobs(id), *r.held.blobs, engine_.time_us());
      }
      ++st_->cycles[proc_name("vision", id)];
      StageTimer t(st_, "controller");
      r.controller->on_estimate(*r.held.estimate, 0.0);
    }
    if (!r.held.has_fins) throw std::logic_error("in-process controller: no command this stop");
    out.send(channels::fins(id), r.held.fins, engine_.time_us());
    engine_.set_command(id, from_message(r.held.fins));
    r.held.clear();
    ++st_->cycles[proc_name("controller", id)];
  }
  engine_.fill_truth(&sc.truth);
  out.send(channels::kTruth, sc.truth, engine_.time_us());
  ++st_->ticks;
}

void Session::set_fins(int id, const fin_cmd_t& m) {
  if (id < 0 || id >= static_cast<int>(external_.size()) || !external_[static_cast<size_t>(id)]) {
    throw std::invalid_argument("set_fins: robot " + std::to_string(id) + " is not external");
  }
  log_->out.send(channels::fins(id), m, engine_.time_us());
  engine_.set_command(id, from_message(m));
}

void Session::finish() {
  if (finished_) return;
  finished_ = true;
  st_->sim_time_s = static_cast<double>(engine_.time_us()) * 1e-6;
  st_->clamped = engine_.world().clamped_commands();
  st_->final_hash = engine_.world().state_hash();
  log_->out.send(channels::kRunSummary, make_summary(engine_.scenario(), *st_, engine_.time_us()),
                 engine_.time_us());
  if (log_->rec) log_->rec->finish();
}

}  // namespace shoal::sim
