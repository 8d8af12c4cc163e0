#include "shoal/vision/blobs.h"

#include <cstring>
#include <stdexcept>

namespace shoal::vision {
namespace {

constexpr uint64_t kOnes = 0x0101010101010101ULL;
constexpr uint64_t kHighs = 0x8080808080808080ULL;

// True when any of the 8 bytes of `x` exceeds t (t <= 127). A carry out of a byte >= 128 can
// flag its neighbour too, but such a word holds a bright byte anyway, so the answer is right.
inline bool any_above(uint64_t x, uint64_t add) { return (((x + add) | x) & kHighs) != 0; }

}  // namespace

BlobDetector::BlobDetector(int width_px, int height_px, int max_blobs)
    : width_(width_px), height_(height_px), max_blobs_(max_blobs) {
  if (width_px <= 0 || height_px <= 0 || max_blobs <= 0) {
    throw std::invalid_argument("BlobDetector: image size and max_blobs must be positive");
  }
  const size_t n = static_cast<size_t>(width_px) * static_cast<size_t>(height_px);
  visited_.assign(n, 0);
  queue_.assign(n, 0);
  ring_.assign(n, 0);
  blobs_.assign(static_cast<size_t>(max_blobs), Blob{});
}

int BlobDetector::detect(const uint8_t* image, int threshold, int min_px, int max_px) {
  count_ = 0;
  overflow_ = 0;
  const int w = width_, h = height_;
  const bool word_scan = threshold >= 0 && threshold <= 127;
  const uint64_t add = kOnes * static_cast<uint64_t>(127 - (word_scan ? threshold : 0));
  const uint8_t* img = image;
  uint8_t* visited = visited_.data();
  int32_t* queue = queue_.data();
  int tail = 0;
  for (int v = 0; v < h; ++v) {
    const uint8_t* row = img + static_cast<ptrdiff_t>(v) * w;
    int u = 0;
    while (u < w) {
      if (word_scan && u + 8 <= w) {
        uint64_t x;
        std::memcpy(&x, row + u, 8);
        if (!any_above(x, add)) {
          u += 8;
          continue;
        }
      }
      const int end = (word_scan && u + 8 <= w) ? u + 8 : u + 1;
      for (; u < end; ++u) {
        const int seed = v * w + u;
        if (row[u] <= threshold || visited[seed]) continue;
        // Breadth-first fill; the queue keeps every pixel so visited can be cleared at the end.
        const int start = tail;
        int head = tail;
        queue[tail++] = seed;
        visited[seed] = 1;
        while (head < tail) {
          const int p = queue[head++];
          const int pv = p / w, pu = p - pv * w;
          const int v0 = pv > 0 ? pv - 1 : 0, v1 = pv < h - 1 ? pv + 1 : h - 1;
          const int u0 = pu > 0 ? pu - 1 : 0, u1 = pu < w - 1 ? pu + 1 : w - 1;
          for (int nv = v0; nv <= v1; ++nv) {
            for (int nu = u0; nu <= u1; ++nu) {
              const int q = nv * w + nu;
              if (!visited[q] && img[q] > threshold) {
                visited[q] = 1;
                queue[tail++] = q;
              }
            }
          }
        }
        // Moments about the seed (exact in 64-bit integers), over the blob and its dim ring.
        int nring = 0;
        int64_t sw = 0, su = 0, sv = 0, suu = 0, suv = 0, svv = 0;
        const int su0 = u, sv0 = v;
        auto accumulate = [&](int p) {
          const int pv = p / w, pu = p - pv * w;
          const int64_t wt = img[p], du = pu - su0, dv = pv - sv0;
          sw += wt;
          su += wt * du;
          sv += wt * dv;
          suu += wt * du * du;
          suv += wt * du * dv;
          svv += wt * dv * dv;
        };
        for (int k = start; k < tail; ++k) visited[queue[k]] = 3;  // this blob, for the ring test
        // A dim pixel next to another blob's bright pixel holds light of both: left out.
        auto shared = [&](int q) {
          const int qv = q / w, qu = q - qv * w;
          const int v0 = qv > 0 ? qv - 1 : 0, v1 = qv < h - 1 ? qv + 1 : h - 1;
          const int u0 = qu > 0 ? qu - 1 : 0, u1 = qu < w - 1 ? qu + 1 : w - 1;
          for (int nv = v0; nv <= v1; ++nv) {
            for (int nu = u0; nu <= u1; ++nu) {
              const int r = nv * w + nu;
              if (img[r] > threshold && visited[r] != 3) return true;
            }
          }
          return false;
        };
        for (int k = start; k < tail; ++k) {
          const int p = queue[k];
          accumulate(p);
          const int pv = p / w, pu = p - pv * w;
          const int v0 = pv > 0 ? pv - 1 : 0, v1 = pv < h - 1 ? pv + 1 : h - 1;
          const int u0 = pu > 0 ? pu - 1 : 0, u1 = pu < w - 1 ? pu + 1 : w - 1;
          for (int nv = v0; nv <= v1; ++nv) {
            for (int nu = u0; nu <= u1; ++nu) {
              const int q = nv * w + nu;
              if (!visited[q] && img[q] > 0) {  // dim (else it would be in the blob), unseen
                visited[q] = 2;
                ring_[static_cast<size_t>(nring++)] = q;
                if (!shared(q)) accumulate(q);
              }
            }
          }
        }
        for (int k = 0; k < nring; ++k) visited[ring_[static_cast<size_t>(k)]] = 0;
        for (int k = start; k < tail; ++k) visited[queue[k]] = 1;
        const int pixels = tail - start;
        if (pixels < min_px || pixels > max_px) continue;
        if (count_ >= max_blobs_) {
          ++overflow_;
          continue;
        }
        Blob& b = blobs_[static_cast<size_t>(count_++)];
        const double iw = 1.0 / static_cast<double>(sw);
        const double mu = static_cast<double>(su) * iw, mv = static_cast<double>(sv) * iw;
        b.u_px = su0 + mu;
        b.v_px = sv0 + mv;
        b.cov_uu = static_cast<double>(suu) * iw - mu * mu;
        b.cov_uv = static_cast<double>(suv) * iw - mu * mv;
        b.cov_vv = static_cast<double>(svv) * iw - mv * mv;
        b.pixels = pixels;
      }
    }
  }
  for (int i = 0; i < tail; ++i) visited[queue[i]] = 0;
  return count_;
}

}  // namespace shoal::vision
