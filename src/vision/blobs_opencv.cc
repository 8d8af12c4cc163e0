#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "shoal/vision/blobs.h"

namespace shoal::vision {

struct OpenCvBlobDetector::Mats {
  cv::Mat binary, labels, stats, centroids;
};

OpenCvBlobDetector::OpenCvBlobDetector(int width_px, int height_px)
    : width_(width_px), height_(height_px), mats_(std::make_unique<Mats>()) {
  mats_->binary.create(height_px, width_px, CV_8U);
  mats_->labels.create(height_px, width_px, CV_32S);
}

OpenCvBlobDetector::~OpenCvBlobDetector() = default;

int OpenCvBlobDetector::detect(const uint8_t* image, int threshold, int min_px, int max_px,
                               std::vector<Blob>* out) {
  // cv::Mat does not write through a header built on input data; the cast only satisfies its API.
  const cv::Mat src(height_, width_, CV_8U, const_cast<uint8_t*>(image));
  cv::threshold(src, mats_->binary, threshold, 255, cv::THRESH_BINARY);
  const int n = cv::connectedComponentsWithStats(mats_->binary, mats_->labels, mats_->stats,
                                                 mats_->centroids, 8, CV_32S);
  out->clear();
  for (int i = 1; i < n; ++i) {  // label 0 is the background
    const int area = mats_->stats.at<int>(i, cv::CC_STAT_AREA);
    if (area < min_px || area > max_px) continue;
    Blob b;
    b.u_px = mats_->centroids.at<double>(i, 0);
    b.v_px = mats_->centroids.at<double>(i, 1);
    b.pixels = area;
    out->push_back(b);
  }
  return static_cast<int>(out->size());
}

}  // namespace shoal::vision
