// shoal-camera: a robot's two cameras onto its camera bus, as shoal-sim publishes them in the
// loop, so that shoal-vision runs on the robot unchanged. A shell over shoal::camera::CameraPair
// (shoal/camera/capture.h: what is captured, converted and stamped) and CaptureSchedule.
//
// Exit status: 0 when stopped (SIGINT, SIGTERM) or when a finite source (image sequence, video
// file) ends without --loop; 1 when a camera stops delivering frames, an image does not decode
// or the switch command fails (each named on stderr); 2 for a bad command line.
#include <opencv2/core/utils/logger.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>

#include "app_util.h"
#include "shoal/bus.h"
#include "shoal/bus_transport.h"
#include "shoal/camera/capture.h"
#include "shoal/camera/config.h"
#include "shoal/camera/schedule.h"
#include "shoal/channels.h"

namespace {

constexpr const char* kUsage =
    "usage: shoal-camera --robot ID --left SRC --right SRC [--period S] [--lcm-url URL]\n"
    "                    [--robot-bus per-robot|shared] [--scenario FILE] [--robot-model FILE]\n"
    "                    [--switch CMD] [--loop] [--profile NAME|FILE] [--set PATH=VALUE ...]\n"
    "  Publishes robot ID's camera images on SHOAL_R<ID>_CAM_RIGHT and _CAM_LEFT (image_t, 8-bit\n"
    "  grey, the lens model's size, tick -1, both stamped with the cycle's capture time), as\n"
    "  shoal-sim does, for shoal-vision. Each cycle captures the right camera, then the left.\n"
    "  SRC: a V4L2 device (/dev/video0, or its index 0), an image sequence (a printf pattern,\n"
    "       left_%04d.png, from the first of indices 0 to 4 that exists to the first missing)\n"
    "       or a video file (left.mp4). Colour frames give their blue channel; frames of another\n"
    "       size are resized to the lens model's; nothing is flipped or rotated.\n"
    "  --period S          seconds between capture cycles (default: the scenario's perception\n"
    "                      period, else the robot model's: 0.2 s)\n"
    "  --switch CMD        run `CMD right` / `CMD left` (/bin/sh, waited for, at most 5 s)\n"
    "                      before each capture: a multi-camera adapter on one camera connector;\n"
    "                      then --left and --right may name the same device (opened once)\n"
    "  --loop              a sequence or video file starts again at its end; without it the\n"
    "                      first to end stops shoal-camera (exit 0, its last whole cycle sent)\n"
    "  --robot-bus B       per-robot (default: the camera bus, the main bus's port + 200 + ID,\n"
    "                      where shoal-vision listens by default) or shared (the main bus)\n"
    "  --scenario FILE     the robot model and perception period of a scenario (ID in it),\n"
    "                      with --profile and --set as for shoal-sim\n"
    "  --robot-model FILE  robot model YAML (default: config/bluebot.yaml, as shoal-vision)\n"
    "  A camera that stops delivering frames is named on stderr and ends it with exit status 1.";

int64_t wall_us() {
  using namespace std::chrono;
  return duration_cast<microseconds>(system_clock::now().time_since_epoch()).count();
}

// Sleeps until `until_s` (monotonic), waking every 0.1 s for a stop; false when stopped.
bool sleep_until(double until_s) {
  for (;;) {
    if (shoal::app::stop_requested()) return false;
    const double left = until_s - shoal::monotonic_s();
    if (left <= 0.0) return true;
    std::this_thread::sleep_for(std::chrono::duration<double>(std::min(left, 0.1)));
  }
}

int run(int argc, char** argv) {
  using namespace shoal;
  using camera::Side;
  const app::Flags flags(argc, argv,
                         {{"robot", true}, {"left", true}, {"right", true}, {"period", true},
                          {"lcm-url", true}, {"robot-bus", true}, {"scenario", true},
                          {"robot-model", true}, {"switch", true}, {"loop", false},
                          {app::kSetFlag, app::Arg::kRepeated}, {app::kProfileFlag, true}},
                         kUsage);
  if (flags.has("help")) {
    std::puts(kUsage);
    return 0;
  }
  const int robot_id = app::robot_id_from(flags);
  camera::SourceSpec left_src, right_src;
  try {
    left_src = camera::parse_source(flags.require("left"));
    right_src = camera::parse_source(flags.require("right"));
  } catch (const camera::CameraError& e) {
    throw app::UsageError(e.what());
  }

  camera::CameraConfig config;
  try {
    config = camera::load_camera_config(flags.get("scenario"), flags.get("robot-model"),
                                        app::overrides_from(flags), robot_id,
                                        app::executable_dir());
  } catch (const std::invalid_argument& e) {
    throw app::UsageError(e.what());
  }
  const double period_s = flags.get_double("period", config.period_s);
  if (!(period_s > 0.0) || !std::isfinite(period_s)) {
    throw app::UsageError("--period must be a positive number of seconds");
  }
  const std::string main_url = Bus::resolve_url(flags.get("lcm-url"));
  const RobotBus mode = app::robot_bus_from(flags);

  // Our own messages name the device or file that failed; OpenCV's warnings would repeat them.
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  std::optional<camera::SwitchCommand> sw;
  if (flags.has("switch")) sw.emplace(flags.get("switch"));
  const int width = config.lens.width_px, height = config.lens.height_px;
  camera::CameraSources sources =
      camera::open_cameras(left_src, right_src, sw.has_value(), width, height);
  camera::CaptureOptions opt;
  opt.robot_id = robot_id;
  opt.width_px = width;
  opt.height_px = height;
  opt.loop = flags.has("loop");
  opt.now_us = wall_us;
  camera::CameraPair pair(sources.left, sources.right, sw ? &*sw : nullptr, opt);
  // The camera bus by shoal-vision's rule (shoal/bus.h), so that the two agree on it.
  Bus bus(camera_bus_url(main_url, robot_id, mode));
  std::printf("shoal-camera: robot %d: right %s, left %s, every %.3f s, %d x %d (%s), on %s\n",
              robot_id, right_src.text.c_str(), left_src.text.c_str(), period_s, width, height,
              config.model_source.c_str(), bus.url().c_str());
  std::fflush(stdout);

  app::install_stop_handlers();
  const std::string right_channel = channels::cam_right(robot_id);
  const std::string left_channel = channels::cam_left(robot_id);
  camera::CaptureSchedule schedule(period_s, monotonic_s());
  bool noted_resize[2] = {false, false};
  int status = 0;
  while (sleep_until(schedule.next_s())) {
    const camera::CycleOutcome out = pair.capture();
    if (out.status == camera::CycleStatus::kEnded) {
      std::fprintf(stderr, "shoal-camera: %s\n", out.message.c_str());
      break;
    }
    if (out.status == camera::CycleStatus::kFailed) {
      std::fprintf(stderr, "shoal-camera: %s\n", out.message.c_str());
      status = 1;
      break;
    }
    bus.publish(right_channel, pair.image(Side::kRight));  // right first, as the sim sends them
    bus.publish(left_channel, pair.image(Side::kLeft));
    for (Side s : {Side::kLeft, Side::kRight}) {
      bool& noted = noted_resize[s == Side::kLeft ? 0 : 1];
      if (pair.resized(s) && !noted) {
        noted = true;
        std::fprintf(stderr, "shoal-camera: %s: frames resized to %d x %d\n",
                     pair.name(s).c_str(), width, height);
      }
    }
    schedule.advance(monotonic_s());
  }
  std::printf("shoal-camera: robot %d: %llu cycles published, %llu slots skipped (a cycle "
              "took longer than the period)\n",
              robot_id, static_cast<unsigned long long>(pair.cycles()),
              static_cast<unsigned long long>(schedule.skipped()));
  return status;
}

}  // namespace

int main(int argc, char** argv) {
  return shoal::app::run_main("shoal-camera", [&] { return run(argc, argv); });
}
