// Shared-memory frames: what the sim writes is what the vision reads, a slot written again is
// reported as such, and a segment or reference that is not right is refused with its name.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <string>
#include <vector>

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
