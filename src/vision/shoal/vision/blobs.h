// Stage 1 of the vision: threshold an 8-bit image and group bright pixels into blobs.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

namespace shoal::vision {

// Centroid and spread of a blob, weighted by pixel value over the blob and its 8-neighbour ring
// of dim pixels (<= threshold): the ring holds the edge light of a spot of a pixel or two, and
// leaving it out locks small spots' centroids to pixel centres (up to ~0.2 px of bias).
struct Blob {
  double u_px = 0.0;  // centroid column; pixel centres at integers
  double v_px = 0.0;  // centroid row
  double cov_uu = 0.0, cov_uv = 0.0, cov_vv = 0.0;  // intensity-weighted covariance, px^2
  int pixels = 0;     // pixels above the threshold
  bool split = false; // cut from a larger blob at a valley of its row profile (two LEDs stacked,
                      // halos touching): each part holds some of the other's halo
};

// A bright group the pass did not keep, for debugging views (the vision's blob record).
enum class BlobDrop : uint8_t { kTooSmall, kTooBig, kOverflow };
struct DroppedBlob {
  double u_px = 0.0, v_px = 0.0;  // centroid (unweighted for kTooSmall and kTooBig)
  int pixels = 0;
  BlobDrop why = BlobDrop::kTooSmall;
};

// Hand-written pass: a word-at-a-time scan that skips dark runs, then a breadth-first fill of each
// 8-connected group. A group whose light per row has two maxima with a valley below half the
// lower one between them (LEDs stacked, their halos touching) is cut at the valley row into parts
// with their own centroids (up to 4 parts; the valley row's light goes half to each side).
// Buffers are sized at construction; detect() never allocates.
class BlobDetector {
 public:
  // How the image given to detect() lies: upright, or a camera's raw frame, turned by 180 degrees
  // (lcmtypes/shoal_image_t.lcm), which is read as its upright view in place, without a copy.
  enum class Orientation { kUpright, kTurned180 };

  BlobDetector(int width_px, int height_px, int max_blobs);

  // Finds blobs of pixels > threshold whose size lies in [min_px, max_px] (before any cut); keeps
  // the first max_blobs in raster order of their first pixel, parts top to bottom. Returns the
  // number kept. Raster order, centroids and everything else are the upright view's: a turned
  // frame gives the very blobs, bit for bit, of the same frame turned upright.
  int detect(const uint8_t* image, int threshold, int min_px, int max_px,
             Orientation orientation = Orientation::kUpright);

  const Blob* blobs() const { return blobs_.data(); }
  int count() const { return count_; }
  int overflow() const { return overflow_; }  // blobs of the right size that did not fit
  // The groups of the last detect() outside [min_px, max_px] or beyond max_blobs, in raster
  // order, at most max_blobs of them (the rest are not recorded).
  const DroppedBlob* dropped() const { return dropped_.data(); }
  int num_dropped() const { return num_dropped_; }

 private:
  template <bool kTurned>
  int detect_view(const uint8_t* image, int threshold, int min_px, int max_px);

  int width_, height_, max_blobs_;
  std::vector<uint8_t> visited_;
  std::vector<int32_t> queue_;  // every bright pixel of the frame, blob after blob
  std::vector<int32_t> ring_;   // the current blob's dim neighbours
  std::vector<int64_t> row_sum_;  // the current blob's light per row
  std::vector<int> row_seg_;      // per row: 2k = part k, 2k + 1 = shared by parts k and k + 1
  std::vector<Blob> blobs_;
  std::vector<DroppedBlob> dropped_;
  int count_ = 0;
  int num_dropped_ = 0;
  int overflow_ = 0;
};

// The same stage done with OpenCV (cv::threshold + cv::connectedComponentsWithStats), kept as the
// reference the hand-written pass is tested and benchmarked against. Centroids are unweighted.
// It allocates inside OpenCV on every call, which is one reason the robot path does not use it.
class OpenCvBlobDetector {
 public:
  OpenCvBlobDetector(int width_px, int height_px);
  ~OpenCvBlobDetector();
  int detect(const uint8_t* image, int threshold, int min_px, int max_px,
             std::vector<Blob>* out);

 private:
  struct Mats;
  int width_, height_;
  std::unique_ptr<Mats> mats_;
};

}  // namespace shoal::vision
