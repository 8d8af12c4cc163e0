// The notices a sim and its launcher exchange on a socket pair (shoal-sim --loop-fd FD), one
// per line:
//   sim -> launcher  `start`  the loop starts (after the handshake)
//                    `end`    the loop has ended (before the final tick)
//   launcher -> sim  `ok`     the robot-side processes' CPU clocks are read: go on
//                    `gone`   every robot-side process has exited (the drain may end early)
// The sim waits up to 1 s for `ok` after each of its notices, so that the launcher reads the
// clocks before any robot goes on. Both ends use this class.
#pragma once

#include <deque>
#include <optional>
#include <string>

namespace shoal::launch {

enum class LoopNotice { kStart, kEnd, kOk, kGone };
const char* loop_notice_text(LoopNotice n);
std::optional<LoopNotice> parse_loop_notice(const std::string& line);

class LoopChannel {
 public:
  // Takes `fd` (one end of a SOCK_STREAM socket pair); closes it when destroyed.
  explicit LoopChannel(int fd) : fd_(fd) {}
  LoopChannel(const LoopChannel&) = delete;
  LoopChannel& operator=(const LoopChannel&) = delete;
  ~LoopChannel();

  // False if the other end has gone (no SIGPIPE).
  bool say(LoopNotice n);
  // Waits up to timeout_ms for `want` and takes it; other notices stay queued for next().
  bool wait_for(LoopNotice want, int timeout_ms);
  // The next notice, waiting up to timeout_ms for one; nothing when none came (or the other
  // end has gone: closed() then says so). Lines that are no notice are skipped.
  std::optional<LoopNotice> next(int timeout_ms);
  bool closed() const { return closed_; }

 private:
  // Reads what is there, waiting up to timeout_ms; false when nothing came.
  bool fill(int timeout_ms);

  int fd_;
  bool closed_ = false;
  std::string buf_;
  std::deque<LoopNotice> queued_;
};

}  // namespace shoal::launch
