// shoal-vision: one robot's vision process. Subscribes to the robot's two camera channels, pairs
// the images of each perception cycle, runs the vision core and publishes a leader estimate for
// every cycle (also "not seen"), stamped with the images' utime and tick.
//
// --config FILE is either a scenario file (its `vision:` block and robot model are used; the
// robot id must exist in it) or a YAML file whose only key is a `vision:` mapping. Without it the
// built-in defaults apply. The robot model: --robot-model FILE, else the scenario's, else
// config/bluebot.yaml next to the build or install tree, else the built-in defaults.
//
// Frames arrive as image_t messages (CAM_LEFT, CAM_RIGHT, paired by tick) or, from a sim on this
// host run with --image-transport shm, in shared memory (CAMS_SHM: both frames, read in place);
// it takes either without being told.
//
// It listens only on the robot's camera bus (see RobotBus in shoal/bus.h): by default the robot's
// own (--robot-bus per-robot, the simulator's default), or the main bus (--robot-bus shared: a
// real robot, or lcm-logplayer). It publishes its estimates and announcements on the main bus,
// and the estimates on the robot's bus too, for its controller. After each estimate of an image
// cycle it publishes the cycle's blob record (SHOAL_R<id>_BLOBS) on the main bus, for viewers.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <memory>
#include <set>
#include <string>

#include "app_util.h"
#include "shoal/bus.h"
#include "shoal/channels.h"
#include "shoal/config.h"
#include "shoal/led_rays_t.hpp"
#include "shoal/convert.h"
#include "shoal/hello_t.hpp"
#include "shoal/image_t.hpp"
#include "shoal/scenario.h"
#include "shoal/shm_images.h"
#include "shoal/shm_images_t.hpp"
#include "shoal/tick_t.hpp"
#include "shoal/version.h"
#include "shoal/vision/cycle.h"
#include "shoal/vision/blobs_message.h"
#include "shoal/vision/vision.h"
#include "shoal/vision_blobs_t.hpp"

namespace {

using Clock = std::chrono::steady_clock;

constexpr const char* kUsage =
    "usage: shoal-vision --robot ID [--config FILE] [--robot-model FILE] [--lcm-url URL]\n"
    "                    [--robot-bus per-robot|shared] [--profile NAME|FILE] [--set PATH=VALUE ...]\n"
    "  --config FILE       a scenario file, or a YAML file with a `vision:` mapping\n"
    "  --robot-model FILE  robot model YAML (default: config/bluebot.yaml)\n"
    "  --robot-bus B       per-robot (default: images arrive on the main bus's port + 200 + ID\n"
    "                      and estimates also go to port + 100 + ID, as the simulator expects)\n"
    "                      or shared (everything on the main bus: a real robot, lcm-logplayer)\n"
    "  --profile, --set    overlay the scenario given with --config, as for shoal-sim";

std::string exe_dir() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  if (n <= 0) return ".";
  std::string p(buf, static_cast<size_t>(n));
  return p.substr(0, p.find_last_of('/'));
}

std::string find_default_model() {
  const std::string dir = exe_dir();
  for (const char* rel : {"/../../config/bluebot.yaml", "/../config/bluebot.yaml",
                          "/../share/shoal/config/bluebot.yaml"}) {
    const std::string p = dir + rel;
    if (FILE* f = std::fopen(p.c_str(), "r")) {
      std::fclose(f);
      return p;
    }
  }
  return "";
}

int run(int argc, char** argv) {
  using namespace shoal;
  const app::Flags flags(argc, argv,
                         {{"robot", true}, {"config", true}, {"robot-model", true},
                          {"lcm-url", true}, {"robot-bus", true},
                          {app::kSetFlag, app::Arg::kRepeated}, {app::kProfileFlag, true}},
                         kUsage);
  if (flags.has("help")) {
    std::puts(kUsage);
    return 0;
  }
  const int robot_id = flags.get_int("robot", -1);
  flags.require("robot");
  if (robot_id < 0) throw app::UsageError("--robot must be a non-negative id");

  const Overrides overrides = app::overrides_from(flags);
  if (!overrides.empty() && flags.has("robot-model")) {
    throw app::UsageError("--profile and --set overlay the scenario's robot model: drop --robot-model");
  }
  BluebotModel model;
  bool have_model = false;
  vision::VisionParams params;
  if (flags.has("config")) {
    const std::string path = flags.get("config");
    // Parsed once (yaml-cpp takes milliseconds over a 50-robot scenario, in every vision).
    const std::string text = read_text_file(path);
    const YAML::Node tree = ConfigNode::parse(text, path);
    ConfigNode root(tree, path, "");
    if (root.has("leaders") || root.has("followers")) {
      Scenario sc = load_scenario_tree(tree, text, path, -1, resolve_overrides(overrides));
      sc.robot_by_id(robot_id);  // throws for an id the scenario does not have
      params = vision::load_vision_params(sc.vision);
      model = sc.robot;
      have_model = true;
    } else {
      if (!overrides.empty()) {
        throw app::UsageError("--profile and --set need --config to be a scenario");
      }
      params = vision::load_vision_params(root.child("vision", true));
      root.finish();
    }
  }
  if (!overrides.empty() && !flags.has("config")) {
    throw app::UsageError("--profile and --set need --config SCENARIO");
  }
  if (flags.has("robot-model")) {
    model = load_bluebot_file(flags.get("robot-model"));
  } else if (!have_model) {
    const std::string p = find_default_model();
    if (!p.empty()) {
      model = load_bluebot_file(p);
    } else {
      std::fprintf(stderr, "shoal-vision: config/bluebot.yaml not found; built-in robot model\n");
    }
  }

  vision::Vision vision(model, params);
  vision.set_robot_id(robot_id);
  Bus bus(Bus::resolve_url(flags.get("lcm-url")));
  const RobotBus mode = parse_robot_bus(flags.get("robot-bus", "per-robot"));
  const std::string in_url = camera_bus_url(bus.url(), robot_id, mode);
  const std::string robot_url = robot_bus_url(bus.url(), robot_id, mode);
  // `bus` and `robot_bus` only publish (LCM opens no receive socket before a subscription); `in`
  // is where everything this process reads arrives.
  std::unique_ptr<Bus> own_in, robot_bus;
  if (in_url != bus.url()) own_in = std::make_unique<Bus>(in_url);
  if (robot_url != bus.url()) robot_bus = std::make_unique<Bus>(robot_url);
  Bus& in = own_in ? *own_in : bus;
  const std::string leader_channel = channels::leader(robot_id);
  const std::string blobs_channel = channels::blobs(robot_id);

  leader_estimate_t out_msg;
  out_msg.leaders.reserve(static_cast<size_t>(params.max_leaders));
  vision_blobs_t blobs_msg;
  blobs_msg.blobs.reserve(static_cast<size_t>(vision_blobs_t::MAX_BLOBS));
  uint64_t cycles = 0, seen = 0;
  double total_ms = 0.0;
  // To the robot's bus first: its controller is waiting for it; the sim only records it.
  auto publish_estimate = [&] {
    if (robot_bus) robot_bus->publish(leader_channel, out_msg);
    bus.publish(leader_channel, out_msg);
  };
  // Frames read in place from shared memory: checked again once processed (the sim may have
  // written their slot meanwhile, in real time), and not published if it had.
  ShmImageReader shm;
  const shm_images_t* shm_ref = nullptr;
  uint64_t shm_stale = 0;
  auto on_cycle = [&](const vision::Cycle& c) {
    const LeaderEstimate& e = vision.process(c.left, c.right, c.utime, c.tick);
    if (shm_ref && !shm.unchanged(*shm_ref)) {
      ++shm_stale;
      return;
    }
    to_message(e, &out_msg);
    publish_estimate();
    // For viewers only (the controller does not read it): the main bus.
    vision::to_message(vision, &blobs_msg);
    bus.publish(blobs_channel, blobs_msg);
    ++cycles;
    seen += e.seen ? 1 : 0;
    total_ms += e.processing_ms;
  };
  const int image_bytes = model.lens.width_px * model.lens.height_px;
  // Hardware frames (tick = -1) of one cycle lie within half a perception period.
  vision::CyclePairer pairer(image_bytes,
                             static_cast<int64_t>(0.5e6 * model.perception_period_s), on_cycle);

  uint64_t bad_images[8] = {};
  uint64_t bad_total = 0;
  Clock::time_point pending_since = Clock::now();
  // Images are read where they arrived (no copy, no allocation); the bus counts the ones that do
  // not decode.
  vision::ImageView img;
  std::vector<Subscription> subs;
  for (int cam = 0; cam < 2; ++cam) {
    subs.push_back(in.subscribe_raw(
        channels::camera(robot_id, cam),
        [&, cam](const std::string&, const void* data, int size) {
          if (!vision::read_image(data, size, &img)) return false;
          const image_t& m = img.header;
          const vision::ImageError err = vision::check_image(img, model.lens, robot_id);
          if (err == vision::ImageError::kNone && m.camera != cam) {
            ++bad_images[static_cast<int>(vision::ImageError::kCamera)];
            ++bad_total;
            return true;
          }
          if (err != vision::ImageError::kNone) {
            ++bad_images[static_cast<int>(err)];
            ++bad_total;
            return true;
          }
          if (!pairer.pending()) pending_since = Clock::now();
          pairer.add(cam, m.utime, m.tick, img.pixels);
          return true;
        }));
  }

  // Both frames of a cycle in shared memory (shoal-sim --image-transport shm): a whole cycle,
  // processed on arrival.
  shm_images_t shm_msg;
  std::string shm_error;
  bool stop = false;
  subs.push_back(in.subscribe_raw(
      channels::cams_shm(robot_id), [&](const std::string&, const void* data, int size) {
        if (shm_msg.decode(data, 0, size) != size) return false;
        vision::ImageError err = vision::ImageError::kNone;
        if (shm_msg.robot_id != robot_id) err = vision::ImageError::kRobot;
        if (shm_msg.width != model.lens.width_px || shm_msg.height != model.lens.height_px) {
          err = vision::ImageError::kSize;
        }
        if (err != vision::ImageError::kNone) {
          ++bad_images[static_cast<int>(err)];
          ++bad_total;
          return true;
        }
        const uint8_t *left = nullptr, *right = nullptr;
        try {
          if (shm.view(shm_msg, &left, &right) == ShmImageReader::Status::kStale) {
            ++shm_stale;
            return true;
          }
        } catch (const ShmError& e) {
          shm_error = e.what();  // cannot see anything: the run is told by this process's exit
          stop = true;
          return true;
        }
        if (pairer.pending()) pairer.flush();  // a half cycle of image_t messages: alone, first
        vision::Cycle c;
        c.utime = shm_msg.utime;
        c.tick = shm_msg.tick;
        c.left = left;
        c.right = right;
        shm_ref = &shm_msg;
        on_cycle(c);
        shm_ref = nullptr;
        return true;
      }));

  // Analytic perception: the simulator sends the exact LED directions instead of images.
  led_rays_t rays_msg;
  std::vector<Eigen::Vector3d> rays;
  subs.push_back(in.subscribe_raw(
      channels::led_rays(robot_id), [&](const std::string&, const void* data, int size) {
        if (rays_msg.decode(data, 0, size) != size) return false;
        if (rays_msg.robot_id != robot_id || rays_msg.num_rays < 0) return false;
        rays.resize(rays_msg.rays.size());
        for (size_t i = 0; i < rays.size(); ++i) {
          if (rays_msg.rays[i].size() != 3) return false;
          rays[i] = Eigen::Vector3d(rays_msg.rays[i][0], rays_msg.rays[i][1], rays_msg.rays[i][2]);
        }
        const LeaderEstimate& e = vision.process_rays(rays.data(), static_cast<int>(rays.size()),
                                                      rays_msg.utime, rays_msg.tick);
        to_message(e, &out_msg);
        publish_estimate();
        ++cycles;
        seen += e.seen ? 1 : 0;
        total_ms += e.processing_ms;
        return true;
      }));

  hello_t hello;
  hello.role = hello_t::ROLE_VISION;
  hello.robot_id = robot_id;
  hello.pid = static_cast<int32_t>(getpid());
  hello.version = kVersion;
  hello.robot_bus_url = in_url;
  std::set<std::string> sim_runs;
  subs.push_back(in.subscribe<hello_t>(channels::kHello, [&](const std::string&, const hello_t& h) {
    if (h.role != hello_t::ROLE_SIM || sim_runs.count(h.run_id)) return;
    sim_runs.insert(h.run_id);
    hello.run_id = h.run_id;
    hello.utime = h.utime;
    bus.publish(channels::kHello, hello);
  }));
  subs.push_back(in.subscribe<tick_t>(channels::kTick, [&](const std::string&, const tick_t& t) {
    pairer.flush_through_tick(t.tick);  // the sim sends a tick after all of its images
    if (t.final_tick) stop = true;
  }));

  app::install_stop_handlers();
  bus.publish(channels::kHello, hello);
  auto last_hello = Clock::now(), last_report = Clock::now();
  uint64_t reported = 0;
  while (!stop && !app::stop_requested()) {
    in.handle(100);
    const auto now = Clock::now();
    // Hardware frames: a half-cycle nobody completes is processed alone after one period.
    if (pairer.pending() &&
        now - pending_since > std::chrono::duration<double>(model.perception_period_s)) {
      pairer.flush();
    }
    if (now - last_hello >= std::chrono::milliseconds(500)) {
      bus.publish(channels::kHello, hello);
      last_hello = now;
    }
    if (now - last_report >= std::chrono::seconds(10)) {
      last_report = now;
      const BusStats& bs = in.stats();
      const uint64_t problems = bad_total + pairer.stats().incomplete + pairer.stats().stale +
                                shm_stale + bs.dropped();
      if (problems != reported) {
        reported = problems;
        std::fprintf(stderr,
                     "shoal-vision: robot %d: bad images %llu (format %llu, size %llu, length "
                     "%llu, camera %llu, robot %llu), one-camera cycles %llu, stale %llu, shared-memory "
                     "frames overwritten %llu, decode "
                     "errors %llu, handler errors %llu, lost %llu\n",
                     robot_id, static_cast<unsigned long long>(bad_total),
                     static_cast<unsigned long long>(bad_images[1]),
                     static_cast<unsigned long long>(bad_images[2]),
                     static_cast<unsigned long long>(bad_images[3]),
                     static_cast<unsigned long long>(bad_images[4]),
                     static_cast<unsigned long long>(bad_images[5]),
                     static_cast<unsigned long long>(pairer.stats().incomplete),
                     static_cast<unsigned long long>(pairer.stats().stale),
                     static_cast<unsigned long long>(shm_stale),
                     static_cast<unsigned long long>(bs.decode_errors),
                     static_cast<unsigned long long>(bs.handler_errors),
                     static_cast<unsigned long long>(bs.kernel_drops + bs.bad_packets +
                                                     bs.incomplete));
      }
    }
  }
  if (!shm_error.empty()) {
    throw std::runtime_error("robot " + std::to_string(robot_id) + ": " + shm_error);
  }
  pairer.flush();
  std::printf(
      "shoal-vision: robot %d: %llu cycles, seen %.3f, mean %.3f ms/cycle, %llu one-camera, "
      "%llu bad images, %llu decode errors, %llu lost (receive buffer full), %llu shared-memory "
      "frames overwritten before use\n",
      robot_id, static_cast<unsigned long long>(cycles),
      cycles ? static_cast<double>(seen) / static_cast<double>(cycles) : 0.0,
      cycles ? total_ms / static_cast<double>(cycles) : 0.0,
      static_cast<unsigned long long>(pairer.stats().incomplete),
      static_cast<unsigned long long>(bad_total),
      static_cast<unsigned long long>(in.stats().decode_errors + in.stats().bad_packets),
      static_cast<unsigned long long>(in.stats().kernel_drops + in.stats().incomplete),
      static_cast<unsigned long long>(shm_stale));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return shoal::app::run_main("shoal-vision", [&] { return run(argc, argv); });
}
