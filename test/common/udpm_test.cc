// shoal's receiver of LCM's UDP multicast packets against LCM itself and against hand-made
// datagrams: short and fragmented messages, order, foreign and broken packets, fragments out of
// order or repeated, messages left unfinished, datagrams the kernel dropped, and LCM's channel
// patterns. Run in a private network namespace (shoal-netns).
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "shoal/bus.h"
#include "shoal/udpm.h"

namespace shoal {
namespace {

constexpr const char* kUrl = "udpm://239.255.76.67:7901?ttl=0";

std::vector<uint8_t> pattern_bytes(size_t n, uint8_t seed) {
  std::vector<uint8_t> v(n);
  for (size_t i = 0; i < n; ++i) v[i] = static_cast<uint8_t>(seed + i * 7 + (i >> 9));
  return v;
}

struct Received {
  std::string channel;
  std::vector<uint8_t> data;
};

// Collects what a Bus delivers on every channel.
struct Collector {
  explicit Collector(Bus& bus, const std::string& pattern = ".*")
      : sub(bus.subscribe_raw(pattern, [this](const std::string& ch, const void* d, int n) {
          const auto* p = static_cast<const uint8_t*>(d);
          got.push_back({ch, std::vector<uint8_t>(p, p + n)});
          return true;
        })) {}
  std::vector<Received> got;
  Subscription sub;
};

void handle_until(Bus& bus, const std::vector<Received>& got, size_t n) {
  for (int i = 0; i < 200 && got.size() < n; ++i) bus.handle(10);
}

// Sends raw datagrams to the bus's group and port, as a foreign sender would.
class RawSender {
 public:
  RawSender() {
    fd_ = socket(AF_INET, SOCK_DGRAM, 0);
    const unsigned char ttl = 0;
    setsockopt(fd_, IPPROTO_IP, IP_MULTICAST_TTL, &ttl, sizeof ttl);
    const UdpmAddress a = parse_udpm_url(kUrl);
    to_.sin_family = AF_INET;
    to_.sin_addr = a.group;
    to_.sin_port = htons(a.port);
  }
  ~RawSender() { close(fd_); }
  void send(const std::vector<uint8_t>& packet) {
    ASSERT_EQ(sendto(fd_, packet.data(), packet.size(), 0, reinterpret_cast<sockaddr*>(&to_),
                     sizeof to_),
              static_cast<ssize_t>(packet.size()));
  }

 private:
  int fd_;
  sockaddr_in to_{};
};

void put32(std::vector<uint8_t>& v, uint32_t x) {
  x = htonl(x);
  const auto* p = reinterpret_cast<const uint8_t*>(&x);
  v.insert(v.end(), p, p + 4);
}
void put16(std::vector<uint8_t>& v, uint16_t x) {
  x = htons(x);
  const auto* p = reinterpret_cast<const uint8_t*>(&x);
  v.insert(v.end(), p, p + 2);
}

std::vector<uint8_t> short_packet(uint32_t seq, const std::string& channel,
                                  const std::vector<uint8_t>& data) {
  std::vector<uint8_t> v;
  put32(v, 0x4c433032);
  put32(v, seq);
  v.insert(v.end(), channel.begin(), channel.end());
  v.push_back(0);
  v.insert(v.end(), data.begin(), data.end());
  return v;
}

// Fragment `number` of `count` of a message of `data`, cut into pieces of `piece` bytes
// (fragment 0 also carries the channel).
std::vector<uint8_t> fragment_packet(uint32_t seq, const std::string& channel,
                                     const std::vector<uint8_t>& data, uint16_t number,
                                     uint16_t count, size_t piece) {
  const size_t begin = number * piece;
  const size_t end = std::min(data.size(), begin + piece);
  std::vector<uint8_t> v;
  put32(v, 0x4c433033);
  put32(v, seq);
  put32(v, static_cast<uint32_t>(data.size()));
  put32(v, static_cast<uint32_t>(begin));
  put16(v, number);
  put16(v, count);
  if (number == 0) {
    v.insert(v.end(), channel.begin(), channel.end());
    v.push_back(0);
  }
  v.insert(v.end(), data.begin() + static_cast<long>(begin), data.begin() + static_cast<long>(end));
  return v;
}

TEST(Udpm, ReadsUrlsAsLcmDoes) {
  UdpmAddress a = parse_udpm_url("udpm://239.255.76.67:7668?ttl=0&recv_buf_size=8388608");
  EXPECT_EQ(a.port, 7668);
  EXPECT_EQ(a.recv_buf_size, 8388608);
  EXPECT_EQ(a.group.s_addr, inet_addr("239.255.76.67"));
  a = parse_udpm_url("udpm://");
  EXPECT_EQ(a.port, 7667);
  EXPECT_EQ(a.group.s_addr, inet_addr("239.255.76.67"));
  EXPECT_EQ(parse_udpm_url("udpm://239.1.2.3").port, 7667);
  EXPECT_THROW(parse_udpm_url("udpm://239.1.2.3:port"), BusError);
  EXPECT_THROW(parse_udpm_url("udpm://nogroup:7667"), BusError);
  EXPECT_THROW(parse_udpm_url("udpm://239.1.2.3:7667?recv_buf_size=big"), BusError);
}

TEST(Udpm, LcmsShortMessagesArriveWholeAndInOrder) {
  Bus bus("udpm://239.255.76.67:7901?ttl=0&recv_buf_size=2097152");
  Collector c(bus);
  lcm::LCM sender(kUrl);
  std::vector<std::vector<uint8_t>> sent;
  // Up to 30 KB each, read in bursts of 4.
  for (int i = 0; i < 200; ++i) {
    sent.push_back(pattern_bytes(static_cast<size_t>(1 + i * 150), static_cast<uint8_t>(i)));
    sender.publish("CH_" + std::to_string(i % 3), sent.back().data(),
                   static_cast<unsigned>(sent.back().size()));
    if (i % 4 == 3) handle_until(bus, c.got, sent.size());
  }
  ASSERT_EQ(c.got.size(), sent.size()) << "kernel drops " << bus.stats().kernel_drops;
  for (size_t i = 0; i < sent.size(); ++i) {
    EXPECT_EQ(c.got[i].channel, "CH_" + std::to_string(i % 3));
    EXPECT_EQ(c.got[i].data, sent[i]) << i;
  }
  EXPECT_EQ(bus.stats().bad_packets, 0u);
  EXPECT_EQ(bus.stats().kernel_drops, 0u);
}

TEST(Udpm, LcmsFragmentedMessagesAreReassembled) {
  Bus bus("udpm://239.255.76.67:7901?ttl=0&recv_buf_size=8388608");
  Collector c(bus);
  lcm::LCM sender(kUrl);
  // 65 KB is just past one datagram; 3 MB is 46 fragments.
  const std::vector<size_t> sizes = {65000, 66000, 300000, 3000000};
  std::vector<std::vector<uint8_t>> sent;
  for (size_t i = 0; i < sizes.size(); ++i) {
    sent.push_back(pattern_bytes(sizes[i], static_cast<uint8_t>(i + 1)));
    sender.publish("BIG", sent.back().data(), static_cast<unsigned>(sent.back().size()));
    handle_until(bus, c.got, i + 1);
  }
  ASSERT_EQ(c.got.size(), sent.size());
  for (size_t i = 0; i < sent.size(); ++i) EXPECT_EQ(c.got[i].data, sent[i]) << sizes[i];
  EXPECT_EQ(bus.stats().incomplete, 0u);
}

TEST(Udpm, WhatLcmSendsLcmsOwnReceiverAndShoalsBothGet) {
  // Two sockets on one port (SO_REUSEADDR, as LCM's tools and other processes bind it).
  Bus direct(kUrl);
  Bus threaded(kUrl, Receiver::kLcmThread);
  Collector a(direct, "X"), b(threaded, "X");
  Bus sender(kUrl);
  const std::vector<uint8_t> m = pattern_bytes(100000, 9);
  sender.publish_raw("X", m.data(), static_cast<int>(m.size()));
  handle_until(direct, a.got, 1);
  handle_until(threaded, b.got, 1);
  ASSERT_EQ(a.got.size(), 1u);
  ASSERT_EQ(b.got.size(), 1u);
  EXPECT_EQ(a.got[0].data, m);
  EXPECT_EQ(b.got[0].data, m);
}

TEST(Udpm, ForeignAndBrokenPacketsAreCountedAndDropped) {
  Bus bus(kUrl);
  Collector c(bus);
  RawSender raw;
  raw.send({1, 2, 3});                                          // too short
  raw.send({'H', 'T', 'T', 'P', 0, 0, 0, 1, 'x', 0});           // not LCM's magic
  raw.send(short_packet(1, std::string(64, 'c'), {1, 2}));      // channel past 63 bytes
  std::vector<uint8_t> unterminated = short_packet(2, "ABC", {});
  unterminated.pop_back();                                      // channel without its NUL
  raw.send(unterminated);
  // A fragment whose payload runs past the message size it states.
  std::vector<uint8_t> past = fragment_packet(3, "F", pattern_bytes(100, 1), 1, 2, 60);
  past[8 + 3] = 50;  // message size 50 < offset 60 + 40
  raw.send(past);
  raw.send(short_packet(4, "GOOD", {7, 8, 9}));
  handle_until(bus, c.got, 1);
  for (int i = 0; i < 5; ++i) bus.handle(5);
  ASSERT_EQ(c.got.size(), 1u);
  EXPECT_EQ(c.got[0].channel, "GOOD");
  EXPECT_EQ(c.got[0].data, (std::vector<uint8_t>{7, 8, 9}));
  EXPECT_EQ(bus.stats().bad_packets, 5u);
}

TEST(Udpm, RandomPacketsNeverCrashAndAGoodMessageStillArrives) {
  Bus bus("udpm://239.255.76.67:7901?ttl=0&recv_buf_size=2097152");
  Collector c(bus, "GOOD");
  RawSender raw;
  std::mt19937 rng(7);
  auto byte = [&] { return static_cast<uint8_t>(rng()); };
  for (int i = 0; i < 3000; ++i) {
    std::vector<uint8_t> p;
    // Either magic, or none; then random header fields, channel bytes and payload.
    const int kind = static_cast<int>(rng() % 3);
    if (kind < 2) put32(p, kind == 0 ? 0x4c433032 : 0x4c433033);
    const size_t n = rng() % 200;
    for (size_t k = 0; k < n; ++k) p.push_back(byte());
    if (kind == 1 && p.size() >= 20 && rng() % 2) {
      p[8] = p[9] = 0;                          // a plausible message size (< 64 KB)
      p[12] = p[13] = p[14] = 0;                // and offset
      p[16] = 0;                                // fragment number < 256
      p[18] = 0;                                // fragment count < 256
    }
    if (p.empty()) p.push_back(0);
    raw.send(p);
    if (i % 50 == 49) bus.handle(0);
  }
  raw.send(short_packet(1, "GOOD", {1}));
  handle_until(bus, c.got, 1);
  ASSERT_EQ(c.got.size(), 1u);
  EXPECT_GT(bus.stats().bad_packets, 1000u);
}

TEST(Udpm, FragmentsOutOfOrderOrRepeatedStillMakeOneMessage) {
  Bus bus(kUrl);
  Collector c(bus);
  RawSender raw;
  const std::vector<uint8_t> m = pattern_bytes(10000, 3);
  for (uint16_t n : {3, 1, 1, 0, 2, 3, 4}) raw.send(fragment_packet(10, "FRAG", m, n, 5, 2000));
  handle_until(bus, c.got, 1);
  for (int i = 0; i < 5; ++i) bus.handle(5);
  ASSERT_EQ(c.got.size(), 1u);
  EXPECT_EQ(c.got[0].channel, "FRAG");
  EXPECT_EQ(c.got[0].data, m);
}

TEST(Udpm, AnUnfinishedMessageIsCountedWhenTheSendersNextOneStarts) {
  Bus bus(kUrl);
  Collector c(bus);
  RawSender raw;
  const std::vector<uint8_t> lost = pattern_bytes(6000, 1), kept = pattern_bytes(6000, 2);
  raw.send(fragment_packet(20, "A", lost, 0, 3, 2000));
  raw.send(fragment_packet(20, "A", lost, 1, 3, 2000));  // fragment 2 never comes
  for (uint16_t n = 0; n < 3; ++n) raw.send(fragment_packet(21, "A", kept, n, 3, 2000));
  handle_until(bus, c.got, 1);
  ASSERT_EQ(c.got.size(), 1u);
  EXPECT_EQ(c.got[0].data, kept);
  EXPECT_EQ(bus.stats().incomplete, 1u);
}

TEST(Udpm, DatagramsTheKernelDroppedAreCounted) {
  if (std::getenv("SHOAL_UNDER_EMULATION")) {
    // qemu-user drops the SO_RXQ_OVFL control message ("Unsupported ancillary data"): the
    // count is the kernel's, so it is checked on the machine the test runs on natively.
    GTEST_SKIP() << "qemu-user does not pass SO_RXQ_OVFL's ancillary data";
  }
  // A receive buffer far too small for what is sent before anyone reads.
  Bus bus("udpm://239.255.76.67:7901?ttl=0&recv_buf_size=4096");
  Collector c(bus);
  lcm::LCM sender(kUrl);
  const std::vector<uint8_t> m = pattern_bytes(1000, 5);
  constexpr int kSent = 300;
  for (int i = 0; i < kSent; ++i) sender.publish("D", m.data(), static_cast<unsigned>(m.size()));
  for (int i = 0; i < 20; ++i) bus.handle(5);
  // The kernel tells its count with the next datagram it queues.
  sender.publish("D", m.data(), static_cast<unsigned>(m.size()));
  for (int i = 0; i < 20; ++i) bus.handle(5);
  EXPECT_GT(bus.stats().kernel_drops, 0u);
  EXPECT_EQ(c.got.size() + bus.stats().kernel_drops, static_cast<size_t>(kSent + 1))
      << c.got.size() << " delivered";
}

TEST(Udpm, ChannelPatternsAreAnchoredRegularExpressionsAsInLcm) {
  Bus bus(kUrl);
  Collector fins(bus, "SHOAL_R[0-9]+_FINS");
  Collector others(bus, "(?!(SHOAL_TICK|SHOAL_TRUTH)$).*");
  Bus sender(kUrl);
  const uint8_t b = 1;
  for (const char* ch : {"SHOAL_R12_FINS", "SHOAL_R12_FINS_X", "XSHOAL_R1_FINS", "SHOAL_TICK",
                         "SHOAL_TRUTH", "SHOAL_TICKS"}) {
    sender.publish_raw(ch, &b, 1);
  }
  handle_until(bus, others.got, 4);
  ASSERT_EQ(fins.got.size(), 1u);
  EXPECT_EQ(fins.got[0].channel, "SHOAL_R12_FINS");
  std::vector<std::string> seen;
  for (const auto& r : others.got) seen.push_back(r.channel);
  EXPECT_EQ(seen, (std::vector<std::string>{"SHOAL_R12_FINS", "SHOAL_R12_FINS_X",
                                            "XSHOAL_R1_FINS", "SHOAL_TICKS"}));
  EXPECT_THROW(bus.subscribe_raw("(unclosed", [](const std::string&, const void*, int) {
    return true;
  }), BusError);
}

TEST(Udpm, AHandlerMayEndASubscriptionWhileMessagesAreDelivered) {
  Bus bus(kUrl);
  int first = 0, second = 0;
  Subscription b;
  Subscription a = bus.subscribe_raw("E", [&](const std::string&, const void*, int) {
    ++first;
    b = Subscription();  // ends the other subscription to the same channel
    return true;
  });
  b = bus.subscribe_raw("E", [&](const std::string&, const void*, int) {
    ++second;
    return true;
  });
  Bus sender(kUrl);
  const uint8_t x = 0;
  sender.publish_raw("E", &x, 1);
  sender.publish_raw("E", &x, 1);
  for (int i = 0; i < 50 && first < 2; ++i) bus.handle(10);
  EXPECT_EQ(first, 2);
  EXPECT_EQ(second, 0);
}

}  // namespace
}  // namespace shoal
