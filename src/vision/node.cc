#include "shoal/vision/node.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "shoal/channels.h"
#include "shoal/config.h"
#include "shoal/convert.h"
#include "shoal/scenario.h"
#include "shoal/vision/blobs_message.h"

namespace shoal::vision {

VisionNode::VisionNode(const BluebotModel& model, const VisionParams& params,
                       const VisionNodeOptions& opt, NodeTransport* out)
    : robot_id_(opt.robot_id),
      timing_(opt.timing),
      period_s_(model.perception_period_s),
      out_(out),
      protocol_(NodeRole::kVision, opt.robot_id, opt.listen_url, out),
      vision_(model, params),
      lens_(model.lens),
      // Hardware frames (tick = -1) of one cycle lie within half a perception period.
      pairer_(model.lens.width_px * model.lens.height_px,
              static_cast<int64_t>(0.5e6 * model.perception_period_s),
              [this](const Cycle& c) { emit(c); }) {
  vision_.set_robot_id(opt.robot_id);
  estimate_msg_.leaders.reserve(static_cast<size_t>(params.max_leaders));
  blobs_msg_.blobs.reserve(static_cast<size_t>(vision_blobs_t::MAX_BLOBS));
}

std::vector<std::pair<std::string, VisionNode::Input>> VisionNode::inputs() const {
  return {{channels::cam_left(robot_id_), Input::kCamLeft},
          {channels::cam_right(robot_id_), Input::kCamRight},
          {channels::cams_shm(robot_id_), Input::kCamsShm},
          {channels::led_rays(robot_id_), Input::kLedRays},
          {channels::kHello, Input::kHello},
          {channels::kTick, Input::kTick}};
}

bool VisionNode::receive(Input input, const void* data, int size, double now_s) {
  switch (input) {
    case Input::kCamLeft:
    case Input::kCamRight: {
      // Read where it arrived: no copy, no allocation.
      if (!read_image(data, size, &image_)) return false;
      const int cam = input == Input::kCamLeft ? 0 : 1;
      const ImageError err = check_image(image_, lens_, robot_id_);
      if (err != ImageError::kNone) {
        refuse(err);
      } else if (image_.header.camera != cam) {
        refuse(ImageError::kCamera);
      } else {
        on_image(image_, now_s);
      }
      return true;
    }
    case Input::kCamsShm: return receive_shm(data, size);
    case Input::kLedRays: return receive_rays(data, size);
    case Input::kHello: return protocol_.receive_hello(data, size, now_s);
    case Input::kTick: {
      if (!protocol_.receive_tick(data, size, now_s, &tick_msg_)) return false;
      pairer_.flush_through_tick(tick_msg_.tick);  // the sim sends a tick after its images
      return true;
    }
  }
  return false;
}

void VisionNode::refuse(ImageError err) {
  ++stats_.bad_images[static_cast<int>(err)];
  ++stats_.bad_total;
}

bool VisionNode::receive_shm(const void* data, int size) {
  if (shm_msg_.decode(data, 0, size) != size) return false;
  if (shm_msg_.width != lens_.width_px || shm_msg_.height != lens_.height_px) {
    refuse(ImageError::kSize);
    return true;
  }
  if (shm_msg_.robot_id != robot_id_) {
    refuse(ImageError::kRobot);
    return true;
  }
  const uint8_t *left = nullptr, *right = nullptr;
  try {
    if (shm_.view(shm_msg_, &left, &right) == ShmImageReader::Status::kStale) {
      ++stats_.shm_stale;
      return true;
    }
  } catch (const ShmError& e) {
    shm_error_ = e.what();
    stop_ = true;
    return true;
  }
  if (pairer_.pending()) pairer_.flush();  // a half cycle of image_t messages: alone, first
  shm_ref_ = &shm_msg_;
  on_frames(shm_msg_.utime, shm_msg_.tick, left, right);
  shm_ref_ = nullptr;
  return true;
}

bool VisionNode::receive_rays(const void* data, int size) {
  if (rays_msg_.decode(data, 0, size) != size) return false;
  if (rays_msg_.robot_id != robot_id_ || rays_msg_.num_rays < 0) return false;
  rays_.resize(rays_msg_.rays.size());
  for (size_t i = 0; i < rays_.size(); ++i) {
    const std::vector<double>& r = rays_msg_.rays[i];
    if (r.size() != 3) return false;
    rays_[i] = Eigen::Vector3d(r[0], r[1], r[2]);
  }
  on_rays(rays_.data(), static_cast<int>(rays_.size()), rays_msg_.utime, rays_msg_.tick);
  return true;
}

void VisionNode::on_image(const ImageView& img, double now_s) {
  if (!pairer_.pending()) pending_since_s_ = now_s;
  if (img.header.tick < 0) {
    last_hw_image_s_ = now_s;
    last_hw_utime_ = img.header.utime;
    hw_stop_reported_ = false;
  }
  pairer_.add(img.header.camera, img.header.utime, img.header.tick, img.pixels);
}

void VisionNode::on_frames(int64_t utime, int64_t tick, const uint8_t* left,
                           const uint8_t* right) {
  if (pairer_.pending()) pairer_.flush();  // a half cycle of image_t messages: alone, first
  Cycle c;
  c.utime = utime;
  c.tick = tick;
  c.left = left;
  c.right = right;
  emit(c);
}

void VisionNode::emit(const Cycle& c, bool counted) {
  const LeaderEstimate& e = vision_.process(c.left, c.right, c.utime, c.tick);
  // Frames read in place from shared memory: not published if the sim has written their slot
  // meanwhile (real time).
  if (shm_ref_ && !shm_.unchanged(*shm_ref_)) {
    ++stats_.shm_stale;
    return;
  }
  publish(e, counted);
  if (out_->wants_blobs()) {
    to_message(vision_, &blobs_msg_);
    blobs_msg_.robot_id = robot_id_;
    out_->send_blobs(blobs_msg_);
  }
}

void VisionNode::on_rays(const Eigen::Vector3d* rays, int n, int64_t utime, int64_t tick) {
  publish(vision_.process_rays(rays, n, utime, tick));
}

void VisionNode::publish(const LeaderEstimate& e, bool counted) {
  to_message(e, &estimate_msg_);
  estimate_msg_.robot_id = robot_id_;
  if (timing_ == Timing::kZero) estimate_msg_.processing_ms = 0.0f;
  out_->send_estimate(estimate_msg_);
  if (!counted) return;
  ++stats_.cycles;
  stats_.seen += e.seen ? 1 : 0;
  stats_.total_ms += e.processing_ms;
}

void VisionNode::on_tick(const tick_t& t, double now_s) {
  pairer_.flush_through_tick(t.tick);  // the sim sends a tick after all of its images
  protocol_.on_tick(t, now_s);
}

void VisionNode::on_wall(double now_s) {
  // Hardware frames: a half cycle nobody completes is processed alone after one period.
  if (pairer_.pending() && now_s - pending_since_s_ > period_s_) pairer_.flush();
  // Hardware frames that stopped coming: a cycle without images says the leader is unseen.
  if (last_hw_image_s_ >= 0.0 && !hw_stop_reported_ && !pairer_.pending() &&
      now_s - last_hw_image_s_ > kImagesStoppedPeriods * period_s_) {
    hw_stop_reported_ = true;
    ++stats_.images_stopped;
    Cycle c;
    c.utime = last_hw_utime_ + std::llround((now_s - last_hw_image_s_) * 1e6);
    emit(c, false);
  }
  protocol_.on_wall(now_s);
}

double VisionNode::next_deadline_s() const {
  double until = protocol_.next_deadline_s();
  if (last_hw_image_s_ >= 0.0 && !hw_stop_reported_) {
    until = std::min(until, last_hw_image_s_ + kImagesStoppedPeriods * period_s_);
  }
  if (!pairer_.pending()) return until;
  return std::min(until, pending_since_s_ + period_s_);
}

bool VisionNode::finished(double) const { return stop_ || protocol_.final_tick_seen(); }

void VisionNode::finish() {
  if (!shm_error_.empty()) {
    throw std::runtime_error("robot " + std::to_string(robot_id_) + ": " + shm_error_);
  }
  pairer_.flush();
}

uint64_t VisionNode::problems(const BusStats& bs) const {
  return stats_.bad_total + pairing().incomplete + pairing().stale +
         stats_.shm_stale + bs.dropped();
}

namespace {
unsigned long long ull(uint64_t v) { return static_cast<unsigned long long>(v); }
}  // namespace

std::string VisionNode::problem_report(const BusStats& bs) const {
  char b[512];
  std::snprintf(b, sizeof b,
                "robot %d: bad images %llu (format %llu, size %llu, length %llu, camera %llu, "
                "robot %llu), one-camera cycles %llu, stale %llu, shared-memory frames "
                "overwritten %llu, decode errors %llu, handler errors %llu, lost %llu",
                robot_id_, ull(stats_.bad_total), ull(stats_.bad_images[1]),
                ull(stats_.bad_images[2]), ull(stats_.bad_images[3]), ull(stats_.bad_images[4]),
                ull(stats_.bad_images[5]), ull(pairing().incomplete), ull(pairing().stale),
                ull(stats_.shm_stale), ull(bs.decode_errors), ull(bs.handler_errors),
                ull(bs.kernel_drops + bs.bad_packets + bs.incomplete));
  return b;
}

std::string VisionNode::summary(const BusStats& bs) const {
  const double n = static_cast<double>(stats_.cycles);
  char b[512];
  std::snprintf(b, sizeof b,
                "robot %d: %llu cycles, seen %.3f, mean %.3f ms/cycle, %llu one-camera, %llu bad "
                "images, %llu decode errors, %llu lost (receive buffer full), %llu shared-memory "
                "frames overwritten before use",
                robot_id_, ull(stats_.cycles), n > 0 ? static_cast<double>(stats_.seen) / n : 0.0,
                n > 0 ? stats_.total_ms / n : 0.0, ull(pairing().incomplete),
                ull(stats_.bad_total), ull(bs.decode_errors + bs.bad_packets),
                ull(bs.kernel_drops + bs.incomplete), ull(stats_.shm_stale));
  return b;
}

VisionNodeConfig load_vision_node_config(const std::string& config_path,
                                         const std::string& model_path,
                                         const Overrides& overrides, int robot_id,
                                         const std::string& exe_dir, std::string* model_note) {
  VisionNodeConfig c;
  bool have_model = false;
  if (!overrides.empty() && !model_path.empty()) {
    throw std::invalid_argument(
        "--profile and --set overlay the scenario's robot model: drop --robot-model");
  }
  if (!config_path.empty()) {
    // Parsed once (yaml-cpp takes milliseconds over a 50-robot scenario, in every vision).
    const std::string text = read_text_file(config_path);
    const YAML::Node tree = ConfigNode::parse(text, config_path);
    ConfigNode root(tree, config_path, "");
    if (root.has("leaders") || root.has("followers")) {
      Scenario sc =
          load_scenario_tree(tree, text, config_path, -1, resolve_overrides(overrides));
      sc.robot_by_id(robot_id);  // throws for an id the scenario does not have
      c.params = load_vision_params(sc.vision);
      c.model = sc.robot;
      have_model = true;
    } else {
      if (!overrides.empty()) {
        throw std::invalid_argument("--profile and --set need --config to be a scenario");
      }
      c.params = load_vision_params(root.child("vision", true));
      root.finish();
    }
  } else if (!overrides.empty()) {
    throw std::invalid_argument("--profile and --set need --config SCENARIO");
  }
  if (!model_path.empty()) {
    c.model = load_bluebot_file(model_path);
  } else if (!have_model) {
    for (const char* rel : {"/../../config/bluebot.yaml", "/../config/bluebot.yaml",
                            "/../share/shoal/config/bluebot.yaml"}) {
      const std::string p = exe_dir + rel;
      if (FILE* f = std::fopen(p.c_str(), "r")) {
        std::fclose(f);
        c.model = load_bluebot_file(p);
        return c;
      }
    }
    if (model_note) *model_note = "config/bluebot.yaml not found; built-in robot model";
  }
  return c;
}

}  // namespace shoal::vision
