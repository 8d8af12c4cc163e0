// shoal.sim: the in-process engine (shoal/sim/session.h) as a Python extension. A Sim loads a
// scenario as the command line does (profile, --set overrides), runs it with shoal's own
// vision and controllers (run: the same bits as `shoal-sim --in-process`), or stops at each
// perception stop where a robot driven from Python (external) is due and hands over its inputs.
// Vision and Controller are the robot-side nodes themselves, so that a Python loop feeding them
// reproduces run() bit for bit.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "shoal/config.h"
#include "shoal/controller/node.h"
#include "shoal/node_transport.h"
#include "shoal/scenario.h"
#include "shoal/sim/session.h"
#include "shoal/sim/world.h"
#include "shoal/version.h"
#include "shoal/vision/node.h"

namespace py = pybind11;

namespace shoal::python {
namespace {

// One robot's row of Sim.truth().
struct TruthRow {
  int32_t id;
  double position_m[3];
  double yaw_rad;
  double velocity_m_s[3];
  double yaw_rate_rad_s;
  bool leds_on;
};

sim::RunOptions run_options(double duration_s, const std::string& log) {
  sim::RunOptions opt;
  opt.mode = sim::RunMode::kInProcess;
  opt.duration_s = duration_s;
  opt.log_path = log;
  opt.progress = false;
  return opt;
}

// A due external robot's inputs at one stop: its depth message and, for a follower, the LED
// rays (analytic) or its two camera images (rendered), the latter written by the renderer
// straight into these arrays (no copy).
struct RobotInputs {
  int robot = 0;
  depth_t depth{};
  std::optional<py::array_t<double>> rays;
  std::optional<py::array_t<uint8_t>> left, right;
  double depth_m() const { return depth.depth_m; }
};

struct Stop {
  double time_s = 0.0;
  int64_t tick = 0;
  py::dict inputs;  // robot id -> RobotInputs
};

class Sim {
 public:
  Sim(std::string scenario, int64_t seed, std::optional<std::string> perception,
      std::optional<std::string> profile, std::vector<std::string> sets,
      std::vector<int> external)
      : path_(std::move(scenario)), external_(std::move(external)) {
    overrides_.profile = profile.value_or("");
    overrides_.sets = std::move(sets);
    if (perception) {
      if (*perception != "analytic" && *perception != "rendered") {
        throw py::value_error("perception takes \"analytic\" or \"rendered\", not \"" +
                              *perception + "\"");
      }
      perception_ = parse_perception(*perception);
    }
    load(seed);
  }

  void reset(std::optional<int64_t> seed) {
    session_.reset();
    load(seed.value_or(scenario_->seed));
  }

  py::dict run(std::optional<double> duration_s, std::optional<std::string> log) {
    if (session_) {
      throw std::runtime_error("run() starts from t = 0: this Sim has been stepped or run; "
                               "call reset() first");
    }
    if (!external_.empty()) {
      throw py::value_error("run() drives every robot with shoal's own vision and controllers; "
                            "this Sim has external robots: use step()");
    }
    if (duration_s) {
      if (!(*duration_s > 0.0)) throw py::value_error("duration_s must be > 0");
      scenario_->duration_s = *duration_s;
    }
    start(log.value_or(""));
    {
      py::gil_scoped_release unlocked;
      int64_t n = 0;
      while (session_->next_stop()) {
        session_->serve();
        if (++n % 256 == 0) {
          py::gil_scoped_acquire locked;
          if (PyErr_CheckSignals() != 0) throw py::error_already_set();
        }
      }
      stats_.sim_time_s = time_s();
      session_->finish();
    }
    return stats();
  }

  // Advances to the next stop where an external robot is due (every stop when there is none);
  // None past the scenario's end.
  std::optional<Stop> step() {
    if (!session_) start("");
    if (done_) return std::nullopt;
    while (true) {
      if (!session_->next_stop()) {
        done_ = true;
        stats_.sim_time_s = time_s();
        session_->finish();
        return std::nullopt;
      }
      session_->serve();
      if (external_.empty() || !session_->external_due().empty()) break;
    }
    Stop stop;
    sim::Engine& e = session_->engine();
    stop.time_s = time_s();
    stop.tick = e.tick();
    for (int id : session_->external_due()) {
      RobotInputs in;
      in.robot = id;
      in.depth = session_->depth(id);
      if (e.is_follower(id)) {
        if (e.rendered()) {
          in.left = std::move(pending_[static_cast<size_t>(id)].first);
          in.right = std::move(pending_[static_cast<size_t>(id)].second);
        } else {
          const auto& r = e.led_rays(id);
          py::array_t<double> a({static_cast<py::ssize_t>(r.size()), py::ssize_t{3}});
          auto m = a.mutable_unchecked<2>();
          for (size_t i = 0; i < r.size(); ++i) {
            for (int k = 0; k < 3; ++k) m(static_cast<py::ssize_t>(i), k) = r[i][k];
          }
          in.rays = std::move(a);
        }
      }
      stop.inputs[py::int_(id)] = py::cast(std::move(in));
    }
    return stop;
  }

  void set_fins(int id, double caudal, double left, double right, double dorsal) {
    if (!session_) throw std::runtime_error("set_fins: step() first");
    fin_cmd_t m{};
    m.utime = session_->engine().time_us();
    m.tick = session_->engine().tick();
    m.robot_id = id;
    m.caudal_hz = caudal;
    m.pectoral_left_hz = left;
    m.pectoral_right_hz = right;
    m.dorsal_hz = dorsal;
    session_->set_fins(id, m);
  }

  double time_s() const {
    return session_ ? static_cast<double>(session_->engine().time_us()) * 1e-6 : 0.0;
  }

  py::array truth() {
    const int n = static_cast<int>(scenario_->robots.size());
    py::array_t<TruthRow> out(n);
    std::memset(out.mutable_data(), 0, sizeof(TruthRow) * static_cast<size_t>(n));  // padding too
    auto rows = out.mutable_unchecked<1>();
    if (!session_) start("");
    const sim::Engine& e = session_->engine();
    truth_t t;
    e.fill_truth(&t);
    for (int i = 0; i < n; ++i) {
      const robot_truth_t& r = t.robots[static_cast<size_t>(i)];
      TruthRow& o = rows(i);
      o.id = r.id;
      for (int k = 0; k < 3; ++k) {
        o.position_m[k] = r.position[k];
        o.velocity_m_s[k] = r.velocity[k];
      }
      o.yaw_rad = r.yaw;
      o.yaw_rate_rad_s = r.yaw_rate;
      o.leds_on = r.leds_on;
    }
    return out;
  }

  uint64_t state_hash() {
    if (!session_) start("");
    return session_->engine().world().state_hash();
  }

  py::dict stats() const {
    py::dict d;
    d["sim_time_s"] = stats_.sim_time_s;
    d["ticks"] = stats_.ticks;
    d["final_hash"] = stats_.final_hash;
    d["clamped"] = stats_.clamped;
    py::dict cycles;
    for (const auto& [k, v] : stats_.cycles) cycles[py::str(k)] = v;
    d["cycles"] = cycles;
    return d;
  }

  py::list robots() const {
    py::list l;
    for (const RobotSpec& r : scenario_->robots) {
      py::dict d;
      d["id"] = r.id;
      d["name"] = r.name;
      d["role"] = r.role == Role::kLeader ? "leader" : "follower";
      d["external"] = is_external(r.id);
      if (r.role == Role::kFollower) {
        const controller::ControllerParams p =
            controller::load_controller_params(r.controller, scenario_->robot, r.role);
        d["slot_alpha_rad"] = p.follower.slot.alpha_rad;
        d["slot_lateral_m"] = p.follower.slot.lateral_m;
      }
      l.append(d);
    }
    return l;
  }

  bool is_external(int id) const {
    for (int e : external_) {
      if (e == id) return true;
    }
    return false;
  }

  const std::shared_ptr<Scenario>& scenario() const { return scenario_; }
  PerceptionMode perception() const { return perception_.value_or(scenario_->perception.mode); }
  std::string scenario_text() const { return scenario_->text; }
  int64_t seed() const { return scenario_->seed; }
  double duration_s() const { return scenario_->duration_s; }
  double period_s() const { return scenario_->perception.period_s; }
  py::tuple fin_max_hz() const {
    const auto& f = scenario_->robot.fins;
    return py::make_tuple(f[kCaudal].max_hz, f[kPectoralLeft].max_hz, f[kPectoralRight].max_hz,
                          f[kDorsal].max_hz);
  }
  py::dict tank() const {
    const TankSpec& t = scenario_->tank;
    py::dict d;
    d["type"] = t.type;
    d["depth_m"] = t.depth_m;
    if (t.type == "box") {
      d["length_m"] = t.length_m;
      d["width_m"] = t.width_m;
    } else {
      d["diameter_m"] = t.diameter_m;
    }
    return d;
  }
  // The hull's box in the body frame (LED1 at the origin; x forward, y right, z down).
  py::dict hull() const {
    const BluebotModel& m = scenario_->robot;
    py::dict d;
    d["length_m"] = m.hull_length_m;
    d["width_m"] = m.hull_width_m;
    d["height_m"] = m.hull_height_m;
    d["center_m"] = py::make_tuple(m.hull_center_m.x(), m.hull_center_m.y(), m.hull_center_m.z());
    return d;
  }
  py::tuple image_size() const {
    return py::make_tuple(scenario_->robot.lens.width_px, scenario_->robot.lens.height_px);
  }

 private:
  void load(int64_t seed) {
    if (seed < 0) throw py::value_error("seed must be >= 0");
    scenario_ = std::make_shared<Scenario>(load_scenario_file(path_, seed, overrides_));
    for (int id : external_) {
      if (id < 0 || id >= static_cast<int>(scenario_->robots.size())) {
        throw py::value_error("external robot " + std::to_string(id) + ": " + path_ + " has " +
                              std::to_string(scenario_->robots.size()) + " robots");
      }
    }
    // The blocks the engine and the nodes parse when a run starts, parsed now so that a bad
    // key is raised here, as the command line reports it before it runs.
    for (const RobotSpec& r : scenario_->robots) controller::Controller::from_scenario(*scenario_, r.id);
    vision::load_vision_params(ConfigNode(scenario_->vision));
    sim::load_physics_params(ConfigNode(scenario_->sim).child("physics"));
    done_ = false;
    stats_ = sim::RunStats{};
  }

  void start(const std::string& log) {
    stats_ = sim::RunStats{};
    session_ = std::make_unique<sim::Session>(*scenario_, run_options(-1.0, log), perception(),
                                              external_, &stats_);
    done_ = false;
    sim::Engine& e = session_->engine();
    if (e.rendered() && !external_.empty()) {
      // External followers' images are rendered into fresh arrays handed to Python as they are.
      pending_.assign(scenario_->robots.size(), {});
      const py::ssize_t w = e.image_width(), h = e.image_height();
      e.image_targets([this, w, h](int id, uint8_t** left, uint8_t** right) {
        if (!session_->is_external(id)) return false;
        auto& p = pending_[static_cast<size_t>(id)];
        p.first = py::array_t<uint8_t>({h, w});
        p.second = py::array_t<uint8_t>({h, w});
        *left = p.first->mutable_data();
        *right = p.second->mutable_data();
        return true;
      });
    }
  }

  std::string path_;
  Overrides overrides_;
  std::optional<PerceptionMode> perception_;
  std::vector<int> external_;
  std::shared_ptr<Scenario> scenario_;
  sim::RunStats stats_;
  std::unique_ptr<sim::Session> session_;
  std::vector<std::pair<std::optional<py::array_t<uint8_t>>, std::optional<py::array_t<uint8_t>>>>
      pending_;
  bool done_ = false;
};

// The robot model's physics alone, for replaying recorded fin commands (shoal-fit): the
// scenario's World (the same Bullet world and forces as every run), one robot put at a recorded
// state and driven by the commands in force at each moment, sampled at given times.
class Replay {
 public:
  Replay(const std::string& scenario, std::optional<std::string> profile,
         std::vector<std::string> sets, int64_t seed) {
    Overrides o;
    o.profile = profile.value_or("");
    o.sets = std::move(sets);
    scenario_ = std::make_unique<Scenario>(load_scenario_file(scenario, seed, o));
    sim::load_physics_params(ConfigNode(scenario_->sim).child("physics"));
  }

  // start: [x, y, z, yaw, vx, vy, vz, yaw_rate] of LED1 at start_t (world frame, SI). fin_t
  // (n), fins (n, 4): commands, each in force from its time to the next (the one at or before
  // start_t is in force at the start; none: fins off). sample_t (m), increasing, >= start_t.
  // Returns (m, 8) states in start's layout.
  py::array_t<double> run(int robot, py::array_t<double, py::array::c_style | py::array::forcecast> start,
                          double start_t,
                          py::array_t<double, py::array::c_style | py::array::forcecast> fin_t,
                          py::array_t<double, py::array::c_style | py::array::forcecast> fins,
                          py::array_t<double, py::array::c_style | py::array::forcecast> sample_t) {
    if (robot < 0 || robot >= static_cast<int>(scenario_->robots.size())) {
      throw py::value_error("Replay.run: no robot " + std::to_string(robot));
    }
    if (start.size() != 8) throw py::value_error("Replay.run: start has 8 numbers");
    const py::ssize_t n = fin_t.size(), m = sample_t.size();
    if (fins.ndim() != 2 || fins.shape(0) != n || fins.shape(1) != 4) {
      throw py::value_error("Replay.run: fins must be (len(fin_t), 4)");
    }
    const double* ft = fin_t.data();
    const double* fv = fins.data();
    const double* st = sample_t.data();
    for (py::ssize_t i = 1; i < n; ++i) {
      if (!(ft[i] >= ft[i - 1])) throw py::value_error("Replay.run: fin_t must be increasing");
    }
    for (py::ssize_t j = 0; j < m; ++j) {
      if (!(st[j] >= (j ? st[j - 1] : start_t))) {
        throw py::value_error("Replay.run: sample_t must be increasing, from start_t on");
      }
    }
    py::array_t<double> out({m, py::ssize_t{8}});
    double* o = out.mutable_data();
    {
      py::gil_scoped_release unlocked;
      sim::World w = sim::World::from_scenario(*scenario_);
      const double* s0 = start.data();
      sim::RobotState init;
      init.position_m = {s0[0], s0[1], s0[2]};
      init.yaw_rad = s0[3];
      init.velocity_mps = {s0[4], s0[5], s0[6]};
      init.yaw_rate_rps = s0[7];
      w.set_state(robot, init);
      const auto command = [&](py::ssize_t i) {
        FinCommand c;
        for (int k = 0; k < kNumFins; ++k) c.hz[k] = i < 0 ? 0.0 : fv[i * 4 + k];
        w.set_command(robot, c);
      };
      py::ssize_t i = 0;
      while (i < n && ft[i] <= start_t) ++i;
      command(i - 1);
      double now = start_t;
      for (py::ssize_t j = 0; j < m; ++j) {
        for (; i < n && ft[i] <= st[j]; ++i) {
          w.advance(ft[i] - now);
          now = ft[i];
          command(i);
        }
        w.advance(st[j] - now);
        now = st[j];
        const sim::RobotState r = w.state(robot);
        double* row = o + j * 8;
        row[0] = r.position_m.x();
        row[1] = r.position_m.y();
        row[2] = r.position_m.z();
        row[3] = r.yaw_rad;
        row[4] = r.velocity_mps.x();
        row[5] = r.velocity_mps.y();
        row[6] = r.velocity_mps.z();
        row[7] = r.yaw_rate_rps;
      }
    }
    return out;
  }

  std::string robot_model_text() const { return scenario_->robot_model_text; }

 private:
  std::unique_ptr<Scenario> scenario_;
};

// A leader estimate as the vision node said it.
struct Estimate {
  leader_estimate_t msg;
  bool seen() const { return msg.seen; }
  // The nearest leader's reading as numbers: [seen, bearing, pitch, distance, heading,
  // distance_valid, heading_valid] (NaN where not seen).
  py::array_t<double> vector() const {
    py::array_t<double> a(7);
    double* v = a.mutable_data();
    const double nan = std::nan("");
    if (msg.seen && !msg.leaders.empty()) {
      const leader_obs_t& o = msg.leaders[0];
      v[0] = 1.0;
      v[1] = o.bearing_rad;
      v[2] = o.pitch_rad;
      v[3] = o.distance_m;
      v[4] = o.heading_rad;
      v[5] = o.distance_valid ? 1.0 : 0.0;
      v[6] = o.heading_valid ? 1.0 : 0.0;
    } else {
      v[0] = 0.0;
      v[1] = v[2] = v[3] = v[4] = nan;
      v[5] = v[6] = 0.0;
    }
    return a;
  }
  py::list leaders() const {
    py::list l;
    for (const leader_obs_t& o : msg.leaders) {
      py::dict d;
      d["bearing_rad"] = o.bearing_rad;
      d["pitch_rad"] = o.pitch_rad;
      d["distance_m"] = o.distance_m;
      d["heading_rad"] = o.heading_rad;
      d["position_m"] = py::make_tuple(o.position_m[0], o.position_m[1], o.position_m[2]);
      d["distance_valid"] = o.distance_valid;
      d["heading_valid"] = o.heading_valid;
      d["num_blobs"] = o.num_blobs;
      l.append(d);
    }
    return l;
  }
};

// One follower's vision node, configured from the Sim's scenario.
class Vision {
 public:
  Vision(const Sim& sim, int robot_id)
      : scenario_(sim.scenario()), rendered_(sim.perception() == PerceptionMode::kRendered) {
    const RobotSpec& r = scenario_->robot_by_id(robot_id);
    if (r.role != Role::kFollower) {
      throw py::value_error("Vision: robot " + std::to_string(robot_id) + " is a leader");
    }
    vision::VisionNodeOptions vo;
    vo.robot_id = robot_id;
    vo.timing = vision::Timing::kZero;
    node_ = std::make_unique<vision::VisionNode>(
        scenario_->robot, vision::load_vision_params(ConfigNode(scenario_->vision)), vo, &held_);
  }

  Estimate process(const RobotInputs& in) { return Estimate{run(in)}; }

  // The estimate of the last cycle (process or observe).
  Estimate last() const {
    if (held_.estimate == nullptr) throw std::runtime_error("Vision.last: no cycle yet");
    return Estimate{*held_.estimate};
  }

  // process() as the Gymnasium environments observe it: float32 [seen, bearing, pitch,
  // distance, heading, distance_valid, heading_valid, depth_m], 0 where the vision has no
  // reading (the flags say so).
  py::array_t<float> observe(const RobotInputs& in) {
    const leader_estimate_t& m = run(in);
    py::array_t<float> a(8);
    float* v = a.mutable_data();
    std::fill(v, v + 8, 0.0f);
    if (m.seen && !m.leaders.empty()) {
      const leader_obs_t& o = m.leaders[0];
      const auto num = [](double x) { return std::isfinite(x) ? static_cast<float>(x) : 0.0f; };
      v[0] = 1.0f;
      v[1] = num(o.bearing_rad);
      v[2] = num(o.pitch_rad);
      v[3] = num(o.distance_m);
      v[4] = num(o.heading_rad);
      v[5] = o.distance_valid ? 1.0f : 0.0f;
      v[6] = o.heading_valid ? 1.0f : 0.0f;
    }
    v[7] = static_cast<float>(in.depth.depth_m);
    return a;
  }

 private:
  const leader_estimate_t& run(const RobotInputs& in) {
    held_.clear();
    const int64_t utime = in.depth.utime, tick = in.depth.tick;
    if (rendered_) {
      if (!in.left || !in.right) throw py::value_error("Vision.process: no images in these inputs");
      node_->on_frames(utime, tick, in.left->data(), in.right->data());
    } else {
      if (!in.rays) throw py::value_error("Vision.process: no LED rays in these inputs");
      rays_.resize(static_cast<size_t>(in.rays->shape(0)));
      auto r = in.rays->unchecked<2>();
      for (size_t i = 0; i < rays_.size(); ++i) {
        rays_[i] = {r(static_cast<py::ssize_t>(i), 0), r(static_cast<py::ssize_t>(i), 1),
                    r(static_cast<py::ssize_t>(i), 2)};
      }
      node_->on_rays(rays_.data(), static_cast<int>(rays_.size()), utime, tick);
    }
    if (held_.estimate == nullptr) throw std::logic_error("Vision.process: no estimate");
    return *held_.estimate;
  }

  std::shared_ptr<Scenario> scenario_;
  bool rendered_;
  HeldOutputs held_{false};
  std::unique_ptr<vision::VisionNode> node_;
  std::vector<Eigen::Vector3d> rays_;
};

// One robot's controller node, configured from the Sim's scenario.
class Controller {
 public:
  Controller(const Sim& sim, int robot_id) : scenario_(sim.scenario()) {
    node_ = std::make_unique<controller::ControllerNode>(
        *scenario_, robot_id, controller::ControllerNodeOptions{}, &held_);
  }

  // One control cycle: the depth, then (a follower) the estimate. Returns (caudal_hz,
  // pectoral_left_hz, pectoral_right_hz, dorsal_hz).
  py::tuple step(const RobotInputs& in, const Estimate* estimate) {
    held_.clear();
    node_->on_depth(in.depth, 0.0);
    if (node_->follower()) {
      if (estimate == nullptr) throw py::value_error("Controller.step: a follower needs its estimate");
      node_->on_estimate(estimate->msg, 0.0);
    }
    if (!held_.has_fins) throw std::logic_error("Controller.step: no command this cycle");
    const fin_cmd_t& f = held_.fins;
    return py::make_tuple(f.caudal_hz, f.pectoral_left_hz, f.pectoral_right_hz, f.dorsal_hz);
  }

  std::string mode() const { return controller::mode_name(node_->controller().mode()); }

 private:
  std::shared_ptr<Scenario> scenario_;
  HeldOutputs held_{false};
  std::unique_ptr<controller::ControllerNode> node_;
};

}  // namespace
}  // namespace shoal::python

PYBIND11_MODULE(sim, m) {
  using namespace shoal::python;
  namespace sh = shoal;
  m.doc() = "shoal's in-process engine: scenarios run with shoal's own vision and controllers, "
            "or stepped with some robots driven from Python.";
  m.attr("__version__") = sh::kVersion;
  PYBIND11_NUMPY_DTYPE(TruthRow, id, position_m, yaw_rad, velocity_m_s, yaw_rate_rad_s, leds_on);
  static py::exception<sh::ConfigError> config_error(m, "ConfigError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const sh::ConfigError& e) {
      config_error(e.what());
    } catch (const std::invalid_argument& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });

  py::class_<RobotInputs>(m, "RobotInputs",
                          "A due external robot's inputs at one stop. Images are (height, width) "
                          "uint8 arrays of the camera's size; rays are unit vectors (n, 3) in the "
                          "robot frame (x forward, y right, z down).")
      .def_readonly("robot", &RobotInputs::robot)
      .def_property_readonly("depth_m", &RobotInputs::depth_m)
      .def_property_readonly("utime", [](const RobotInputs& r) { return r.depth.utime; })
      .def_property_readonly("tick", [](const RobotInputs& r) { return r.depth.tick; })
      .def_readonly("rays", &RobotInputs::rays)
      .def_readonly("left", &RobotInputs::left)
      .def_readonly("right", &RobotInputs::right);

  py::class_<Stop>(m, "Stop", "A perception stop: its time and the due external robots' inputs.")
      .def_readonly("time_s", &Stop::time_s)
      .def_readonly("tick", &Stop::tick)
      .def_readonly("inputs", &Stop::inputs);

  py::class_<Sim>(m, "Sim")
      .def(py::init<std::string, int64_t, std::optional<std::string>, std::optional<std::string>,
                    std::vector<std::string>, std::vector<int>>(),
           py::arg("scenario"), py::arg("seed") = 0, py::arg("perception") = py::none(),
           py::arg("profile") = py::none(), py::arg("set") = std::vector<std::string>{},
           py::arg("external") = std::vector<int>{},
           "Loads SCENARIO as shoal-sim does: seed, perception (\"analytic\" | \"rendered\"; "
           "None: the scenario's), profile (NAME or FILE) and set (PATH=VALUE overrides). "
           "Robots in `external` are driven from Python (step, set_fins).")
      .def("run", &Sim::run, py::arg("duration_s") = py::none(), py::arg("log") = py::none(),
           "Runs from t = 0 to duration_s (None: the scenario's) with shoal's own vision and "
           "controllers, writing an LCM log to `log` if given: the same bits as shoal-sim "
           "--in-process. Returns the run's counts.")
      .def("step", &Sim::step,
           "Advances to the next perception stop where an external robot is due; returns a Stop "
           "or None past the end.")
      .def("set_fins", &Sim::set_fins, py::arg("robot_id"), py::arg("caudal_hz"),
           py::arg("pectoral_left_hz"), py::arg("pectoral_right_hz"), py::arg("dorsal_hz"),
           "Sets an external robot's fin frequencies until its next stop.")
      .def("reset", &Sim::reset, py::arg("seed") = py::none(),
           "Back to t = 0, the scenario reloaded with `seed` (None: the same).")
      .def("truth", &Sim::truth, "Every robot's state now, a numpy structured array.")
      .def("state_hash", &Sim::state_hash, "The world's exact state as one number (FNV-1a).")
      .def("stats", &Sim::stats)
      .def_property_readonly("time_s", &Sim::time_s)
      .def_property_readonly("seed", &Sim::seed)
      .def_property_readonly("duration_s", &Sim::duration_s)
      .def_property_readonly("period_s", &Sim::period_s)
      .def_property_readonly("image_size", &Sim::image_size)
      .def_property_readonly("fin_max_hz", &Sim::fin_max_hz,
                             "(caudal, pectoral_left, pectoral_right, dorsal): the robot's limits")
      .def_property_readonly("tank", &Sim::tank)
      .def_property_readonly("hull", &Sim::hull,
                             "The hull's box: length_m, width_m, height_m and center_m, its centre "
                             "in the body frame (LED1 at the origin).")
      .def_property_readonly("robots", &Sim::robots)
      .def_property_readonly("scenario_text", &Sim::scenario_text)
      .def_property_readonly("perception", [](const Sim& s) {
        return std::string(sh::perception_name(s.perception()));
      });

  py::class_<Replay>(m, "Replay",
                     "The scenario's physics for one robot under recorded fin commands (shoal-fit).")
      .def(py::init<const std::string&, std::optional<std::string>, std::vector<std::string>,
                    int64_t>(),
           py::arg("scenario"), py::arg("profile") = py::none(),
           py::arg("set") = std::vector<std::string>{}, py::arg("seed") = 0)
      .def("run", &Replay::run, py::arg("robot"), py::arg("start"), py::arg("start_t"),
           py::arg("fin_t"), py::arg("fins"), py::arg("sample_t"),
           "Puts `robot` at start = [x, y, z, yaw, vx, vy, vz, yaw_rate] (LED1, world frame) at "
           "start_t, applies each command of fins (n, 4) from its time in fin_t, and returns the "
           "states at sample_t, (m, 8) in start's layout.")
      .def_property_readonly("robot_model_text", &Replay::robot_model_text);

  py::class_<Estimate>(m, "Estimate", "A leader estimate, as the robot's vision reports it.")
      .def_property_readonly("seen", &Estimate::seen)
      .def_property_readonly("utime", [](const Estimate& e) { return e.msg.utime; })
      .def_property_readonly("tick", [](const Estimate& e) { return e.msg.tick; })
      .def_property_readonly("num_blobs", [](const Estimate& e) { return e.msg.num_blobs; })
      .def_property_readonly("leaders", &Estimate::leaders)
      .def("vector", &Estimate::vector,
           "The nearest leader: [seen, bearing, pitch, distance, heading, distance_valid, "
           "heading_valid], NaN where not seen.");

  py::class_<Vision>(m, "Vision", "A follower's vision node (the one it runs on board).")
      .def(py::init<const Sim&, int>(), py::arg("sim"), py::arg("robot_id"))
      .def("process", &Vision::process, py::arg("inputs"))
      .def("last", &Vision::last, "The last cycle's estimate.")
      .def("observe", &Vision::observe, py::arg("inputs"),
           "process() as a float32 vector: [seen, bearing, pitch, distance, heading, "
           "distance_valid, heading_valid, depth_m], 0 where there is no reading.");

  py::class_<Controller>(m, "Controller", "A robot's controller node (the one it runs on board).")
      .def(py::init<const Sim&, int>(), py::arg("sim"), py::arg("robot_id"))
      .def("step", &Controller::step, py::arg("inputs"), py::arg("estimate") = nullptr)
      .def_property_readonly("mode", &Controller::mode);
}
