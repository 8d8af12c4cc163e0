// What a camera image costs on the LCM bus, by how many other processes listen on the same
// multicast group and port: the kernel copies each datagram into every bound socket and every
// listener's LCM thread reads it, so on one shared bus the cost grows with the swarm. The
// listeners here are threads with their own LCM instance (own socket), like processes.
// Run inside test/scripts/in-netns.sh (scripts/bench.sh does): udpm needs a multicast route.
#include <benchmark/benchmark.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstring>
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

// One stop of the lockstep protocol with no work in it: the transport's own cost per stop, the
// floor under what multi-process adds to in-process (docs/BENCHMARKS.md, "lockstep adds ... per
// stop"). Three processes in series, as shoal-run starts them: this one (the sim), a vision and
// a controller, forked, each on its own buses. The sim sends the vision a frame reference (the
// frames are in shared memory), the vision answers its controller with an estimate, the
// controller the sim with a fin command. Range 0: those three messages only. Range 1: every
// message shoal sends at a stop with one follower due, with its size: before the images the
// depth to the robot's bus and its copy on the main bus, after them the truth and the tick on
// the main bus, and after the estimate the vision's copies of it and its blobs on the main bus.
constexpr int kDepthBytes = 40, kFrameRefBytes = 64, kEstimateBytes = 120, kBlobsBytes = 200,
              kTruthBytes = 1100, kTickBytes = 60, kFinsBytes = 48;

// A message of `size` bytes whose first 8 are the stop's number, made once and restamped.
struct Stamped {
  explicit Stamped(int size) : bytes(static_cast<size_t>(size), 0) {}
  const uint8_t* at(int64_t stop) {
    std::memcpy(bytes.data(), &stop, sizeof stop);
    return bytes.data();
  }
  int size() const { return static_cast<int>(bytes.size()); }
  std::vector<uint8_t> bytes;
};
int64_t stop_of(const void* data, int size) {
  int64_t stop = -1;
  if (size >= 8) std::memcpy(&stop, data, sizeof stop);
  return stop;
}

// Runs `body` in a child process that tells `ready` once it listens; returns its pid (-1 if
// fork failed).
template <class Body>
pid_t fork_listener(int ready_fd, Body body) {
  const pid_t pid = fork();
  if (pid != 0) return pid;
  try {
    body(ready_fd);
  } catch (...) {
    _exit(1);
  }
  _exit(0);
}

void BM_LockstepChain(benchmark::State& state) {
  const bool full = state.range(0) == 1;
  const std::string robot_url = shoal::robot_bus_url(kUrl, 1, shoal::RobotBus::kPerRobot);
  const std::string camera_url = shoal::camera_bus_url(kUrl, 1, shoal::RobotBus::kPerRobot);
  const std::string frames_ch = shoal::channels::cams_shm(1), depth_ch = shoal::channels::depth(1),
                    leader_ch = shoal::channels::leader(1), blobs_ch = shoal::channels::blobs(1),
                    fins_ch = shoal::channels::fins(1);
  int ready[2];
  if (pipe(ready) != 0) {
    state.SkipWithError("pipe failed");
    return;
  }
  // A child tells once and closes its end, so that the pipe ends (and the read below returns)
  // when a child dies before telling. It leaves when its parent does.
  const pid_t parent = getpid();
  auto tell_ready = [&](int fd) {
    close(ready[0]);
    const char c = 1;
    if (write(fd, &c, 1) != 1) _exit(1);
    close(fd);
  };
  auto parent_alive = [parent] { return getppid() == parent; };
  // The vision: a frame reference in, an estimate out (and its copies).
  const pid_t vision = fork_listener(ready[1], [&](int fd) {
    shoal::Bus in(camera_url), robot(robot_url), main(kUrl);
    bool stop = false;
    Stamped est(kEstimateBytes), blobs(kBlobsBytes);
    auto sub = in.subscribe_raw(frames_ch, [&](const std::string&, const void* d, int n) {
      const int64_t k = stop_of(d, n);
      if (k < 0) {
        stop = true;
        return true;
      }
      robot.publish_raw(leader_ch, est.at(k), est.size());
      if (full) {
        main.publish_raw(leader_ch, est.at(k), est.size());
        main.publish_raw(blobs_ch, blobs.at(k), blobs.size());
      }
      return true;
    });
    tell_ready(fd);
    while (!stop && parent_alive()) in.handle(100);
  });
  // The controller: the stop's depth (range 1) and estimate in, a fin command out.
  const pid_t controller = fork_listener(ready[1], [&](int fd) {
    shoal::Bus in(robot_url), main(kUrl);
    bool stop = false;
    int64_t depth_stop = -1, estimate_stop = -1, answered = -1;
    Stamped fins(kFinsBytes);
    auto answer = [&] {
      if (estimate_stop > answered && (!full || depth_stop == estimate_stop)) {
        answered = estimate_stop;
        main.publish_raw(fins_ch, fins.at(answered), fins.size());
      }
    };
    auto on_depth = in.subscribe_raw(depth_ch, [&](const std::string&, const void* d, int n) {
      depth_stop = stop_of(d, n);
      if (depth_stop < 0) stop = true;
      answer();
      return true;
    });
    auto on_estimate = in.subscribe_raw(leader_ch, [&](const std::string&, const void* d, int n) {
      estimate_stop = stop_of(d, n);
      answer();
      return true;
    });
    tell_ready(fd);
    while (!stop && parent_alive()) in.handle(100);
  });
  close(ready[1]);
  // Both tell once they listen (the pipe ends early if one fails).
  int told = 0;
  char c;
  while (told < 2 && read(ready[0], &c, 1) == 1) ++told;
  const bool listening = told == 2 && vision > 0 && controller > 0;
  close(ready[0]);

  shoal::Bus sim_in(kUrl), camera_out(camera_url), robot_out(robot_url), main_out(kUrl);
  int64_t answered = -1;
  auto sub = sim_in.subscribe_raw(fins_ch, [&](const std::string&, const void* d, int n) {
    answered = std::max(answered, stop_of(d, n));
    return true;
  });
  int64_t k = 0;
  Stamped depth(kDepthBytes), frames(kFrameRefBytes), truth(kTruthBytes), tick(kTickBytes);
  if (listening) {
    for (auto _ : state) {
      if (full) {
        robot_out.publish_raw(depth_ch, depth.at(k), depth.size());
        main_out.publish_raw(depth_ch, depth.at(k), depth.size());
      }
      camera_out.publish_raw(frames_ch, frames.at(k), frames.size());
      if (full) {
        main_out.publish_raw(shoal::channels::kTruth, truth.at(k), truth.size());
        main_out.publish_raw(shoal::channels::kTick, tick.at(k), tick.size());
      }
      const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
      while (answered < k && std::chrono::steady_clock::now() < deadline) sim_in.handle(100);
      if (answered < k) {
        state.SkipWithError("no fin command within 5 s");
        break;
      }
      ++k;
    }
  } else {
    state.SkipWithError("a listener did not start");
  }
  // The end: a negative stop number to both.
  Stamped end(8);
  camera_out.publish_raw(frames_ch, end.at(-1), end.size());
  robot_out.publish_raw(depth_ch, end.at(-1), end.size());
  for (pid_t pid : {vision, controller}) {
    if (pid <= 0) continue;  // fork failed: no child (and kill(-1) would signal everything)
    int status = 0;
    for (int i = 0; i < 100 && waitpid(pid, &status, WNOHANG) == 0; ++i) usleep(10000);
    if (waitpid(pid, &status, WNOHANG) == 0) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
    }
  }
  state.SetLabel(full ? "shoal's messages at a stop" : "frames, estimate, fins only");
}
BENCHMARK(BM_LockstepChain)->Arg(0)->Arg(1)->UseRealTime()->Unit(benchmark::kMicrosecond);

}  // namespace

