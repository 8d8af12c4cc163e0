// Over LCM, in lockstep or real time: the sim publishes sensors and ticks, the robot-side
// processes answer with fin commands (handshake, timeouts, rejoins).
#include "drivers.h"


#include <lcm/lcm-cpp.hpp>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <deque>
#include <functional>
#include <limits>
#include <map>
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
#include "shoal/shm_images.h"
#include "shoal/shm_images_t.hpp"
#include "shoal/sim/engine.h"
#include "shoal/sim/renderer.h"
#include "shoal/tick_t.hpp"
#include "shoal/truth_t.hpp"
#include "shoal/version.h"
#include "shoal/vision/vision.h"

#include "driver_util.h"
#include "log_writer.h"
#include "outbox.h"

namespace shoal::sim {
namespace {

// Over LCM: the robot-side processes run separately.
class BusRun {
 public:
  BusRun(const Scenario& s, const RunOptions& opt, PerceptionMode perception)
      : s_(s), opt_(opt), perception_(perception), bus_(opt.lcm_url), e_(s, perception) {
    if (!opt.log_path.empty()) rec_ = std::make_unique<LogWriter>(opt.log_path);
    out_ = std::make_unique<Outbox>(&bus_, rec_.get(), &st_);
    out_->set_log_images(opt.log_images);
    const size_t n = s.robots.size();
    const RobotBus rb = opt.robot_bus;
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
    for (const auto& [id, name] : opt.controller_names) controller_names_[static_cast<size_t>(id)] = name;
    for (const auto& [id, name] : opt.vision_names) vision_names_[static_cast<size_t>(id)] = name;
    latest_.resize(n);
    answered_tick_.assign(n, -1);
    ctrl_alive_.assign(n, true);
    ctrl_rejoining_.assign(n, false);
    ctrl_last_hello_.assign(n, -1e9);
    ctrl_pid_.assign(n, 0);
    wrong_tick_.assign(n, kNoTick);
    refused_pid_.assign(n, 0);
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
    run_info_ = make_run_info(s_, opt_, perception_);
    out_->send(channels::kRunInfo, run_info_, 0);
    if (opt_.mode == RunMode::kLockstep) handshake();
    const LoopClock loop(opt_);
    Progress progress(opt_.progress, s_.duration_s);
    Scratch sc;
    // Rendered, with every follower's images on a camera bus of its own (the default): a
    // follower's images and its tick copy go out from the render thread that made them, right
    // after them, so that its vision starts while the others' images are rendered, and the
    // sends share the render threads. The driver's thread logs them in the robots' order.
    bool early = e_.rendered();
    for (const RobotSpec& r : s_.robots) {
      if (r.role == Role::kFollower && !out_->camera_bus(r.id)) early = false;
    }
    if (early) {
      make_shm_writers();
      // Through shared memory, the frames are rendered into the segment's next slot, in place.
      e_.image_targets([this](int id, uint8_t** left, uint8_t** right) {
        ShmImageWriter* w = shm_[static_cast<size_t>(id)].get();
        if (!w) return false;
        w->begin(left, right);
        return true;
      });
      e_.on_images([this, &sc](int id, const uint8_t* left, const uint8_t* right) {
        thread_local shm_images_t ref;
        thread_local std::vector<uint8_t> buf;
        Bus* cb = out_->camera_bus(id);
        if (ShmImageWriter* w = shm_[static_cast<size_t>(id)].get()) {
          // One small message, which its vision processes on arrival (no tick copy to wait for).
          w->commit(e_.time_us(), e_.tick(), &ref);
          Outbox::publish_from_thread(cb, channels::cams_shm(id), ref, &buf);
          return;
        }
        Outbox::publish_image_from_thread(cb, channels::cam_right(id), image_header(e_, id, 1),
                                          right, &buf);
        Outbox::publish_image_from_thread(cb, channels::cam_left(id), image_header(e_, id, 0),
                                          left, &buf);
        Outbox::publish_from_thread(cb, channels::kTick, sc.tick, &buf);
      });
    }
    while (true) {
      {
        // Real time: the physics keeps pace with the wall clock step by step, and a fin command
        // applies from the step after it arrives, as on the robot.
        const bool paced = opt_.mode == RunMode::kRealtime;
        StageTimer t(&st_, paced ? "physics paced to the wall clock" : "physics");
        if (!e_.next_stop(paced ? pace_ : nullptr)) break;
      }
      if (opt_.should_stop && opt_.should_stop()) {
        st_.interrupted = true;
        break;
      }
      if (opt_.mode == RunMode::kRealtime) wait_for_wall_time(e_.time_us());
      make_tick(sc, false);
      for (int id : e_.due()) {
        send_sensors(e_, id, *out_, sc, &st_, early);
        // The vision closes its cycle on the tick: on its camera bus it follows the robot's
        // images at once, so that one wake-up reads all three.
        StageTimer t(&st_, "publish");
        if (!early || !e_.is_follower(id)) out_->send_camera_copy(id, channels::kTick, sc.tick);
      }
      {
        StageTimer t(&st_, "publish");
        e_.fill_truth(&sc.truth);
        out_->send(channels::kTruth, sc.truth, e_.time_us());
        // On the main bus the tick follows every robot's sensors and the truth.
        out_->send(channels::kTick, sc.tick, e_.time_us());
      }
      // Again every simulated second, on the bus only (the log has it at its start), so that a
      // process joining late (a viewer, an lcm-logger) still learns what runs.
      if (e_.time_us() >= next_run_info_us_) {
        next_run_info_us_ = e_.time_us() + 1000000;
        if (e_.time_us() > 0) bus_.publish(channels::kRunInfo, run_info_);
      }
      if (opt_.mode == RunMode::kLockstep) {
        StageTimer t(&st_, "waiting for fin commands");
        collect_lockstep();
      } else {
        apply_latest_realtime();
      }
      ++st_.ticks;
      progress.update(static_cast<double>(e_.time_us()) * 1e-6);
    }
    // The loop's wall and CPU time end here, before the final tick (on which the robots'
    // processes leave): what follows is not simulation.
    loop.finish(&st_);
    make_tick(sc, true);
    out_->send(channels::kTick, sc.tick, e_.time_us());
    // Every robot's processes listen on their own buses: the final tick goes there too.
    for (const RobotSpec& r : s_.robots) out_->repeat_on_robot_buses(r.id, true);
    drain_after_final_tick();
    st_.sim_time_s = static_cast<double>(e_.time_us()) * 1e-6;
    st_.received = bus_.stats().received;
    st_.dropped = bus_.stats().dropped();
    st_.clamped = e_.world().clamped_commands();
    st_.final_hash = e_.world().state_hash();
    out_->send(channels::kRunSummary, make_summary(s_, st_, e_.time_us()), e_.time_us());
    if (rec_) rec_->finish();
    return st_;
  }

 private:
  double wall() const { return seconds_since(t0_); }
  bool stop_requested() const { return opt_.should_stop && opt_.should_stop(); }

  // Lets the processes see the final tick and reads their last messages into the log: for
  // kMaxDrain_s, or, once every robot-side process has exited (RunOptions::robots_gone),
  // until the bus has been quiet for 5 ms. A process that has exited has sent everything, and
  // a datagram sent on the host is in the socket when its send returns (a softirq deferred
  // under load takes well under 5 ms).
  void drain_after_final_tick() {
    constexpr double kMaxDrain_s = 0.2;
    constexpr int kQuiet_ms = 5;
    const auto t_end = SteadyClock::now();
    auto left_ms = [&] {
      return static_cast<int>(std::ceil((kMaxDrain_s - seconds_since(t_end)) * 1000.0));
    };
    bool gone = false;
    st_.drain_end = DrainEnd::kFullTime;
    for (int ms = left_ms(); ms > 0; ms = left_ms()) {
      if (gone) {
        if (bus_.handle(std::min(ms, kQuiet_ms)) > 0) continue;
        st_.drain_end = DrainEnd::kRobotsGone;
        break;
      }
      if (opt_.robots_gone) {
        bus_.handle(0);
        gone = opt_.robots_gone(std::min(ms, 2));
      } else {
        bus_.handle(std::min(ms, 20));
      }
    }
    st_.drain_s = seconds_since(t_end);
  }

  // How the messages name a robot's processes: ours by their command line, another by what
  // started it (RunOptions::controller_names, shoal-run --controller ID=CMD).
  std::string controller_name(int id) const {
    const auto it = controller_names_.find(static_cast<size_t>(id));
    return it != controller_names_.end() ? it->second
                                         : "shoal-controller --robot " + std::to_string(id);
  }
  std::string vision_name(int id) const {
    const auto it = vision_names_.find(static_cast<size_t>(id));
    return it != vision_names_.end() ? it->second : "shoal-vision --robot " + std::to_string(id);
  }
  static std::string custom_suffix(const std::map<size_t, std::string>& names, size_t i) {
    const auto it = names.find(i);
    return it != names.end() ? " (" + it->second + ")" : "";
  }

  // Shared-memory frames (RunOptions::image_transport): a segment per follower whose vision is
  // ours, made before the first stop; the others get image_t messages, and so do all from the
  // first segment that cannot be made (a full or missing /dev/shm), said once.
  void make_shm_writers() {
    shm_.resize(s_.robots.size());
    if (opt_.image_transport != ImageTransport::kSharedMemory) return;
    static std::atomic<int> runs{0};
    const int run = runs++;
    const int removed = remove_stale_shm_segments();
    if (removed > 0) {
      std::fprintf(stderr, "shoal-sim: removed %d shared-memory segments of sims no longer running\n",
                   removed);
    }
    for (const RobotSpec& r : s_.robots) {
      if (r.role != Role::kFollower || vision_names_.count(static_cast<size_t>(r.id))) continue;
      try {
        shm_[static_cast<size_t>(r.id)] = std::make_unique<ShmImageWriter>(
            shm_segment_name(getpid(), run, r.id), r.id, e_.image_width(), e_.image_height());
      } catch (const ShmError& e) {
        // The run goes on: this robot and the rest get image_t messages (the same run).
        event(std::string(e.what()) + ": robot " + std::to_string(r.id) +
              " and the robots after it get their frames in image_t messages");
        break;
      }
    }
  }

  void on_hello(const hello_t& m) {
    if (m.robot_id < 0 || m.robot_id >= static_cast<int>(s_.robots.size())) return;
    const size_t i = static_cast<size_t>(m.robot_id);
    const bool vision = m.role == hello_t::ROLE_VISION;
    const std::string& expected = vision ? camera_bus_url_[i] : robot_bus_url_[i];
    if ((m.role == hello_t::ROLE_CONTROLLER || vision) && m.robot_bus_url != expected) {
      // It would wait for inputs that never come: say so instead of timing out.
      const std::string what =
          (vision ? vision_name(m.robot_id) : controller_name(m.robot_id)) + " listens on " +
          (m.robot_bus_url.empty() ? "an unnamed bus" : m.robot_bus_url) +
          ", but this sim sends its inputs on " + expected +
          ": start both with the same --robot-bus (per-robot or shared)";
      if (bus_mismatch_.insert(what).second) event(what);
      return;
    }
    if (m.role == hello_t::ROLE_CONTROLLER) {
      // One that answered with the wrong tick is taken back only as a new process (another pid):
      // the same one would only fail again.
      if (!ctrl_alive_[i] && refused_pid_[i] != 0 && m.pid == refused_pid_[i]) return;
      ctrl_last_hello_[i] = wall();
      ctrl_pid_[i] = m.pid;
      // A returning controller is expected again from the next tick on: it missed this one's
      // inputs.
      if (!ctrl_alive_[i] && !ctrl_rejoining_[i]) {
        ctrl_rejoining_[i] = true;
        event("controller R" + std::to_string(m.robot_id) + custom_suffix(controller_names_, i) +
              " rejoined at t = " + sim_time_str());
      }
    } else if (m.role == hello_t::ROLE_VISION) {
      vision_last_hello_[i] = wall();
      if (vision_silent_[i]) {
        vision_silent_[i] = false;
        event("vision R" + std::to_string(m.robot_id) + custom_suffix(vision_names_, i) +
              " rejoined at t = " + sim_time_str());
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
    if (opt_.mode == RunMode::kLockstep && m.tick != e_.tick()) wrong_tick_[i] = m.tick;
    if (m.tick < e_.tick()) {
      ++st_.late;  // answers an earlier tick: too late to apply
      if (opt_.mode == RunMode::kLockstep) return;
    }
    if (opt_.mode == RunMode::kLockstep && m.tick > e_.tick()) return;  // a tick not sent yet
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
      if (stop_requested()) throw std::runtime_error("stopped during the lockstep handshake");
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
      if (ctrl_last_hello_[i] < 0) missing.push_back(controller_name(r.id));
      if (r.role == Role::kFollower && vision_last_hello_[i] < 0) {
        missing.push_back(vision_name(r.id));
      }
    }
    return missing;
  }

  // This stop's tick, sent by the caller: on the main bus after the stop's sensors and truth,
  // on a due robot's camera bus right after its images (the vision closes its cycle on it; the
  // controller needs only the final tick, which goes to every robot's buses). A robot's tick
  // copies go after its inputs on the same socket: two sockets keep no order between them.
  void make_tick(Scratch& sc, bool final_tick) {
    tick_t& t = sc.tick;
    t.utime = e_.time_us();
    t.tick = e_.tick();
    t.next_utime = e_.time_us() + std::llround(s_.perception.period_s * 1e6);
    t.expected_ids.clear();
    for (size_t i = 0; i < ctrl_rejoining_.size(); ++i) {
      if (ctrl_rejoining_[i]) ctrl_alive_[i] = true;
      ctrl_rejoining_[i] = false;
    }
    if (opt_.mode == RunMode::kLockstep && !final_tick) {
      for (int id : e_.due()) {
        if (ctrl_alive_[static_cast<size_t>(id)]) t.expected_ids.push_back(id);
      }
    }
    t.num_expected = static_cast<int32_t>(t.expected_ids.size());
    t.lockstep = opt_.mode == RunMode::kLockstep;
    t.final_tick = final_tick;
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
    // Waiting in slices of at most 0.1 s, so that a stop request (Ctrl-C, shoal-run stopping
    // the run) ends the run cleanly, its log finished, without naming anyone.
    while (pending() && wall() < deadline) {
      if (stop_requested()) return;
      bus_.handle(static_cast<int>(std::clamp((deadline - wall()) * 1000.0, 1.0, 100.0)));
    }
    for (int id : e_.due()) {
      const size_t i = static_cast<size_t>(id);
      const int64_t wrong = wrong_tick_[i];
      wrong_tick_[i] = kNoTick;
      if (!ctrl_alive_[i]) {
        e_.set_command(id, FinCommand{});
        continue;
      }
      if (answered_tick_[i] == k) {
        e_.set_command(id, latest_[i]);
      } else {
        ctrl_alive_[i] = false;
        ++st_.missing;
        const std::string name = controller_name(id);
        if (std::find(st_.failed.begin(), st_.failed.end(), name) == st_.failed.end()) {
          st_.failed.push_back(name);
        }
        const std::string within = " within " +
                                   std::to_string(opt_.response_timeout_s).substr(0, 4) + " s";
        if (wrong != kNoTick) {
          // It answers, but not this tick: a command must carry the tick of the inputs it
          // answers. Not taken back until another process announces itself.
          refused_pid_[i] = ctrl_pid_[i];
          event(name + " answered tick " + std::to_string(k) + " (t = " + sim_time_str() +
                ") with a command stamped tick " + std::to_string(wrong) +
                " (a fin command carries the tick of the inputs it answers) and not with tick " +
                std::to_string(k) + within +
                ": its fins are off and the run goes on without it until a new process announces "
                "itself");
        } else {
          event(name + " did not answer tick " + std::to_string(k) + " (t = " + sim_time_str() +
                ")" + within +
                ": its fins are off and the run goes on without it until it announces itself "
                "again");
        }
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
        const std::string name = vision_name(r.id);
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
  PerceptionMode perception_;
  Bus bus_;
  Engine e_;
  RunStats st_;
  std::unique_ptr<LogWriter> rec_;
  std::unique_ptr<Outbox> out_;
  std::vector<std::unique_ptr<Bus>> robot_buses_;
  std::vector<std::unique_ptr<ShmImageWriter>> shm_;  // per robot id; null: image_t messages
  run_info_t run_info_;
  int64_t next_run_info_us_ = 0;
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
  static constexpr int64_t kNoTick = std::numeric_limits<int64_t>::min();
  std::vector<int32_t> ctrl_pid_;      // from its last announcement
  std::vector<int64_t> wrong_tick_;    // this tick: the last command stamped with another tick
  std::vector<int32_t> refused_pid_;   // answered the wrong tick: not taken back as this pid
  std::map<size_t, std::string> controller_names_, vision_names_;
  std::vector<double> vision_last_hello_;
  std::vector<bool> vision_silent_;
  SteadyClock::time_point t0_;
  SteadyClock::time_point rt_start_ = SteadyClock::now();
};

}  // namespace

RunStats run_on_bus(const Scenario& s, const RunOptions& opt, PerceptionMode perception) {
  BusRun run(s, opt, perception);
  return run.run();
}

}  // namespace shoal::sim
