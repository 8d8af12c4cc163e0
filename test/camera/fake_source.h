// A FrameSource for the tests: frames from a list, each read noted in a log, then its end (a
// sequence) or a failure (a device that stops).
#pragma once

#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "shoal/camera/frame_source.h"

namespace shoal::camera::test {

class FakeSource final : public FrameSource {
 public:
  enum class AtEnd { kEnd, kFail };
  // Each read appends "read NAME" to `log_file` (when given), beside the switch's lines.
  FakeSource(const std::string& text, std::vector<cv::Mat> frames, AtEnd at_end = AtEnd::kEnd,
             std::string log_file = "")
      : spec_(parse_source(text)), frames_(std::move(frames)), at_end_(at_end),
        log_file_(std::move(log_file)) {}

  ReadStatus read(cv::Mat* frame, std::string* why) override {
    if (!log_file_.empty()) {
      std::ofstream(log_file_, std::ios::app) << "read " << spec_.text << "\n";
    }
    if (next_ >= frames_.size()) {
      if (at_end_ == AtEnd::kEnd) return ReadStatus::kEnd;
      *why = "stopped delivering frames after " + std::to_string(next_) + " frames";
      return ReadStatus::kFailed;
    }
    *frame = frames_[next_++];
    return ReadStatus::kFrame;
  }
  bool rewind() override {
    next_ = 0;
    return at_end_ == AtEnd::kEnd;
  }
  const SourceSpec& spec() const override { return spec_; }
  int frames() const override { return static_cast<int>(next_); }

 private:
  SourceSpec spec_;
  std::vector<cv::Mat> frames_;
  size_t next_ = 0;
  AtEnd at_end_;
  std::string log_file_;
};

// n grey frames of the lens size, frame i every pixel first + i.
inline std::vector<cv::Mat> grey_frames(int n, int first, int w = 256, int h = 192) {
  std::vector<cv::Mat> v;
  for (int i = 0; i < n; ++i) v.emplace_back(h, w, CV_8UC1, cv::Scalar(first + i));
  return v;
}

}  // namespace shoal::camera::test
