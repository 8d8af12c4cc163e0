// LCM's UDP multicast transport, received on the thread that asks for messages.
//
// LCM 1.3's udpm provider reads its socket on a thread of its own and hands each message to the
// application's thread through a pipe: two wake-ups and a pipe write and read per message. In a
// lockstep swarm every robot process handles several datagrams per stop, and these hand-offs cost
// more CPU than the vision itself (see the README, Benchmarks, "The bus"). A Bus on a udpm:// URL
// therefore receives with a UdpmReceiver: one socket, read with recvmmsg by the thread that calls
// Bus::handle, no thread and no pipe. It reads LCM's own packets, short (one datagram) and
// fragmented, so it interoperates with any LCM process; sending stays with LCM.
#pragma once

#include <netinet/in.h>

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

namespace shoal {

// What a udpm:// URL names: the multicast group and port, and the receive buffer to ask for.
struct UdpmAddress {
  in_addr group{};           // network byte order
  uint16_t port = 0;         // host byte order
  int recv_buf_size = 0;     // bytes; 0 = the kernel's default
};

// What to do when multicast has no route (for error messages).
std::string multicast_route_advice();

// Reads "udpm://GROUP[:PORT][?opt=value&...]" as LCM does (no group: 239.255.76.67, no port:
// 7667). Throws BusError for a group or port it cannot read.
UdpmAddress parse_udpm_url(const std::string& url);

struct UdpmStats {
  uint64_t datagrams = 0;     // read from the socket
  uint64_t bad_packets = 0;   // not LCM's: too short, unknown magic, bad channel or fragment
  uint64_t kernel_drops = 0;  // datagrams the kernel dropped, its buffer full (told with the next)
  uint64_t incomplete = 0;    // fragmented messages given up with fragments missing
};

class UdpmReceiver {
 public:
  // Opens the socket, binds it to the group and port beside any other LCM process on the host
  // and joins the group. Throws BusError saying why and how to fix it.
  explicit UdpmReceiver(const UdpmAddress& address);
  ~UdpmReceiver();
  UdpmReceiver(const UdpmReceiver&) = delete;
  UdpmReceiver& operator=(const UdpmReceiver&) = delete;

  int fd() const { return fd_; }

  // Called for each complete message; data stays valid until the call returns.
  using Deliver = std::function<void(const char* channel, const uint8_t* data, int size)>;

  // Reads every datagram already waiting, without blocking, and delivers each complete message
  // in arrival order. Returns the number of messages delivered.
  int drain(const Deliver& deliver);
  // Waits up to timeout_ms for a datagram; true if one is waiting.
  bool wait(int timeout_ms) const;

  const UdpmStats& stats() const { return stats_; }

 private:
  struct Partial {
    std::string channel;
    std::vector<uint8_t> data;
    std::vector<bool> have;
    uint32_t remaining = 0;
    uint64_t last_use = 0;
  };
  using FragmentKey = std::tuple<uint32_t, uint16_t, uint32_t>;  // sender address, port, seqno

  int parse(const uint8_t* packet, int size, const sockaddr_in& from, const Deliver& deliver);
  int fragment(const uint8_t* packet, int size, const sockaddr_in& from, const Deliver& deliver);
  void evict_partials();

  int fd_ = -1;
  UdpmStats stats_;
  uint32_t last_drop_count_ = 0;
  // kBatch datagram buffers, left uninitialised: a page becomes resident only when a datagram
  // is read into it, so a process that receives small messages keeps a small footprint.
  std::unique_ptr<uint8_t[]> buffers_;
  std::map<FragmentKey, Partial> partials_;
  size_t partial_bytes_ = 0;
  uint64_t use_counter_ = 0;
};

}  // namespace shoal
