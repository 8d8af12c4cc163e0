// The simulation engine: the world, the cameras (rendered or analytic) and the perception
// clocks, advanced stop by stop. It knows nothing of LCM; the drivers in run.h move its outputs
// to the robot-side cores, in process or over the bus.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "shoal/perception.h"
#include "shoal/scenario.h"
#include "shoal/sim/world.h"
#include "shoal/truth_t.hpp"

namespace shoal::sim {

class Renderer;
class RenderFarm;

class Engine {
 public:
  // perception: "rendered" or "analytic" (the scenario's choice unless overridden).
  Engine(const Scenario& s, PerceptionMode perception);
  ~Engine();

  const Scenario& scenario() const { return s_; }
  bool rendered() const { return rendered_; }

  // Moves to the next perception stop (the first call stays at t = 0): advances the physics with
  // the current commands, switches LEDs per the scenario, and sets the robots that are due.
  // Returns false once the next stop would pass the scenario's duration. `between_steps`, when
  // given, is called after every internal physics step with the simulation time (real time:
  // it waits for the wall clock and applies the commands that have arrived meanwhile); the
  // steps taken are the same either way.
  bool next_stop(const std::function<void(int64_t time_us)>& between_steps = nullptr);
  int64_t tick() const { return tick_; }
  int64_t time_us() const { return world_->time_us(); }
  const std::vector<int>& due() const { return due_; }
  bool is_follower(int id) const;

  // Sensors of a due robot at this stop.
  double depth_reading(int id);                                  // fresh pressure reading
  // Rendered mode. The first image asked for at a stop renders both cameras of every due
  // follower at once (RenderFarm: on render.threads threads).
  const uint8_t* image(int id, int camera);
  // Rendered mode: `f` is called on the render thread that rendered follower id's two images,
  // right after them, once per follower and stop: work on those images that may run in
  // parallel with the other followers' rendering (the in-process vision). Empty: none.
  using ImagesDone = std::function<void(int id, const uint8_t* left, const uint8_t* right)>;
  void on_images(ImagesDone f);
  // Rendered mode: where follower id's two images of a stop are made, asked once per follower
  // and stop on the thread that calls image(), before they are rendered. True with `left` and
  // `right` set to width x height bytes each, valid until the stop's images have been read
  // (image() returns them that stop); false: in the engine's own buffers. Empty: always those.
  using ImageTarget = std::function<bool(int id, uint8_t** left, uint8_t** right)>;
  void image_targets(ImageTarget f) { image_target_ = std::move(f); }
  const std::vector<Eigen::Vector3d>& led_rays(int id);          // analytic mode
  int image_width() const;
  int image_height() const;

  void set_command(int id, const FinCommand& cmd) { world_->set_command(id, cmd); }
  void fill_truth(truth_t* out) const;
  World& world() { return *world_; }
  // The renderer on the calling thread, its scene this stop's (snapshots); nullptr if analytic.
  Renderer* renderer();
  bool leds_on(int id) const { return leds_[static_cast<size_t>(id)]; }

 private:
  void update_leds();
  void update_scene();
  int64_t next_period_us(int id);

  const Scenario& s_;
  bool rendered_;
  std::unique_ptr<World> world_;
  std::unique_ptr<RenderFarm> farm_;
  std::vector<bool> leds_;
  std::vector<int64_t> next_due_us_;
  std::vector<Rng> clock_rng_;
  std::vector<Rng> visibility_rng_;
  std::vector<int> due_;
  int64_t tick_ = -1;
  int64_t step_us_ = 1;
  int64_t end_us_ = 0;
  bool scene_valid_ = false;
  std::vector<std::vector<uint8_t>> images_;       // [robot * 2 + camera]
  std::vector<int64_t> image_tick_;                // tick each image was rendered for
  std::vector<uint8_t*> image_at_;                 // where it was: images_ or a target
  ImageTarget image_target_;
  std::vector<int> render_batch_;                  // scratch: the robots image() renders
  std::vector<uint8_t*> render_out_;               // scratch: their images
  ImagesDone images_done_;
  std::function<void(int)> batch_done_;            // images_done_ for render_batch_[index]
  std::vector<std::vector<Eigen::Vector3d>> rays_;  // [robot]
  std::vector<int64_t> rays_tick_;                  // [robot]: tick rays_ was computed for
};

// Exact LED directions robot `observer` sees, unit vectors in its robot frame. With
// Visibility::kCameras: field of view of either camera, blind cone and hull occlusion from the
// geometry. With kReference: the rules of ReferenceVisibility, drawing from `rng` (required),
// each visible robot's LEDs in order as one group. Exposed for tests.
void analytic_led_rays(const Scenario& s, const std::vector<RobotState>& states,
                       const std::vector<bool>& leds_on, int observer,
                       std::vector<Eigen::Vector3d>* out, Rng* rng = nullptr);

}  // namespace shoal::sim
