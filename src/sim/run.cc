#include "shoal/sim/run.h"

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
#include "shoal/vision/vision.h"

namespace shoal::sim {
namespace {

using SteadyClock = std::chrono::steady_clock;

double seconds_since(SteadyClock::time_point t0) {
  return std::chrono::duration<double>(SteadyClock::now() - t0).count();
}

// Accumulates wall time into one of RunStats' stages while in scope.
class StageTimer {
 public:
  StageTimer(RunStats* st, const char* stage) : st_(st), stage_(stage), t0_(SteadyClock::now()) {}
  ~StageTimer() { st_->stage_s[stage_] += seconds_since(t0_); }
  StageTimer(const StageTimer&) = delete;
  StageTimer& operator=(const StageTimer&) = delete;

 private:
  RunStats* st_;
  const char* stage_;
  SteadyClock::time_point t0_;
};

// An LCM log stamped with simulation time, so that a run's log is the same however fast it ran.
// A thread of its own writes it, keeping the disk off the lockstep's critical path: events keep
// their order, their buffers are recycled (no allocation once warm), and the queue is bounded,
// so when the disk falls behind the sim waits rather than dropping anything. A failed write
// stops the run with the reason (finish(), or the next write()).
class Recorder {
 public:
  explicit Recorder(const std::string& path) : path_(path), log_(path, "w") {
    if (!log_.good()) throw std::runtime_error("cannot write the log file '" + path + "'");
    thread_ = std::thread([this] { drain(); });
  }
  ~Recorder() { stop(); }  // an error has been thrown by then, or the run is unwinding anyway
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  void write(const std::string& channel, const void* data, int size, int64_t utime) {
    std::unique_lock<std::mutex> lock(mu_);
    not_full_.wait(lock, [&] { return queued_bytes_ < kMaxQueuedBytes || !error_.empty(); });
    if (!error_.empty()) throw std::runtime_error(error_);
    Event ev;
    if (!spare_.empty()) {
      ev = std::move(spare_.back());
      spare_.pop_back();
    }
    ev.channel.assign(channel);
    ev.utime = utime;
    const auto* bytes = static_cast<const uint8_t*>(data);
    ev.data.assign(bytes, bytes + size);
    queued_bytes_ += static_cast<size_t>(size);
    queue_.push_back(std::move(ev));
    // Wake the writer for a batch, not for every message (a wake-up costs more than a write).
    const bool wake = queued_bytes_ >= kBatchBytes && !wake_sent_;
    if (wake) wake_sent_ = true;
    lock.unlock();
    if (wake) not_empty_.notify_one();
  }

  // Writes out everything queued and closes the file. Throws naming the file when a write failed.
  void finish() {
    stop();
    if (error_.empty() && std::fflush(log_.getFilePtr()) != 0) {
      error_ = "writing the log file '" + path_ + "' failed: " + std::strerror(errno);
    }
    if (!error_.empty()) throw std::runtime_error(error_);
  }

 private:
  struct Event {
    std::string channel;
    int64_t utime = 0;
    std::vector<uint8_t> data;
  };
  static constexpr size_t kMaxQueuedBytes = size_t{64} << 20;
  // The writer wakes for this much, or after kFlushEvery with whatever is queued.
  static constexpr size_t kBatchBytes = size_t{1} << 20;
  static constexpr std::chrono::milliseconds kFlushEvery{100};

  void stop() {
    {
      std::lock_guard<std::mutex> lock(mu_);
      finished_ = true;
    }
    not_empty_.notify_one();
    if (thread_.joinable()) thread_.join();
  }

  void drain() {
    std::vector<Event> batch;
    std::unique_lock<std::mutex> lock(mu_);
    while (true) {
      not_empty_.wait_for(lock, kFlushEvery, [&] { return finished_ || wake_sent_; });
      wake_sent_ = false;
      if (queue_.empty()) {
        if (finished_) return;  // finished and written out
        continue;
      }
      batch.clear();
      while (!queue_.empty()) {
        batch.push_back(std::move(queue_.front()));
        queue_.pop_front();
      }
      lock.unlock();
      std::string failure;
      size_t bytes = 0;
      for (Event& ev : batch) {
        bytes += ev.data.size();
        if (!failure.empty()) continue;
        lcm::LogEvent le;
        le.eventnum = 0;  // LogFile numbers events itself
        le.timestamp = ev.utime;
        le.channel = ev.channel;
        le.datalen = static_cast<int32_t>(ev.data.size());
        le.data = ev.data.data();
        if (log_.writeEvent(&le) != 0) {
          failure = "writing the log file '" + path_ + "' failed: " + std::strerror(errno);
        }
      }
      lock.lock();
      if (!failure.empty() && error_.empty()) error_ = failure;
      queued_bytes_ -= bytes;
      for (Event& ev : batch) spare_.push_back(std::move(ev));
      not_full_.notify_all();
    }
  }

  std::string path_;
  lcm::LogFile log_;
  std::mutex mu_;
  std::condition_variable not_empty_, not_full_;
  std::deque<Event> queue_;
  std::vector<Event> spare_;
  size_t queued_bytes_ = 0;
  bool wake_sent_ = false;
  bool finished_ = false;
  std::string error_;
  std::thread thread_;
};

// Encodes a message once and sends it to the bus and/or the log. A robot's own channels go to
// its robot bus or camera bus where it has them (see RobotBus in bus.h).
class Outbox {
 public:
  Outbox(Bus* bus, Recorder* rec, RunStats* st) : bus_(bus), rec_(rec), st_(st) {}
  // False when nothing would be sent anywhere (an in-process run without a log).
  bool active() const { return bus_ || rec_; }
  // Camera images stay out of the log when false (they still go to the bus).
  void set_log_images(bool on) { log_images_ = on; }
  // False when a camera image would go nowhere.
  bool wants_images() const { return bus_ || (rec_ && log_images_); }
  // Robot `id`'s own buses (nullptr: the main bus). Owned by the caller.
  void set_robot_buses(int id, Bus* robot_bus, Bus* camera_bus) {
    const size_t i = static_cast<size_t>(id);
    if (robot_.size() <= i) robot_.resize(i + 1, nullptr);
    if (camera_.size() <= i) camera_.resize(i + 1, nullptr);
    robot_[i] = robot_bus;
    camera_[i] = camera_bus;
  }
  // To the main bus.
  template <class M>
  void send(const std::string& channel, const M& m, int64_t utime) {
    send_on(bus_, channel, m, utime);
  }
  // To robot `id`'s bus, and to the main bus too when it has a bus of its own.
  template <class M>
  void send_robot(int id, const std::string& channel, const M& m, int64_t utime) {
    Bus* rb = at(robot_, id);
    send_on(rb ? rb : bus_, channel, m, utime);
    if (rb && bus_) bus_->publish_raw(channel, buf_.data(), static_cast<int>(buf_.size()));
  }
  // To robot `id`'s camera bus only.
  template <class M>
  void send_camera(int id, const std::string& channel, const M& m, int64_t utime) {
    Bus* cb = at(camera_, id);
    send_on(cb ? cb : bus_, channel, m, utime);
  }
  // A camera image: like send_camera, logged only when images are (set_log_images).
  void send_image(int id, const std::string& channel, const image_t& m, int64_t utime) {
    Bus* cb = at(camera_, id);
    send_on(cb ? cb : bus_, channel, m, utime, log_images_);
  }
  // Publishes the last message sent once more on robot `id`'s camera bus and, with
  // `robot_bus_too`, its robot bus, where it has them (not logged again).
  void repeat_on_robot_buses(int id, bool robot_bus_too) {
    for (Bus* b : {robot_bus_too ? at(robot_, id) : nullptr, at(camera_, id)}) {
      if (b) b->publish_raw(last_channel_, buf_.data(), static_cast<int>(buf_.size()));
    }
  }

 private:
  static Bus* at(const std::vector<Bus*>& v, int id) {
    return static_cast<size_t>(id) < v.size() ? v[static_cast<size_t>(id)] : nullptr;
  }
  template <class M>
  void send_on(Bus* bus, const std::string& channel, const M& m, int64_t utime,
               bool to_log = true) {
    if (!bus && !(rec_ && to_log)) return;
    const int size = m.getEncodedSize();
    buf_.resize(static_cast<size_t>(size));
    m.encode(buf_.data(), 0, size);
    last_channel_ = channel;
    if (bus) bus->publish_raw(channel, buf_.data(), size);
    if (rec_ && to_log) rec_->write(channel, buf_.data(), size, utime);
    ++st_->sent;
  }

  Bus* bus_;
  Recorder* rec_;
  RunStats* st_;
  std::vector<Bus*> robot_, camera_;
  std::vector<uint8_t> buf_;
  std::string last_channel_;
  bool log_images_ = true;
};

std::string run_id_for(const Scenario& s) { return s.name + "-seed" + std::to_string(s.seed); }

run_info_t make_run_info(const Scenario& s, const RunOptions& opt, const std::string& perception) {
  run_info_t m;
  m.utime = 0;
  m.run_id = run_id_for(s);
  m.version = kVersion;
  m.scenario_name = s.name;
  m.scenario_path = s.file;
  m.scenario_yaml = s.text;
  m.robot_model_yaml = s.robot_model_text;
  m.seed = s.seed;
  m.mode = opt.mode;
  m.perception = perception;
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

// Messages reused every stop: nothing is allocated per tick once they have grown.
struct Scratch {
  image_t image;
  depth_t depth;
  led_rays_t rays;
  truth_t truth;
  leader_estimate_t estimate;
  tick_t tick;
};

void fill_image(Engine& e, int id, int cam, image_t* m) {
  m->utime = e.time_us();
  m->tick = e.tick();
  m->robot_id = id;
  m->camera = static_cast<int8_t>(cam);
  m->width = static_cast<int16_t>(e.image_width());
  m->height = static_cast<int16_t>(e.image_height());
  m->pixel_format = image_t::FORMAT_GRAY8;
  m->size = m->width * m->height;
  const uint8_t* px = e.image(id, cam);
  m->data.assign(px, px + m->size);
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
double send_sensors(Engine& e, int id, Outbox& out, Scratch& sc, RunStats* st) {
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
      if (out.wants_images()) {
        // The robot's cameras are captured right, then left.
        fill_image(e, id, 1, &sc.image);
        out.send_image(id, channels::cam_right(id), sc.image, e.time_us());
        fill_image(e, id, 0, &sc.image);
        out.send_image(id, channels::cam_left(id), sc.image, e.time_us());
      }
    } else {
      fill_rays(e.led_rays(id), e, id, &sc.rays);
      out.send_camera(id, channels::led_rays(id), sc.rays, e.time_us());
    }
  }
  sc.depth.utime = e.time_us();
  sc.depth.tick = e.tick();
  sc.depth.robot_id = id;
  sc.depth.depth_m = e.depth_reading(id);
  out.send_robot(id, channels::depth(id), sc.depth, e.time_us());
  return sc.depth.depth_m;
}

class Progress {
 public:
  Progress(bool on, double duration) : on_(on), duration_(duration), t0_(SteadyClock::now()) {}
  void update(double sim_t) {
    if (!on_) return;
    const double w = seconds_since(t0_);
    if (w < next_) return;
    next_ = w + 2.0;
    std::fprintf(stderr, "shoal-sim: t = %7.1f / %.0f s   %6.1fx real time\n", sim_t, duration_,
                 w > 0 ? sim_t / w : 0.0);
  }

 private:
  bool on_;
  double duration_;
  SteadyClock::time_point t0_;
  double next_ = 2.0;
};

std::string proc_name(const char* role, int id) { return std::string(role) + " R" + std::to_string(id); }

// ---------------------------------------------------------------------------------------------
RunStats run_in_process(const Scenario& s, const RunOptions& opt, const std::string& perception,
                        const std::function<void(Engine&)>& at_end = nullptr) {
  RunStats st;
  Engine e(s, perception);
  std::unique_ptr<Recorder> rec;
  if (!opt.log_path.empty()) rec = std::make_unique<Recorder>(opt.log_path);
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
  Scratch sc;
  Progress progress(opt.progress, s.duration_s);
  const auto t0 = SteadyClock::now();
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
          // Same two images the vision process would pair: left and right of this tick.
          est = &v.process(e.image(id, 0), e.image(id, 1), e.time_us(), e.tick());
        } else {
          const auto& rays = e.led_rays(id);
          est = &v.process_rays(rays.data(), static_cast<int>(rays.size()), e.time_us(), e.tick());
        }
        to_message(*est, &sc.estimate);
        sc.estimate.robot_id = id;
        sc.estimate.processing_ms = 0.0f;
        out.send(channels::leader(id), sc.estimate, e.time_us());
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
  st.wall_time_s = seconds_since(t0);
  st.clamped = e.world().clamped_commands();
  st.final_hash = e.world().state_hash();
  out.send(channels::kRunSummary, make_summary(s, st, e.time_us()), e.time_us());
  if (rec) rec->finish();
  if (at_end) at_end(e);
  return st;
}

// ---------------------------------------------------------------------------------------------
// Over LCM: the robot-side processes run separately.
class BusRun {
 public:
  BusRun(const Scenario& s, const RunOptions& opt, const std::string& perception)
      : s_(s), opt_(opt), perception_(perception), bus_(opt.lcm_url), e_(s, perception) {
    if (!opt.log_path.empty()) rec_ = std::make_unique<Recorder>(opt.log_path);
    out_ = std::make_unique<Outbox>(&bus_, rec_.get(), &st_);
    out_->set_log_images(opt.log_images);
    const size_t n = s.robots.size();
    const RobotBus rb = parse_robot_bus(opt.robot_bus);
    robot_bus_url_.resize(n);
    camera_bus_url_.resize(n);
    for (const RobotSpec& r : s.robots) {
      const size_t i = static_cast<size_t>(r.id);
      robot_bus_url_[i] = robot_bus_url(bus_.url(), r.id, rb);
      camera_bus_url_[i] = camera_bus_url(bus_.url(), r.id, rb);
      if (robot_bus_url_[i] == bus_.url()) continue;
      // Publish only: LCM opens no receive socket before a subscription.
      robot_buses_.push_back(std::make_unique<Bus>(robot_bus_url_[i]));
      Bus* robot_bus = robot_buses_.back().get();
      Bus* camera_bus = nullptr;
      if (r.role == Role::kFollower) {
        robot_buses_.push_back(std::make_unique<Bus>(camera_bus_url_[i]));
        camera_bus = robot_buses_.back().get();
      }
      out_->set_robot_buses(r.id, robot_bus, camera_bus);
    }
    latest_.resize(n);
    answered_tick_.assign(n, -1);
    ctrl_alive_.assign(n, true);
    ctrl_rejoining_.assign(n, false);
    ctrl_last_hello_.assign(n, -1e9);
    vision_last_hello_.assign(n, -1e9);
    vision_silent_.assign(n, false);
    for (const char* ch : {channels::kTruth, channels::kTick, channels::kRunInfo,
                           channels::kRunSummary, "LCM_SELF_TEST"}) {
      own_.insert(ch);
    }
    for (size_t i = 0; i < n; ++i) {
      const int id = static_cast<int>(i);
      for (const std::string& ch : {channels::cam_left(id), channels::cam_right(id),
                                    channels::depth(id), channels::led_rays(id)}) {
        own_.insert(ch);
      }
    }
    subs_.push_back(bus_.subscribe<hello_t>(
        channels::kHello, [this](const std::string&, const hello_t& m) { on_hello(m); }));
    subs_.push_back(bus_.subscribe<fin_cmd_t>(
        "SHOAL_R[0-9]+_FINS", [this](const std::string&, const fin_cmd_t& m) { on_fins(m); }));
    subs_.push_back(bus_.subscribe_raw("SHOAL_R[0-9]+_LEADER",
                                       [this](const std::string& ch, const void*, int) {
                                         count_estimate(ch);
                                         return true;
                                       }));
    if (rec_) {
      // Everything else on the bus, the other processes' messages and any foreign ones. The
      // sim's own messages come back too (multicast loops back to every socket of the host):
      // they are excluded in the pattern, so that LCM drops them before waking this thread.
      std::string own;
      for (const std::string& ch : own_) own += (own.empty() ? "" : "|") + ch;
      subs_.push_back(bus_.subscribe_raw("(?!(" + own + ")$).*",
                                         [this](const std::string& ch, const void* d, int n) {
                                           if (!own_.count(ch)) rec_->write(ch, d, n, e_.time_us());
                                           return true;
                                         }));
    }
    t0_ = SteadyClock::now();
  }

  RunStats run() {
    out_->send(channels::kRunInfo, make_run_info(s_, opt_, perception_), 0);
    if (opt_.mode == "lockstep") handshake();
    const auto t_start = SteadyClock::now();
    Progress progress(opt_.progress, s_.duration_s);
    Scratch sc;
    while (true) {
      {
        // Real time: the physics keeps pace with the wall clock step by step, and a fin command
        // applies from the step after it arrives, as on the robot.
        const bool paced = opt_.mode == "realtime";
        StageTimer t(&st_, paced ? "physics paced to the wall clock" : "physics");
        if (!e_.next_stop(paced ? pace_ : nullptr)) break;
      }
      if (opt_.should_stop && opt_.should_stop()) {
        st_.interrupted = true;
        break;
      }
      if (opt_.mode == "realtime") wait_for_wall_time(e_.time_us());
      for (int id : e_.due()) send_sensors(e_, id, *out_, sc, &st_);
      {
        StageTimer t(&st_, "publish");
        e_.fill_truth(&sc.truth);
        out_->send(channels::kTruth, sc.truth, e_.time_us());
        send_tick(sc, false);
      }
      if (opt_.mode == "lockstep") {
        StageTimer t(&st_, "waiting for fin commands");
        collect_lockstep();
      } else {
        apply_latest_realtime();
      }
      ++st_.ticks;
      progress.update(static_cast<double>(e_.time_us()) * 1e-6);
    }
    send_tick(sc, true);
    // The loop's wall time ends here: what follows is not simulation.
    const auto t_end = SteadyClock::now();
    // Let the processes see the final tick and drain their last messages into the log.
    while (std::chrono::duration<double>(SteadyClock::now() - t_end).count() < 0.2) bus_.handle(20);
    st_.sim_time_s = static_cast<double>(e_.time_us()) * 1e-6;
    st_.wall_time_s = std::chrono::duration<double>(t_end - t_start).count();
    st_.received = bus_.stats().received;
    st_.dropped = bus_.stats().decode_errors + bus_.stats().handler_errors;
    st_.clamped = e_.world().clamped_commands();
    st_.final_hash = e_.world().state_hash();
    out_->send(channels::kRunSummary, make_summary(s_, st_, e_.time_us()), e_.time_us());
    if (rec_) rec_->finish();
    return st_;
  }

 private:
  double wall() const { return seconds_since(t0_); }

  void on_hello(const hello_t& m) {
    if (m.robot_id < 0 || m.robot_id >= static_cast<int>(s_.robots.size())) return;
    const size_t i = static_cast<size_t>(m.robot_id);
    const bool vision = m.role == hello_t::ROLE_VISION;
    const std::string& expected = vision ? camera_bus_url_[i] : robot_bus_url_[i];
    if ((m.role == hello_t::ROLE_CONTROLLER || vision) && m.robot_bus_url != expected) {
      // It would wait for inputs that never come: say so instead of timing out.
      const std::string what =
          std::string(vision ? "shoal-vision" : "shoal-controller") + " --robot " +
          std::to_string(m.robot_id) + " listens on " +
          (m.robot_bus_url.empty() ? "an unnamed bus" : m.robot_bus_url) +
          ", but this sim sends its inputs on " + expected +
          ": start both with the same --robot-bus (per-robot or shared)";
      if (bus_mismatch_.insert(what).second) event(what);
      return;
    }
    if (m.role == hello_t::ROLE_CONTROLLER) {
      ctrl_last_hello_[i] = wall();
      // A returning controller is expected again from the next tick on: it missed this one's
      // inputs.
      if (!ctrl_alive_[i] && !ctrl_rejoining_[i]) {
        ctrl_rejoining_[i] = true;
        event("controller R" + std::to_string(m.robot_id) + " rejoined at t = " + sim_time_str());
      }
    } else if (m.role == hello_t::ROLE_VISION) {
      vision_last_hello_[i] = wall();
      if (vision_silent_[i]) {
        vision_silent_[i] = false;
        event("vision R" + std::to_string(m.robot_id) + " rejoined at t = " + sim_time_str());
      }
    }
  }

  void on_fins(const fin_cmd_t& m) {
    if (m.robot_id < 0 || m.robot_id >= static_cast<int>(s_.robots.size())) {
      ++st_.dropped;
      return;
    }
    const size_t i = static_cast<size_t>(m.robot_id);
    ++st_.cycles[proc_name("controller", m.robot_id)];
    if (m.tick < e_.tick()) {
      ++st_.late;  // answers an earlier tick: too late to apply
      if (opt_.mode == "lockstep") return;
    }
    latest_[i] = from_message(m);
    answered_tick_[i] = m.tick;
  }

  void count_estimate(const std::string& ch) {
    // SHOAL_R<id>_LEADER
    const int id = std::atoi(ch.c_str() + 7);
    ++st_.cycles[proc_name("vision", id)];
  }

  void event(const std::string& what) {
    st_.events.push_back(what);
    std::fprintf(stderr, "shoal-sim: %s\n", what.c_str());
  }

  std::string sim_time_str() const {
    char b[32];
    std::snprintf(b, sizeof b, "%.1f s", static_cast<double>(e_.time_us()) * 1e-6);
    return b;
  }

  void handshake() {
    hello_t me;
    me.role = hello_t::ROLE_SIM;
    me.robot_id = -1;
    me.pid = static_cast<int32_t>(getpid());
    me.version = kVersion;
    me.run_id = run_id_for(s_);
    const double deadline = wall() + opt_.handshake_timeout_s;
    double next_hello = 0.0;
    const std::string robot_buses =
        robot_buses_.empty()
            ? "the same bus"
            : "buses per robot, port + " + std::to_string(kRobotPortOffset) + " + id and port + " +
                  std::to_string(kCameraPortOffset) + " + id for the cameras";
    std::fprintf(stderr,
                 "shoal-sim: waiting for %zu controllers and %d visions on %s (robot inputs: "
                 "%s)\n",
                 s_.robots.size(), static_cast<int>(s_.robots.size()) - s_.num_leaders(),
                 bus_.url().c_str(), robot_buses.c_str());
    while (true) {
      if (wall() >= next_hello) {
        me.utime = 0;
        bus_.publish(channels::kHello, me);
        for (auto& rb : robot_buses_) rb->publish(channels::kHello, me);
        next_hello = wall() + 0.2;
      }
      bus_.handle(50);
      if (!bus_mismatch_.empty()) throw std::runtime_error(*bus_mismatch_.begin());
      const std::vector<std::string> missing = missing_processes();
      if (missing.empty()) break;
      if (wall() > deadline) {
        std::string names;
        for (const auto& m : missing) names += (names.empty() ? "" : ", ") + m;
        throw std::runtime_error("lockstep handshake timed out after " +
                                 std::to_string(static_cast<int>(opt_.handshake_timeout_s)) +
                                 " s: no announcement from " + names +
                                 " (start them with --lcm-url " + bus_.url() + ")");
      }
    }
  }

  std::vector<std::string> missing_processes() const {
    std::vector<std::string> missing;
    for (const RobotSpec& r : s_.robots) {
      const size_t i = static_cast<size_t>(r.id);
      if (ctrl_last_hello_[i] < 0) missing.push_back("shoal-controller --robot " + std::to_string(r.id));
      if (r.role == Role::kFollower && vision_last_hello_[i] < 0) {
        missing.push_back("shoal-vision --robot " + std::to_string(r.id));
      }
    }
    return missing;
  }

  void send_tick(Scratch& sc, bool final_tick) {
    tick_t& t = sc.tick;
    t.utime = e_.time_us();
    t.tick = e_.tick();
    t.next_utime = e_.time_us() + std::llround(s_.perception.period_s * 1e6);
    t.expected_ids.clear();
    for (size_t i = 0; i < ctrl_rejoining_.size(); ++i) {
      if (ctrl_rejoining_[i]) ctrl_alive_[i] = true;
      ctrl_rejoining_[i] = false;
    }
    if (opt_.mode == "lockstep" && !final_tick) {
      for (int id : e_.due()) {
        if (ctrl_alive_[static_cast<size_t>(id)]) t.expected_ids.push_back(id);
      }
    }
    t.num_expected = static_cast<int32_t>(t.expected_ids.size());
    t.lockstep = opt_.mode == "lockstep";
    t.final_tick = final_tick;
    out_->send(channels::kTick, t, e_.time_us());
    // A robot's processes listen on its own bus: the tick goes there too, after its inputs
    // (two sockets keep no order between them).
    if (final_tick) {
      for (const RobotSpec& r : s_.robots) out_->repeat_on_robot_buses(r.id, true);
    } else {
      // The vision closes its cycle on it; the controller needs only the final tick.
      for (int id : e_.due()) out_->repeat_on_robot_buses(id, false);
    }
  }

  void collect_lockstep() {
    const int64_t k = e_.tick();
    const double deadline = wall() + opt_.response_timeout_s;
    auto pending = [&] {
      for (int id : e_.due()) {
        const size_t i = static_cast<size_t>(id);
        if (ctrl_alive_[i] && answered_tick_[i] != k) return true;
      }
      return false;
    };
    while (pending() && wall() < deadline) bus_.handle(static_cast<int>(std::max(1.0, (deadline - wall()) * 1000.0)));
    for (int id : e_.due()) {
      const size_t i = static_cast<size_t>(id);
      if (!ctrl_alive_[i]) {
        e_.set_command(id, FinCommand{});
        continue;
      }
      if (answered_tick_[i] == k) {
        e_.set_command(id, latest_[i]);
      } else {
        ctrl_alive_[i] = false;
        ++st_.missing;
        const std::string name = "shoal-controller --robot " + std::to_string(id);
        if (std::find(st_.failed.begin(), st_.failed.end(), name) == st_.failed.end()) {
          st_.failed.push_back(name);
        }
        event(name + " did not answer tick " + std::to_string(k) + " (t = " + sim_time_str() +
              ") within " + std::to_string(opt_.response_timeout_s).substr(0, 4) +
              " s: its fins are off and the run goes on without it until it announces itself again");
        e_.set_command(id, FinCommand{});
      }
    }
    check_visions();
  }

  void check_visions() {
    const double now = wall();
    for (const RobotSpec& r : s_.robots) {
      const size_t i = static_cast<size_t>(r.id);
      if (r.role != Role::kFollower || vision_silent_[i]) continue;
      // Never heard yet (real time has no handshake): the run's start counts as the last word.
      if (now - std::max(vision_last_hello_[i], 0.0) > 3.0) {
        vision_silent_[i] = true;
        const std::string name = "shoal-vision --robot " + std::to_string(r.id);
        if (std::find(st_.failed.begin(), st_.failed.end(), name) == st_.failed.end()) {
          st_.failed.push_back(name);
        }
        event(name + " has been silent for 3 s (t = " + sim_time_str() + ")");
      }
    }
  }

  void wait_for_wall_time(int64_t t_us) {
    const double target = static_cast<double>(t_us) * 1e-6 / opt_.rate;
    while (true) {
      const double now = seconds_since(rt_start_);
      if (now >= target) break;
      bus_.handle(static_cast<int>(std::max(1.0, (target - now) * 1000.0)));
    }
  }

  void apply_arrived_realtime() {
    bus_.handle(0);
    if (applied_tick_.size() < s_.robots.size()) applied_tick_.assign(s_.robots.size(), -1);
    for (size_t i = 0; i < s_.robots.size(); ++i) {
      if (answered_tick_[i] > applied_tick_[i]) {
        e_.set_command(static_cast<int>(i), latest_[i]);
        applied_tick_[i] = answered_tick_[i];
      }
    }
  }

  void apply_latest_realtime() {
    // Real time: whatever each robot's controller said last applies; a robot due at the
    // previous stop that has not answered yet is counted as missing for that stop.
    bus_.handle(0);
    for (int id : e_.due()) {
      const size_t i = static_cast<size_t>(id);
      if (prev_due_tick_.size() < s_.robots.size()) prev_due_tick_.assign(s_.robots.size(), -1);
      if (prev_due_tick_[i] >= 0 && answered_tick_[i] < prev_due_tick_[i]) ++st_.missing;
      prev_due_tick_[i] = e_.tick();
      e_.set_command(id, latest_[i]);
    }
    check_visions();
  }

  const Scenario& s_;
  RunOptions opt_;
  std::string perception_;
  Bus bus_;
  Engine e_;
  RunStats st_;
  std::unique_ptr<Recorder> rec_;
  std::unique_ptr<Outbox> out_;
  std::vector<std::unique_ptr<Bus>> robot_buses_;
  std::vector<std::string> robot_bus_url_;   // per robot id: where its controller listens
  std::vector<std::string> camera_bus_url_;  // per robot id: where its vision listens
  std::set<std::string> bus_mismatch_;
  std::vector<Subscription> subs_;
  std::set<std::string> own_;
  std::vector<FinCommand> latest_;
  std::vector<int64_t> answered_tick_;
  std::vector<int64_t> prev_due_tick_;
  std::vector<int64_t> applied_tick_;  // real time: the last answer applied, per robot
  std::function<void(int64_t)> pace_ = [this](int64_t t_us) {
    wait_for_wall_time(t_us);
    apply_arrived_realtime();
  };
  std::vector<bool> ctrl_alive_;
  std::vector<bool> ctrl_rejoining_;
  std::vector<double> ctrl_last_hello_;
  std::vector<double> vision_last_hello_;
  std::vector<bool> vision_silent_;
  SteadyClock::time_point t0_;
  SteadyClock::time_point rt_start_ = SteadyClock::now();
};

}  // namespace

RunStats run_scenario(const Scenario& s_in, const RunOptions& opt) {
  Scenario s = s_in;
  if (opt.duration_s > 0) s.duration_s = opt.duration_s;
  const std::string perception = opt.perception.empty() ? s.perception.mode : opt.perception;
  if (perception != "rendered" && perception != "analytic") {
    throw std::runtime_error("unknown perception '" + perception + "': use rendered or analytic");
  }
  if (opt.mode == "in-process") return run_in_process(s, opt, perception);
  if (opt.mode != "lockstep" && opt.mode != "realtime") {
    throw std::runtime_error("unknown mode '" + opt.mode + "'");
  }
  if (!(opt.rate > 0.0)) throw std::runtime_error("--rate must be > 0");
  BusRun run(s, opt, perception);
  return run.run();
}

void write_scenario_snapshots(const Scenario& s_in, const RunOptions& opt, double at_s,
                              const std::string& dir) {
  Scenario s = s_in;
  s.duration_s = at_s;
  const std::string perception = opt.perception.empty() ? s.perception.mode : opt.perception;
  RunOptions o = opt;
  o.log_path.clear();
  run_in_process(s, o, perception, [&](Engine& e) {
    std::vector<RobotPose> poses;
    for (int i = 0; i < e.world().num_robots(); ++i) {
      const RobotState st = e.world().state(i);
      poses.push_back({i, st.position_m, st.yaw_rad, e.leds_on(i)});
    }
    if (e.renderer()) {
      write_snapshots(*e.renderer(), poses, dir);
    } else {
      Renderer r = Renderer::from_scenario(s);
      write_snapshots(r, poses, dir);
    }
  });
}

std::string format_summary(const Scenario& s, const RunOptions& opt, const RunStats& st) {
  std::ostringstream o;
  char b[256];
  std::snprintf(b, sizeof b, "shoal-sim summary: %s (seed %lld), %s, %s perception\n",
                s.name.c_str(), static_cast<long long>(s.seed), opt.mode.c_str(),
                (opt.perception.empty() ? s.perception.mode : opt.perception).c_str());
  o << b;
  std::snprintf(b, sizeof b,
                "  simulated %.1f s in %.2f s wall: %.1fx real time, %lld ticks\n", st.sim_time_s,
                st.wall_time_s, st.real_time_factor(), static_cast<long long>(st.ticks));
  o << b;
  std::snprintf(b, sizeof b,
                "  messages: %llu sent, %llu received, %llu dropped; fin commands: %llu late, "
                "%llu missing; %llu fin values clamped\n",
                static_cast<unsigned long long>(st.sent), static_cast<unsigned long long>(st.received),
                static_cast<unsigned long long>(st.dropped), static_cast<unsigned long long>(st.late),
                static_cast<unsigned long long>(st.missing),
                static_cast<unsigned long long>(st.clamped));
  o << b;
  o << "  wall time by stage:";
  for (const auto& [stage, sec] : st.stage_s) {
    std::snprintf(b, sizeof b, " %s %.2f s (%.0f %%);", stage.c_str(), sec,
                  st.wall_time_s > 0 ? 100.0 * sec / st.wall_time_s : 0.0);
    o << b;
  }
  o << "\n  cycles:";
  for (const auto& [name, n] : st.cycles) o << " " << name << "=" << n;
  o << "\n";
  if (st.interrupted) o << "  interrupted before the scenario's end\n";
  for (const auto& e : st.events) o << "  event: " << e << "\n";
  if (!st.failed.empty()) {
    o << "  processes that stopped answering:";
    for (const auto& f : st.failed) o << " [" << f << "]";
    o << "\n";
  }
  std::snprintf(b, sizeof b, "  final state hash %016llx\n",
                static_cast<unsigned long long>(st.final_hash));
  o << b;
  return o.str();
}

}  // namespace shoal::sim
