// SPDX-License-Identifier: LGPL-2.1-or-later
#include "morph/pair_morph.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include <opencv2/core/hal/intrin.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "morph/morph_arith.h"

namespace miketalk::morph {

namespace {

using namespace arith;

constexpr uint8_t kHas0 = 1, kHas1 = 2, kMedian = 4;
// From one warp alone while the other has weight: a median candidate where a
// neighbour comes from another source (decided once all rows are blended).
constexpr uint8_t kSingle = 8;

std::string describeMat(const cv::Mat& m) {
  return std::to_string(m.cols) + "x" + std::to_string(m.rows) + " " + cv::typeToString(m.type());
}

void checkInputs(const cv::Mat& i0, const cv::Mat& i1, const cv::Mat& c0, const cv::Mat& c1) {
  if (i0.empty() || i0.type() != CV_8UC3)
    throw Error("The morph needs 8-bit BGR images; give image 0 as CV_8UC3.",
                "image 0 (" + describeMat(i0) + ")");
  if (i1.size() != i0.size() || i1.type() != CV_8UC3)
    throw Error("The two images of a morph must be CV_8UC3 of one size.",
                "image 1 (" + describeMat(i1) + ", image 0 is " + describeMat(i0) + ")");
  if (c0.size() != i0.size() || c0.type() != CV_32FC2)
    throw Error("Flow C_01 must be CV_32FC2 at the images' size.", "flow C_01 (" + describeMat(c0) + ")");
  if (c1.size() != i0.size() || c1.type() != CV_32FC2)
    throw Error("Flow C_10 must be CV_32FC2 at the images' size.", "flow C_10 (" + describeMat(c1) + ")");
}

struct Bounds {
  int x0 = INT32_MAX, y0 = INT32_MAX, x1 = -1, y1 = -1;  // inclusive
  void add(int x, int y) {
    x0 = std::min(x0, x);
    x1 = std::max(x1, x);
    y0 = std::min(y0, y);
    y1 = std::max(y1, y);
  }
  bool empty() const { return x1 < 0; }
};

// Every pixel that moves at some alpha in [0,1] (its rounded landing at full
// strength differs from its place; landings are monotonic in alpha), with
// the in-image part of its path. Pixels whose flow rounds to no motion are
// left out: sub-half-pixel flow noise never moves a pixel (Figure 6 rounds).
// Rows [y0, y1); returns the first non-finite value's place as (x, y), or (-1, -1).
// Whether any of n floats is not surely still (|v| >= kSurelyStill or NaN).
// Vectorised: most rows of a face do not move, and this scan is most of the
// cost of preparing a pair.
bool anyMayMove(const float* f, int n) {
  int k = 0;
#if CV_SIMD
  const cv::v_float32 limit = cv::vx_setall_f32(kSurelyStill);
  cv::v_uint32 acc = cv::vx_setzero_u32();
  for (; k + cv::v_float32::nlanes <= n; k += cv::v_float32::nlanes)
    acc = acc | ~cv::v_reinterpret_as_u32(cv::v_abs(cv::vx_load(f + k)) < limit);  // NaN compares false
  if (cv::v_check_any(cv::v_reinterpret_as_s32(acc))) return true;
#endif
  for (; k < n; ++k)
    if (!(std::fabs(f[k]) < kSurelyStill)) return true;
  return false;
}

// Every pixel that moves at some alpha in [0,1] (its rounded landing at full
// strength differs from its place; landings are monotonic in alpha), with
// the in-image part of its path. Pixels whose flow rounds to no motion are
// left out: sub-half-pixel flow noise never moves a pixel (Figure 6 rounds).
// Rows [y0, y1); returns the first non-finite value's place as (x, y), or (-1, -1).
cv::Point addMovingRows(const cv::Mat& flow, int y0, int y1, Bounds& b) {
  const int w = flow.cols, h = flow.rows;
  constexpr int kChunk = 16;  // pixels per vectorised test
  for (int y = y0; y < y1; ++y) {
    const float* f = flow.ptr<float>(y);
    for (int c0 = 0; c0 < w; c0 += kChunk) {
      const int c1 = std::min(w, c0 + kChunk);
      if (!anyMayMove(f + 2 * c0, 2 * (c1 - c0))) continue;
      for (int x = c0; x < c1; ++x) {
        const float dx = f[2 * x], dy = f[2 * x + 1];
        if (std::fabs(dx) < kSurelyStill && std::fabs(dy) < kSurelyStill) continue;
        if (!std::isfinite(dx) || !std::isfinite(dy)) return {x, y};
        const int ox = landingOffset(quantizeFlow(dx), kAlphaOne);
        const int oy = landingOffset(quantizeFlow(dy), kAlphaOne);
        if (ox == 0 && oy == 0) continue;
        b.add(x, y);
        b.add(std::clamp(x + ox, 0, w - 1), std::clamp(y + oy, 0, h - 1));
      }
    }
  }
  return {-1, -1};
}

// The same over the whole flow, in row stripes when `parallel`; throws for a
// non-finite value (after the loop: an exception must not cross parallel_for_).
void addMovingPixels(const cv::Mat& flow, const char* name, bool parallel, Bounds& b) {
  const int stripes = parallel ? std::max(1, std::min(cv::getNumThreads(), flow.rows / 32)) : 1;
  std::vector<Bounds> part(static_cast<size_t>(stripes), Bounds());
  std::vector<cv::Point> bad(size_t(stripes), cv::Point(-1, -1));
  auto body = [&](const cv::Range& r) {
    for (int k = r.start; k < r.end; ++k)
      bad[size_t(k)] =
          addMovingRows(flow, flow.rows * k / stripes, flow.rows * (k + 1) / stripes, part[size_t(k)]);
  };
  if (stripes > 1)
    cv::parallel_for_(cv::Range(0, stripes), body, stripes);
  else
    body(cv::Range(0, 1));
  for (int k = 0; k < stripes; ++k) {
    const cv::Point p = bad[size_t(k)];
    if (p.x >= 0)
      throw Error("The flow holds a non-finite value; rebuild the model or fix the flow.",
                  std::string(name) + " at (" + std::to_string(p.x) + ", " + std::to_string(p.y) + ")");
    if (!part[size_t(k)].empty()) {
      b.add(part[size_t(k)].x0, part[size_t(k)].y0);
      b.add(part[size_t(k)].x1, part[size_t(k)].y1);
    }
  }
}

void addDifferingPixels(const cv::Mat& i0, const cv::Mat& i1, Bounds& b) {
  const size_t rowBytes = size_t(i0.cols) * 3;
  for (int y = 0; y < i0.rows; ++y) {
    const uint8_t* p = i0.ptr<uint8_t>(y);
    const uint8_t* q = i1.ptr<uint8_t>(y);
    if (std::memcmp(p, q, rowBytes) == 0) continue;
    size_t first = 0, last = rowBytes - 1;
    while (p[first] == q[first]) ++first;
    while (p[last] == q[last]) --last;
    b.add(int(first / 3), y);
    b.add(int(last / 3), y);
  }
}

// Whether the 3x3 neighbourhood of a single-source pixel holds a pixel of
// another source class (W0 only, W1 only, both, hole): the mismatch the
// paper's median removes is between sources; inside a disoccluded area
// that one warp alone covers there is none, and its texture stays sharp.
bool mixesSources(const uint8_t* const states[3], const int xs[3]) {
  const int mine = states[1][xs[1]] & (kHas0 | kHas1);
  for (int k = 0; k < 9; ++k)
    if ((states[k / 3][xs[k % 3]] & (kHas0 | kHas1)) != mine) return true;
  return false;
}

}  // namespace

void MorphPair::pack(const cv::Mat& img, const cv::Mat& flow, Warp& w) const {
  const cv::Rect r = region_;
  w.flow.resize(size_t(r.area()) * 2);
  w.src.resize(size_t(r.area()));
  w.dyMin = w.dyMax = 0;
  for (int y = 0; y < r.height; ++y) {
    const float* f = flow.ptr<float>(r.y + y) + 2 * r.x;
    const uint8_t* p = img.ptr<uint8_t>(r.y + y) + 3 * r.x;
    int16_t* q = w.flow.data() + size_t(y) * r.width * 2;
    uint32_t* s = w.src.data() + size_t(y) * r.width;
    for (int x = 0; x < r.width; ++x) {
      const int16_t dx = quantizeFlow(f[2 * x]), dy = quantizeFlow(f[2 * x + 1]);
      q[2 * x] = dx;
      q[2 * x + 1] = dy;
      const uint32_t prio = options_.collisions == CollisionRule::kLargestMotion ? motionPriority(dx, dy) : 1;
      s[x] = uint32_t(p[3 * x]) | uint32_t(p[3 * x + 1]) << 8 | uint32_t(p[3 * x + 2]) << 16 | prio << 24;
      const int oy = landingOffset(dy, kAlphaOne);
      w.dyMin = std::min(w.dyMin, oy);
      w.dyMax = std::max(w.dyMax, oy);
    }
  }
}

void MorphPair::prepare(const cv::Mat& i0, const cv::Mat& i1, const cv::Mat& c0, const cv::Mat& c1,
                        const MorphOptions& options, bool parallel) {
  checkInputs(i0, i1, c0, c1);
  options_ = options;
  size_ = i0.size();
  i0_ = i0;
  i1_ = i1;
  const cv::Rect frame(cv::Point(0, 0), size_);
  // The full-frame median changes still pixels too, so it needs the frame.
  if (!options.restrictToRegion || options.median == MedianScope::kFullFrame) {
    region_ = frame;
    // Still validates both flows (non-finite values).
    Bounds ignored;
    addMovingPixels(c0, "flow C_01", parallel, ignored);
    addMovingPixels(c1, "flow C_10", parallel, ignored);
  } else {
    Bounds b;
    addMovingPixels(c0, "flow C_01", parallel, b);
    addMovingPixels(c1, "flow C_10", parallel, b);
    addDifferingPixels(i0, i1, b);
    if (b.empty()) {
      region_ = cv::Rect();
    } else {
      // One pixel of margin: the median reads the neighbours of a candidate,
      // and hole runs then always end on a covered pixel inside the region
      // (a still pixel lands on itself) or at the frame's edge.
      region_ = cv::Rect(cv::Point(b.x0 - 1, b.y0 - 1), cv::Point(b.x1 + 2, b.y1 + 2)) & frame;
    }
  }
  pack(i0, c0, w0_);
  pack(i1, c1, w1_);
}

void MorphRenderer::warpBand(const MorphPair::Warp& w, int a, std::vector<uint32_t>& dst, int y0,
                             int y1) const {
  const cv::Rect r = pair_->region_;
  const int rw = r.width, rh = r.height;
  // Only source rows that can land in [y0, y1): offsets lie in [dyMin, dyMax].
  const int s0 = std::max(0, y0 - w.dyMax), s1 = std::min(rh, y1 - w.dyMin);
  std::fill(dst.begin() + size_t(y0) * rw, dst.begin() + size_t(y1) * rw, 0u);
  for (int s = s0; s < s1; ++s) {
    const int16_t* f = w.flow.data() + size_t(s) * rw * 2;
    const uint32_t* src = w.src.data() + size_t(s) * rw;
    for (int x = 0; x < rw; ++x) {
      const int ty = s + landingOffset(f[2 * x + 1], a);
      if (ty < y0 || ty >= y1) continue;
      const int tx = x + landingOffset(f[2 * x], a);
      // The region holds every in-frame landing, so its bounds are the frame's.
      if (tx < 0 || tx >= rw) continue;
      uint32_t& d = dst[size_t(ty) * rw + tx];
      const uint32_t v = src[x];
      if ((v >> 24) >= (d >> 24)) d = v;
    }
  }
}

void MorphRenderer::blendBand(int y0, int y1) {
  const MorphPair& p = *pair_;
  const int rw = p.region_.width;
  const int a = a_;
  const MedianScope scope = p.options_.median;
  const int weight = std::min(a, kAlphaOne - a);
  const int threshold = p.options_.disagreement;
  for (int y = y0; y < y1; ++y) {
    const uint32_t* w0 = warp0_.data() + size_t(y) * rw;
    const uint32_t* w1 = warp1_.data() + size_t(y) * rw;
    uint8_t* out = pre_.data() + size_t(y) * rw * 3;
    uint8_t* st = state_.data() + size_t(y) * rw;
    bool anyCovered = false;
    uint8_t marks = 0;
    for (int x = 0; x < rw; ++x) {
      const uint32_t u = w0[x], v = w1[x];
      const bool h0 = (u >> 24) != 0, h1 = (v >> 24) != 0;
      uint8_t s = uint8_t((h0 ? kHas0 : 0) | (h1 ? kHas1 : 0));
      if (h0 && h1) {
        int diff = 0;
        for (int c = 0; c < 3; ++c) {
          const int c0 = (u >> (8 * c)) & 255, c1 = (v >> (8 * c)) & 255;
          out[3 * x + c] = blend(c0, c1, a);
          diff = std::max(diff, std::abs(c0 - c1));
        }
        if (scope == MedianScope::kNoise && ((diff * weight) >> kAlphaBits) > threshold) s |= kMedian;
      } else if (h0 || h1) {
        const uint32_t c = h0 ? u : v;
        out[3 * x] = uint8_t(c);
        out[3 * x + 1] = uint8_t(c >> 8);
        out[3 * x + 2] = uint8_t(c >> 16);
        // A pixel from one warp alone differs from blended neighbours by the
        // weight of the missing warp: none at alpha 0 (only W0 exists) or 1,
        // so the endpoints come back exact.
        if (scope == MedianScope::kNoise && (h0 ? a > 0 : a < kAlphaOne)) s |= kSingle;
      } else if (scope == MedianScope::kNoise) {
        s |= kMedian;  // a filled hole
      }
      if (scope == MedianScope::kFullFrame) s |= kMedian;
      anyCovered |= h0 || h1;
      marks |= s;
      st[x] = s;
    }
    rowWithoutPixels_[y] = !anyCovered;
    rowHasMarks_[y] = (marks & (kMedian | kSingle)) != 0;
    if (anyCovered) fillHoleRow(y);
  }
}

// Scanline filling (paper 5.4, after [9]): each run of holes takes the
// linear interpolation between the covered pixels at its two ends; a run
// that reaches the frame's edge takes the one end it has.
void MorphRenderer::fillHoleRow(int y) {
  const int rw = pair_->region_.width;
  uint8_t* row = pre_.data() + size_t(y) * rw * 3;
  const uint8_t* st = state_.data() + size_t(y) * rw;
  int x = 0;
  while (x < rw) {
    if (st[x] & (kHas0 | kHas1)) {
      ++x;
      continue;
    }
    const int start = x;
    while (x < rw && !(st[x] & (kHas0 | kHas1))) ++x;
    const int left = start - 1, right = x;  // covered ends, -1 / rw when absent
    for (int c = 0; c < 3; ++c) {
      if (left >= 0 && right < rw) {
        const int n = right - left;
        for (int k = start; k < right; ++k)
          row[3 * k + c] = interpolate(row[3 * left + c], row[3 * right + c], k - left, n);
      } else {
        const uint8_t v = left >= 0 ? row[3 * left + c] : row[3 * right + c];
        for (int k = start; k < right; ++k) row[3 * k + c] = v;
      }
    }
  }
}

void MorphRenderer::finishRows(const MorphPair& p, cv::Mat& out, int y0, int y1) const {
  const cv::Rect r = p.region_;
  const size_t rowBytes = size_t(p.size_.width) * 3;
  for (int y = y0; y < y1; ++y) {
    const uint8_t* i0 = p.i0_.ptr<uint8_t>(y);
    uint8_t* o = out.ptr<uint8_t>(y);
    if (y < r.y || y >= r.y + r.height) {
      std::memcpy(o, i0, rowBytes);
      continue;
    }
    const int ly = y - r.y;
    std::memcpy(o, i0, size_t(r.x) * 3);
    const size_t right = size_t(r.x + r.width) * 3;
    std::memcpy(o + right, i0 + right, rowBytes - right);
    const uint8_t* pre = pre_.data() + size_t(ly) * r.width * 3;
    uint8_t* om = o + size_t(r.x) * 3;
    std::memcpy(om, pre, size_t(r.width) * 3);
    if (!anyMedian_) continue;
    // The median comes from medianBlur over the region buffer, whose border
    // is replicated: a candidate lies a pixel inside the region unless the
    // region meets the frame's edge, where that is the frame's border.
    const uint8_t* med = med_.data() + size_t(ly) * r.width * 3;
    const uint8_t* states[3];
    for (int k = -1; k <= 1; ++k)
      states[k + 1] = state_.data() + size_t(std::clamp(ly + k, 0, r.height - 1)) * r.width;
    const uint8_t* st = states[1];
    for (int x = 0; x < r.width; ++x) {
      if (!(st[x] & (kMedian | kSingle))) continue;
      const int xs[3] = {std::max(x - 1, 0), x, std::min(x + 1, r.width - 1)};
      if (!(st[x] & kMedian) && !mixesSources(states, xs)) continue;
      om[3 * x] = med[3 * x];
      om[3 * x + 1] = med[3 * x + 1];
      om[3 * x + 2] = med[3 * x + 2];
    }
  }
}

void MorphRenderer::render(const MorphPair& pair, double alpha, cv::Mat& out, bool parallel) {
  if (pair.empty()) throw Error("The morph pair was never prepared; call MorphPair::prepare() first.");
  if (!std::isfinite(alpha) || alpha < 0.0 || alpha > 1.0)
    throw Error("The morph parameter alpha must lie in [0, 1].", "alpha = " + std::to_string(alpha));
  out.create(pair.size(), CV_8UC3);
  pair_ = &pair;
  a_ = quantizeAlpha(alpha);
  const cv::Rect r = pair.region_;
  const size_t n = size_t(r.area());
  if (n > 0) {
    // resize() keeps the capacity, so this allocates only for a larger region.
    warp0_.resize(n);
    warp1_.resize(n);
    pre_.resize(n * 3);
    state_.resize(n);
    rowWithoutPixels_.resize(size_t(r.height));
    rowHasMarks_.resize(size_t(r.height));
    // Bands of destination rows: each band warps the source rows that can
    // land in it and writes only its own rows, in scan order, so every
    // destination sees the same writes in the same order as one pass.
    const int bands = parallel ? std::max(1, std::min(cv::getNumThreads(), r.height / 16)) : 1;
    auto bandBody = [&](const cv::Range& range) {
      for (int b = range.start; b < range.end; ++b) {
        const int y0 = r.height * b / bands, y1 = r.height * (b + 1) / bands;
        warpBand(pair.w0_, a_, warp0_, y0, y1);
        warpBand(pair.w1_, kAlphaOne - a_, warp1_, y0, y1);
        blendBand(y0, y1);
      }
    };
    if (bands > 1)
      cv::parallel_for_(cv::Range(0, bands), bandBody, bands);
    else
      bandBody(cv::Range(0, 1));
    // A row that neither warp covers at all takes the filled row above it,
    // or I0's row at the top of the frame (never seen on a face: the
    // background does not move). In order, after all bands: it reads across them.
    for (int y = 0; y < r.height; ++y) {
      if (!rowWithoutPixels_[y]) continue;
      uint8_t* row = pre_.data() + size_t(y) * r.width * 3;
      const uint8_t* above =
          y > 0 ? pre_.data() + size_t(y - 1) * r.width * 3 : pair.i0_.ptr<uint8_t>(r.y) + size_t(r.x) * 3;
      std::memcpy(row, above, size_t(r.width) * 3);
    }
    anyMedian_ =
        std::any_of(rowHasMarks_.begin(), rowHasMarks_.begin() + r.height, [](uint8_t v) { return v != 0; });
    if (anyMedian_) {
      // OpenCV's vectorised 3x3 median over the whole region costs less than
      // a scalar median at each candidate (about a tenth of the pixels).
      med_.resize(n * 3);
      const cv::Mat pre(r.height, r.width, CV_8UC3, pre_.data());
      cv::Mat med(r.height, r.width, CV_8UC3, med_.data());
      cv::medianBlur(pre, med, 3);
    }
  } else {
    anyMedian_ = false;
  }
  const int h = pair.size_.height;
  if (parallel) {
    cv::parallel_for_(
        cv::Range(0, h), [&](const cv::Range& rows) { finishRows(pair, out, rows.start, rows.end); },
        std::max(1, cv::getNumThreads()));
  } else {
    finishRows(pair, out, 0, h);
  }
}

void MorphRenderer::stages(const MorphPair& p, MorphStages& st) const {
  if (pair_ != &p) throw Error("MorphRenderer::stages() needs the pair of the last render().");
  const cv::Rect r = p.region_;
  p.i0_.copyTo(st.warp0);
  p.i1_.copyTo(st.warp1);  // equals I0 outside the region
  p.i0_.copyTo(st.blended);
  p.i0_.copyTo(st.filled);
  st.hole0 = cv::Mat::zeros(p.size_, CV_8U);
  st.hole1 = cv::Mat::zeros(p.size_, CV_8U);
  st.holes = cv::Mat::zeros(p.size_, CV_8U);
  st.medianed = cv::Mat::zeros(p.size_, CV_8U);
  for (int y = 0; y < r.height; ++y) {
    for (int x = 0; x < r.width; ++x) {
      const size_t i = size_t(y) * r.width + x;
      const int X = r.x + x, Y = r.y + y;
      auto put = [&](cv::Mat& img, cv::Mat& hole, uint32_t v) {
        const bool has = (v >> 24) != 0;
        img.at<cv::Vec3b>(Y, X) =
            has ? cv::Vec3b(uint8_t(v), uint8_t(v >> 8), uint8_t(v >> 16)) : cv::Vec3b(0, 0, 0);
        hole.at<uint8_t>(Y, X) = has ? 0 : 255;
      };
      put(st.warp0, st.hole0, warp0_[i]);
      put(st.warp1, st.hole1, warp1_[i]);
      const cv::Vec3b pre(pre_[3 * i], pre_[3 * i + 1], pre_[3 * i + 2]);
      const bool covered = state_[i] & (kHas0 | kHas1);
      st.blended.at<cv::Vec3b>(Y, X) = covered ? pre : cv::Vec3b(0, 0, 0);
      st.holes.at<uint8_t>(Y, X) = covered ? 0 : 255;
      st.filled.at<cv::Vec3b>(Y, X) = pre;
      bool median = state_[i] & kMedian;
      if (!median && (state_[i] & kSingle)) {
        const uint8_t* states[3];
        for (int k = -1; k <= 1; ++k)
          states[k + 1] = state_.data() + size_t(std::clamp(y + k, 0, r.height - 1)) * r.width;
        const int xs[3] = {std::max(x - 1, 0), x, std::min(x + 1, r.width - 1)};
        median = mixesSources(states, xs);
      }
      st.medianed.at<uint8_t>(Y, X) = median ? 255 : 0;
    }
  }
}

}  // namespace miketalk::morph
