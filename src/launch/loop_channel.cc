#include "shoal/launch/loop_channel.h"

#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>

namespace shoal::launch {

const char* loop_notice_text(LoopNotice n) {
  switch (n) {
    case LoopNotice::kStart: return "start";
    case LoopNotice::kEnd: return "end";
    case LoopNotice::kOk: return "ok";
    case LoopNotice::kGone: return "gone";
  }
  return "";
}

std::optional<LoopNotice> parse_loop_notice(const std::string& line) {
  for (LoopNotice n : {LoopNotice::kStart, LoopNotice::kEnd, LoopNotice::kOk, LoopNotice::kGone}) {
    if (line == loop_notice_text(n)) return n;
  }
  return std::nullopt;
}

LoopChannel::~LoopChannel() {
  if (fd_ >= 0) close(fd_);
}

bool LoopChannel::say(LoopNotice n) {
  if (closed_) return false;
  const std::string l = std::string(loop_notice_text(n)) + "\n";
  return send(fd_, l.data(), l.size(), MSG_NOSIGNAL) == static_cast<ssize_t>(l.size());
}

bool LoopChannel::fill(int timeout_ms) {
  if (closed_) return false;
  pollfd p{fd_, POLLIN, 0};
  if (poll(&p, 1, std::max(0, timeout_ms)) <= 0) return false;
  char b[64];
  const ssize_t n = read(fd_, b, sizeof b);
  if (n <= 0) {
    closed_ = true;  // the other end has gone: no notice will come
    return false;
  }
  buf_.append(b, static_cast<size_t>(n));
  for (size_t eol; (eol = buf_.find('\n')) != std::string::npos; buf_.erase(0, eol + 1)) {
    if (const auto notice = parse_loop_notice(buf_.substr(0, eol))) queued_.push_back(*notice);
  }
  return true;
}

bool LoopChannel::wait_for(LoopNotice want, int timeout_ms) {
  using Clock = std::chrono::steady_clock;
  const auto deadline = Clock::now() + std::chrono::milliseconds(timeout_ms);
  while (true) {
    const auto it = std::find(queued_.begin(), queued_.end(), want);
    if (it != queued_.end()) {
      queued_.erase(it);
      return true;
    }
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
    if (closed_ || left < 0) return false;
    if (!fill(static_cast<int>(left)) && (closed_ || Clock::now() >= deadline)) return false;
  }
}

std::optional<LoopNotice> LoopChannel::next(int timeout_ms) {
  if (queued_.empty()) fill(timeout_ms);
  if (queued_.empty()) return std::nullopt;
  const LoopNotice n = queued_.front();
  queued_.pop_front();
  return n;
}

}  // namespace shoal::launch
