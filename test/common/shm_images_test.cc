// Shared-memory frames: what the sim writes is what the vision reads, a slot written again is
// reported as such (also while another process writes as fast as it can: every frame taken is
// one write, whole), and a segment or reference that is not right is refused with its name.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <new>
#include <string>
#include <vector>

#include "shoal/image_t.hpp"
#include "shoal/shm_images.h"

namespace shoal {
namespace {

constexpr int kW = 64, kH = 48;

std::vector<uint8_t> frame(uint8_t seed) {
  std::vector<uint8_t> f(kW * kH);
  for (size_t i = 0; i < f.size(); ++i) f[i] = static_cast<uint8_t>(seed + i * 7);
  return f;
}

std::string unique_name(int robot) { return shm_segment_name(getpid(), 900 + robot, robot); }

bool exists(const std::string& name) {
  const int fd = shm_open(name.c_str(), O_RDONLY, 0);
  if (fd < 0) return false;
  close(fd);
  return true;
}

// Machines without lock-free 64-bit atomics (armel) refuse segments: the test below says so.
#define SKIP_WITHOUT_SHARED_FRAMES() \
  if (!kShmImagesSupported) GTEST_SKIP() << "no lock-free 64-bit atomics here"

TEST(ShmImages, WithoutLockFree64BitAtomicsSegmentsAreRefusedNamingUdp) {
  if (kShmImagesSupported) GTEST_SKIP() << "this machine shares frames";
  try {
    ShmImageWriter w(unique_name(3), 3, kW, kH);
    FAIL() << "a segment was made";
  } catch (const ShmError& e) {
    EXPECT_NE(std::string(e.what()).find("--image-transport udp"), std::string::npos) << e.what();
  }
}

TEST(ShmImages, WhatIsWrittenIsRead) {
  SKIP_WITHOUT_SHARED_FRAMES();
  ShmImageWriter w(unique_name(3), 3, kW, kH);
  ShmImageReader r;
  for (int k = 0; k < 10; ++k) {
    const auto left = frame(static_cast<uint8_t>(k)), right = frame(static_cast<uint8_t>(100 + k));
    shm_images_t ref;
    w.write(1000 * k, k, left.data(), right.data(), &ref);
    EXPECT_EQ(ref.robot_id, 3);
    EXPECT_EQ(ref.tick, k);
    EXPECT_EQ(ref.utime, 1000 * k);
    EXPECT_EQ(ref.slot, k % kShmSlots);
    EXPECT_EQ(ref.sequence, 2 * k + 2);
    const uint8_t *l = nullptr, *rr = nullptr;
    ASSERT_EQ(r.view(ref, &l, &rr), ShmImageReader::Status::kOk);
    EXPECT_EQ(std::memcmp(l, left.data(), left.size()), 0);
    EXPECT_EQ(std::memcmp(rr, right.data(), right.size()), 0);
    EXPECT_TRUE(r.unchanged(ref));
  }
}

TEST(ShmImages, ASlotWrittenAgainIsStale) {
  SKIP_WITHOUT_SHARED_FRAMES();
  ShmImageWriter w(unique_name(1), 1, kW, kH);
  ShmImageReader r;
  const auto f = frame(1);
  shm_images_t first, later;
  w.write(0, 0, f.data(), f.data(), &first);
  const uint8_t *l, *rr;
  ASSERT_EQ(r.view(first, &l, &rr), ShmImageReader::Status::kOk);
  // Three more writes use the other slots: the first one's frames are still there.
  for (int k = 1; k < kShmSlots; ++k) w.write(k, k, f.data(), f.data(), &later);
  EXPECT_TRUE(r.unchanged(first));
  EXPECT_EQ(r.view(first, &l, &rr), ShmImageReader::Status::kOk);
  // The next one reuses its slot: read before, the frames are reported changed; after, stale.
  w.write(9, 9, f.data(), f.data(), &later);
  EXPECT_EQ(later.slot, first.slot);
  EXPECT_FALSE(r.unchanged(first));
  EXPECT_EQ(r.view(first, &l, &rr), ShmImageReader::Status::kStale);
  EXPECT_EQ(r.view(later, &l, &rr), ShmImageReader::Status::kOk);
}

TEST(ShmImages, FramesMadeInPlaceAreReadAsWritten) {
  SKIP_WITHOUT_SHARED_FRAMES();
  // begin() hands out the next slot's memory (the sim renders into it), commit() closes it.
  ShmImageWriter w(unique_name(4), 4, kW, kH);
  ShmImageReader r;
  std::vector<shm_images_t> refs(1);
  w.write(0, 0, frame(1).data(), frame(2).data(), &refs[0]);  // the two ways mix
  for (int k = 1; k < 2 * kShmSlots; ++k) {
    uint8_t *l = nullptr, *rr = nullptr;
    w.begin(&l, &rr);
    ASSERT_NE(l, nullptr);
    ASSERT_EQ(rr, l + kW * kH);
    const auto left = frame(static_cast<uint8_t>(k)), right = frame(static_cast<uint8_t>(50 + k));
    std::memcpy(l, left.data(), left.size());
    std::memcpy(rr, right.data(), right.size());
    // While open, the slot's previous frames (kShmSlots writes ago) read as changed.
    if (k >= kShmSlots) {
      EXPECT_FALSE(r.unchanged(refs[static_cast<size_t>(k - kShmSlots)]));
    }
    shm_images_t ref;
    w.commit(1000 * k, k, &ref);
    EXPECT_EQ(ref.slot, k % kShmSlots);
    EXPECT_EQ(ref.sequence, 2 * k + 2);
    EXPECT_EQ(ref.tick, k);
    EXPECT_EQ(ref.utime, 1000 * k);
    const uint8_t *vl = nullptr, *vr = nullptr;
    ASSERT_EQ(r.view(ref, &vl, &vr), ShmImageReader::Status::kOk);
    EXPECT_EQ(std::memcmp(vl, left.data(), left.size()), 0);
    EXPECT_EQ(std::memcmp(vr, right.data(), right.size()), 0);
    refs.push_back(ref);
  }
  // Out of order: refused, and the writer still works.
  shm_images_t ref;
  EXPECT_THROW(w.commit(0, 0, &ref), std::logic_error);
  uint8_t *l = nullptr, *rr = nullptr;
  w.begin(&l, &rr);
  EXPECT_THROW(w.begin(&l, &rr), std::logic_error);
  w.commit(5, 5, &ref);
  const uint8_t *vl = nullptr, *vr = nullptr;
  EXPECT_EQ(r.view(ref, &vl, &vr), ShmImageReader::Status::kOk);
}

TEST(ShmImages, AnotherProcessReadsTheFrames) {
  SKIP_WITHOUT_SHARED_FRAMES();
  ShmImageWriter w(unique_name(2), 2, kW, kH);
  const auto left = frame(5), right = frame(6);
  shm_images_t ref;
  w.write(77, 7, left.data(), right.data(), &ref);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ShmImageReader r;
    const uint8_t *l, *rr;
    const bool ok = r.view(ref, &l, &rr) == ShmImageReader::Status::kOk &&
                    std::memcmp(l, left.data(), left.size()) == 0 &&
                    std::memcmp(rr, right.data(), right.size()) == 0 && r.unchanged(ref);
    _exit(ok ? 0 : 1);
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
}

// The concurrent test's frames, the cameras' size. Each 8-byte word k of camera c's frame of
// write n holds n mixed with (k, c): a frame made of two writes, or with its cameras swapped, has
// a word that is not write n's.
constexpr int kCamW = 256, kCamH = 192;
constexpr size_t kCamBytes = static_cast<size_t>(kCamW) * kCamH;
constexpr size_t kCamWords = kCamBytes / 8;

uint64_t word_of(uint64_t n, size_t k, int camera) {
  return n ^ ((k + 1 + static_cast<uint64_t>(camera) * kCamWords) * 0x9E3779B97F4A7C15ull);
}
void fill(uint8_t* frame, uint64_t n, int camera) {
  for (size_t k = 0; k < kCamWords; ++k) {
    const uint64_t w = word_of(n, k, camera);
    std::memcpy(frame + 8 * k, &w, 8);
  }
}
// How many of the frame's words are not write n's.
size_t wrong_words(const uint8_t* frame, uint64_t n, int camera, size_t from = 0,
                   size_t to = kCamWords) {
  size_t wrong = 0;
  for (size_t k = from; k < to; ++k) {
    uint64_t w;
    std::memcpy(&w, frame + 8 * k, 8);
    wrong += w != word_of(n, k, camera);
  }
  return wrong;
}

// Shared by the writer process and the reader (an anonymous shared mapping). `latest` stands for
// the shm_images_t the sim sends after each write: (sequence << 8) | slot, 0 before the first.
// Pausing: the reader sets `pause` to a new odd number; between two writes the writer answers
// with the same number in `paused` and waits until `pause` changes. Stalling: the reader sets
// `stall_slot` to 1 + a slot; the writer's next write into that slot stops halfway (the left
// frame written, the right one not), says 1 + its write number in `stalled` and waits until
// `release` says the same.
struct WriterControl {
  uint64_t latest, pause, paused, stop, stall_slot, stalled, release;
};

uint64_t load(const uint64_t* p) { return __atomic_load_n(p, __ATOMIC_ACQUIRE); }
void store(uint64_t* p, uint64_t v) { __atomic_store_n(p, v, __ATOMIC_RELEASE); }

void stall(WriterControl* c, uint64_t n) {
  store(&c->stalled, n + 1);
  while (load(&c->release) != n + 1 && !load(&c->stop)) sched_yield();
}

// write() copies inside the library: to stop it halfway, the right frame's source ends on a
// page made unreadable, and the fault handler stalls, then makes the page readable again (the
// copy then resumes where it faulted).
struct CopyTrap {
  WriterControl* c = nullptr;
  uint8_t* page = nullptr;
  size_t page_bytes = 0;
  uint64_t n = 0;
};
CopyTrap copy_trap;

void on_copy_fault(int, siginfo_t* info, void*) {
  auto* at = static_cast<uint8_t*>(info->si_addr);
  if (at < copy_trap.page || at >= copy_trap.page + copy_trap.page_bytes) {
    signal(SIGSEGV, SIG_DFL);  // not the trap: fault again, and die of it
    return;
  }
  stall(copy_trap.c, copy_trap.n);
  mprotect(copy_trap.page, copy_trap.page_bytes, PROT_READ | PROT_WRITE);
}

// The writer: as fast as it can, rendering in place (begin/commit, as the sim does) into even
// writes' slots and copying in (write) into odd ones'. Ends when told, or after a minute.
[[noreturn]] void write_until_stopped(ShmImageWriter* w, WriterControl* c) {
  const size_t page = static_cast<size_t>(sysconf(_SC_PAGESIZE));
  const size_t bytes = (kCamBytes + page - 1) / page * page;
  auto* left = static_cast<uint8_t*>(
      mmap(nullptr, 2 * bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0));
  if (left == MAP_FAILED) _exit(4);
  uint8_t* right = left + bytes;
  copy_trap = CopyTrap{c, right + (kCamBytes - 1) / page * page, page, 0};
  struct sigaction sa {};
  sa.sa_sigaction = on_copy_fault;
  sa.sa_flags = SA_SIGINFO;
  if (sigaction(SIGSEGV, &sa, nullptr) != 0) _exit(4);
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::minutes(1);
  shm_images_t ref;
  for (uint64_t n = 0; !load(&c->stop); ++n) {
    if (std::chrono::steady_clock::now() > give_up) _exit(3);
    if (const uint64_t p = load(&c->pause); p % 2 == 1) {
      store(&c->paused, p);
      while (load(&c->pause) == p && !load(&c->stop)) {
        if (std::chrono::steady_clock::now() > give_up) _exit(3);
        sched_yield();
      }
    }
    const bool stall_here = load(&c->stall_slot) == n % kShmSlots + 1;
    if (stall_here) store(&c->stall_slot, 0);
    if (n % 2 == 0) {
      uint8_t *l = nullptr, *r = nullptr;
      w->begin(&l, &r);
      fill(l, n, 0);
      if (stall_here) stall(c, n);
      fill(r, n, 1);
      w->commit(static_cast<int64_t>(n), static_cast<int64_t>(n), &ref);
    } else {
      fill(left, n, 0);
      fill(right, n, 1);
      if (stall_here) {
        copy_trap.n = n;
        if (mprotect(copy_trap.page, page, PROT_NONE) != 0) _exit(4);
      }
      w->write(static_cast<int64_t>(n), static_cast<int64_t>(n), left, right, &ref);
    }
    store(&c->latest, static_cast<uint64_t>(ref.sequence) << 8 | static_cast<uint64_t>(ref.slot));
  }
  _exit(0);
}

// Polls done() (yielding: the writer may share this core); false after a time far beyond any
// wait for a working writer.
template <typename F>
bool wait_for(F done) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (!done()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    sched_yield();
  }
  return true;
}

// Reads of the concurrent test, by what the writer does meanwhile:
//   kFree: it writes on, the read races it (counts reported only);
//   kPaused: it waits until the frames are used: the read must be taken, whole;
//   kLapped: it writes the slot again, wholly, while the reader is halfway through the frames;
//   kStalled: it is halfway through writing the slot again (rendering in place in even rounds,
//             copying in with write() in odd ones) while the reader reads all of the frames.
// Every kLapped and kStalled read must be dropped; every read taken must be one write, whole.
enum ReadKind { kFree, kPaused, kLapped, kStalled, kNumKinds };
const char* const kKindNames[kNumKinds] = {"free", "paused", "lapped", "stalled"};
struct ReadCounts {
  int reads = 0, stale = 0, dropped = 0, taken = 0, mixed = 0;  // mixed: taken, not whole
};

// The reader reads the frames in place with plain loads while the writer process writes them, as
// shoal-vision does: the sequence lock's fences (shm_images.cc) order those loads against the
// sequence number, and no sanitizer of the build (ASan, UBSan) watches another process's stores.
TEST(ShmImages, AFrameWrittenAgainWhileReadIsDroppedNeverMixed) {
  SKIP_WITHOUT_SHARED_FRAMES();
  ShmImageWriter w(unique_name(8), 8, kCamW, kCamH);
  void* mem = mmap(nullptr, sizeof(WriterControl), PROT_READ | PROT_WRITE,
                   MAP_SHARED | MAP_ANONYMOUS, -1, 0);
  ASSERT_NE(mem, MAP_FAILED);
  auto* c = new (mem) WriterControl{};
  const pid_t writer = fork();
  ASSERT_GE(writer, 0);
  if (writer == 0) write_until_stopped(&w, c);
  struct StopWriter {  // also when an assertion ends the test early
    WriterControl* c;
    pid_t pid;
    int status = -1;
    void stop() {
      if (pid < 0) return;
      store(&c->stop, 1);
      waitpid(pid, &status, 0);
      pid = -1;
    }
    ~StopWriter() {
      stop();
      munmap(c, sizeof(WriterControl));
    }
  } guard{c, writer};

  uint64_t pause = 0;
  auto pause_writer = [&] {
    store(&c->pause, ++pause);  // odd
    return wait_for([&] { return load(&c->paused) == pause; });
  };
  auto resume_writer = [&] { store(&c->pause, ++pause); };
  uint64_t latest = 0;
  auto wait_latest = [&] { return wait_for([&] { return (latest = load(&c->latest)) != 0; }); };
  auto written = [&] { return static_cast<int64_t>(load(&c->latest) >> 8) / 2 - 1; };

  constexpr int kRounds = 100;  // one read of each kind per round
  ShmImageReader reader;
  ReadCounts counts[kNumKinds];
  std::string first_mixed;
  for (int round = 0; round < kRounds; ++round) {
    for (int kind = 0; kind < kNumKinds; ++kind) {
      ReadCounts& count = counts[kind];
      ++count.reads;
      // Every kind but kFree views its frames while the writer waits: the view cannot be stale.
      if (kind != kFree) {
        ASSERT_TRUE(pause_writer()) << "the writer stopped answering";
      }
      ASSERT_TRUE(wait_latest()) << "the writer wrote nothing";
      shm_images_t ref;
      ref.sequence = static_cast<int64_t>(latest >> 8);  // write n has sequence 2n + 2
      ref.slot = static_cast<int32_t>(latest & 0xff);
      if (kind == kStalled && (ref.sequence / 2 - 1) % 2 != round % 2 && ref.sequence > 2) {
        // The write before (its slot not yet written again): one of the other way.
        ref.sequence -= 2;
        ref.slot = (ref.slot + kShmSlots - 1) % kShmSlots;
      }
      ref.utime = ref.tick = ref.sequence / 2 - 1;
      ref.robot_id = 8;
      ref.width = kCamW;
      ref.height = kCamH;
      ref.pixel_format = image_t::FORMAT_GRAY8;
      ref.segment = w.name();
      const auto n = static_cast<uint64_t>(ref.tick);
      const uint8_t *left = nullptr, *right = nullptr;
      const ShmImageReader::Status status = reader.view(ref, &left, &right);
      if (kind == kStalled) store(&c->stall_slot, static_cast<uint64_t>(ref.slot) + 1);
      if (kind != kPaused && kind != kFree) resume_writer();
      if (status == ShmImageReader::Status::kStale) {
        ++count.stale;
        if (kind == kPaused) resume_writer();
        continue;
      }
      size_t wrong = 0;
      uint64_t stalled = 0;
      if (kind == kStalled) {
        ASSERT_TRUE(wait_for([&] { return (stalled = load(&c->stalled)) != 0; }))
            << "the writer did not write slot " << ref.slot << " again";
        wrong = wrong_words(left, n, 0) + wrong_words(right, n, 1);
      } else {
        wrong = wrong_words(left, n, 0, 0, kCamWords / 2);
        if (kind == kLapped) {
          const auto lapped = static_cast<int64_t>(n) + kShmSlots;
          ASSERT_TRUE(wait_for([&] { return written() >= lapped; }))
              << "the writer did not write slot " << ref.slot << " again";
        }
        wrong += wrong_words(left, n, 0, kCamWords / 2) + wrong_words(right, n, 1);
      }
      // What was read of a slot written again meanwhile holds other writes' words: the race was
      // there to be missed.
      if (kind == kLapped || kind == kStalled) {
        EXPECT_GT(wrong, 0u) << kKindNames[kind] << " read of write " << n;
      }
      const bool whole = reader.unchanged(ref);
      if (kind == kPaused) resume_writer();
      if (kind == kStalled) {
        store(&c->stalled, 0);
        store(&c->release, stalled);
      }
      if (!whole) {
        ++count.dropped;
        continue;
      }
      ++count.taken;
      if (wrong > 0) {
        ++count.mixed;
        if (first_mixed.empty()) {
          first_mixed = std::string(kKindNames[kind]) + " read of write " + std::to_string(n) +
                        " (slot " + std::to_string(ref.slot) + ") taken with " +
                        std::to_string(wrong) + " words of other writes";
        }
      }
    }
  }
  guard.stop();
  EXPECT_TRUE(WIFEXITED(guard.status) && WEXITSTATUS(guard.status) == 0)
      << "the writer ended with status " << guard.status;
  std::printf("%d writes; reads by kind: reads stale dropped taken mixed\n",
              static_cast<int>(written() + 1));
  for (int kind = 0; kind < kNumKinds; ++kind) {
    const ReadCounts& k = counts[kind];
    std::printf("  %-7s %4d %4d %4d %4d %4d\n", kKindNames[kind], k.reads, k.stale, k.dropped,
                k.taken, k.mixed);
    EXPECT_EQ(k.mixed, 0) << kKindNames[kind] << ", the first: " << first_mixed;
  }
  // A frame nobody writes meanwhile is taken; one written again before it was used is dropped.
  EXPECT_EQ(counts[kPaused].taken, kRounds);
  EXPECT_EQ(counts[kLapped].dropped, kRounds);
  EXPECT_EQ(counts[kStalled].dropped, kRounds);
}

TEST(ShmImages, TheWriterRemovesItsSegment) {
  SKIP_WITHOUT_SHARED_FRAMES();
  const std::string name = unique_name(4);
  {
    ShmImageWriter w(name, 4, kW, kH);
    EXPECT_TRUE(exists(name));
    EXPECT_THROW(ShmImageWriter(name, 4, kW, kH), ShmError);  // never two writers on one
  }
  EXPECT_FALSE(exists(name));
}

std::string error_of(const shm_images_t& ref, ShmImageReader* r) {
  const uint8_t *l, *rr;
  try {
    r->view(ref, &l, &rr);
  } catch (const ShmError& e) {
    return e.what();
  }
  return "";
}

TEST(ShmImages, BadSegmentsAndReferencesAreRefusedByName) {
  SKIP_WITHOUT_SHARED_FRAMES();
  ShmImageWriter w(unique_name(5), 5, kW, kH);
  const auto f = frame(0);
  shm_images_t good;
  w.write(0, 0, f.data(), f.data(), &good);
  ShmImageReader r;

  shm_images_t ref = good;
  ref.segment = "/shoal-no-such-segment";
  std::string err = error_of(ref, &r);
  EXPECT_NE(err.find("cannot open the shared-memory segment /shoal-no-such-segment"),
            std::string::npos) << err;
  EXPECT_NE(err.find("--image-transport udp"), std::string::npos) << err;

  ref.segment = "no-slash";
  EXPECT_NE(error_of(ref, &r).find("not a segment name"), std::string::npos);

  ref = good;
  ref.width = kW * 2;
  EXPECT_NE(error_of(ref, &r).find("holds robot 5's 64x48 frames, not robot 5's 128x48"),
            std::string::npos) << error_of(ref, &r);
  ref = good;
  ref.robot_id = 6;
  EXPECT_NE(error_of(ref, &r).find("not robot 6's"), std::string::npos);
  ref = good;
  ref.slot = kShmSlots;
  EXPECT_NE(error_of(ref, &r).find("inconsistent (slot 4 of 4"), std::string::npos);
  ref = good;
  ref.sequence = 3;  // odd: a slot being written is never referenced
  EXPECT_NE(error_of(ref, &r).find("inconsistent"), std::string::npos);

  // A segment that is not one of ours.
  const std::string foreign = unique_name(6);
  const int fd = shm_open(foreign.c_str(), O_CREAT | O_RDWR, 0600);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(ftruncate(fd, 4096), 0);
  close(fd);
  ref = good;
  ref.segment = foreign;
  EXPECT_NE(error_of(ref, &r).find("cannot be read: it is not a shoal image segment"),
            std::string::npos) << error_of(ref, &r);
  shm_unlink(foreign.c_str());
  // After the errors, the good reference still reads.
  const uint8_t *l, *rr;
  EXPECT_EQ(r.view(good, &l, &rr), ShmImageReader::Status::kOk);
}

TEST(ShmImages, StaleSegmentsOfDeadSimsAreRemoved) {
  SKIP_WITHOUT_SHARED_FRAMES();
  // A process that made a segment and died without removing it (as a killed sim would).
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const std::string name = shm_segment_name(getpid(), 0, 1);
    const int fd = shm_open(name.c_str(), O_CREAT | O_RDWR, 0600);
    _exit(fd >= 0 ? 0 : 1);
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  const std::string dead = shm_segment_name(child, 0, 1);
  ASSERT_TRUE(exists(dead));
  ShmImageWriter alive(unique_name(7), 7, kW, kH);
  EXPECT_GE(remove_stale_shm_segments(), 1);
  EXPECT_FALSE(exists(dead));
  EXPECT_TRUE(exists(alive.name()));  // this process runs: its segment stays
}

TEST(ShmImages, TransportNames) {
  EXPECT_EQ(parse_image_transport("udp"), ImageTransport::kUdp);
  EXPECT_EQ(parse_image_transport("shm"), ImageTransport::kSharedMemory);
  EXPECT_STREQ(image_transport_name(ImageTransport::kSharedMemory), "shm");
  EXPECT_THROW(parse_image_transport("tcp"), std::invalid_argument);
}

}  // namespace
}  // namespace shoal
