#include "shoal/sim/render_pool.h"

#include <chrono>
#include <stdexcept>
#include <string>

namespace shoal::sim {
namespace {

// A job lasts some 0.1 ms: a worker spins this long for the next one before it sleeps (a wake-up
// through the kernel costs tens of microseconds), and the caller as long for the last chunk.
constexpr std::chrono::microseconds kSpin(30);

inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}

}  // namespace

RenderPool::RenderPool(int threads) {
  if (threads < 1 || threads > kMaxThreads) {
    throw std::invalid_argument("renderer: threads must be in [1, " +
                                std::to_string(kMaxThreads) + "], not " +
                                std::to_string(threads));
  }
  workers_.reserve(static_cast<size_t>(threads - 1));
  for (int i = 1; i < threads; ++i) workers_.emplace_back([this] { work(); });
}

RenderPool::~RenderPool() {
  {
    std::lock_guard<std::mutex> lock(m_);
    stop_ = true;
    generation_.fetch_add(1, std::memory_order_release);
  }
  wake_.notify_all();
  for (std::thread& t : workers_) t.join();
}

void RenderPool::claim(int chunks, Fn fn, const void* ctx) {
  for (int c; (c = next_.fetch_add(1, std::memory_order_relaxed)) < chunks;) {
    fn(ctx, c);
    done_.fetch_add(1, std::memory_order_release);
  }
}

void RenderPool::run_raw(int chunks, Fn fn, const void* ctx) {
  if (workers_.empty() || chunks <= 1) {
    for (int c = 0; c < chunks; ++c) fn(ctx, c);
    return;
  }
  {
    // A worker copies the job under the lock before it claims; one that woke late for the last
    // job may still be claiming from it, so wait until it has left.
    std::unique_lock<std::mutex> lock(m_);
    idle_.wait(lock, [&] { return active_.load(std::memory_order_relaxed) == 0; });
    fn_ = fn;
    ctx_ = ctx;
    chunks_ = chunks;
    next_.store(0, std::memory_order_relaxed);
    done_.store(0, std::memory_order_relaxed);
    generation_.fetch_add(1, std::memory_order_release);
  }
  wake_.notify_all();
  claim(chunks, fn, ctx);
  auto finished = [&] {
    return done_.load(std::memory_order_acquire) == chunks &&
           active_.load(std::memory_order_acquire) == 0;
  };
  const auto until = std::chrono::steady_clock::now() + kSpin;
  while (!finished() && std::chrono::steady_clock::now() < until) cpu_relax();
  if (!finished()) {
    std::unique_lock<std::mutex> lock(m_);
    idle_.wait(lock, finished);
  }
}

void RenderPool::work() {
  uint64_t seen = 0;
  for (;;) {
    const auto until = std::chrono::steady_clock::now() + kSpin;
    while (generation_.load(std::memory_order_acquire) == seen &&
           std::chrono::steady_clock::now() < until) {
      cpu_relax();
    }
    Fn fn;
    const void* ctx;
    int chunks;
    {
      std::unique_lock<std::mutex> lock(m_);
      wake_.wait(lock, [&] { return generation_.load(std::memory_order_relaxed) != seen; });
      seen = generation_.load(std::memory_order_relaxed);
      if (stop_) return;
      fn = fn_;
      ctx = ctx_;
      chunks = chunks_;
      active_.fetch_add(1, std::memory_order_relaxed);
    }
    claim(chunks, fn, ctx);
    {
      std::lock_guard<std::mutex> lock(m_);
      active_.fetch_sub(1, std::memory_order_release);
    }
    idle_.notify_one();
  }
}

}  // namespace shoal::sim
