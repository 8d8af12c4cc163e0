// camera_vision_check: what the camera tests read from a recorded bus.
//
//   camera_vision_check estimates LOG ROBOT
//     one line per SHOAL_R<ROBOT>_LEADER estimate in LOG: "utime tick seen num_blobs num_leaders"
//   camera_vision_check compare LOG ROBOT LEFT_PATTERN RIGHT_PATTERN CONFIG
//     feeds the images LEFT_PATTERN % i, RIGHT_PATTERN % i (i = 0, 1, ... to the first missing)
//     through the vision node in process, as shoal-sim sends them (right, left, then the tick;
//     tick i), and compares its estimates with the first ones of LOG bit for bit (utime, tick and
//     processing time aside: the camera stamps wall time, tick -1). The estimate after them must
//     be the one that says the images stopped (nothing seen). Two controls must differ from the
//     log, or the comparison could not tell a wrong camera from a right one: the same images
//     with left and right swapped, and turned by 180 degrees.
//
// Exit status: 0 identical; 1 they differ (the first difference named); 2 the check cannot be
// made (no image, no estimate, a control that does not differ, too few seen).
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "shoal/analysis/logfile.h"
#include "shoal/channels.h"
#include "shoal/image_t.hpp"
#include "shoal/leader_estimate_t.hpp"
#include "shoal/node_transport.h"
#include "shoal/tick_t.hpp"
#include "shoal/vision/node.h"

namespace {

using shoal::leader_estimate_t;

struct Frames {
  std::vector<std::vector<uint8_t>> left, right;
};

std::string file_of(const std::string& pattern, int i) {
  std::vector<char> b(pattern.size() + 32);
  std::snprintf(b.data(), b.size(), pattern.c_str(), i);
  return b.data();
}

std::vector<uint8_t> load_grey(const std::string& path, int w, int h) {
  const cv::Mat m = cv::imread(path, cv::IMREAD_GRAYSCALE);
  if (m.empty()) throw std::runtime_error("cannot read " + path);
  if (m.cols != w || m.rows != h) throw std::runtime_error(path + " is not of the lens's size");
  std::vector<uint8_t> v(static_cast<size_t>(w) * h);
  for (int r = 0; r < h; ++r) std::memcpy(v.data() + static_cast<size_t>(r) * w, m.ptr(r), w);
  return v;
}

Frames load_frames(const std::string& left, const std::string& right, int w, int h) {
  Frames f;
  for (int i = 0;; ++i) {
    const std::string l = file_of(left, i), r = file_of(right, i);
    FILE* a = std::fopen(l.c_str(), "rb");
    FILE* b = std::fopen(r.c_str(), "rb");
    if (a) std::fclose(a);
    if (b) std::fclose(b);
    if (!a || !b) break;
    f.left.push_back(load_grey(l, w, h));
    f.right.push_back(load_grey(r, w, h));
  }
  return f;
}

std::vector<leader_estimate_t> logged(const std::string& log, int robot) {
  const shoal::analysis::LogContents c = shoal::analysis::read_log(log);
  const std::string channel = shoal::channels::leader(robot);
  std::vector<leader_estimate_t> out;
  for (const auto& ev : c.events) {
    if (ev.channel != channel) continue;
    leader_estimate_t e;
    if (!shoal::analysis::decode_event(ev, &e)) {
      throw std::runtime_error("an estimate that does not decode");
    }
    out.push_back(e);
  }
  return out;
}

// The estimate's bytes with what may differ between the two paths zeroed.
std::vector<uint8_t> normalized(leader_estimate_t e) {
  e.utime = 0;
  e.tick = 0;
  e.processing_ms = 0.0f;
  std::vector<uint8_t> b(static_cast<size_t>(e.getEncodedSize()));
  e.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}

std::string describe(const leader_estimate_t& e) {
  char b[256];
  std::snprintf(b, sizeof b, "seen %d, %d blobs, %d leaders", e.seen ? 1 : 0, e.num_blobs,
                e.num_leaders);
  std::string s = b;
  for (const auto& o : e.leaders) {
    std::snprintf(b, sizeof b, "; distance %.17g m, bearing %.17g, pitch %.17g, heading %.17g",
                  o.distance_m, o.bearing_rad, o.pitch_rad, o.heading_rad);
    s += b;
  }
  return s;
}

// The vision node fed as the simulator sends a robot's images: per tick, right, left, tick.
std::vector<leader_estimate_t> reference(const shoal::vision::VisionNodeConfig& cfg, int robot,
                                         const Frames& f) {
  shoal::HeldOutputs held(false);
  shoal::vision::VisionNodeOptions opt;
  opt.robot_id = robot;
  opt.timing = shoal::vision::Timing::kZero;
  shoal::vision::VisionNode node(cfg.model, cfg.params, opt, &held);
  std::vector<leader_estimate_t> out;
  const int w = cfg.model.lens.width_px, h = cfg.model.lens.height_px;
  const int64_t period_us = static_cast<int64_t>(cfg.model.perception_period_s * 1e6);
  std::vector<uint8_t> bytes;
  auto feed = [&](shoal::vision::VisionNode::Input in, const auto& msg) {
    bytes.resize(static_cast<size_t>(msg.getEncodedSize()));
    msg.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
    if (!node.receive(in, bytes.data(), static_cast<int>(bytes.size()), 0.0)) {
      throw std::runtime_error("the reference's message does not decode");
    }
    if (held.estimate) out.push_back(*held.estimate);
    held.clear();
  };
  for (size_t k = 0; k < f.left.size(); ++k) {
    for (int cam : {1, 0}) {
      shoal::image_t m;
      m.utime = static_cast<int64_t>(k) * period_us;
      m.tick = static_cast<int64_t>(k);
      m.robot_id = robot;
      m.camera = static_cast<int8_t>(cam);
      m.width = static_cast<int16_t>(w);
      m.height = static_cast<int16_t>(h);
      m.pixel_format = shoal::image_t::FORMAT_GRAY8;
      m.size = w * h;
      m.data = cam == 0 ? f.left[k] : f.right[k];
      feed(cam == 0 ? shoal::vision::VisionNode::Input::kCamLeft
                    : shoal::vision::VisionNode::Input::kCamRight,
           m);
    }
    shoal::tick_t t{};
    t.utime = static_cast<int64_t>(k) * period_us;
    t.tick = static_cast<int64_t>(k);
    feed(shoal::vision::VisionNode::Input::kTick, t);
  }
  return out;
}

// Index of the first estimate that differs, -1 when all of `ref` equal the start of `got`.
int first_difference(const std::vector<leader_estimate_t>& ref,
                     const std::vector<leader_estimate_t>& got) {
  for (size_t i = 0; i < ref.size(); ++i) {
    if (i >= got.size() || normalized(ref[i]) != normalized(got[i])) return static_cast<int>(i);
  }
  return -1;
}

int compare(const std::string& log, int robot, const std::string& left, const std::string& right,
            const std::string& config) {
  const shoal::vision::VisionNodeConfig cfg =
      shoal::vision::load_vision_node_config(config, "", {}, robot, ".", nullptr);
  const int w = cfg.model.lens.width_px, h = cfg.model.lens.height_px;
  const Frames f = load_frames(left, right, w, h);
  if (f.left.empty()) {
    std::fprintf(stderr, "camera_vision_check: no images %s\n", file_of(left, 0).c_str());
    return 2;
  }
  const std::vector<leader_estimate_t> ref = reference(cfg, robot, f);
  const std::vector<leader_estimate_t> got = logged(log, robot);
  if (ref.size() != f.left.size()) {
    std::fprintf(stderr, "camera_vision_check: the reference made %zu estimates of %zu cycles\n",
                 ref.size(), f.left.size());
    return 2;
  }
  size_t seen = 0;
  for (const auto& e : ref) seen += e.seen ? 1 : 0;
  if (2 * seen < ref.size()) {
    std::fprintf(stderr, "camera_vision_check: the leader is seen in only %zu of %zu cycles: "
                 "too few to tell images apart\n", seen, ref.size());
    return 2;
  }
  if (got.size() < ref.size()) {
    std::fprintf(stderr, "camera_vision_check: %zu estimates in the log, %zu cycles sent\n",
                 got.size(), ref.size());
    return got.empty() ? 2 : 1;
  }
  const int d = first_difference(ref, got);
  if (d >= 0) {
    std::fprintf(stderr, "camera_vision_check: estimate %d differs:\n  sim path:    %s\n"
                 "  camera path: %s\n", d, describe(ref[d]).c_str(), describe(got[d]).c_str());
    return 1;
  }
  // Identical: the controls say whether that means anything, i.e. whether a camera that swapped
  // the sides or turned the frames would have been caught.
  Frames swapped{f.right, f.left}, turned = f;
  for (auto* side : {&turned.left, &turned.right}) {
    for (auto& img : *side) std::reverse(img.begin(), img.end());  // 180 degrees, row-major
  }
  for (const auto& [name, frames] : {std::pair<const char*, const Frames*>{"swapped", &swapped},
                                     {"turned by 180 degrees", &turned}}) {
    if (first_difference(reference(cfg, robot, *frames), got) < 0) {
      std::fprintf(stderr, "camera_vision_check: the log also matches the images %s: the "
                   "comparison cannot tell\n", name);
      return 2;
    }
  }
  // After the last cycle: the images stopped, and the leader is reported unseen.
  if (got.size() != ref.size() + 1 || got.back().seen || got.back().num_blobs != 0 ||
      got.back().utime <= got[ref.size() - 1].utime) {
    std::fprintf(stderr, "camera_vision_check: after the %zu cycles the log holds %zu estimates, "
                 "not one that says the images stopped\n", ref.size(), got.size() - ref.size());
    return 1;
  }
  std::printf("camera_vision_check: %zu estimates identical (%zu seen), then the leader unseen "
              "when the images stopped; swapped and turned images differ\n", ref.size(), seen);
  return 0;
}

int estimates(const std::string& log, int robot) {
  for (const leader_estimate_t& e : logged(log, robot)) {
    std::printf("%lld %lld %d %d %d\n", static_cast<long long>(e.utime),
                static_cast<long long>(e.tick), e.seen ? 1 : 0, e.num_blobs, e.num_leaders);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const std::string cmd = argc > 1 ? argv[1] : "";
    if (cmd == "estimates" && argc == 4) return estimates(argv[2], std::stoi(argv[3]));
    if (cmd == "compare" && argc == 7) {
      return compare(argv[2], std::stoi(argv[3]), argv[4], argv[5], argv[6]);
    }
    std::fprintf(stderr, "usage: camera_vision_check estimates LOG ROBOT\n"
                         "       camera_vision_check compare LOG ROBOT LEFT RIGHT CONFIG\n");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "camera_vision_check: %s\n", e.what());
  }
  return 2;
}
