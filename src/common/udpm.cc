#include "shoal/udpm.h"

#include <arpa/inet.h>
#include <errno.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>

#include "shoal/bus.h"

namespace shoal {

namespace {

// LCM's packets (its documented UDP multicast protocol), all fields big-endian:
//   short:      "LC02" magic, u32 sequence number, channel NUL-terminated, payload
//   fragment:   "LC03" magic, u32 sequence number, u32 message size, u32 offset of this
//               fragment's payload in the message, u16 fragment number, u16 fragment count;
//               fragment 0 has the channel, NUL-terminated, before its payload
constexpr uint32_t kMagicShort = 0x4c433032;
constexpr uint32_t kMagicFragment = 0x4c433033;
constexpr int kShortHeader = 8;
constexpr int kFragmentHeader = 20;
constexpr size_t kMaxChannel = 63;             // LCM's limit on a channel name
constexpr uint32_t kMaxMessage = 1u << 28;     // LCM's limit on a message
constexpr size_t kMaxPartialBytes = 1u << 28;  // fragments held at once, all senders
constexpr size_t kMaxPartials = 64;

// One recvmmsg call reads up to kBatch datagrams of up to kDatagram bytes.
constexpr int kBatch = 16;
constexpr int kDatagram = 65536;

uint32_t be32(const uint8_t* p) {
  uint32_t v;
  std::memcpy(&v, p, 4);
  return ntohl(v);
}
uint16_t be16(const uint8_t* p) {
  uint16_t v;
  std::memcpy(&v, p, 2);
  return ntohs(v);
}

// The channel starting at p, NUL-terminated within n bytes and at most kMaxChannel long; its
// length, or -1.
int channel_length(const uint8_t* p, int n) {
  const int limit = std::min<int>(n, static_cast<int>(kMaxChannel) + 1);
  for (int i = 0; i < limit; ++i) {
    if (p[i] == 0) return i;
  }
  return -1;
}

}  // namespace

std::string multicast_route_advice() {
  return "Multicast needs a route, even on one host. Fix: add one on loopback with\n"
         "  sudo ip route add 224.0.0.0/4 dev lo\n"
         "or run inside a private network namespace:\n"
         "  unshare --net sh -c 'ip link set lo up; ip route add 224.0.0.0/4 dev lo; exec CMD'";
}

UdpmAddress parse_udpm_url(const std::string& url) {
  const std::string scheme = "udpm://";
  if (url.rfind(scheme, 0) != 0) throw BusError("'" + url + "' is not a udpm:// URL");
  const size_t q = url.find('?');
  std::string address = url.substr(scheme.size(), q == std::string::npos ? std::string::npos
                                                                          : q - scheme.size());
  if (address.empty()) address = "239.255.76.67:7667";
  UdpmAddress a;
  const size_t colon = address.find(':');
  const std::string group = address.substr(0, colon);
  if (inet_aton(group.c_str(), &a.group) == 0) {
    throw BusError("cannot read the multicast group '" + group + "' of the LCM URL '" + url + "'");
  }
  long port = kLcmDefaultPort;
  if (colon != std::string::npos) {
    const std::string digits = address.substr(colon + 1);
    char* end = nullptr;
    port = std::strtol(digits.c_str(), &end, 0);
    if (digits.empty() || *end != '\0' || port < 0 || port > 65535) {
      throw BusError("cannot read the port of the LCM URL '" + url + "'");
    }
  }
  a.port = static_cast<uint16_t>(port);
  if (q != std::string::npos) {
    const std::string query = url.substr(q + 1);
    size_t start = 0;
    while (start <= query.size()) {
      const size_t amp = std::min(query.find('&', start), query.size());
      const std::string opt = query.substr(start, amp - start);
      const size_t eq = opt.find('=');
      if (eq != std::string::npos && opt.substr(0, eq) == "recv_buf_size") {
        const std::string v = opt.substr(eq + 1);
        char* end = nullptr;
        const long n = std::strtol(v.c_str(), &end, 0);
        if (v.empty() || *end != '\0' || n < 0 || n > (1L << 30)) {
          throw BusError("cannot read recv_buf_size '" + v + "' of the LCM URL '" + url + "'");
        }
        a.recv_buf_size = static_cast<int>(n);
      }
      start = amp + 1;
    }
  }
  return a;
}

UdpmReceiver::UdpmReceiver(const UdpmAddress& address) {
  char group[INET_ADDRSTRLEN] = {};
  inet_ntop(AF_INET, &address.group, group, sizeof group);
  const std::string where = std::string(group) + ":" + std::to_string(address.port);
  fd_ = socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw BusError("cannot open a UDP socket: " + std::string(std::strerror(errno)));
  auto fail = [&](const std::string& what) {
    const std::string msg = what + ": " + std::strerror(errno);
    ::close(fd_);
    fd_ = -1;
    return BusError(msg);
  };
  const int one = 1;
  // Other processes of the host (LCM's tools, the other robots' processes) bind the same port.
  if (setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one) < 0) {
    throw fail("cannot share the port of " + where);
  }
  if (address.recv_buf_size > 0) {
    // SO_RCVBUF is capped at net.core.rmem_max; root may go past it.
    setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &address.recv_buf_size, sizeof address.recv_buf_size);
    int got = 0;
    socklen_t len = sizeof got;
    getsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &got, &len);
    if (got < address.recv_buf_size) {
      setsockopt(fd_, SOL_SOCKET, SO_RCVBUFFORCE, &address.recv_buf_size,
                 sizeof address.recv_buf_size);
    }
  }
  // The kernel reports with each datagram how many it has dropped for lack of buffer space.
  setsockopt(fd_, SOL_SOCKET, SO_RXQ_OVFL, &one, sizeof one);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr = address.group;
  addr.sin_port = htons(address.port);
  if (bind(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) < 0) {
    throw fail("cannot bind to the LCM bus " + where);
  }
  ip_mreq mreq{};
  mreq.imr_multiaddr = address.group;
  mreq.imr_interface.s_addr = htonl(INADDR_ANY);
  if (setsockopt(fd_, IPPROTO_IP, IP_ADD_MEMBERSHIP, &mreq, sizeof mreq) < 0) {
    const int err = errno;
    ::close(fd_);
    fd_ = -1;
    throw BusError("cannot join the multicast group of the LCM bus " + where + " (" +
                   std::strerror(err) + "). " + multicast_route_advice());
  }
  buffers_.reset(new uint8_t[static_cast<size_t>(kBatch) * kDatagram]);
}

UdpmReceiver::~UdpmReceiver() {
  if (fd_ >= 0) ::close(fd_);
}

bool UdpmReceiver::wait(int timeout_ms) const {
  pollfd p{fd_, POLLIN, 0};
  // A signal (a stop request) ends the wait early: the caller looks.
  return poll(&p, 1, timeout_ms) > 0;
}

int UdpmReceiver::drain(const Deliver& deliver) {
  mmsghdr msgs[kBatch];
  iovec iov[kBatch];
  sockaddr_in from[kBatch];
  alignas(cmsghdr) char control[kBatch][CMSG_SPACE(sizeof(uint32_t))];
  int delivered = 0;
  while (true) {
    for (int i = 0; i < kBatch; ++i) {
      iov[i].iov_base = buffers_.get() + static_cast<size_t>(i) * kDatagram;
      iov[i].iov_len = kDatagram;
      msgs[i].msg_hdr = msghdr{};
      msgs[i].msg_hdr.msg_name = &from[i];
      msgs[i].msg_hdr.msg_namelen = sizeof from[i];
      msgs[i].msg_hdr.msg_iov = &iov[i];
      msgs[i].msg_hdr.msg_iovlen = 1;
      msgs[i].msg_hdr.msg_control = control[i];
      msgs[i].msg_hdr.msg_controllen = sizeof control[i];
      msgs[i].msg_len = 0;
    }
    const int n = recvmmsg(fd_, msgs, kBatch, MSG_DONTWAIT, nullptr);
    if (n <= 0) {
      if (n < 0 && errno == EINTR) continue;
      break;  // EAGAIN: nothing more waiting
    }
    for (int i = 0; i < n; ++i) {
      ++stats_.datagrams;
      msghdr& h = msgs[i].msg_hdr;
      for (cmsghdr* c = CMSG_FIRSTHDR(&h); c; c = CMSG_NXTHDR(&h, c)) {
        if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL) {
          uint32_t count;
          std::memcpy(&count, CMSG_DATA(c), sizeof count);
          stats_.kernel_drops += count - last_drop_count_;  // the kernel's running count
          last_drop_count_ = count;
        }
      }
      if (h.msg_flags & MSG_TRUNC) {
        ++stats_.bad_packets;
        continue;
      }
      delivered += parse(static_cast<const uint8_t*>(iov[i].iov_base),
                         static_cast<int>(msgs[i].msg_len), from[i], deliver);
    }
    if (n < kBatch) break;
  }
  return delivered;
}

int UdpmReceiver::parse(const uint8_t* p, int size, const sockaddr_in& from,
                        const Deliver& deliver) {
  if (size < kShortHeader) {
    ++stats_.bad_packets;
    return 0;
  }
  const uint32_t magic = be32(p);
  if (magic == kMagicFragment) return fragment(p, size, from, deliver);
  if (magic != kMagicShort) {
    ++stats_.bad_packets;
    return 0;
  }
  const int len = channel_length(p + kShortHeader, size - kShortHeader);
  if (len < 0) {
    ++stats_.bad_packets;
    return 0;
  }
  const int offset = kShortHeader + len + 1;
  deliver(reinterpret_cast<const char*>(p + kShortHeader), p + offset, size - offset);
  return 1;
}

int UdpmReceiver::fragment(const uint8_t* p, int size, const sockaddr_in& from,
                           const Deliver& deliver) {
  if (size < kFragmentHeader) {
    ++stats_.bad_packets;
    return 0;
  }
  const uint32_t seqno = be32(p + 4);
  const uint32_t msg_size = be32(p + 8);
  const uint32_t offset = be32(p + 12);
  const uint16_t number = be16(p + 16);
  const uint16_t count = be16(p + 18);
  const uint8_t* payload = p + kFragmentHeader;
  int payload_size = size - kFragmentHeader;
  std::string channel;
  if (number == 0) {
    const int len = channel_length(payload, payload_size);
    if (len < 0) {
      ++stats_.bad_packets;
      return 0;
    }
    channel.assign(reinterpret_cast<const char*>(payload), static_cast<size_t>(len));
    payload += len + 1;
    payload_size -= len + 1;
  }
  if (msg_size > kMaxMessage || count == 0 || number >= count ||
      static_cast<uint64_t>(offset) + static_cast<uint64_t>(payload_size) > msg_size) {
    ++stats_.bad_packets;
    return 0;
  }
  const FragmentKey key{from.sin_addr.s_addr, from.sin_port, seqno};
  auto it = partials_.find(key);
  if (it != partials_.end() &&
      (it->second.data.size() != msg_size || it->second.have.size() != count)) {
    // The sender's sequence numbers wrapped, or the fragments disagree: start again.
    ++stats_.incomplete;
    partial_bytes_ -= it->second.data.size();
    partials_.erase(it);
    it = partials_.end();
  }
  if (it == partials_.end()) {
    // A sender's new message supersedes its unfinished older ones (LCM sends a message's
    // fragments back to back).
    for (auto o = partials_.begin(); o != partials_.end();) {
      if (std::get<0>(o->first) == std::get<0>(key) && std::get<1>(o->first) == std::get<1>(key)) {
        ++stats_.incomplete;
        partial_bytes_ -= o->second.data.size();
        o = partials_.erase(o);
      } else {
        ++o;
      }
    }
    while (!partials_.empty() &&
           (partials_.size() >= kMaxPartials || partial_bytes_ + msg_size > kMaxPartialBytes)) {
      evict_partials();
    }
    Partial fresh;
    fresh.data.resize(msg_size);
    fresh.have.assign(count, false);
    fresh.remaining = count;
    partial_bytes_ += msg_size;
    it = partials_.emplace(key, std::move(fresh)).first;
  }
  Partial& part = it->second;
  part.last_use = ++use_counter_;
  if (number == 0) part.channel = std::move(channel);
  if (part.have[number]) return 0;  // a duplicate
  part.have[number] = true;
  if (payload_size > 0) std::memcpy(part.data.data() + offset, payload, static_cast<size_t>(payload_size));
  if (--part.remaining > 0) return 0;
  // Complete. Deliver from a moved-out copy so that a handler may not see the map change.
  Partial done = std::move(part);
  partial_bytes_ -= done.data.size();
  partials_.erase(it);
  deliver(done.channel.c_str(), done.data.data(), static_cast<int>(done.data.size()));
  return 1;
}

void UdpmReceiver::evict_partials() {
  auto oldest = partials_.begin();
  for (auto it = partials_.begin(); it != partials_.end(); ++it) {
    if (it->second.last_use < oldest->second.last_use) oldest = it;
  }
  ++stats_.incomplete;
  partial_bytes_ -= oldest->second.data.size();
  partials_.erase(oldest);
}

}  // namespace shoal
