// The run's LCM log writer: an LCM log stamped with simulation time, so that a run's log is the
// same however fast it ran. A thread of its own writes it, keeping the disk off the lockstep's
// critical path: events keep their order, their buffers are recycled (no allocation once warm),
// and the queue is bounded, so when the disk falls behind the sim waits rather than dropping
// anything. A failed write stops the run with the reason (finish(), or the next write()).
#pragma once

#include <lcm/lcm-cpp.hpp>

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace shoal::sim {

class LogWriter {
 public:
  // Opens `path` for writing; throws std::runtime_error naming it when it cannot.
  explicit LogWriter(const std::string& path);
  ~LogWriter();  // an error has been thrown by then, or the run is unwinding anyway
  LogWriter(const LogWriter&) = delete;
  LogWriter& operator=(const LogWriter&) = delete;

  // Queues one event (copied); waits while the queue is full. Throws after a failed write.
  void write(const std::string& channel, const void* data, int size, int64_t utime);
  // The same for an event of `size` bytes that `fill` writes in place (a message encoded
  // straight into the queue, not first elsewhere and then copied).
  void write_with(const std::string& channel, int size, int64_t utime,
                  const std::function<void(uint8_t*)>& fill);
  // Writes out everything queued and closes the file. Throws naming the file when a write failed.
  void finish();

 private:
  struct Event {
    std::string channel;
    int64_t utime = 0;
    std::vector<uint8_t> data;
  };
  static constexpr size_t kMaxQueuedBytes = size_t{64} << 20;
  // The writer wakes for this much, or after kFlushEvery with whatever is queued.
  static constexpr size_t kBatchBytes = size_t{1} << 20;
  static constexpr std::chrono::milliseconds kFlushEvery{100};

  void stop();
  void drain();

  std::string path_;
  lcm::LogFile log_;
  std::mutex mu_;
  std::condition_variable not_empty_, not_full_;
  std::deque<Event> queue_;
  std::vector<Event> spare_;
  size_t queued_bytes_ = 0;
  bool wake_sent_ = false;
  bool finished_ = false;
  std::string error_;
  std::thread thread_;
};

}  // namespace shoal::sim
