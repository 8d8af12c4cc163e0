// One robot's vision as a node: the messages it reads in, the messages it says out (through a
// NodeTransport), with the handshake and liveness rules of NodeProtocol. The same node runs in
// shoal-vision (on the LCM buses, run_on_bus), in the simulator's in-process driver and in
// `shoal-log replay`, so that all three compute the same estimates by construction.
//
// Per cycle (both images of a tick, the pair of shared-memory frames, or the exact LED rays of
// analytic perception) it publishes one leader estimate (also "not seen"), stamped with the
// inputs' utime and tick, and after an image cycle's estimate the cycle's blob record. Images
// are paired by tick (CyclePairer); a half cycle is released by the sim's tick that follows its
// images, by the next cycle's image, or (hardware frames, tick -1) one perception period after
// it came. It leaves at the sim's final tick. On hardware, when no image has come for
// kImagesStoppedPeriods perception periods, it publishes one estimate with nothing seen (a cycle
// without images, stamped with the last image's utime plus the time since): the cameras stopped,
// so the leader is reported unseen rather than its last estimate standing.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "shoal/bluebot.h"
#include "shoal/bus.h"
#include "shoal/hello_t.hpp"
#include "shoal/leader_estimate_t.hpp"
#include "shoal/led_rays_t.hpp"
#include "shoal/node_protocol.h"
#include "shoal/node_transport.h"
#include "shoal/overrides.h"
#include "shoal/shm_images.h"
#include "shoal/shm_images_t.hpp"
#include "shoal/tick_t.hpp"
#include "shoal/vision/cycle.h"
#include "shoal/vision/vision.h"
#include "shoal/vision_blobs_t.hpp"

namespace shoal::vision {

// Whether the estimate carries the cycle's measured processing time (a process on the bus) or
// 0 (in process and in replay, where the log must not depend on the machine).
enum class Timing { kMeasured, kZero };

struct VisionNodeOptions {
  int robot_id = 0;
  std::string listen_url;  // announced in its hello
  Timing timing = Timing::kMeasured;
};

struct VisionNodeStats {
  uint64_t cycles = 0, seen = 0;
  double total_ms = 0.0;
  uint64_t bad_images[6] = {};   // by ImageError
  uint64_t bad_total = 0;        // images (and shared-memory notices) refused
  uint64_t shm_stale = 0;        // shared-memory frames overwritten before they were used
  uint64_t images_stopped = 0;   // hardware: the images stopped (an unseen estimate each time)
};

class VisionNode {
 public:
  enum class Input { kCamLeft, kCamRight, kCamsShm, kLedRays, kHello, kTick };
  // Hardware frames: periods without an image after which the leader is reported unseen.
  static constexpr double kImagesStoppedPeriods = 3.0;

  VisionNode(const BluebotModel& model, const VisionParams& params, const VisionNodeOptions& opt,
             NodeTransport* out);

  // The channels it reads, each with the input it is.
  std::vector<std::pair<std::string, Input>> inputs() const;
  // Decodes one message of `input` and handles it. False when the bytes are not that input's
  // message whole (the transport counts a decode error); messages that decode but do not fit
  // (another robot's, wrong size) are counted in stats() and dropped.
  bool receive(Input input, const void* data, int size, double now_s);

  void start(double now_s) { protocol_.start(now_s); }
  // One camera image, read where it lies (see read_image).
  void on_image(const ImageView& img, double now_s);
  // Both frames of one cycle (either may be nullptr): shared memory, or the in-process renderer.
  void on_frames(int64_t utime, int64_t tick, const uint8_t* left, const uint8_t* right);
  void on_rays(const Eigen::Vector3d* rays, int n, int64_t utime, int64_t tick);
  void on_hello(const hello_t& h, double now_s) { protocol_.on_hello(h, now_s); }
  void on_tick(const tick_t& t, double now_s);
  void on_wall(double now_s);
  double next_deadline_s() const;
  bool finished(double now_s) const;
  // Releases a pending half cycle; throws std::runtime_error if the shared memory the sim named
  // could not be read (this vision saw nothing: the run is told by the process's failure).
  void finish();

  const Vision& vision() const { return vision_; }
  const VisionNodeStats& stats() const { return stats_; }
  const PairerStats& pairing() const { return pairer_.stats(); }
  const NodeProtocol& protocol() const { return protocol_; }
  // Everything that went wrong so far, with the bus's own counts: the figure whose change the
  // process reports, and the text it reports.
  uint64_t problems(const BusStats& bus) const;
  std::string problem_report(const BusStats& bus) const;
  // The end-of-run line.
  std::string summary(const BusStats& bus) const;

 private:
  // `counted`: a cycle of the stats (not the estimate that says the hardware images stopped).
  void emit(const Cycle& c, bool counted = true);
  void publish(const LeaderEstimate& e, bool counted = true);
  void refuse(ImageError err);
  bool receive_shm(const void* data, int size);
  bool receive_rays(const void* data, int size);

  int robot_id_;
  Timing timing_;
  double period_s_;
  NodeTransport* out_;
  NodeProtocol protocol_;
  Vision vision_;
  LensParams lens_;
  CyclePairer pairer_;
  double pending_since_s_ = 0.0;
  // Hardware frames: when the last came (-1: none yet), its utime, and whether their stop has
  // been reported.
  double last_hw_image_s_ = -1.0;
  int64_t last_hw_utime_ = 0;
  bool hw_stop_reported_ = false;
  // Reused every cycle: nothing is allocated once they have grown.
  leader_estimate_t estimate_msg_;
  vision_blobs_t blobs_msg_;
  ImageView image_;
  led_rays_t rays_msg_;
  std::vector<Eigen::Vector3d> rays_;
  shm_images_t shm_msg_;
  tick_t tick_msg_;
  ShmImageReader shm_;
  const shm_images_t* shm_ref_ = nullptr;  // the frames being processed lie in shared memory
  std::string shm_error_;
  bool stop_ = false;
  VisionNodeStats stats_;
};

// What a vision node is configured from. `config_path` is a scenario (its `vision:` block and
// robot model; the robot must be in it; `overrides` apply to it) or a YAML file whose only key is
// `vision:`; "" for the defaults. The robot model: `model_path` if given, else the scenario's,
// else config/bluebot.yaml beside the executable's tree (`exe_dir`), else the built-in one
// (`*model_note` then says so). Throws ConfigError (or std::invalid_argument for a wrong
// combination of arguments) with the file, line and key.
struct VisionNodeConfig {
  BluebotModel model;
  VisionParams params;
};
VisionNodeConfig load_vision_node_config(const std::string& config_path,
                                         const std::string& model_path,
                                         const Overrides& overrides, int robot_id,
                                         const std::string& exe_dir, std::string* model_note);

}  // namespace shoal::vision
