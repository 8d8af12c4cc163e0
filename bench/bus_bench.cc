// What a camera image costs on the LCM bus, by how many other processes listen on the same
// multicast group and port: the kernel copies each datagram into every bound socket and every
// listener's LCM thread reads it, so on one shared bus the cost grows with the swarm. The
// listeners here are threads with their own LCM instance (own socket), like processes.
// Run inside test/scripts/in-netns.sh (scripts/bench.sh does): udpm needs a multicast route.
#include <benchmark/benchmark.h>

#include <atomic>
#include <memory>
#include <thread>
#include <vector>

#include "shoal/bus.h"
#include "shoal/channels.h"
#include "shoal/image_t.hpp"

namespace {

constexpr const char* kUrl = "udpm://239.255.76.67:7668?ttl=0&recv_buf_size=8388608";

// A camera frame as the sim sends it: 256 x 192 GRAY8, 49 KB.
shoal::image_t camera_image() {
  shoal::image_t img{};
  img.width = 256;
  img.height = 192;
  img.size = 256 * 192;
  img.pixel_format = shoal::image_t::FORMAT_GRAY8;
  img.data.assign(static_cast<size_t>(img.size), 17);
  return img;
}

// Publishes robot 1's right image and waits until robot 1's vision (a listener subscribed to it)
// has it: wall time per delivered image, with state.range(0) other listeners on the same bus.
void BM_ImageDelivery(benchmark::State& state) {
  const int others = static_cast<int>(state.range(0));
  const shoal::image_t img = camera_image();
  const std::string channel = shoal::channels::cam_right(1);

  std::atomic<bool> stop{false};
  std::atomic<int64_t> delivered{0};
  std::vector<std::thread> threads;
  std::vector<std::unique_ptr<shoal::Bus>> buses;
  std::vector<shoal::Subscription> subs;
  for (int i = 0; i <= others; ++i) {
    buses.push_back(std::make_unique<shoal::Bus>(kUrl));
    // Listener 0 is the robot's vision; the others listen to channels of their own.
    const std::string ch = i == 0 ? channel : shoal::channels::depth(100 + i);
    subs.push_back(buses.back()->subscribe_raw(ch, [&delivered](const std::string&, const void*,
                                                                int) {
      delivered.fetch_add(1, std::memory_order_release);
      return true;
    }));
  }
  for (auto& b : buses) {
    threads.emplace_back([&stop, bus = b.get()] {
      while (!stop.load(std::memory_order_acquire)) bus->handle(5);
    });
  }
  shoal::Bus sender(kUrl);
  int64_t sent = 0;
  for (auto _ : state) {
    sender.publish(channel, img);
    ++sent;
    while (delivered.load(std::memory_order_acquire) < sent) std::this_thread::yield();
  }
  stop = true;
  for (auto& t : threads) t.join();
  state.SetBytesProcessed(state.iterations() * img.getEncodedSize());
  state.counters["listeners"] = others + 1;
}
BENCHMARK(BM_ImageDelivery)->Arg(0)->Arg(1)->Arg(6)->Arg(13)->UseRealTime()->Unit(benchmark::kMicrosecond);

// One lockstep hop and back: the sim sends a 49 KB image to a robot's bus, the robot answers
// with a fin command on the main bus, the sim waits for it. Round-trip wall time, with the
// receiving side of both buses read by shoal's receiver (range 0) or by LCM's own receive thread
// (range 1). The robot is a thread with its own buses, so each message wakes a sleeping thread
// as it wakes a process.
void BM_LockstepRoundTrip(benchmark::State& state) {
  const shoal::Receiver rx = state.range(0) == 0 ? shoal::Receiver::kDirect
                                                 : shoal::Receiver::kLcmThread;
  const std::string robot_url = "udpm://239.255.76.67:7768?ttl=0&recv_buf_size=8388608";
  const shoal::image_t img = camera_image();
  const std::string image_ch = shoal::channels::cam_left(1), fins_ch = shoal::channels::fins(1);

  std::atomic<bool> stop{false};
  shoal::Bus robot_in(robot_url, rx), robot_out(kUrl, rx);
  auto robot_sub = robot_in.subscribe_raw(image_ch, [&](const std::string&, const void*, int) {
    const uint8_t answer[16] = {};
    robot_out.publish_raw(fins_ch, answer, sizeof answer);
    return true;
  });
  std::thread robot([&] {
    while (!stop.load(std::memory_order_acquire)) robot_in.handle(5);
  });
  shoal::Bus sim_in(kUrl, rx), sim_out(robot_url, rx);
  int64_t answers = 0;
  auto sim_sub = sim_in.subscribe_raw(fins_ch, [&](const std::string&, const void*, int) {
    ++answers;
    return true;
  });
  int64_t sent = 0;
  for (auto _ : state) {
    sim_out.publish(image_ch, img);
    ++sent;
    while (answers < sent) sim_in.handle(100);
  }
  stop = true;
  robot.join();
  state.SetLabel(rx == shoal::Receiver::kDirect ? "shoal receiver" : "LCM receive thread");
}
BENCHMARK(BM_LockstepRoundTrip)->Arg(0)->Arg(1)->UseRealTime()->Unit(benchmark::kMicrosecond);

}  // namespace

