#include "log_writer.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <utility>

namespace shoal::sim {

LogWriter::LogWriter(const std::string& path) : path_(path), log_(path, "w") {
  if (!log_.good()) throw std::runtime_error("cannot write the log file '" + path + "'");
  thread_ = std::thread([this] { drain(); });
}

LogWriter::~LogWriter() { stop(); }

void LogWriter::write(const std::string& channel, const void* data, int size, int64_t utime) {
  const auto* bytes = static_cast<const uint8_t*>(data);
  write_with(channel, size, utime,
             [&](uint8_t* out) { std::memcpy(out, bytes, static_cast<size_t>(size)); });
}

void LogWriter::write_with(const std::string& channel, int size, int64_t utime,
                           const std::function<void(uint8_t*)>& fill) {
  Event ev;
  {
    std::unique_lock<std::mutex> lock(mu_);
    not_full_.wait(lock, [&] { return queued_bytes_ < kMaxQueuedBytes || !error_.empty(); });
    if (!error_.empty()) throw std::runtime_error(error_);
    if (!spare_.empty()) {
      ev = std::move(spare_.back());
      spare_.pop_back();
    }
  }
  // Filled outside the lock: the writer thread does not wait for a 49 KB copy.
  ev.channel.assign(channel);
  ev.utime = utime;
  ev.data.resize(static_cast<size_t>(size));
  if (size > 0) fill(ev.data.data());
  std::unique_lock<std::mutex> lock(mu_);
  queued_bytes_ += static_cast<size_t>(size);
  queue_.push_back(std::move(ev));
  // Wake the writer for a batch, not for every message (a wake-up costs more than a write).
  const bool wake = queued_bytes_ >= kBatchBytes && !wake_sent_;
  if (wake) wake_sent_ = true;
  lock.unlock();
  if (wake) not_empty_.notify_one();
}

void LogWriter::finish() {
  stop();
  if (error_.empty() && std::fflush(log_.getFilePtr()) != 0) {
    error_ = "writing the log file '" + path_ + "' failed: " + std::strerror(errno);
  }
  if (!error_.empty()) throw std::runtime_error(error_);
}

void LogWriter::stop() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    finished_ = true;
  }
  not_empty_.notify_one();
  if (thread_.joinable()) thread_.join();
}

void LogWriter::drain() {
  std::vector<Event> batch;
  std::unique_lock<std::mutex> lock(mu_);
  while (true) {
    not_empty_.wait_for(lock, kFlushEvery, [&] { return finished_ || wake_sent_; });
    wake_sent_ = false;
    if (queue_.empty()) {
      if (finished_) return;  // finished and written out
      continue;
    }
    batch.clear();
    while (!queue_.empty()) {
      batch.push_back(std::move(queue_.front()));
      queue_.pop_front();
    }
    lock.unlock();
    std::string failure;
    size_t bytes = 0;
    for (Event& ev : batch) {
      bytes += ev.data.size();
      if (!failure.empty()) continue;
      lcm::LogEvent le;
      le.eventnum = 0;  // LogFile numbers events itself
      le.timestamp = ev.utime;
      le.channel = ev.channel;
      le.datalen = static_cast<int32_t>(ev.data.size());
      le.data = ev.data.data();
      if (log_.writeEvent(&le) != 0) {
        failure = "writing the log file '" + path_ + "' failed: " + std::strerror(errno);
      }
    }
    lock.lock();
    if (!failure.empty() && error_.empty()) error_ = failure;
    queued_bytes_ -= bytes;
    for (Event& ev : batch) spare_.push_back(std::move(ev));
    not_full_.notify_all();
  }
}

}  // namespace shoal::sim
