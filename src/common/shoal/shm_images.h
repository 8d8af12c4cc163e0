// Camera frames through shared memory, when the sim and a robot's vision share a host
// (--image-transport shm). The sim writes each follower's two frames into a POSIX shared-memory
// segment of its own and sends only a small shm_images_t naming where they lie; the vision reads
// them in place. Over UDP each 49 KB frame is copied into the kernel by the sim and out of it by
// the vision; here the sim renders it into the segment (begin/commit), or copies it in once
// (write).
//
// Segment layout (all fields native-endian: both ends are on one host):
//   SegmentHeader, kHeaderBytes long
//   `slots` slots, slot_stride bytes apart, each: SlotHeader (kSlotHeaderBytes), then the left
//   frame, then the right frame, width * height bytes each (GRAY8, row-major; the raw frames,
//   turned by 180 degrees as image_t's data is: lcmtypes/shoal_image_t.lcm)
// Writing a slot is a sequence lock: its sequence number is odd while the frames are written and
// even once they are whole, one more each time, so a reader that sees the same even number before
// and after reading knows it read one whole write, and a reader holding an older number knows the
// slot was written again since. The n-th write (n = 0, 1, ...) goes to slot n % slots with the
// final sequence number 2n + 2: a slot is only overwritten `slots` writes later.
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "shoal/shm_images_t.hpp"

namespace shoal {

// How camera frames travel from the sim to a robot's vision: inside image_t messages on the
// robot's camera bus (kUdp: any host, any listener), or through shared memory on this host
// (kSharedMemory: shoal-vision only; see above).
enum class ImageTransport { kUdp, kSharedMemory };
// "udp" or "shm"; throws std::invalid_argument naming the accepted values.
ImageTransport parse_image_transport(const std::string& name);
const char* image_transport_name(ImageTransport t);

// A segment that cannot be made, opened or read, named, with what to do about it.
// Whether this machine can share frames: the sequence lock needs 64-bit atomics that are
// lock-free (and so work between processes). ARMv5TE (armel) has none; there the writer and the
// reader refuse, naming the other transport.
constexpr bool kShmImagesSupported = __atomic_always_lock_free(sizeof(uint64_t), 0);

class ShmError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

constexpr size_t kShmHeaderBytes = 64;
constexpr size_t kShmSlotHeaderBytes = 64;
constexpr int kShmSlots = 4;

// The segment's name for robot `robot_id` in run number `run` (of the runs the process made) of
// the sim with process id `pid`: "/shoal-PID-RUN-RID".
std::string shm_segment_name(int pid, int run, int robot_id);

// The sim's side: makes the segment (a new one: throws if the name exists) and removes it when
// destroyed.
class ShmImageWriter {
 public:
  ShmImageWriter(const std::string& name, int robot_id, int width, int height,
                 int slots = kShmSlots);
  ~ShmImageWriter();
  ShmImageWriter(const ShmImageWriter&) = delete;
  ShmImageWriter& operator=(const ShmImageWriter&) = delete;

  // Copies both frames into the next slot and fills `ref` (every field) to say where they are.
  void write(int64_t utime, int64_t tick, const uint8_t* left, const uint8_t* right,
             shm_images_t* ref);
  // The same in two steps, for frames made in place: begin() opens the next slot (its sequence
  // number odd) and says where its frames go; commit() closes it (even) and fills `ref`. Each
  // begin() is followed by its commit() before the next begin(); they may run on different
  // threads if something orders them (a mutex, a thread's start).
  void begin(uint8_t** left, uint8_t** right);
  void commit(int64_t utime, int64_t tick, shm_images_t* ref);
  const std::string& name() const { return name_; }

 private:
  uint8_t* next_slot() const;  // where the next write goes: its SlotHeader, then its frames

  std::string name_;
  int robot_id_, width_, height_, slots_;
  size_t stride_ = 0, bytes_ = 0;
  uint8_t* base_ = nullptr;
  uint64_t writes_ = 0;
  bool open_ = false;  // between begin() and commit()
};

// The vision's side: maps the segment a reference names (kept mapped until another is named) and
// checks the reference against it.
class ShmImageReader {
 public:
  ShmImageReader() = default;
  ~ShmImageReader();
  ShmImageReader(const ShmImageReader&) = delete;
  ShmImageReader& operator=(const ShmImageReader&) = delete;

  enum class Status { kOk, kStale };
  // The frames `ref` names, read in place: `left` and `right` point into the mapping, valid
  // until the next call. kStale: the slot was written again since `ref` was sent (the frames
  // are gone). Throws ShmError for a segment that cannot be opened, is not one, or disagrees
  // with `ref` (robot, size, slot), and for a reference that is not consistent.
  Status view(const shm_images_t& ref, const uint8_t** left, const uint8_t** right);
  // After the frames of the last kOk view were used: true if the slot was not written meanwhile,
  // so what was read is the frames `ref` named, whole.
  bool unchanged(const shm_images_t& ref) const;

 private:
  void map(const shm_images_t& ref);
  void unmap();
  const uint8_t* slot_at(int slot) const {
    return base_ + kShmHeaderBytes + static_cast<size_t>(slot) * stride_;
  }

  std::string name_;
  const uint8_t* base_ = nullptr;
  size_t bytes_ = 0;
  int slots_ = 0, width_ = 0, height_ = 0, robot_id_ = -1;
  size_t stride_ = 0;
};

// Removes the segments in /dev/shm that a sim which no longer runs left behind (a sim killed
// before it could remove its own); returns how many.
int remove_stale_shm_segments();

}  // namespace shoal
