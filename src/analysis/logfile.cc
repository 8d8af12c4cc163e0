#include "shoal/analysis/logfile.h"

#include <fstream>

namespace shoal::analysis {
namespace {

constexpr uint32_t kSync = 0xEDA1DA01u;
constexpr int kHeaderBytes = 28;
constexpr uint32_t kMaxChannel = 256;
constexpr uint32_t kMaxData = 64u << 20;

uint64_t be(const uint8_t* p, int n) {
  uint64_t v = 0;
  for (int i = 0; i < n; ++i) v = (v << 8) | p[i];
  return v;
}

}  // namespace

LogContents read_log(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open the log");
  in.seekg(0, std::ios::end);
  const uint64_t size = static_cast<uint64_t>(in.tellg());
  in.seekg(0);
  LogContents out;
  uint64_t off = 0;
  uint8_t h[kHeaderBytes];
  while (off < size) {
    if (size - off < kHeaderBytes) {
      out.error = "truncated event header";
      out.error_offset = off;
      break;
    }
    in.read(reinterpret_cast<char*>(h), kHeaderBytes);
    if (static_cast<uint32_t>(be(h, 4)) != kSync) {
      out.error = "bad sync word (not an LCM log, or corrupt)";
      out.error_offset = off;
      break;
    }
    LogEvent ev;
    ev.offset = off;
    ev.eventnum = static_cast<int64_t>(be(h + 4, 8));
    ev.timestamp = static_cast<int64_t>(be(h + 12, 8));
    const uint32_t chan_len = static_cast<uint32_t>(be(h + 20, 4));
    const uint32_t data_len = static_cast<uint32_t>(be(h + 24, 4));
    if (chan_len == 0 || chan_len > kMaxChannel || data_len > kMaxData) {
      out.error = "implausible channel or data length (corrupt event header)";
      out.error_offset = off;
      break;
    }
    if (size - off - kHeaderBytes < static_cast<uint64_t>(chan_len) + data_len) {
      out.error = "truncated event (the file ends inside it)";
      out.error_offset = off;
      break;
    }
    ev.channel.resize(chan_len);
    in.read(ev.channel.data(), chan_len);
    ev.data.resize(data_len);
    in.read(reinterpret_cast<char*>(ev.data.data()), data_len);
    off += kHeaderBytes + chan_len + data_len;
    out.events.push_back(std::move(ev));
  }
  return out;
}

}  // namespace shoal::analysis
