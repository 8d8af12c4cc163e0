#include "driver_util.h"

#include "shoal/cpu.h"

#include "shoal/channels.h"
#include "shoal/version.h"

namespace shoal::sim {

std::string run_id_for(const Scenario& s) { return s.name + "-seed" + std::to_string(s.seed); }

run_info_t make_run_info(const Scenario& s, const RunOptions& opt, PerceptionMode perception) {
  run_info_t m;
  m.utime = 0;
  m.run_id = run_id_for(s);
  m.version = kVersion;
  m.scenario_name = s.name;
  m.scenario_path = s.file;
  m.scenario_yaml = s.text;
  m.robot_model_yaml = s.robot_model_text;
  m.seed = s.seed;
  m.mode = run_mode_name(opt.mode);
  m.perception = perception_name(perception);
  return m;
}

run_summary_t make_summary(const Scenario& s, const RunStats& st, int64_t utime) {
  run_summary_t m;
  m.utime = utime;
  m.run_id = run_id_for(s);
  m.sim_time_s = st.sim_time_s;
  m.wall_time_s = st.wall_time_s;
  m.real_time_factor = st.real_time_factor();
  m.ticks = st.ticks;
  m.sent = static_cast<int64_t>(st.sent);
  m.received = static_cast<int64_t>(st.received);
  m.dropped = static_cast<int64_t>(st.dropped);
  m.late = static_cast<int64_t>(st.late);
  m.missing = static_cast<int64_t>(st.missing);
  m.clamped = static_cast<int64_t>(st.clamped);
  m.interrupted = st.interrupted;
  m.events = st.events;
  m.num_events = static_cast<int32_t>(m.events.size());
  m.failed = st.failed;
  m.num_failed = static_cast<int32_t>(m.failed.size());
  m.final_hash = static_cast<int64_t>(st.final_hash);
  return m;
}


image_t image_header(const Engine& e, int id, int cam) {
  image_t m;
  m.utime = e.time_us();
  m.tick = e.tick();
  m.robot_id = id;
  m.camera = static_cast<int8_t>(cam);
  m.width = static_cast<int16_t>(e.image_width());
  m.height = static_cast<int16_t>(e.image_height());
  m.pixel_format = image_t::FORMAT_GRAY8;
  m.size = m.width * m.height;
  return m;
}

void fill_rays(const std::vector<Eigen::Vector3d>& rays, Engine& e, int id, led_rays_t* m) {
  m->utime = e.time_us();
  m->tick = e.tick();
  m->robot_id = id;
  m->num_rays = static_cast<int16_t>(rays.size());
  m->rays.resize(rays.size());
  for (size_t i = 0; i < rays.size(); ++i) m->rays[i].assign(rays[i].data(), rays[i].data() + 3);
}

// Publishes the sensors of one due robot; returns its depth reading.
double send_sensors(Engine& e, int id, Outbox& out, Scratch& sc, RunStats* st,
                    bool images_sent) {
  {
    // The depth first: its controller reads it while the images are made, not in the way of
    // its vision's wake-up that follows them.
    StageTimer t(st, "publish");
    sc.depth.utime = e.time_us();
    sc.depth.tick = e.tick();
    sc.depth.robot_id = id;
    sc.depth.depth_m = e.depth_reading(id);
    out.send_robot(id, channels::depth(id), sc.depth, e.time_us());
  }
  if (e.is_follower(id)) {
    StageTimer t(st, e.rendered() ? "render" : "analytic rays");
    if (e.rendered()) {
      e.image(id, 1);
      e.image(id, 0);
    } else {
      e.led_rays(id);
    }
  }
  StageTimer t(st, "publish");
  if (e.is_follower(id) && out.active()) {
    if (e.rendered()) {
      // The robot's cameras are captured right, then left.
      for (int cam : {1, 0}) {
        const std::string channel = cam ? channels::cam_right(id) : channels::cam_left(id);
        if (images_sent) {
          out.log_sent_image(channel, image_header(e, id, cam), e.image(id, cam), e.time_us());
        } else if (out.wants_images()) {
          out.send_image(id, channel, image_header(e, id, cam), e.image(id, cam), e.time_us());
        }
      }
    } else {
      fill_rays(e.led_rays(id), e, id, &sc.rays);
      out.send_camera(id, channels::led_rays(id), sc.rays, e.time_us());
    }
  }
  return sc.depth.depth_m;
}


LoopClock::LoopClock(const RunOptions& opt) : opt_(opt) {
  if (opt_.on_loop) opt_.on_loop(LoopEdge::kStart);
  t0_ = SteadyClock::now();
  cpu0_ = process_cpu_s();
}

void LoopClock::finish(RunStats* st) const {
  st->wall_time_s = seconds_since(t0_);
  st->cpu_s = process_cpu_s() - cpu0_;
  if (opt_.on_loop) opt_.on_loop(LoopEdge::kEnd);
}

std::string proc_name(const char* role, int id) { return std::string(role) + " R" + std::to_string(id); }

}  // namespace shoal::sim
