#include "shoal/sim/render_farm.h"

#include <algorithm>
#include <functional>
#include <stdexcept>
#include <string>
#include <thread>

namespace shoal::sim {
namespace {

// Render threads outlive the farms that use them: a thread's OpenGL context (and its copy of
// OSMesa, see render_gl.cc) cannot pass to another thread, so a farm borrows idle threads and
// gives them back, and a thread made for one farm serves the next. Never destroyed: its threads
// wait for work until the process ends.
class RenderThreads {
 public:
  static RenderThreads& get() {
    static RenderThreads* pool = new RenderThreads;
    return *pool;
  }

  // Runs `job` on an idle thread (a new one when none is idle) and returns at once; `done` is
  // set, under `m`, when it has returned, and `cv` notified.
  void run(std::function<void()> job, std::mutex* m, std::condition_variable* cv, bool* done) {
    std::lock_guard<std::mutex> lock(m_);
    Slot* slot = nullptr;
    for (auto& s : slots_) {
      if (!s->busy) slot = s.get();
    }
    if (slot == nullptr) {
      slots_.push_back(std::make_unique<Slot>());
      slot = slots_.back().get();
      std::thread([this, slot] { serve(slot); }).detach();
    }
    slot->busy = true;
    slot->job = std::move(job);
    slot->m = m;
    slot->cv = cv;
    slot->done = done;
    wake_.notify_all();
  }

 private:
  struct Slot {
    bool busy = false;
    std::function<void()> job;
    std::mutex* m = nullptr;
    std::condition_variable* cv = nullptr;
    bool* done = nullptr;
  };

  void serve(Slot* slot) {
    std::unique_lock<std::mutex> lock(m_);
    for (;;) {
      wake_.wait(lock, [&] { return static_cast<bool>(slot->job); });
      std::function<void()> job = std::move(slot->job);
      slot->job = nullptr;
      std::mutex* m = slot->m;
      std::condition_variable* cv = slot->cv;
      bool* done = slot->done;
      lock.unlock();
      job();
      {
        // Notified under the farm's lock: the farm, once it sees `done`, may be destroyed.
        std::lock_guard<std::mutex> l(*m);
        *done = true;
        cv->notify_all();
      }
      lock.lock();
      slot->busy = false;
    }
  }

  std::mutex m_;
  std::condition_variable wake_;
  std::vector<std::unique_ptr<Slot>> slots_;
};

}  // namespace

RenderFarm::RenderFarm(const BluebotModel& robot, const TankSpec& tank, const RenderParams& p,
                       uint64_t seed)
    : model_(robot), tank_(tank), params_(p), seed_(seed) {
  if (p.threads < 1 || p.threads > kMaxThreads) {
    throw std::invalid_argument("renderer: threads must be in [1, " +
                                std::to_string(kMaxThreads) + "], not " +
                                std::to_string(p.threads));
  }
  self_.renderer = std::make_unique<Renderer>(robot, tank, p, seed);
  for (int i = 1; i < p.threads; ++i) {
    workers_.push_back(std::make_unique<Worker>());
    Worker* w = workers_.back().get();
    RenderThreads::get().run([this, w] { work(w); }, &m_, &done_cv_, &w->finished);
  }
  // Every thread makes its renderer now (a copy of OSMesa to load, shaders to compile: some
  // 0.1 s), not in the first stop's render time.
  std::exception_ptr error;
  {
    std::unique_lock<std::mutex> lock(m_);
    for (auto& w : workers_) {
      done_cv_.wait(lock, [&] { return w->ready; });
      if (w->error && !error) error = w->error;
    }
  }
  if (error) {
    stop_workers();
    std::rethrow_exception(error);
  }
}

std::unique_ptr<RenderFarm> RenderFarm::from_scenario(const Scenario& s) {
  ConfigNode sim = s.sim;
  const RenderParams p = load_render_params(sim.child("render"));
  return std::make_unique<RenderFarm>(s.robot, s.tank, p, derive_seed(s.seed, /*stream=*/4));
}

RenderFarm::~RenderFarm() { stop_workers(); }

void RenderFarm::stop_workers() {
  {
    std::lock_guard<std::mutex> lock(m_);
    stop_ = true;
  }
  wake_.notify_all();
  std::unique_lock<std::mutex> lock(m_);
  for (auto& w : workers_) {
    done_cv_.wait(lock, [&] { return w->finished; });
  }
}

void RenderFarm::set_scene(const std::vector<RobotPose>& robots) {
  scene_ = robots;
  ++scene_version_;
  int max_id = -1;
  for (const RobotPose& r : robots) max_id = std::max(max_id, r.id);
  if (frames_.size() < static_cast<size_t>(2 * (max_id + 1))) frames_.resize(2 * (max_id + 1), 0);
}

bool RenderFarm::claim(int* index) {
  std::lock_guard<std::mutex> lock(m_);
  if (job_next_ >= job_size_) return false;
  *index = job_next_++;
  return true;
}

void RenderFarm::render_item(Worker& w, int index) {
  if (w.scene_version != scene_version_) {
    w.renderer->set_scene(scene_);
    w.scene_version = scene_version_;
  }
  const int id = (*job_robots_)[static_cast<size_t>(index)];
  if (id < 0 || static_cast<size_t>(2 * id + 1) >= frames_.size()) {
    throw std::invalid_argument("renderer: robot " + std::to_string(id) +
                                " is not in the scene (call set_scene first)");
  }
  // Each robot is claimed by one thread per job, so its counters are touched by that one only.
  for (int camera : {1, 0}) {
    uint64_t& frame = frames_[static_cast<size_t>(2 * id + camera)];
    w.renderer->render_frame(id, camera, frame, job_out_[2 * index + camera]);
    ++frame;
  }
  if (*job_done_fn_) (*job_done_fn_)(index);
}

void RenderFarm::finish_item(std::exception_ptr error) {
  bool last;
  {
    std::lock_guard<std::mutex> lock(m_);
    if (error && !job_error_) job_error_ = error;
    last = ++job_done_ == job_size_;
  }
  if (last) done_cv_.notify_one();
}

void RenderFarm::work(Worker* w) {
  std::exception_ptr error;
  try {
    w->renderer = std::make_unique<Renderer>(model_, tank_, params_, seed_);
  } catch (...) {
    error = std::current_exception();
  }
  {
    std::lock_guard<std::mutex> lock(m_);
    w->ready = true;
    w->error = error;
    done_cv_.notify_all();
  }
  uint64_t seen = 0;
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(m_);
      wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) break;
      seen = generation_;
    }
    for (int i; claim(&i);) {
      std::exception_ptr error;
      try {
        render_item(*w, i);  // w->renderer exists: the farm's constructor saw to it
      } catch (...) {
        error = std::current_exception();
      }
      finish_item(error);
    }
  }
  w->renderer.reset();  // on this thread, whose context holds its objects
}

void RenderFarm::render(const std::vector<int>& robots, uint8_t* const* out,
                        const std::function<void(int index)>& done) {
  if (robots.empty()) return;
  {
    std::lock_guard<std::mutex> lock(m_);
    job_robots_ = &robots;
    job_out_ = out;
    job_done_fn_ = &done;
    job_next_ = 0;
    job_done_ = 0;
    job_size_ = static_cast<int>(robots.size());
    job_error_ = nullptr;
    if (robots.size() > 1 && !workers_.empty()) ++generation_;
  }
  if (robots.size() > 1) wake_.notify_all();
  for (int i; claim(&i);) {
    std::exception_ptr error;
    try {
      render_item(self_, i);
    } catch (...) {
      error = std::current_exception();
    }
    finish_item(error);
  }
  std::exception_ptr error;
  {
    std::unique_lock<std::mutex> lock(m_);
    done_cv_.wait(lock, [&] { return job_done_ == job_size_; });
    error = job_error_;
    job_robots_ = nullptr;
    job_out_ = nullptr;
    job_done_fn_ = nullptr;
  }
  if (error) std::rethrow_exception(error);
}

RenderStats RenderFarm::stats() const {
  RenderStats s = self_.renderer->stats();
  for (const auto& w : workers_) {
    if (!w->renderer) continue;
    const RenderStats& r = w->renderer->stats();
    s.images += r.images;
    s.gl_s += r.gl_s;
    s.compose_s += r.compose_s;
    s.quads += r.quads;
    s.boxes += r.boxes;
  }
  return s;
}

Renderer& RenderFarm::local() {
  if (self_.scene_version != scene_version_) {
    self_.renderer->set_scene(scene_);
    self_.scene_version = scene_version_;
  }
  return *self_.renderer;
}

}  // namespace shoal::sim
