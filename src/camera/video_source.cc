// V4L2 devices and video files through OpenCV's videoio. A device is opened with the V4L2
// backend, asked for the lens model's size and a single buffer (each read is a fresh frame, also
// after a multi-camera adapter switched); a read that fails (OpenCV's V4L2 timeout is 10 s,
// OPENCV_VIDEOIO_V4L_SELECT_TIMEOUT) means it stopped delivering. A file is opened by whichever
// backend reads it; its first frame is decoded at open, and a failed read later is its end.
#include <opencv2/videoio.hpp>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sys/stat.h>

#include "shoal/camera/frame_source.h"

namespace shoal::camera {
namespace {

bool is_device(SourceKind k) { return k == SourceKind::kDevice || k == SourceKind::kIndex; }

class VideoSource final : public FrameSource {
 public:
  VideoSource(const SourceSpec& s, int width_px, int height_px) : spec_(s) {
    if (is_device(s.kind)) {
      open_device(width_px, height_px);
    } else {
      open_file();
    }
  }

  ReadStatus read(cv::Mat* frame, std::string* why) override {
    if (have_first_) {
      have_first_ = false;
    } else if (!cap_.read(frame_) || frame_.empty()) {
      if (!is_device(spec_.kind)) return ReadStatus::kEnd;
      if (why) {
        *why = frames_ == 0 ? "delivered no frame" : "stopped delivering frames after " +
                                                         std::to_string(frames_) + " frames";
      }
      return ReadStatus::kFailed;
    }
    ++frames_;
    *frame = frame_;
    return ReadStatus::kFrame;
  }

  bool rewind() override {
    if (is_device(spec_.kind)) return false;
    cap_.release();
    have_first_ = false;
    frames_ = 0;
    return cap_.open(spec_.path, cv::CAP_ANY);
  }

  const SourceSpec& spec() const override { return spec_; }
  int frames() const override { return frames_; }

 private:
  // "/dev/video0", or "0 (/dev/video0)" for an index.
  std::string device() const {
    return spec_.text == spec_.path ? spec_.path : spec_.text + " (" + spec_.path + ")";
  }

  void open_device(int width_px, int height_px) {
    struct stat st {};
    if (::stat(spec_.path.c_str(), &st) != 0) {
      throw CameraError("device " + device() + ": " + std::strerror(errno) +
                        " (is the camera connected and enabled?)");
    }
    if (!S_ISCHR(st.st_mode)) {
      throw CameraError("device " + device() + " is not a character device");
    }
    if (!cap_.open(spec_.path, cv::CAP_V4L2) || !cap_.isOpened()) {
      throw CameraError("device " + device() +
                        " does not open as a V4L2 capture device (busy, or not a camera?)");
    }
    cap_.set(cv::CAP_PROP_FRAME_WIDTH, width_px);
    cap_.set(cv::CAP_PROP_FRAME_HEIGHT, height_px);
    cap_.set(cv::CAP_PROP_BUFFERSIZE, 1);
  }

  void open_file() {
    {
      std::ifstream f(spec_.path, std::ios::binary);
      if (!f) {
        throw CameraError("video file " + spec_.text + ": cannot read it: " +
                          std::strerror(errno));
      }
    }
    if (!cap_.open(spec_.path, cv::CAP_ANY) || !cap_.isOpened()) {
      throw CameraError("video file " + spec_.text +
                        ": no OpenCV backend reads it (not a video, or a codec missing?)");
    }
    if (!cap_.read(frame_) || frame_.empty()) {
      throw CameraError("video file " + spec_.text + ": holds no frame that decodes");
    }
    have_first_ = true;
  }

  SourceSpec spec_;
  cv::VideoCapture cap_;
  cv::Mat frame_;
  bool have_first_ = false;
  int frames_ = 0;
};

}  // namespace

std::unique_ptr<FrameSource> open_video(const SourceSpec& s, int width_px, int height_px) {
  if (s.kind == SourceKind::kPattern) {
    throw CameraError(s.text + " is an image sequence, not a video");
  }
  return std::make_unique<VideoSource>(s, width_px, height_px);
}

}  // namespace shoal::camera
