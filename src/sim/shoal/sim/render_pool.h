// A small persistent pool for the renderer's per-pixel loops: the calling thread and the workers
// claim chunks of one job until none is left. Each chunk must write only its own outputs, so the
// result does not depend on who ran which chunk (bit for bit the single-threaded result).
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <thread>
#include <vector>

namespace shoal::sim {

class RenderPool {
 public:
  // threads counts the caller: threads - 1 workers are started (none for 1). Throws
  // std::invalid_argument unless 1 <= threads <= kMaxThreads.
  explicit RenderPool(int threads);
  RenderPool(const RenderPool&) = delete;
  RenderPool& operator=(const RenderPool&) = delete;
  ~RenderPool();

  // Calls f(chunk) once for every chunk in [0, chunks), on this thread and the workers, and
  // returns when all have returned. No allocation. f must not throw.
  template <class F>
  void run(int chunks, const F& f) {
    run_raw(chunks, [](const void* ctx, int c) { (*static_cast<const F*>(ctx))(c); }, &f);
  }

  int threads() const { return static_cast<int>(workers_.size()) + 1; }

  static constexpr int kMaxThreads = 16;

 private:
  using Fn = void (*)(const void*, int);
  void run_raw(int chunks, Fn fn, const void* ctx);
  void claim(int chunks, Fn fn, const void* ctx);
  void work();

  std::vector<std::thread> workers_;
  std::mutex m_;
  std::condition_variable wake_, idle_;
  // The job, written under m_ while no worker is active.
  Fn fn_ = nullptr;
  const void* ctx_ = nullptr;
  int chunks_ = 0;
  bool stop_ = false;
  std::atomic<uint64_t> generation_{0};
  std::atomic<int> next_{0};    // next chunk to claim
  std::atomic<int> done_{0};    // chunks finished
  std::atomic<int> active_{0};  // workers inside the current job
};

}  // namespace shoal::sim
