#include "shoal/vision/blobs.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace shoal::vision {
namespace {

// The 3 x 3 neighbourhood of pixel p, clipped to the image: rows v0..v1, columns u0..u1.
struct Neighbourhood {
  int v0, v1, u0, u1;
  Neighbourhood(int p, int w, int h) {
    const int v = p / w, u = p - v * w;
    v0 = v > 0 ? v - 1 : 0;
    v1 = v < h - 1 ? v + 1 : h - 1;
    u0 = u > 0 ? u - 1 : 0;
    u1 = u < w - 1 ? u + 1 : w - 1;
  }
};

constexpr uint64_t kOnes = 0x0101010101010101ULL;
constexpr uint64_t kHighs = 0x8080808080808080ULL;
constexpr int kMaxParts = 4;  // parts a blob is cut into along the vertical, at most
// A row-profile valley below kValleyNum / kValleyDen of the lower of its two peaks cuts the blob.
constexpr int64_t kValleyNum = 1, kValleyDen = 2;

// True when any of the 8 bytes of `x` exceeds t (t <= 127). A carry out of a byte >= 128 can
// flag its neighbour too, but such a word holds a bright byte anyway, so the answer is right.
inline bool any_above(uint64_t x, uint64_t add) { return (((x + add) | x) & kHighs) != 0; }

// The upright view of an image, read in place: the image itself, or (kTurned) a frame turned by
// 180 degrees, whose pixel n - 1 - p is upright pixel p (lcmtypes/shoal_image_t.lcm).
template <bool kTurned>
struct Upright {
  const uint8_t* data;
  int last;  // n - 1
  uint8_t operator[](int p) const { return data[kTurned ? last - p : p]; }
  // Upright row v (of width w) as a pointer to its pixel 0: pixel u is row[u], or (turned)
  // row[-u]. The raster scan walks rows so, as the plain pass of an upright image does.
  const uint8_t* row(int v, int w) const { return data + (kTurned ? last - v * w : v * w); }
  // Upright pixels u..u+7 of a row as one word; turned, they lie side by side backwards, which
  // any_above does not mind.
  static uint64_t word(const uint8_t* row, int u) {
    uint64_t x;
    std::memcpy(&x, kTurned ? row - u - 7 : row + u, sizeof x);
    return x;
  }
};

// From column u on, the first word of eight pixels of an upright row that holds a pixel above
// the threshold, or the row's last partial word: dark words are skipped whole. A function of its
// own, not inlined, so that the column stays in a register: inside the blob pass's large body
// GCC kept it in memory, and this loop, most of the pass's time, ran at half speed
// (bench_vision, BM_BlobsHandWritten and BM_BlobsHandWrittenTurned).
template <bool kTurned>
__attribute__((noinline)) int skip_dark(const uint8_t* row, int u, int w, uint64_t add) {
  while (u + 8 <= w && !any_above(Upright<kTurned>::word(row, u), add)) u += 8;
  return u;
}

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
  row_sum_.assign(static_cast<size_t>(width_px + height_px), 0);
  row_seg_.assign(static_cast<size_t>(width_px + height_px), 0);
  blobs_.assign(static_cast<size_t>(max_blobs), Blob{});
  dropped_.assign(static_cast<size_t>(max_blobs), DroppedBlob{});
}

int BlobDetector::detect(const uint8_t* image, int threshold, int min_px, int max_px,
                         Orientation orientation) {
  return orientation == Orientation::kTurned180
             ? detect_view<true>(image, threshold, min_px, max_px)
             : detect_view<false>(image, threshold, min_px, max_px);
}

template <bool kTurned>
int BlobDetector::detect_view(const uint8_t* image, int threshold, int min_px, int max_px) {
  count_ = 0;
  overflow_ = 0;
  num_dropped_ = 0;
  const int w = width_, h = height_;
  const bool word_scan = threshold >= 0 && threshold <= 127;
  const uint64_t add = kOnes * static_cast<uint64_t>(127 - (word_scan ? threshold : 0));
  const Upright<kTurned> img{image, w * h - 1};
  uint8_t* visited = visited_.data();
  int32_t* queue = queue_.data();
  int tail = 0;
  for (int v = 0; v < h; ++v) {
    const uint8_t* row = img.row(v, w);
    int u = 0;
    while (u < w) {
      if (word_scan) {
        u = skip_dark<kTurned>(row, u, w, add);
        if (u >= w) break;
      }
      const int end = (word_scan && u + 8 <= w) ? u + 8 : u + 1;
      for (; u < end; ++u) {
        const int seed = v * w + u;
        if (row[kTurned ? -u : u] <= threshold || visited[seed]) continue;
        // Breadth-first fill; the queue keeps every pixel so visited can be cleared at the end.
        const int start = tail;
        int head = tail;
        queue[tail++] = seed;
        visited[seed] = 1;
        while (head < tail) {
          const int p = queue[head++];
          const Neighbourhood nb(p, w, h);
          for (int nv = nb.v0; nv <= nb.v1; ++nv) {
            for (int nu = nb.u0; nu <= nb.u1; ++nu) {
              const int q = nv * w + nu;
              if (!visited[q] && img[q] > threshold) {
                visited[q] = 1;
                queue[tail++] = q;
              }
            }
          }
        }
        const int pixels = tail - start;
        if (pixels < min_px || pixels > max_px) {
          if (num_dropped_ < max_blobs_) {
            int64_t su = 0, sv = 0;
            for (int k = start; k < tail; ++k) {
              su += queue[k] % w;
              sv += queue[k] / w;
            }
            DroppedBlob& d = dropped_[static_cast<size_t>(num_dropped_++)];
            d.u_px = static_cast<double>(su) / pixels;
            d.v_px = static_cast<double>(sv) / pixels;
            d.pixels = pixels;
            d.why = pixels < min_px ? BlobDrop::kTooSmall : BlobDrop::kTooBig;
          }
          continue;
        }
        // The blob's light binned by row, and failing a cut there along its major axis (1 px
        // bins): two LEDs in one blob (their halos touching) show as two maxima with a valley
        // between. The blob is cut at each valley below half the lower of its two maxima; the
        // valley bin's light is shared half and half by its two parts.
        double ax = 0.0, ay = 1.0, pmin = 0.0;
        int64_t* rows = row_sum_.data();
        int* seg = row_seg_.data();
        auto bin_of = [&](int p) {
          const int pv = p / w, pu = p - pv * w;
          return static_cast<int>(std::floor(ax * pu + ay * pv - pmin));
        };
        int nseg = 1, vmax = 0;
        for (int pass = 0; pass < 2 && nseg == 1; ++pass) {
          if (pass == 1) {
            double s0 = 0, s1 = 0, s2 = 0, s11 = 0, s12 = 0, s22 = 0;
            for (int k = start; k < tail; ++k) {
              const int p = queue[k], pv = p / w, pu = p - pv * w;
              const double wt = img[p], du = pu - u, dv = pv - v;
              s0 += wt;
              s1 += wt * du;
              s2 += wt * dv;
              s11 += wt * du * du;
              s12 += wt * du * dv;
              s22 += wt * dv * dv;
            }
            const double mu = s1 / s0, mv = s2 / s0;
            const double cuu = s11 / s0 - mu * mu, cuv = s12 / s0 - mu * mv;
            const double cvv = s22 / s0 - mv * mv;
            const double ang = 0.5 * std::atan2(2.0 * cuv, cuu - cvv);
            ax = std::cos(ang);
            ay = std::sin(ang);
          }
          double pmax = -1e300;
          pmin = 1e300;
          for (int k = start; k < tail; ++k) {
            const int p = queue[k], pv = p / w, pu = p - pv * w;
            const double t = ax * pu + ay * pv;
            pmin = std::min(pmin, t);
            pmax = std::max(pmax, t);
          }
          vmax = std::min(static_cast<int>(row_sum_.size()), static_cast<int>(pmax - pmin) + 1) - 1;
          for (int r = 0; r <= vmax; ++r) rows[r] = 0;
          for (int k = start; k < tail; ++k) rows[std::clamp(bin_of(queue[k]), 0, vmax)] += img[queue[k]];
          int64_t lp = rows[0], vval = 0, rp = 0;
          int vrow = -1;
          seg[0] = 0;
          for (int r = 1; r <= vmax; ++r) {
            const int64_t x = rows[r];
            seg[r] = 2 * (nseg - 1);
            if (vrow < 0) {
              if (x >= lp) {
                lp = x;
              } else {
                vrow = r;
                vval = x;
                rp = x;
              }
              continue;
            }
            if (x < vval) {  // still falling, or fell again after a rise too small to count
              vrow = r;
              vval = x;
              rp = x;
              continue;
            }
            rp = std::max(rp, x);
            if (nseg < kMaxParts && vval * kValleyDen < kValleyNum * std::min(lp, rp)) {
              // Cut at vrow: bins after it belong to the new part; vrow itself is shared.
              seg[vrow] = 2 * (nseg - 1) + 1;  // odd: between part nseg-1 and part nseg
              for (int q = vrow + 1; q <= r; ++q) seg[q] = 2 * nseg;
              ++nseg;
              lp = rp;
              vrow = -1;
            }
          }
        }
        // Moments about the seed (exact in 64-bit integers), over each part and its dim ring;
        // weights doubled so that a shared valley row adds half to each side exactly.
        int nring = 0;
        int64_t mom[kMaxParts][6] = {};
        int count[kMaxParts] = {};
        const int su0 = u, sv0 = v;
        auto add_to = [&](int part, int64_t wt, int64_t du, int64_t dv) {
          int64_t* m = mom[part];
          m[0] += wt;
          m[1] += wt * du;
          m[2] += wt * dv;
          m[3] += wt * du * du;
          m[4] += wt * du * dv;
          m[5] += wt * dv * dv;
        };
        auto accumulate = [&](int p, bool bright) {
          const int pv = p / w, pu = p - pv * w;
          const int64_t wt = img[p], du = pu - su0, dv = pv - sv0;
          // Ring pixels beyond either end of the axis go with the nearest part.
          const int sg = seg[std::clamp(bin_of(p), 0, vmax)];
          if (sg % 2 == 0) {
            add_to(sg / 2, 2 * wt, du, dv);
            if (bright) ++count[sg / 2];
          } else {
            add_to(sg / 2, wt, du, dv);
            add_to(sg / 2 + 1, wt, du, dv);
            if (bright) ++count[sg / 2];
          }
        };
        for (int k = start; k < tail; ++k) visited[queue[k]] = 3;  // this blob, for the ring test
        // A dim pixel next to another blob's bright pixel holds light of both: left out.
        auto shared = [&](int q) {
          const Neighbourhood nb(q, w, h);
          for (int nv = nb.v0; nv <= nb.v1; ++nv) {
            for (int nu = nb.u0; nu <= nb.u1; ++nu) {
              const int r = nv * w + nu;
              if (img[r] > threshold && visited[r] != 3) return true;
            }
          }
          return false;
        };
        for (int k = start; k < tail; ++k) {
          const int p = queue[k];
          accumulate(p, true);
          const Neighbourhood nb(p, w, h);
          for (int nv = nb.v0; nv <= nb.v1; ++nv) {
            for (int nu = nb.u0; nu <= nb.u1; ++nu) {
              const int q = nv * w + nu;
              if (!visited[q] && img[q] > 0) {  // dim (else it would be in the blob), unseen
                visited[q] = 2;
                ring_[static_cast<size_t>(nring++)] = q;
                if (!shared(q)) accumulate(q, false);
              }
            }
          }
        }
        for (int k = 0; k < nring; ++k) visited[ring_[static_cast<size_t>(k)]] = 0;
        for (int k = start; k < tail; ++k) visited[queue[k]] = 1;
        for (int part = 0; part < nseg; ++part) {
          const int64_t* m = mom[part];
          if (count_ >= max_blobs_) {
            ++overflow_;
            if (num_dropped_ < max_blobs_ && m[0] > 0) {
              DroppedBlob& d = dropped_[static_cast<size_t>(num_dropped_++)];
              d.u_px = su0 + static_cast<double>(m[1]) / static_cast<double>(m[0]);
              d.v_px = sv0 + static_cast<double>(m[2]) / static_cast<double>(m[0]);
              d.pixels = std::max(1, count[part]);
              d.why = BlobDrop::kOverflow;
            }
            continue;
          }
          if (m[0] <= 0) continue;
          Blob& b = blobs_[static_cast<size_t>(count_++)];
          const double iw = 1.0 / static_cast<double>(m[0]);
          const double mu = static_cast<double>(m[1]) * iw, mv = static_cast<double>(m[2]) * iw;
          b.u_px = su0 + mu;
          b.v_px = sv0 + mv;
          b.cov_uu = static_cast<double>(m[3]) * iw - mu * mu;
          b.cov_uv = static_cast<double>(m[4]) * iw - mu * mv;
          b.cov_vv = static_cast<double>(m[5]) * iw - mv * mv;
          b.pixels = std::max(1, count[part]);
          b.split = nseg > 1;
        }
      }
    }
  }
  for (int i = 0; i < tail; ++i) visited[queue[i]] = 0;
  return count_;
}

}  // namespace shoal::vision
