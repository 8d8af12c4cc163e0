// Reading LCM log files (the format lcm-logger and lcm-logplayer use) with byte offsets, so that
// a corrupt or truncated log is reported where it breaks and everything before it is kept.
#pragma once

#include <cstdint>
#include <exception>
#include <stdexcept>
#include <string>
#include <vector>

namespace shoal::analysis {

struct LogEvent {
  int64_t eventnum = 0;
  int64_t timestamp = 0;  // microseconds (simulation time in shoal's own logs)
  std::string channel;
  std::vector<uint8_t> data;
  uint64_t offset = 0;    // byte offset of the event header in the file
};

struct LogContents {
  std::vector<LogEvent> events;
  std::string error;        // empty when the whole file was read
  uint64_t error_offset = 0;
  bool complete() const { return error.empty(); }
};

// Decodes an event as message type M; false when the bytes are not an M whole. lcm-gen's
// decoders throw on a negative element count (and run out of memory on a huge one): such a
// message is malformed like any other, counted and dropped by the caller.
template <class M>
bool decode_event(const LogEvent& ev, M* m) {
  try {
    return m->decode(ev.data.data(), 0, static_cast<int>(ev.data.size())) ==
           static_cast<int>(ev.data.size());
  } catch (const std::exception&) {
    return false;
  }
}

// Reads every event; stops at the first corrupt or truncated one and says where. Throws
// std::runtime_error only when the file cannot be opened.
LogContents read_log(const std::string& path);

}  // namespace shoal::analysis
