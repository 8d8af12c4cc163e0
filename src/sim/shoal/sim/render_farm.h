// Renders the due robots' camera images on several renderers at once, each on a thread of its
// own with an OpenGL context of its own (llvmpipe rasterises on the calling thread, so contexts
// on separate threads render in parallel); the caller's thread is one of them. The other
// threads are borrowed from a pool that lives for the process (see render_farm.cc). Robots are
// claimed one at a time, both cameras of a robot by the same renderer, and each image's noise is
// drawn from its own stream numbered by that camera's images so far: the bytes are the same for
// any thread count and whichever thread rendered what.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "shoal/sim/renderer.h"

namespace shoal::sim {

class RenderFarm {
 public:
  static constexpr int kMaxThreads = 16;

  // p.threads renderers, each made on its thread before the constructor returns (so that a
  // missing OSMesa throws here). Throws as Renderer does.
  RenderFarm(const BluebotModel& robot, const TankSpec& tank, const RenderParams& p,
             uint64_t seed);
  // Parses s.sim's `render` child; the noise seed derives from s.seed.
  static std::unique_ptr<RenderFarm> from_scenario(const Scenario& s);
  RenderFarm(const RenderFarm&) = delete;
  RenderFarm& operator=(const RenderFarm&) = delete;
  ~RenderFarm();

  // The scene of the next render() calls. No allocation after the first call with a count.
  void set_scene(const std::vector<RobotPose>& robots);
  // Renders both cameras of each robot robots[i] of the scene, right then left, into
  // out[2 i + camera] (width() x height() bytes each). Returns when all are done; rethrows the
  // first error a renderer raised. Call from the thread that made the farm. `done`, if set, is
  // called with i on the thread that rendered robots[i], right after its two images (work on
  // them that may run in parallel, such as the in-process vision); what it throws is rethrown
  // as a renderer's error.
  void render(const std::vector<int>& robots, uint8_t* const* out,
              const std::function<void(int index)>& done = {});

  int width() const { return self_.renderer->width(); }
  int height() const { return self_.renderer->height(); }
  std::string gl_renderer() const { return self_.renderer->gl_renderer(); }
  const RenderParams& params() const { return self_.renderer->params(); }
  // Summed over the renderers (read between render() calls).
  RenderStats stats() const;
  // The caller's renderer, its scene the farm's after render() (snapshots).
  Renderer& local();

 private:
  struct Worker {
    std::unique_ptr<Renderer> renderer;  // made, used and destroyed on the worker's thread
    uint64_t scene_version = 0;          // the farm's scene it holds
    bool ready = false;                  // its renderer is made, or error set (under m_)
    std::exception_ptr error;            // making it failed
    bool finished = false;               // its thread has left work() (under m_)
  };
  // Claims the next robot of the job (under the lock); false when none is left.
  bool claim(int* index);
  // Renders job item `index` on `w`, whose renderer is the calling thread's.
  void render_item(Worker& w, int index);
  void finish_item(std::exception_ptr error);
  void work(Worker* w);
  void stop_workers();  // tells the threads to end and waits until they have

  BluebotModel model_;
  TankSpec tank_;
  RenderParams params_;
  uint64_t seed_;
  Worker self_;  // the caller's renderer (no thread of its own)
  std::vector<std::unique_ptr<Worker>> workers_;
  std::vector<RobotPose> scene_;
  uint64_t scene_version_ = 0;
  std::vector<uint64_t> frames_;  // images rendered so far, per (robot id, camera)

  std::mutex m_;
  std::condition_variable wake_, done_cv_;
  uint64_t generation_ = 0;  // jobs posted
  bool stop_ = false;
  const std::vector<int>* job_robots_ = nullptr;
  uint8_t* const* job_out_ = nullptr;
  const std::function<void(int)>* job_done_fn_ = nullptr;
  int job_next_ = 0, job_done_ = 0, job_size_ = 0;
  std::exception_ptr job_error_;
};

}  // namespace shoal::sim
