#include "shoal/shm_images.h"

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "shoal/image_t.hpp"

namespace shoal {

namespace {

constexpr char kMagic[8] = {'S', 'H', 'O', 'A', 'L', 'I', 'M', 'G'};
constexpr uint32_t kVersion = 1;

struct SegmentHeader {
  char magic[8];
  uint32_t version;
  uint32_t slots;
  uint32_t width;
  uint32_t height;
  int32_t robot_id;
  uint32_t reserved;
  uint64_t slot_stride;
  uint64_t total_bytes;
};
static_assert(sizeof(SegmentHeader) <= kShmHeaderBytes, "segment header too long");

struct SlotHeader {
  uint64_t sequence;  // read and written atomically (sequence lock, see shm_images.h)
  int64_t utime;
  int64_t tick;
};
static_assert(sizeof(SlotHeader) <= kShmSlotHeaderBytes, "slot header too long");

size_t slot_stride(int width, int height) {
  // Frames start on a cache line.
  const size_t frames = 2 * static_cast<size_t>(width) * static_cast<size_t>(height);
  return kShmSlotHeaderBytes + (frames + 63) / 64 * 64;
}

std::string errno_text() { return std::strerror(errno); }

const char* kFix = " (the sim and the vision must share a host and /dev/shm; otherwise start the "
                   "sim with --image-transport udp)";

}  // namespace

ImageTransport parse_image_transport(const std::string& name) {
  if (name == "udp") return ImageTransport::kUdp;
  if (name == "shm") return ImageTransport::kSharedMemory;
  throw std::invalid_argument("image transport '" + name + "': use udp or shm");
}

constexpr const char* kNoLockFreeAtomics =
    "shared-memory images need lock-free 64-bit atomics, which this machine lacks: use "
    "--image-transport udp";

const char* image_transport_name(ImageTransport t) {
  return t == ImageTransport::kUdp ? "udp" : "shm";
}

std::string shm_segment_name(int pid, int run, int robot_id) {
  return "/shoal-" + std::to_string(pid) + "-" + std::to_string(run) + "-R" +
         std::to_string(robot_id);
}

ShmImageWriter::ShmImageWriter(const std::string& name, int robot_id, int width, int height,
                               int slots)
    : name_(name), robot_id_(robot_id), width_(width), height_(height), slots_(slots) {
  if (!kShmImagesSupported) throw ShmError(kNoLockFreeAtomics);
  if (width <= 0 || height <= 0 || slots < 2) {
    throw ShmError("shared-memory images: bad segment shape " + std::to_string(width) + "x" +
                   std::to_string(height) + ", " + std::to_string(slots) + " slots");
  }
  stride_ = slot_stride(width, height);
  bytes_ = kShmHeaderBytes + static_cast<size_t>(slots) * stride_;
  const int fd = shm_open(name.c_str(), O_CREAT | O_EXCL | O_RDWR | O_CLOEXEC, 0644);
  if (fd < 0) throw ShmError("cannot make the shared-memory segment " + name + ": " + errno_text());
  // Allocated now, not page by page as written: a full /dev/shm is an error here, not a SIGBUS
  // in the middle of a run.
  const int err_alloc = posix_fallocate(fd, 0, static_cast<off_t>(bytes_));
  if (err_alloc != 0) {
    ::close(fd);
    shm_unlink(name.c_str());
    throw ShmError("cannot allocate " + std::to_string(bytes_) +
                   " bytes for the shared-memory segment " + name + ": " +
                   std::strerror(err_alloc));
  }
  void* p = mmap(nullptr, bytes_, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
  ::close(fd);
  if (p == MAP_FAILED) {
    const std::string err = errno_text();
    shm_unlink(name.c_str());
    throw ShmError("cannot map the shared-memory segment " + name + ": " + err);
  }
  base_ = static_cast<uint8_t*>(p);
  SegmentHeader h{};
  std::memcpy(h.magic, kMagic, sizeof kMagic);
  h.version = kVersion;
  h.slots = static_cast<uint32_t>(slots);
  h.width = static_cast<uint32_t>(width);
  h.height = static_cast<uint32_t>(height);
  h.robot_id = robot_id;
  h.slot_stride = stride_;
  h.total_bytes = bytes_;
  std::memcpy(base_, &h, sizeof h);  // the slots' sequence numbers start at 0: never written
}

ShmImageWriter::~ShmImageWriter() {
  if (base_) munmap(base_, bytes_);
  shm_unlink(name_.c_str());
}

uint8_t* ShmImageWriter::next_slot() const {
  const auto slot = static_cast<size_t>(writes_ % static_cast<uint64_t>(slots_));
  return base_ + kShmHeaderBytes + slot * stride_;
}

void ShmImageWriter::begin(uint8_t** left, uint8_t** right) {
  if (open_) throw std::logic_error("ShmImageWriter: begin() twice without commit()");
  uint8_t* s = next_slot();
  auto* hdr = reinterpret_cast<SlotHeader*>(s);
  __atomic_store_n(&hdr->sequence, 2 * writes_ + 1, __ATOMIC_RELAXED);
  __atomic_thread_fence(__ATOMIC_RELEASE);  // the odd number is seen before any new byte
  const size_t n = static_cast<size_t>(width_) * static_cast<size_t>(height_);
  *left = s + kShmSlotHeaderBytes;
  *right = s + kShmSlotHeaderBytes + n;
  open_ = true;
}

void ShmImageWriter::commit(int64_t utime, int64_t tick, shm_images_t* ref) {
  if (!open_) throw std::logic_error("ShmImageWriter: commit() without begin()");
  const int slot = static_cast<int>(writes_ % static_cast<uint64_t>(slots_));
  auto* hdr = reinterpret_cast<SlotHeader*>(next_slot());
  const uint64_t done = 2 * writes_ + 2;
  hdr->utime = utime;
  hdr->tick = tick;
  __atomic_store_n(&hdr->sequence, done, __ATOMIC_RELEASE);
  ++writes_;
  open_ = false;
  ref->utime = utime;
  ref->tick = tick;
  ref->robot_id = robot_id_;
  ref->width = static_cast<int16_t>(width_);
  ref->height = static_cast<int16_t>(height_);
  ref->pixel_format = image_t::FORMAT_GRAY8;
  ref->segment = name_;
  ref->slot = slot;
  ref->sequence = static_cast<int64_t>(done);
}

void ShmImageWriter::write(int64_t utime, int64_t tick, const uint8_t* left, const uint8_t* right,
                           shm_images_t* ref) {
  uint8_t *l = nullptr, *r = nullptr;
  begin(&l, &r);
  const size_t n = static_cast<size_t>(width_) * static_cast<size_t>(height_);
  std::memcpy(l, left, n);
  std::memcpy(r, right, n);
  commit(utime, tick, ref);
}

ShmImageReader::~ShmImageReader() { unmap(); }

void ShmImageReader::unmap() {
  if (base_) munmap(const_cast<uint8_t*>(base_), bytes_);
  base_ = nullptr;
  bytes_ = 0;
  name_.clear();
}

void ShmImageReader::map(const shm_images_t& ref) {
  unmap();
  if (!kShmImagesSupported) throw ShmError(kNoLockFreeAtomics);
  const std::string& name = ref.segment;
  if (name.size() < 2 || name[0] != '/' || name.find('/', 1) != std::string::npos) {
    throw ShmError("shared-memory images: '" + name + "' is not a segment name");
  }
  const int fd = shm_open(name.c_str(), O_RDONLY | O_CLOEXEC, 0);
  if (fd < 0) {
    throw ShmError("cannot open the shared-memory segment " + name + ": " + errno_text() + kFix);
  }
  struct stat st {};
  if (fstat(fd, &st) != 0 || st.st_size < static_cast<off_t>(kShmHeaderBytes)) {
    ::close(fd);
    throw ShmError("the shared-memory segment " + name + " is too short to be one of shoal's");
  }
  const size_t size = static_cast<size_t>(st.st_size);
  void* p = mmap(nullptr, size, PROT_READ, MAP_SHARED, fd, 0);
  ::close(fd);
  if (p == MAP_FAILED) {
    throw ShmError("cannot map the shared-memory segment " + name + ": " + errno_text());
  }
  SegmentHeader h;
  std::memcpy(&h, p, sizeof h);
  std::string why;
  if (std::memcmp(h.magic, kMagic, sizeof kMagic) != 0) {
    why = "it is not a shoal image segment";
  } else if (h.version != kVersion) {
    why = "its layout version is " + std::to_string(h.version) + ", this vision reads " +
          std::to_string(kVersion);
  } else if (h.slots < 1 || h.width == 0 || h.height == 0 ||
             h.slot_stride < kShmSlotHeaderBytes + 2ull * h.width * h.height ||
             h.total_bytes != kShmHeaderBytes + h.slots * h.slot_stride || h.total_bytes > size) {
    why = "its header is inconsistent";
  }
  if (!why.empty()) {
    munmap(p, size);
    throw ShmError("the shared-memory segment " + name + " cannot be read: " + why);
  }
  base_ = static_cast<const uint8_t*>(p);
  bytes_ = size;
  name_ = name;
  slots_ = static_cast<int>(h.slots);
  width_ = static_cast<int>(h.width);
  height_ = static_cast<int>(h.height);
  robot_id_ = h.robot_id;
  stride_ = h.slot_stride;
}

ShmImageReader::Status ShmImageReader::view(const shm_images_t& ref, const uint8_t** left,
                                            const uint8_t** right) {
  if (ref.segment != name_ || !base_) map(ref);
  if (ref.robot_id != robot_id_ || ref.width != width_ || ref.height != height_) {
    throw ShmError("the shared-memory segment " + name_ + " holds robot " +
                   std::to_string(robot_id_) + "'s " + std::to_string(width_) + "x" +
                   std::to_string(height_) + " frames, not robot " +
                   std::to_string(ref.robot_id) + "'s " + std::to_string(ref.width) + "x" +
                   std::to_string(ref.height) + " ones");
  }
  if (ref.slot < 0 || ref.slot >= slots_ || ref.sequence <= 0 || ref.sequence % 2 != 0 ||
      ref.pixel_format != image_t::FORMAT_GRAY8) {
    throw ShmError("a reference to the shared-memory segment " + name_ +
                   " is inconsistent (slot " + std::to_string(ref.slot) + " of " +
                   std::to_string(slots_) + ", sequence " + std::to_string(ref.sequence) +
                   ", format " + std::to_string(ref.pixel_format) + ")");
  }
  const uint8_t* s = slot_at(ref.slot);
  const auto* hdr = reinterpret_cast<const SlotHeader*>(s);
  if (__atomic_load_n(&hdr->sequence, __ATOMIC_ACQUIRE) != static_cast<uint64_t>(ref.sequence)) {
    return Status::kStale;
  }
  const size_t n = static_cast<size_t>(width_) * static_cast<size_t>(height_);
  *left = s + kShmSlotHeaderBytes;
  *right = s + kShmSlotHeaderBytes + n;
  return Status::kOk;
}

bool ShmImageReader::unchanged(const shm_images_t& ref) const {
  if (!base_ || ref.segment != name_ || ref.slot < 0 || ref.slot >= slots_) return false;
  const auto* hdr = reinterpret_cast<const SlotHeader*>(slot_at(ref.slot));
  __atomic_thread_fence(__ATOMIC_ACQUIRE);  // the frames' reads happen before this load
  return __atomic_load_n(&hdr->sequence, __ATOMIC_RELAXED) ==
         static_cast<uint64_t>(ref.sequence);
}

int remove_stale_shm_segments() {
  DIR* d = opendir("/dev/shm");
  if (!d) return 0;
  int removed = 0;
  while (dirent* e = readdir(d)) {
    int pid = 0, run = 0, id = 0;
    char tail = 0;
    // "shoal-PID-RUN-RID" exactly.
    if (std::sscanf(e->d_name, "shoal-%d-%d-R%d%c", &pid, &run, &id, &tail) != 3 || pid <= 0) {
      continue;
    }
    if (kill(pid, 0) == 0 || errno != ESRCH) continue;  // alive (or not ours to ask about)
    if (shm_unlink(("/" + std::string(e->d_name)).c_str()) == 0) ++removed;
  }
  closedir(d);
  return removed;
}

}  // namespace shoal
