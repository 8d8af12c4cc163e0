// A recorded image sequence: left_%04d.png read frame by frame with cv::imread, from the first
// of indices 0 to 4 that exists (as FFmpeg's image2 demuxer starts) up to the first index
// missing. An image that is there but does not decode stops the sequence with an error.
#include <opencv2/imgcodecs.hpp>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sys/stat.h>

#include "shoal/camera/frame_source.h"

namespace shoal::camera {
namespace {

constexpr int kFirstIndexMax = 4;

bool exists(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0;
}

// "" when `path` decodes into *img, else why not.
std::string load(const std::string& path, cv::Mat* img) {
  {
    std::ifstream f(path, std::ios::binary);
    if (!f) return "cannot read " + path + ": " + std::strerror(errno);
  }
  // Colour or grey as stored, 8 bits per channel.
  *img = cv::imread(path, cv::IMREAD_ANYCOLOR);
  if (img->empty()) return "cannot decode " + path + " (not an image OpenCV reads)";
  return "";
}

class SequenceSource final : public FrameSource {
 public:
  explicit SequenceSource(const SourceSpec& s) : spec_(s) {
    first_ = -1;
    for (int i = 0; i <= kFirstIndexMax && first_ < 0; ++i) {
      if (exists(sequence_file(s, i))) first_ = i;
    }
    if (first_ < 0) {
      throw CameraError("image sequence " + s.text + ": no image " + sequence_file(s, 0) +
                        " (nor any index up to " + std::to_string(kFirstIndexMax) + ")");
    }
    // The first image is read now, so that an unreadable sequence is an error before anything
    // is published.
    const std::string why = load(sequence_file(s, first_), &frame_);
    if (!why.empty()) throw CameraError("image sequence " + s.text + ": " + why);
    next_ = first_;
    have_first_ = true;
  }

  ReadStatus read(cv::Mat* frame, std::string* why) override {
    if (have_first_) {
      have_first_ = false;
    } else {
      const std::string path = sequence_file(spec_, next_);
      if (!exists(path)) return ReadStatus::kEnd;
      const std::string err = load(path, &frame_);
      if (!err.empty()) {
        if (why) *why = "stopped delivering frames: " + err;
        return ReadStatus::kFailed;
      }
    }
    ++next_;
    ++frames_;
    *frame = frame_;
    return ReadStatus::kFrame;
  }

  bool rewind() override {
    next_ = first_;
    frames_ = 0;
    have_first_ = false;
    return true;
  }

  const SourceSpec& spec() const override { return spec_; }
  int frames() const override { return frames_; }

 private:
  SourceSpec spec_;
  int first_ = 0, next_ = 0, frames_ = 0;
  bool have_first_ = false;
  cv::Mat frame_;
};

}  // namespace

std::unique_ptr<FrameSource> open_sequence(const SourceSpec& s) {
  return std::make_unique<SequenceSource>(s);
}

}  // namespace shoal::camera
