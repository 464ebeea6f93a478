// SPDX-License-Identifier: LGPL-2.1-or-later
#include "morph/multi_morph.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <array>
#include <map>
#include <memory>
#include <string>
#include <type_traits>

#include <opencv2/core/hal/intrin.hpp>
#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "morph/morph_arith.h"

namespace miketalk::morph {

namespace {

using namespace arith;

// Per-pixel state bits: bit k (0..3) = covered by warp k.
constexpr uint8_t kCoverMask = 15, kMedianBit = 16, kSingleBit = 32;
constexpr int kLandingShift = kFlowFracBits + kAlphaBits;

std::string describeMat(const cv::Mat& m) {
  return std::to_string(m.cols) + "x" + std::to_string(m.rows) + " " + cv::typeToString(m.type());
}

// Inclusive pixel bounds of everything that moves or differs.
struct Bounds {
  int x0 = INT32_MAX, y0 = INT32_MAX, x1 = -1, y1 = -1;
  void add(int x, int y) {
    x0 = std::min(x0, x);
    x1 = std::max(x1, x);
    y0 = std::min(y0, y);
    y1 = std::max(y1, y);
  }
  void add(const cv::Rect& r) {
    if (r.area() == 0) return;
    add(r.x, r.y);
    add(r.x + r.width - 1, r.y + r.height - 1);
  }
  bool empty() const { return x1 < 0; }
  cv::Rect grown(int margin, cv::Size size) const {
    if (empty()) return {};
    return cv::Rect(cv::Point(x0 - margin, y0 - margin), cv::Point(x1 + 1 + margin, y1 + 1 + margin)) &
           cv::Rect(cv::Point(), size);
  }
};

// The pixels of one flow that move at full strength, with their landings
// (the pair morph's rule: a flow rounding to no motion never moves a pixel).
// Throws for a non-finite value, naming the flow.
cv::Rect movingBounds(const cv::Mat& flow, const std::string& name, cv::Point origin = {},
                      cv::Size frame = {}) {
  if (frame.area() == 0) frame = flow.size();
  Bounds b;
  for (int y = 0; y < flow.rows; ++y) {
    const float* f = flow.ptr<float>(y);
    auto pixel = [&](int x) {
      const float dx = f[2 * x], dy = f[2 * x + 1];
      if (std::fabs(dx) < kSurelyStill && std::fabs(dy) < kSurelyStill) return;
      const int X = origin.x + x, Y = origin.y + y;
      if (!std::isfinite(dx) || !std::isfinite(dy))
        throw Error("The flow holds a non-finite value; rebuild the model or fix the flow.",
                    name + " at (" + std::to_string(X) + ", " + std::to_string(Y) + ")");
      const int ox = landingOffset(quantizeFlow(dx), kAlphaOne),
                oy = landingOffset(quantizeFlow(dy), kAlphaOne);
      if (ox == 0 && oy == 0) return;
      b.add(X, Y);
      b.add(std::clamp(X + ox, 0, frame.width - 1), std::clamp(Y + oy, 0, frame.height - 1));
    };
    int x = 0;
#if CV_SIMD128
    // Four pixels at a time: pixel()'s integers (landingOffset(q, one) is
    // (q + 32) >> 6), their bounds kept apart in x and y as Bounds does. A
    // group holding a value that is not finite goes to pixel(), which names
    // it. Why by hand: every flow is scanned once per stream, about 3% of
    // the mouth thread's samples in the bench's 26 s of speech.
    {
      const cv::v_float32x4 still = cv::v_setall_f32(kSurelyStill), most = cv::v_setall_f32(FLT_MAX);
      const cv::v_float32x4 scale = cv::v_setall_f32(float(1 << kFlowFracBits));
      const cv::v_float32x4 lo = cv::v_setall_f32(-float(kFlowMax)), hi = cv::v_setall_f32(float(kFlowMax));
      const cv::v_int32x4 half = cv::v_setall_s32(1 << (kFlowFracBits - 1)), zero = cv::v_setzero_s32();
      const cv::v_int32x4 lastX = cv::v_setall_s32(frame.width - 1),
                          lastY = cv::v_setall_s32(frame.height - 1);
      const cv::v_int32x4 lane(0, 1, 2, 3), vY = cv::v_setall_s32(origin.y + y);
      const cv::v_int32x4 big = cv::v_setall_s32(INT32_MAX), none = cv::v_setall_s32(-1);
      cv::v_int32x4 lx = big, ly = big, hx = none, hy = none;
      for (; x + 4 <= flow.cols; x += 4) {
        cv::v_float32x4 dx, dy;
        cv::v_load_deinterleave(f + 2 * x, dx, dy);
        const cv::v_float32x4 ax = cv::v_abs(dx), ay = cv::v_abs(dy);
        if (cv::v_check_all(cv::v_reinterpret_as_s32((ax < still) & (ay < still)))) continue;
        if (!cv::v_check_all(cv::v_reinterpret_as_s32((ax <= most) & (ay <= most)))) {
          for (int j = 0; j < 4; ++j) pixel(x + j);
          continue;
        }
        const cv::v_int32x4 ox =
            cv::v_shr<kFlowFracBits>(cv::v_round(cv::v_min(cv::v_max(dx * scale, lo), hi)) + half);
        const cv::v_int32x4 oy =
            cv::v_shr<kFlowFracBits>(cv::v_round(cv::v_min(cv::v_max(dy * scale, lo), hi)) + half);
        const cv::v_int32x4 m =
            ~cv::v_reinterpret_as_s32((ax < still) & (ay < still)) & ((ox != zero) | (oy != zero));
        if (!cv::v_check_any(m)) continue;
        const cv::v_int32x4 vX = cv::v_setall_s32(origin.x + x) + lane;
        const cv::v_int32x4 tx = cv::v_min(cv::v_max(vX + ox, zero), lastX);
        const cv::v_int32x4 ty = cv::v_min(cv::v_max(vY + oy, zero), lastY);
        lx = cv::v_min(lx, cv::v_select(m, cv::v_min(tx, vX), big));
        ly = cv::v_min(ly, cv::v_select(m, cv::v_min(ty, vY), big));
        hx = cv::v_max(hx, cv::v_select(m, cv::v_max(tx, vX), none));
        hy = cv::v_max(hy, cv::v_select(m, cv::v_max(ty, vY), none));
      }
      if (cv::v_reduce_max(hx) >= 0) {
        b.add(cv::v_reduce_min(lx), cv::v_reduce_min(ly));
        b.add(cv::v_reduce_max(hx), cv::v_reduce_max(hy));
      }
    }
#endif
    for (; x < flow.cols; ++x) pixel(x);
  }
  return b.empty() ? cv::Rect() : cv::Rect(cv::Point(b.x0, b.y0), cv::Point(b.x1 + 1, b.y1 + 1));
}

cv::Rect differingBounds(const cv::Mat& a, const cv::Mat& b) {
  Bounds bb;
  const size_t rowBytes = size_t(a.cols) * 3;
  for (int y = 0; y < a.rows; ++y) {
    const uint8_t* p = a.ptr<uint8_t>(y);
    const uint8_t* q = b.ptr<uint8_t>(y);
    if (std::memcmp(p, q, rowBytes) == 0) continue;
    size_t first = 0, last = rowBytes - 1;
    while (p[first] == q[first]) ++first;
    while (p[last] == q[last]) --last;
    bb.add(int(first / 3), y);
    bb.add(int(last / 3), y);
  }
  return bb.empty() ? cv::Rect() : cv::Rect(cv::Point(bb.x0, bb.y0), cv::Point(bb.x1 + 1, bb.y1 + 1));
}

// A CV_32FC2 flow seen through the rect that holds all its non-zero values:
// outside `held` the flow is exactly zero. MultiMorpher keeps its flows so
// (decodeFlow() leaves exact zeros outside a stored flow's box, so a held
// crop is about the mouth's size and a flow need not be decoded again while
// its crop is cached); multiMorph() looks at whole flows (held = the frame).
struct FlowView {
  const float* data = nullptr;  // the value at held.tl()
  size_t step = 0;              // floats per row
  cv::Rect held;                // never empty
  cv::Size frame;
  const float* at(int X, int Y) const { return data + size_t(Y - held.y) * step + 2 * size_t(X - held.x); }
};

FlowView wholeView(const cv::Mat& flow) {
  FlowView v;
  v.data = flow.ptr<float>();
  v.step = flow.step1();
  v.held = cv::Rect(cv::Point(), flow.size());
  v.frame = flow.size();
  return v;
}

// Bilinear lookup at (x, y), border replicated. The four neighbours are
// clamped to the frame, then to `held`: where held is smaller than the frame
// its outer ring is zero (MultiMorpher grows the non-zero box by one pixel),
// so a neighbour outside it reads the zero the whole flow holds there. The
// arithmetic is the per-component form of
// (a (1 - fx) + b fx) (1 - fy) + (c (1 - fx) + d fx) fy, the same floats in
// the same order for both views.
inline void lookup(const FlowView& v, float x, float y, float& ox, float& oy) {
  const int w = v.frame.width, h = v.frame.height;
  const float fx0 = std::floor(x), fy0 = std::floor(y);
  const float fx = x - fx0, fy = y - fy0;
  const int hx0 = v.held.x, hx1 = v.held.x + v.held.width - 1;
  const int hy0 = v.held.y, hy1 = v.held.y + v.held.height - 1;
  const int x0 = std::clamp(std::clamp(int(fx0), 0, w - 1), hx0, hx1);
  const int x1 = std::clamp(std::clamp(int(fx0) + 1, 0, w - 1), hx0, hx1);
  const int y0 = std::clamp(std::clamp(int(fy0), 0, h - 1), hy0, hy1);
  const int y1 = std::clamp(std::clamp(int(fy0) + 1, 0, h - 1), hy0, hy1);
  const float *a = v.at(x0, y0), *b = v.at(x1, y0), *c = v.at(x0, y1), *d = v.at(x1, y1);
  const float gx = 1 - fx, gy = 1 - fy;
  ox = (a[0] * gx + b[0] * fx) * gy + (c[0] * gx + d[0] * fx) * fy;
  oy = (a[1] * gx + b[1] * fx) * gy + (c[1] * gx + d[1] * fx) * fy;
}

// The flow's value at a pixel (zero outside held).
inline void valueAt(const FlowView& v, int X, int Y, float& dx, float& dy) {
  if (!v.held.contains(cv::Point(X, Y))) {
    dx = dy = 0;
    return;
  }
  const float* p = v.at(X, Y);
  dx = p[0];
  dy = p[1];
}

inline int landing(int64_t num) { return int((num + (int64_t(1) << (kLandingShift - 1))) >> kLandingShift); }

inline int16_t clamp16(int v) { return int16_t(std::clamp(v, -kFlowMax, kFlowMax)); }

// A buffer that keeps nothing when it is resized: its elements are left
// uninitialised (std::vector zero-fills what it grows and copies what it
// held). Why: a flow's terms and crop are written in full right after every
// resize (flowTermRows, composedRows, the decode's copy), and the zeroing and
// copying of the term buffers were about 2.5% of the mouth thread's samples
// in the bench's 26 s of speech (docs/morph.md, "Fewer passes over the
// landings"; the page faults of fresh memory stay).
template <class T>
class ScratchBuffer {
 public:
  // Holds `count` elements with unspecified values afterwards.
  void resizeDiscarding(size_t count) {
    if (count > capacity_) {
      data_.reset(new T[count]);
      capacity_ = count;
    }
    size_ = count;
  }
  T* data() { return data_.get(); }
  const T* data() const { return data_.get(); }
  T& operator[](size_t i) { return data_[i]; }
  const T& operator[](size_t i) const { return data_[i]; }
  size_t size() const { return size_; }
  size_t capacity() const { return capacity_; }

 private:
  std::unique_ptr<T[]> data_;
  size_t size_ = 0, capacity_ = 0;
};

// The occlusion layer (docs/morph.md, "The occlusion layer"): where viseme
// m does not show k's pixel q (m covers it: the lower lip under the teeth in
// f), the model's flows between them disagree, since C_mk at q + C_km(q) is
// the motion of what m shows there. Per ordered pair (k, m), weight-free, so
// MultiMorpher keeps it per stream. Why not a hole (a scratch measurement,
// docs/morph.md): a hidden pixel left out everywhere leaves fills and
// renormalised blends of fewer warps where nothing else lands; as a layer it
// only gives way where another warp lands a pixel every viseme shows.
struct HiddenMask {
  cv::Rect rect;           // outside it both flows are zero: nothing hidden
  std::vector<uint8_t> m;  // per pixel of rect: 0xFF where q is hidden in m (a byte mask), else 0
};

// The mask of C_km (km) against C_mk (mk) over the union of the flows'
// crops (outside it both are exactly zero, the error 0): the same floats
// for whole flows and for crops (lookup()), so the direct and cached paths
// agree.
void hiddenMask(const FlowView& km, const FlowView& mk, float px, HiddenMask& out) {
  out.rect = km.held | mk.held;
  out.m.assign(size_t(out.rect.area()), 0);
  const float limit = px * px;
  for (int y = 0; y < out.rect.height; ++y) {
    const int Y = out.rect.y + y;
    uint8_t* row = out.m.data() + size_t(y) * out.rect.width;
    for (int x = 0; x < out.rect.width; ++x) {
      const int X = out.rect.x + x;
      float fx, fy, bx, by;
      valueAt(km, X, Y, fx, fy);
      lookup(mk, float(X) + fx, float(Y) + fy, bx, by);
      const float ex = fx + bx, ey = fy + by;
      row[x] = ex * ex + ey * ey > limit ? 0xFF : 0;
    }
  }
}

// One render's inputs, flows with their moving bounds.
// The weight-independent part of the landings, kept between frames by
// MultiMorpher (why: the bilinear lookups of the composed flows were most of
// a 3- or 4-way frame's cost, and consecutive frames mostly blend the same
// visemes about the same reference). Per flow, full frame: its quantized
// values and collision priority. Per (k, r, m): over a rect, the quantized
// lookup C_rm(q + C_kr(q)) and the priority of the composed motion, exactly
// what landPixel() computes for them.
struct FlowTerms {
  cv::Rect rect;               // computed over this rect only (what renders read)
  ScratchBuffer<int16_t> q;    // 2 per pixel: quantizeFlow of each component
  ScratchBuffer<uint8_t> prio;  // 1 per pixel: motionPriority of q
  size_t at(int X, int Y) const { return size_t(Y - rect.y) * rect.width + size_t(X - rect.x); }
};
struct ComposedTerms {
  cv::Rect rect;
  ScratchBuffer<int16_t> l;     // 2 per pixel of rect
  ScratchBuffer<uint8_t> prio;  // 1 per pixel of rect
  uint64_t lastUse = 0;
};
class TermSource {
 public:
  virtual ~TermSource() = default;
  // Makes every composed term of the render cover `rect`.
  virtual void cover(const cv::Rect& rect) = 0;
  const FlowTerms* to[kMaxBlend] = {};    // C_kr, null at r
  const FlowTerms* from[kMaxBlend] = {};  // C_rk, null at r
  const ComposedTerms* composed[kMaxBlend][kMaxBlend] = {};  // [k][m], k, m != r, k != m
  const FlowTerms* own[kMaxBlend][kMaxBlend] = {};           // [k][m]: C_km (WarpFlows::kOwn), null at k == m
};

struct Inputs {
  const std::vector<cv::Mat>* images = nullptr;
  std::vector<int> a;  // quantized weights
  int r = 0;
  std::vector<FlowView> toRef, fromRef;  // C_kr, C_rk; empty at r
  cv::Rect moving;                       // all flows' moving pixels and image differences
  MorphOptions options;
  TermSource* terms = nullptr;  // cached terms (MultiMorpher), or computed per pixel (multiMorph())
  bool parallel = false;        // split the work over cv::parallel_for_ (the same bytes)
  bool own = false;             // WarpFlows::kOwn: warp k by sum_m a_m C_km, no reference
  std::vector<FlowView> pairs;  // kOwn: n * n, [k * n + m] = C_km, empty at k == m
  // kOwn with three or four visemes and the occlusion layer on: [k][m],
  // where k's pixels are hidden in m (null at k == m, and when off).
  const HiddenMask* hidden[kMaxBlend][kMaxBlend] = {};
  bool occlusion = false;
  const FlowView& pair(int k, int m) const { return pairs[size_t(k) * a.size() + size_t(m)]; }
};

// Runs body(i) for i in [0, count), over cv::parallel_for_ when allowed.
// body must not throw (an exception may not cross parallel_for_).
template <class Body>
void forEach(bool parallel, int count, const Body& body) {
  if (!parallel || count < 2) {
    for (int i = 0; i < count; ++i) body(i);
    return;
  }
  cv::parallel_for_(cv::Range(0, count), [&](const cv::Range& range) {
    for (int i = range.start; i < range.end; ++i) body(i);
  });
}

// Per-frame buffers, grown to the largest region seen.
struct Workspace {
  std::vector<int> tx, ty;        // landing per viseme per region pixel (n * area; landAndWarp: a row)
  std::vector<uint8_t> prio;      // collision priority per viseme per region pixel
  std::vector<int> oldTx, oldTy;  // the same for the region before it grew
  std::vector<uint8_t> oldPrio;
  std::vector<uint32_t> warp;     // n * area, BGR | priority << 24, 0 = hole
  std::vector<uint8_t> srcHidden; // occlusion layer: n * area, source pixel hidden in a blended viseme
  std::vector<uint8_t> hid;       // the same for each warp's landed pixel
  // Occlusion layer: per region pixel, the fill's share (1/255, 0: none) and
  // the covering warps' mean it is mixed with (BGR).
  std::vector<uint8_t> fillShare, coveredMean;
  std::vector<uint8_t> pre, med;  // BGR after blend and fill; after the median
  std::vector<uint8_t> state;
  std::vector<uint8_t> rowCovered;  // per region row: some warp covers a pixel of it
  std::vector<uint8_t> bandMarks;   // per blend band: some pixel is a median candidate
};

// Pixels [X0, X1) of row Y of warp k from the cached terms: landPixel()'s
// integers, with each term's row found once (a term is a weight times a
// quantized flow or composed lookup, with its collision priority).
void landRowCached(const Inputs& in, int k, int Y, int X0, int X1, bool largest, int* TX, int* TY,
                   uint8_t* P) {
  const int n = int(in.a.size());
  const int r = in.r;
  const TermSource& t = *in.terms;
  const int16_t* q[kMaxBlend];
  const uint8_t* pr[kMaxBlend];
  int64_t w[kMaxBlend];
  int T = 0;
  if (in.own) {
    for (int m = 0; m < n; ++m) {
      if (m == k) continue;
      const FlowTerms& f = *t.own[k][m];
      q[T] = f.q.data() + 2 * f.at(X0, Y);
      pr[T] = f.prio.data() + f.at(X0, Y);
      w[T++] = in.a[m];
    }
  } else if (k == r) {
    for (int m = 0; m < n; ++m) {
      if (m == r) continue;
      const FlowTerms& f = *t.from[m];
      q[T] = f.q.data() + 2 * f.at(X0, Y);
      pr[T] = f.prio.data() + f.at(X0, Y);
      w[T++] = in.a[m];
    }
  } else {
    const FlowTerms& f = *t.to[k];
    q[T] = f.q.data() + 2 * f.at(X0, Y);
    pr[T] = f.prio.data() + f.at(X0, Y);
    w[T++] = kAlphaOne - in.a[k];
    for (int m = 0; m < n; ++m) {
      if (m == r || m == k) continue;
      const ComposedTerms& c = *t.composed[k][m];
      const size_t i = size_t(Y - c.rect.y) * c.rect.width + size_t(X0 - c.rect.x);
      q[T] = c.l.data() + 2 * i;
      pr[T] = c.prio.data() + i;
      w[T++] = in.a[m];
    }
  }
  // The reference's own pixels start at priority 0 (landPixel()).
  const int prio0 = largest ? 0 : 1;
  const int len = X1 - X0;
  // The sums in 32 bits where they cannot overflow: |q| <= kFlowMax, so
  // |sum| + the rounding half <= sumW * kFlowMax + half (sumW is at most
  // about 2 * kAlphaOne: 1 - a_k for the own flow plus the other weights);
  // the same integers as int64, four lanes at a time. Why by hand: the
  // compiler does not vectorise the int64 sums, and these loops were the
  // largest cost of a steady multi-way frame (docs/morph.md, Speed).
  int64_t sumW = 0;
  for (int j = 0; j < T; ++j) sumW += w[j];
  const bool fits32 = sumW * kFlowMax + (int64_t(1) << (kLandingShift - 1)) <= int64_t(INT32_MAX);
  bool weights16 = true;  // every weight an int16 (always: each is below 2^15 where n >= 2)
  for (int j = 0; j < T; ++j) weights16 = weights16 && w[j] <= INT16_MAX;
  // The term count as a constant: the inner loop unrolled (1 to 3 terms).
  auto run = [&](auto terms) {
    constexpr int kT = decltype(terms)::value;
    int x = 0;
#if CV_SIMD128
    if (fits32 && weights16) {
      // Each term's (dx, dy) pairs times (w, 0) and (0, w) in int16 lanes:
      // one multiply-add (v_dotprod, pmaddwd) gives w dx and w dy of four
      // pixels, in pixel order, exact in int32 (|w|, |q| < 2^15). Why: the
      // 32-bit multiplies below are emulated on SSE2, this build's baseline
      // (two pmuludq and shuffles each), and the deinterleave costs shuffles
      // too; these sums were the largest part of the landings.
      const cv::v_int32x4 half = cv::v_setall_s32(1 << (kLandingShift - 1)), lane(0, 1, 2, 3);
      const cv::v_int32x4 four = cv::v_setall_s32(4), vY = cv::v_setall_s32(Y);
      cv::v_int16x8 WX[kT > 0 ? kT : 1], WY[kT > 0 ? kT : 1];
      for (int j = 0; j < kT; ++j) {
        const short wj = short(w[j]);
        WX[j] = cv::v_int16x8(wj, 0, wj, 0, wj, 0, wj, 0);
        WY[j] = cv::v_int16x8(0, wj, 0, wj, 0, wj, 0, wj);
      }
      for (; x + 8 <= len; x += 8) {
        cv::v_int32x4 nx0 = cv::v_setzero_s32(), nx1 = nx0, ny0 = nx0, ny1 = nx0;
        for (int j = 0; j < kT; ++j) {
          const cv::v_int16x8 a = cv::v_load(q[j] + 2 * x), b = cv::v_load(q[j] + 2 * x + 8);
          nx0 += cv::v_dotprod(a, WX[j]);
          ny0 += cv::v_dotprod(a, WY[j]);
          nx1 += cv::v_dotprod(b, WX[j]);
          ny1 += cv::v_dotprod(b, WY[j]);
        }
        const cv::v_int32x4 vX = cv::v_setall_s32(X0 + x) + lane;
        cv::v_store(TX + x, vX + cv::v_shr<kLandingShift>(nx0 + half));
        cv::v_store(TX + x + 4, vX + four + cv::v_shr<kLandingShift>(nx1 + half));
        cv::v_store(TY + x, vY + cv::v_shr<kLandingShift>(ny0 + half));
        cv::v_store(TY + x + 4, vY + cv::v_shr<kLandingShift>(ny1 + half));
      }
    }
    if (fits32) {
      const cv::v_int32x4 half = cv::v_setall_s32(1 << (kLandingShift - 1)), lane(0, 1, 2, 3);
      const cv::v_int32x4 four = cv::v_setall_s32(4), vY = cv::v_setall_s32(Y);
      cv::v_int32x4 W[kT > 0 ? kT : 1];
      for (int j = 0; j < kT; ++j) W[j] = cv::v_setall_s32(int(w[j]));
      for (; x + 8 <= len; x += 8) {
        cv::v_int32x4 nx0 = cv::v_setzero_s32(), nx1 = nx0, ny0 = nx0, ny1 = nx0;
        for (int j = 0; j < kT; ++j) {
          cv::v_int16x8 qx, qy;
          cv::v_load_deinterleave(q[j] + 2 * x, qx, qy);
          cv::v_int32x4 a0, a1, b0, b1;
          cv::v_expand(qx, a0, a1);
          cv::v_expand(qy, b0, b1);
          nx0 += a0 * W[j];
          nx1 += a1 * W[j];
          ny0 += b0 * W[j];
          ny1 += b1 * W[j];
        }
        const cv::v_int32x4 vX = cv::v_setall_s32(X0 + x) + lane;
        cv::v_store(TX + x, vX + cv::v_shr<kLandingShift>(nx0 + half));
        cv::v_store(TX + x + 4, vX + four + cv::v_shr<kLandingShift>(nx1 + half));
        cv::v_store(TY + x, vY + cv::v_shr<kLandingShift>(ny0 + half));
        cv::v_store(TY + x + 4, vY + cv::v_shr<kLandingShift>(ny1 + half));
      }
    }
#endif
    for (; x < len; ++x) {
      int64_t nx = 0, ny = 0;
      for (int j = 0; j < kT; ++j) {
        nx += w[j] * q[j][2 * x];
        ny += w[j] * q[j][2 * x + 1];
      }
      TX[x] = X0 + x + landing(nx);
      TY[x] = Y + landing(ny);
    }
    // Priorities: the largest of the terms' (bytes, sixteen at a time).
    if (!largest) {
      std::memset(P, 1, size_t(std::max(len, 0)));
      return;
    }
    x = 0;
#if CV_SIMD128
    for (; x + 16 <= len; x += 16) {
      cv::v_uint8x16 p = cv::v_setall_u8(uint8_t(prio0));
      for (int j = 0; j < kT; ++j) p = cv::v_max(p, cv::v_load(pr[j] + x));
      cv::v_store(P + x, p);
    }
#endif
    for (; x < len; ++x) {
      int prio = prio0;
      for (int j = 0; j < kT; ++j) prio = std::max<int>(prio, pr[j][x]);
      P[x] = uint8_t(prio);
    }
  };
  switch (T) {
    case 0:
      run(std::integral_constant<int, 0>());
      break;
    case 1:
      run(std::integral_constant<int, 1>());
      break;
    case 2:
      run(std::integral_constant<int, 2>());
      break;
    default:
      run(std::integral_constant<int, 3>());
      break;
  }
}

// Landing and collision priority of pixel (X, Y) in warp k, from the flows.
inline void landPixel(const Inputs& in, int k, int X, int Y, bool largest, int& tx, int& ty,
                      uint8_t& priority) {
  const int n = int(in.a.size());
  const int r = in.r;
  int64_t nx = 0, ny = 0;
  int prio = 1;
  if (in.own) {
    prio = largest ? 0 : 1;
    for (int m = 0; m < n; ++m) {
      if (m == k) continue;
      float cx, cy;
      valueAt(in.pair(k, m), X, Y, cx, cy);
      const int qx = quantizeFlow(cx), qy = quantizeFlow(cy);
      nx += int64_t(in.a[m]) * qx;
      ny += int64_t(in.a[m]) * qy;
      if (largest) prio = std::max<int>(prio, motionPriority(qx, qy));
    }
  } else if (k == r) {
    prio = largest ? 0 : 1;
    for (int m = 0; m < n; ++m) {
      if (m == r) continue;
      float cx, cy;
      valueAt(in.fromRef[m], X, Y, cx, cy);
      const int qx = quantizeFlow(cx), qy = quantizeFlow(cy);
      nx += int64_t(in.a[m]) * qx;
      ny += int64_t(in.a[m]) * qy;
      if (largest) prio = std::max<int>(prio, motionPriority(qx, qy));
    }
  } else {
    float cx, cy;
    valueAt(in.toRef[k], X, Y, cx, cy);
    const int qx = quantizeFlow(cx), qy = quantizeFlow(cy);
    nx = int64_t(kAlphaOne - in.a[k]) * qx;
    ny = int64_t(kAlphaOne - in.a[k]) * qy;
    if (largest) prio = motionPriority(qx, qy);
    const float xr = float(X) + cx, yr = float(Y) + cy;
    for (int m = 0; m < n; ++m) {
      if (m == r || m == k) continue;
      float lxf, lyf;
      lookup(in.fromRef[m], xr, yr, lxf, lyf);
      const int lx = quantizeFlow(lxf), ly = quantizeFlow(lyf);
      nx += int64_t(in.a[m]) * lx;
      ny += int64_t(in.a[m]) * ly;
      if (largest) prio = std::max<int>(prio, motionPriority(clamp16(qx + lx), clamp16(qy + ly)));
    }
  }
  tx = X + landing(nx);
  ty = Y + landing(ny);
  priority = uint8_t(prio);
}

// Landings and priorities of pixels [X0, X1) of row Y in warp k (frame
// coordinates) into TX, TY, P (indexed from X0), and into `mine` the bounds
// of the pixels that move and of their landings inside the frame.
void landSpan(const Inputs& in, int k, int Y, int X0, int X1, bool largest, cv::Size size, int* TX, int* TY,
              uint8_t* P, Bounds& mine) {
  if (in.terms) {
    landRowCached(in, k, Y, X0, X1, largest, TX, TY, P);
  } else {
    for (int X = X0; X < X1; ++X) landPixel(in, k, X, Y, largest, TX[X - X0], TY[X - X0], P[X - X0]);
  }
  const int len = X1 - X0;
  int x = 0;
#if CV_SIMD128
  // The same bounds four pixels at a time: Bounds keeps x and y apart, so
  // the least and largest of the moving pixels and their landings are
  // what adding them one by one gives.
  {
    const cv::v_int32x4 lane(0, 1, 2, 3), vY = cv::v_setall_s32(Y), none = cv::v_setall_s32(-1);
    const cv::v_int32x4 w = cv::v_setall_s32(size.width), h = cv::v_setall_s32(size.height);
    const cv::v_int32x4 big = cv::v_setall_s32(INT32_MAX);
    cv::v_int32x4 lx = big, ly = big, hx = none, hy = none;
    for (; x + 4 <= len; x += 4) {
      const cv::v_int32x4 tx = cv::v_load(TX + x), ty = cv::v_load(TY + x);
      const cv::v_int32x4 vX = cv::v_setall_s32(X0 + x) + lane;
      const cv::v_int32x4 m = ((tx != vX) | (ty != vY)) & (tx > none) & (ty > none) & (tx < w) & (ty < h);
      if (!cv::v_check_any(m)) continue;
      lx = cv::v_min(lx, cv::v_select(m, cv::v_min(tx, vX), big));
      ly = cv::v_min(ly, cv::v_select(m, cv::v_min(ty, vY), big));
      hx = cv::v_max(hx, cv::v_select(m, cv::v_max(tx, vX), none));
      hy = cv::v_max(hy, cv::v_select(m, cv::v_max(ty, vY), none));
    }
    if (cv::v_reduce_max(hx) >= 0) {
      mine.add(cv::v_reduce_min(lx), cv::v_reduce_min(ly));
      mine.add(cv::v_reduce_max(hx), cv::v_reduce_max(hy));
    }
  }
#endif
  for (; x < len; ++x) {
    const int X = X0 + x, tx = TX[x], ty = TY[x];
    // Only moving pixels count: a still one lands on itself, inside R.
    if ((tx != X || ty != Y) && tx >= 0 && ty >= 0 && tx < size.width && ty < size.height) {
      mine.add(tx, ty);
      mine.add(X, Y);
    }
  }
}

// The forward warp of row y of region R (its pixels' landings TX, TY and
// priorities P, R.width of each, frame coordinates; src: the viseme image's
// row at R.x) into warp buffer W (R's size, BGR | priority << 24, 0 a
// hole): a landing outside R is dropped; the largest-motion rule keeps the
// farther-moving pixel, the later one on a tie (Figure 6's last write).
void scatterRow(const cv::Rect& R, const int* TX, const int* TY, const uint8_t* P, const uint8_t* src,
                uint32_t* W) {
  int x = 0;
#if CV_SIMD128
  // Sixteen pixels at a time, the destinations (-1 outside R) and the words
  // made in vector lanes, the writes in order: a pixel's write is kept where
  // its word is at least the destination's priority byte followed by
  // zeros, which is prio >= the destination's priority. Why: this scatter
  // was the largest item of the mouth thread (docs/morph.md).
  {
    const cv::v_int32x4 rx = cv::v_setall_s32(R.x), ry = cv::v_setall_s32(R.y);
    const cv::v_int32x4 rw = cv::v_setall_s32(R.width), rh = cv::v_setall_s32(R.height);
    const cv::v_int32x4 zero = cv::v_setzero_s32(), none = cv::v_setall_s32(-1);
    int dst[16];
    uint32_t word[16];
    for (; x + 16 <= R.width; x += 16) {
      for (int j = 0; j < 16; j += 4) {
        const cv::v_int32x4 lx = cv::v_load(TX + x + j) - rx, ly = cv::v_load(TY + x + j) - ry;
        const cv::v_int32x4 inside = (lx >= zero) & (ly >= zero) & (lx < rw) & (ly < rh);
        cv::v_store(dst + j, cv::v_select(inside, ly * rw + lx, none));
      }
      cv::v_uint8x16 b, g, r;
      cv::v_load_deinterleave(src + 3 * x, b, g, r);
      const cv::v_uint8x16 p = cv::v_load(P + x);
      cv::v_uint8x16 bg0, bg1, rp0, rp1;
      cv::v_zip(b, g, bg0, bg1);
      cv::v_zip(r, p, rp0, rp1);
      cv::v_uint16x8 w0, w1, w2, w3;
      cv::v_zip(cv::v_reinterpret_as_u16(bg0), cv::v_reinterpret_as_u16(rp0), w0, w1);
      cv::v_zip(cv::v_reinterpret_as_u16(bg1), cv::v_reinterpret_as_u16(rp1), w2, w3);
      cv::v_store(word, cv::v_reinterpret_as_u32(w0));
      cv::v_store(word + 4, cv::v_reinterpret_as_u32(w1));
      cv::v_store(word + 8, cv::v_reinterpret_as_u32(w2));
      cv::v_store(word + 12, cv::v_reinterpret_as_u32(w3));
      for (int j = 0; j < 16; ++j) {
        if (dst[j] < 0) continue;
        uint32_t& d = W[dst[j]];
        if (word[j] >= (d & 0xff000000u)) d = word[j];
      }
    }
  }
#endif
  for (; x < R.width; ++x) {
    const int lx = TX[x] - R.x, ly = TY[x] - R.y;
    if (lx < 0 || ly < 0 || lx >= R.width || ly >= R.height) continue;
    uint32_t& d = W[size_t(ly) * R.width + lx];
    const uint32_t prio = P[x];
    if (prio >= (d >> 24))
      d = uint32_t(src[3 * x]) | uint32_t(src[3 * x + 1]) << 8 | uint32_t(src[3 * x + 2]) << 16 | prio << 24;
  }
}

// Landings of every pixel of rect `src` in every warp, into ws (indexed by
// src). Pixels of `done` (inside src) were computed by the previous call, for
// the rect `done`: they are moved, not computed again (the region grows a few
// times per frame, and the landings are most of a frame's cost). `land` gets
// the bounds of the pixels that move and of their landings inside the frame.
void computeLandings(const Inputs& in, cv::Rect src, const cv::Rect& done, Workspace& ws, Bounds& land) {
  const int n = int(in.images->size());
  const size_t area = size_t(src.area());
  const cv::Size size = (*in.images)[0].size();
  const bool reuse = done.area() > 0 && (done & src) == done;
  if (in.terms) in.terms->cover(src);
  if (reuse) {
    ws.oldTx.swap(ws.tx);
    ws.oldTy.swap(ws.ty);
    ws.oldPrio.swap(ws.prio);
  }
  ws.tx.resize(area * n);
  ws.ty.resize(area * n);
  ws.prio.resize(area * n);
  const bool largest = in.options.collisions == CollisionRule::kLargestMotion;
  const size_t oldArea = reuse ? size_t(done.area()) : 0;
  // Tasks: each warp in row bands (the warps are independent; bands keep two
  // threads busy when n is odd). Each has its own bounds, joined after.
  constexpr int kBands = 4;
  const int bands = in.parallel ? std::min(kBands, src.height) : 1;
  std::array<Bounds, kMaxBlend * kBands> found;
  forEach(in.parallel, n * bands, [&](int task) {
    const int k = task / bands, band = task % bands;
    int* TX = ws.tx.data() + area * k;
    int* TY = ws.ty.data() + area * k;
    uint8_t* P = ws.prio.data() + area * k;
    Bounds& mine = found[size_t(task)];
    const int yBegin = src.height * band / bands, yEnd = src.height * (band + 1) / bands;
    // Pixels [x0, x1) of row y (region coordinates) computed afresh.
    auto computeSpan = [&](int y, int x0, int x1) {
      const size_t row = size_t(y) * src.width;
      landSpan(in, k, src.y + y, src.x + x0, src.x + x1, largest, size, TX + row + x0, TY + row + x0,
               P + row + x0, mine);
    };
    for (int y = yBegin; y < yEnd; ++y) {
      const int Y = src.y + y;
      if (!(reuse && Y >= done.y && Y < done.y + done.height)) {
        computeSpan(y, 0, src.width);
        continue;
      }
      // The previous rect's values; their bounds are already in `land`.
      const int d0 = done.x - src.x, d1 = d0 + done.width;
      computeSpan(y, 0, d0);
      const size_t i = size_t(y) * src.width + size_t(d0);
      const size_t j = oldArea * k + size_t(Y - done.y) * done.width;
      std::memcpy(TX + i, ws.oldTx.data() + j, size_t(done.width) * sizeof(int));
      std::memcpy(TY + i, ws.oldTy.data() + j, size_t(done.width) * sizeof(int));
      std::memcpy(P + i, ws.oldPrio.data() + j, size_t(done.width));
      computeSpan(y, d1, src.width);
    }
  });
  for (int t = 0; t < n * bands; ++t)
    if (!found[size_t(t)].empty()) {
      land.add(found[size_t(t)].x0, found[size_t(t)].y0);
      land.add(found[size_t(t)].x1, found[size_t(t)].y1);
    }
}

// The landings of every pixel of R in every warp, each row forward-warped
// (scatterRow()) as soon as it is made, into ws.warp; true when R holds
// every landing of its moving pixels with a pixel of margin, as render()'s
// region loop needs, which is then done: the same warps as computeLandings()
// over R and the scatter after it. Why: the landings were written out for
// the whole region (9 bytes a pixel and warp) and read back by the scatter;
// a row's stay in the cache. False: the caller grows R and starts again
// (ws.warp is then undefined).
void warpRowWithHidden(const cv::Rect& R, const int* TX, const int* TY, const uint8_t* P, const uint8_t* H,
                       const uint8_t* src, uint32_t* W, uint8_t* hid);
void startHidden(const Inputs& in, const cv::Rect& R, Workspace& ws);

// `occlusion`: with the occlusion layer's hidden bits (warpRowWithHidden).
bool landAndWarp(const Inputs& in, const cv::Rect& R, Workspace& ws, bool occlusion) {
  const int n = int(in.images->size());
  const size_t area = size_t(R.area());
  const cv::Size size = (*in.images)[0].size();
  const bool largest = in.options.collisions == CollisionRule::kLargestMotion;
  if (in.terms) in.terms->cover(R);
  ws.warp.assign(area * n, 0u);
  if (occlusion) startHidden(in, R, ws);
  // One row of landings per warp (each warp is one task).
  ws.tx.resize(size_t(R.width) * n);
  ws.ty.resize(size_t(R.width) * n);
  ws.prio.resize(size_t(R.width) * n);
  std::array<Bounds, kMaxBlend> found;
  forEach(in.parallel, n, [&](int k) {
    int* TX = ws.tx.data() + size_t(R.width) * k;
    int* TY = ws.ty.data() + size_t(R.width) * k;
    uint8_t* P = ws.prio.data() + size_t(R.width) * k;
    uint32_t* W = ws.warp.data() + area * k;
    for (int y = 0; y < R.height; ++y) {
      landSpan(in, k, R.y + y, R.x, R.x + R.width, largest, size, TX, TY, P, found[size_t(k)]);
      const uint8_t* src = (*in.images)[k].ptr<uint8_t>(R.y + y) + 3 * R.x;
      if (occlusion)
        warpRowWithHidden(R, TX, TY, P, ws.srcHidden.data() + area * k + size_t(y) * R.width, src, W,
                          ws.hid.data() + area * k);
      else
        scatterRow(R, TX, TY, P, src, W);
    }
  });
  Bounds land;
  for (const Bounds& f : found)
    if (!f.empty()) {
      land.add(f.x0, f.y0);
      land.add(f.x1, f.y1);
    }
  return (land.grown(1, size) | R) == R;
}

// Whether the 3x3 neighbourhood (border replicated in the region) holds
// another source class than the centre's.
bool mixesSources(const std::vector<uint8_t>& state, cv::Size rs, int x, int y) {
  const uint8_t mine = state[size_t(y) * rs.width + x] & kCoverMask;
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      const int yy = std::clamp(y + dy, 0, rs.height - 1), xx = std::clamp(x + dx, 0, rs.width - 1);
      if ((state[size_t(yy) * rs.width + xx] & kCoverMask) != mine) return true;
    }
  return false;
}

// The occlusion layer's source flags over R: bit m of warp k's pixel q is
// set where q is hidden in blended viseme m (HiddenMask).
void markHidden(const Inputs& in, const cv::Rect& R, Workspace& ws) {
  const int n = int(in.a.size());
  const size_t area = size_t(R.area());
  ws.srcHidden.assign(area * n, 0);
  for (int k = 0; k < n; ++k)
    for (int m = 0; m < n; ++m) {
      const HiddenMask* h = in.hidden[k][m];
      if (!h) continue;
      const cv::Rect both = h->rect & R;
      for (int Y = both.y; Y < both.y + both.height; ++Y) {
        const uint8_t* src = h->m.data() + size_t(Y - h->rect.y) * h->rect.width + size_t(both.x - h->rect.x);
        uint8_t* dst = ws.srcHidden.data() + area * k + size_t(Y - R.y) * R.width + size_t(both.x - R.x);
        const uint8_t bit = uint8_t(1 << m);
        int x = 0;
#if CV_SIMD128
        // Sixteen at a time: these ORs run over every mask's rect each frame.
        const cv::v_uint8x16 vbit = cv::v_setall_u8(bit);
        for (; x + 16 <= both.width; x += 16)
          cv::v_store(dst + x, cv::v_load(dst + x) | (cv::v_load(src + x) & vbit));
#endif
        for (; x < both.width; ++x) dst[x] |= uint8_t(src[x] & bit);
      }
    }
}

// One row of the forward warp of one viseme as render()'s plain scatter
// (the same collisions; rows in order make the whole warp), carrying each
// landed pixel's hidden bits into `hid`. TX, TY, P, H and src are the row's;
// W and hid the whole warp's. (A collision rule by the bits, a hidden pixel
// never replacing one that is not, was measured: it changed nothing,
// docs/morph.md.)
void warpRowWithHidden(const cv::Rect& R, const int* TX, const int* TY, const uint8_t* P, const uint8_t* H,
                       const uint8_t* src, uint32_t* W, uint8_t* hid) {
  for (int x = 0; x < R.width; ++x) {
    const int lx = TX[x] - R.x, ly = TY[x] - R.y;
    if (lx < 0 || ly < 0 || lx >= R.width || ly >= R.height) continue;
    const size_t j = size_t(ly) * R.width + lx;
    uint32_t& d = W[j];
    const uint32_t prio = P[x];
    if (prio >= (d >> 24)) {
      d = uint32_t(src[3 * x]) | uint32_t(src[3 * x + 1]) << 8 | uint32_t(src[3 * x + 2]) << 16 | prio << 24;
      hid[j] = H[x];
    }
  }
}

// The occlusion layer's per-render state over R: the source pixels' hidden
// bits (markHidden) and the landed pixels' (warpRowWithHidden fills them).
void startHidden(const Inputs& in, const cv::Rect& R, Workspace& ws) {
  markHidden(in, R, ws);
  ws.hid.assign(size_t(R.area()) * in.a.size(), 0);
}

// The occlusion layer's pixels after the fill: (share * fill + (255 -
// share) * covered mean) / 255, rounded.
void mixFill(Workspace& ws, size_t area) {
  for (size_t i = 0; i < area; ++i) {
    const int share = ws.fillShare[i];
    if (!share) continue;
    for (int c = 0; c < 3; ++c)
      ws.pre[3 * i + c] = uint8_t((ws.pre[3 * i + c] * share + ws.coveredMean[3 * i + c] * (255 - share) + 127) / 255);
  }
}

void render(const Inputs& in, Workspace& ws, cv::Mat& out, MultiMorphStages* stages) {
  const std::vector<cv::Mat>& images = *in.images;
  const int n = int(images.size());
  const cv::Size size = images[0].size();
  const cv::Rect frame(cv::Point(), size);
  const MedianScope scope = in.options.median;

  // The region: what moves or differs, grown until it holds every landing
  // of its own pixels. Pixels outside it are still in every flow they read
  // (a bilinear lookup within a pixel of a still pixel reads still values),
  // so they land on themselves in every warp and are image 0.
  cv::Rect R;
  bool warped = false;  // ws.warp holds R's warps (landAndWarp())
  if (!in.options.restrictToRegion || scope == MedianScope::kFullFrame) {
    R = frame;
    Bounds land;
    computeLandings(in, R, cv::Rect(), ws, land);
  } else {
    Bounds b;
    b.add(in.moving);
    R = b.grown(2, size);
    // Nearly always R already holds every landing: warp as the landings
    // are made, and only where it does not, grow R and start again.
    if (R.area() > 0) warped = landAndWarp(in, R, ws, in.occlusion && n >= 3);
    Bounds land;  // over every rect computed so far: the landings of R's moving pixels
    cv::Rect done;
    for (int pass = 0; R.area() > 0 && !warped; ++pass) {
      // Every landing needs a pixel of margin inside R (the median's neighbours, hole runs ending on a
      // covered pixel); pixels of R that do not move land on themselves.
      computeLandings(in, R, done, ws, land);
      done = R;
      const cv::Rect grown = land.grown(1, size) | R;
      if (grown == R) break;
      R = pass < 4 ? grown : frame;
    }
  }

  images[0].copyTo(out);
  if (stages) {
    stages->warps.assign(size_t(n), cv::Mat());
    stages->holes.assign(size_t(n), cv::Mat());
    for (int k = 0; k < n; ++k) {
      images[k].copyTo(stages->warps[k]);
      stages->holes[k] = cv::Mat::zeros(size, CV_8U);
    }
    images[0].copyTo(stages->blended);
    stages->holesAll = cv::Mat::zeros(size, CV_8U);
    stages->medianed = cv::Mat::zeros(size, CV_8U);
    stages->layered = cv::Mat::zeros(size, CV_8U);
  }
  if (R.area() == 0) return;

  // Forward warps, sources in scan order; the largest-motion rule keeps the
  // farther-moving pixel, the later one on a tie (Figure 6's last write).
  // Each warp has its own buffer: one task each.
  const size_t area = size_t(R.area());
  const bool occlusion = in.occlusion && n >= 3;
  if (occlusion) {
    ws.fillShare.assign(area, 0);
    ws.coveredMean.resize(area * 3);
  }
  if (!warped) {
    ws.warp.assign(area * n, 0u);
    if (occlusion) startHidden(in, R, ws);
    forEach(in.parallel, n, [&](int k) {
      for (int y = 0; y < R.height; ++y) {
        const size_t row = area * k + size_t(y) * R.width;
        const uint8_t* src = images[k].ptr<uint8_t>(R.y + y) + 3 * R.x;
        if (occlusion)
          warpRowWithHidden(R, ws.tx.data() + row, ws.ty.data() + row, ws.prio.data() + row,
                            ws.srcHidden.data() + row, src, ws.warp.data() + area * k, ws.hid.data() + area * k);
        else
          scatterRow(R, ws.tx.data() + row, ws.ty.data() + row, ws.prio.data() + row, src,
                     ws.warp.data() + area * k);
      }
    });
  }

  // Blend: the covering warps with their weights renormalised. Rows are
  // independent: bands of rows, one task each.
  ws.pre.resize(area * 3);
  ws.state.resize(area);
  const uint8_t all = uint8_t((1 << n) - 1);
  ws.rowCovered.assign(size_t(R.height), 0);
  std::vector<uint8_t>& rowCovered = ws.rowCovered;
  constexpr int kBlendBands = 8;
  const int blendBands = in.parallel ? std::min(kBlendBands, R.height) : 1;
  ws.bandMarks.assign(size_t(blendBands), 0);
  // The divisor of the renormalised mean per coverage mask (the sum of the
  // covering warps' weights), and whether it is all of them (a shift).
  int64_t maskWeight[1 << kMaxBlend] = {};
  for (int s = 1; s <= all; ++s)
    for (int k = 0; k < n; ++k)
      if (s & (1 << k)) maskWeight[s] += in.a[k];
  // The division by a mask's weight d (1..2^15) as a multiply and shift:
  // with m = floor(2^40 / d) + 1, (v m) >> 40 is floor(v / d) for every v
  // below 2^24 (the sums with their rounding half are below 2^23 + 2^14):
  // v m / 2^40 exceeds v / d by less than v / 2^40 < 2^-16, while v / d
  // lies at least 1/d >= 2^-15 below the next integer. Why: three 32-bit
  // divisions per partly covered pixel were most of their cost.
  constexpr int kReciprocalBits = 40;
  uint64_t maskReciprocal[1 << kMaxBlend] = {};
  for (int s = 1; s <= all; ++s)
    if (maskWeight[s] > 0) maskReciprocal[s] = (uint64_t(1) << kReciprocalBits) / uint64_t(maskWeight[s]) + 1;
  // (diff * min(a_k, a_l)) >> 15 > disagreement <=> diff >= the pair's
  // threshold: the least diff with diff * min >= (disagreement + 1) << 15
  // (weights are > 0; 256 where no channel difference reaches it).
  int pairThreshold[kMaxBlend][kMaxBlend] = {};
  for (int k = 0; k < n; ++k)
    for (int l = k + 1; l < n; ++l) {
      const int64_t lesser = std::max(1, std::min(in.a[k], in.a[l]));
      const int64_t need = (int64_t(std::max(in.options.disagreement, -1)) + 1) << kAlphaBits;
      pairThreshold[k][l] = int(std::min<int64_t>(256, (need + lesser - 1) / lesser));
    }
#if CV_SIMD128
  // Four pixels at a time; where every warp covers a pixel (most of the
  // region) the renormalised mean is the shift by 2^15 and the pixel is not
  // partly covered, so only the sums and the pairs' disagreement remain: the
  // same integers as pixel() below, which does the other pixels.
  // The weights of warps (2p, 2p + 1) side by side in int16 lanes, for
  // v_dotprod (pmaddwd): with n >= 2 every weight is below 2^15 (they are
  // > 0 and sum to 2^15), a channel below 2^8, so each pair's sum is exact in
  // int32 and the total (< 2^23) is the same integer as the per-pixel sums.
  // Why by hand: 32-bit multiplies are emulated on SSE2 (two pmuludq and
  // shuffles each), and these sums were the vector blend's largest cost.
  cv::v_int16x8 wpair[kMaxBlend / 2];
  cv::v_int32x4 vth[kMaxBlend][kMaxBlend];
  for (int p = 0; 2 * p < n; ++p) {
    const short wk = short(n >= 2 ? in.a[2 * p] : 0), wl = short(2 * p + 1 < n ? in.a[2 * p + 1] : 0);
    wpair[p] = cv::v_int16x8(wk, wl, wk, wl, wk, wl, wk, wl);
  }
  for (int k = 0; k < n; ++k)
    for (int l = k + 1; l < n; ++l) vth[k][l] = cv::v_setall_s32(pairThreshold[k][l]);
#endif
  // The warps m that leave a hole at pixel i (cover mask s) while every
  // covering warp's pixel there is hidden in m: the occlusion layer's case.
  auto hidersAt = [&](size_t i, uint8_t s) {
    uint8_t common = all;
    for (int k = 0; k < n; ++k)
      if (s & (1 << k)) common &= ws.hid[area * k + i];
    return uint8_t(common & ~s & all);
  };
  forEach(in.parallel, blendBands, [&](int band) {
    bool marks = false;
    auto pixel = [&](int x, int y) {
      const size_t i = size_t(y) * R.width + x;
      uint32_t v[kMaxBlend];
      uint8_t s = 0;
      for (int k = 0; k < n; ++k) {
        v[k] = ws.warp[area * k + i];
        if (v[k] >> 24) s |= uint8_t(1 << k);
      }
      if (occlusion && s && s != all) {
        // The occlusion layer: warps m leave a hole here and every covering
        // warp's pixel is hidden in m (bit m set in all of them). m shows
        // surface here that the others hide (the lip out from under the
        // teeth as f opens: their pixels are the cavity behind it), so m's
        // weight goes to the row's fill (m's surface around the hole)
        // instead of to the others: here the covering warps' mean, mixed
        // with the fill after it is made. Why not more (a pixel hidden in m
        // left out wherever another warp lands, or a hole wherever it is
        // hidden): both measured worse (docs/morph.md, "The occlusion layer").
        const uint8_t hiders = hidersAt(i, s);
        if (hiders) {
          int64_t covered = maskWeight[s], hider = 0;
          for (int m = 0; m < n; ++m)
            if (hiders & (1 << m)) hider += in.a[m];
          uint32_t c0 = 0, c1 = 0, c2 = 0;
          for (int k = 0; k < n; ++k)
            if (s & (1 << k)) {
              c0 += uint32_t(in.a[k]) * (v[k] & 255);
              c1 += uint32_t(in.a[k]) * ((v[k] >> 8) & 255);
              c2 += uint32_t(in.a[k]) * ((v[k] >> 16) & 255);
            }
          const uint32_t d = uint32_t(covered), h = uint32_t(covered / 2);
          ws.coveredMean[3 * i] = uint8_t((c0 + h) / d);
          ws.coveredMean[3 * i + 1] = uint8_t((c1 + h) / d);
          ws.coveredMean[3 * i + 2] = uint8_t((c2 + h) / d);
          ws.fillShare[i] =
              uint8_t(std::max<int64_t>(1, (hider * 255 + (covered + hider) / 2) / (covered + hider)));
          s = 0;  // a hole here: the scanline fill, then the mix (and the median of a filled hole)
        }
      }
      const int64_t A = maskWeight[s];
      uint8_t* o = ws.pre.data() + 3 * i;
      if (s) {
        // A hole's word is 0 for n >= 2 (a covering pixel has priority >= 1);
        // the one-viseme render keeps priority 0, so holes are masked.
        uint32_t sum0 = 0, sum1 = 0, sum2 = 0;
        for (int k = 0; k < n; ++k) {
          const uint32_t c = (s & (1 << k)) ? v[k] : 0u, wk = uint32_t(in.a[k]);
          sum0 += wk * (c & 255);
          sum1 += wk * ((c >> 8) & 255);
          sum2 += wk * ((c >> 16) & 255);
        }
        // Below 256 * 2^15: a 32-bit division gives the same quotient.
        if (A == kAlphaOne) {
          o[0] = uint8_t((sum0 + uint32_t(kAlphaOne / 2)) >> kAlphaBits);
          o[1] = uint8_t((sum1 + uint32_t(kAlphaOne / 2)) >> kAlphaBits);
          o[2] = uint8_t((sum2 + uint32_t(kAlphaOne / 2)) >> kAlphaBits);
        } else {
          const uint32_t h = uint32_t(A / 2);
          const uint64_t m = maskReciprocal[s];
          o[0] = uint8_t((uint64_t(sum0 + h) * m) >> kReciprocalBits);
          o[1] = uint8_t((uint64_t(sum1 + h) * m) >> kReciprocalBits);
          o[2] = uint8_t((uint64_t(sum2 + h) * m) >> kReciprocalBits);
        }
        if (scope == MedianScope::kNoise) {
          // Two warps disagreeing, weighted by the lesser weight (the 2-way
          // rule min(alpha, 1-alpha) * |W0 - W1|), for every pair: the
          // largest channel difference at least the pair's threshold.
          for (int k = 0; k < n && !(s & kMedianBit); ++k) {
            if (!(s & (1 << k))) continue;
            for (int l = k + 1; l < n; ++l) {
              if (!(s & (1 << l))) continue;
              const uint32_t x = v[k], y = v[l];
              int diff = std::abs(int(x & 255) - int(y & 255));
              diff = std::max(diff, std::abs(int((x >> 8) & 255) - int((y >> 8) & 255)));
              diff = std::max(diff, std::abs(int((x >> 16) & 255) - int((y >> 16) & 255)));
              if (diff >= pairThreshold[k][l]) {
                s |= kMedianBit;
                break;
              }
            }
          }
          // Not every warp here: differs from blended neighbours by the
          // missing weight (every blended viseme has weight > 0) times the
          // warps' difference. With two visemes always (the 2-way morph's
          // rule, its bytes); with more only where the missing weight could
          // show, missing * 255 > disagreement: a light viseme's warp is
          // full of small holes, and smoothing all of them cost 5 dB on
          // blends with one viseme at 0.9 or more (docs/morph.md).
          if ((s & kCoverMask) != all &&
              (n == 2 || ((int64_t(255) * (kAlphaOne - A)) >> kAlphaBits) > in.options.disagreement))
            s |= kSingleBit;
        }
        rowCovered[size_t(y)] = 1;
      } else {
        o[0] = o[1] = o[2] = 0;
        if (scope == MedianScope::kNoise) s |= kMedianBit;  // a filled hole
      }
      if (scope == MedianScope::kFullFrame) s |= kMedianBit;
      ws.state[i] = s;
      marks |= (s & (kMedianBit | kSingleBit)) != 0;
    };
    for (int y = R.height * band / blendBands; y < R.height * (band + 1) / blendBands; ++y) {
      int x = 0;
#if CV_SIMD128
      if (n >= 2) {
        const cv::v_uint32x4 zero = cv::v_setzero_u32(), m255 = cv::v_setall_u32(255);
        const cv::v_uint32x4 half = cv::v_setall_u32(uint32_t(kAlphaOne / 2));
        for (; x + 4 <= R.width; x += 4) {
          const size_t i = size_t(y) * R.width + x;
          cv::v_uint32x4 raw[kMaxBlend], cov[kMaxBlend];
          cv::v_uint32x4 holes = zero, covers = zero, coverBits = zero;
          for (int k = 0; k < n; ++k) {
            raw[k] = cv::v_load(ws.warp.data() + area * k + i);
            cov[k] = ~(cv::v_shr<24>(raw[k]) == zero);
            holes |= ~cov[k];
            covers |= cov[k];
            coverBits |= cov[k] & cv::v_setall_u32(1u << k);
          }
          // No warp covers any of the four: the per-pixel rule (a fill).
          if (!cv::v_check_any(cv::v_reinterpret_as_s32(covers))) {
            for (int j = 0; j < 4; ++j) pixel(x + j, y);
            continue;
          }
          // Per channel, warps 2p and 2p + 1 as (c_2p, c_2p+1) int16 pairs:
          // one multiply-add gives w_2p c_2p + w_2p+1 c_2p+1 per pixel.
          cv::v_int32x4 sum[3] = {cv::v_setzero_s32(), cv::v_setzero_s32(), cv::v_setzero_s32()};
          for (int p = 0; 2 * p < n; ++p) {
            const int k = 2 * p, l = 2 * p + 1;
            for (int c = 0; c < 3; ++c) {
              cv::v_uint32x4 both = (raw[k] >> (8 * c)) & m255;
              if (l < n) both |= cv::v_shl<16>((raw[l] >> (8 * c)) & m255);
              sum[c] += cv::v_dotprod(cv::v_reinterpret_as_s16(both), wpair[p]);
            }
          }
          const cv::v_int32x4 halfS = cv::v_reinterpret_as_s32(half);
          const cv::v_uint32x4 s0 = cv::v_reinterpret_as_u32(cv::v_shr<kAlphaBits>(sum[0] + halfS));
          const cv::v_uint32x4 s1 = cv::v_reinterpret_as_u32(cv::v_shr<kAlphaBits>(sum[1] + halfS));
          const cv::v_uint32x4 s2 = cv::v_reinterpret_as_u32(cv::v_shr<kAlphaBits>(sum[2] + halfS));
          cv::v_uint32x4 median = zero;
          if (scope == MedianScope::kNoise)
            for (int k = 0; k < n; ++k)
              for (int l = k + 1; l < n; ++l) {
                // The largest channel difference: bytewise |a - b| (the
                // priority byte too), then the max of bytes 0-2 into byte 0.
                const cv::v_uint8x16 d8 =
                    cv::v_absdiff(cv::v_reinterpret_as_u8(raw[k]), cv::v_reinterpret_as_u8(raw[l]));
                const cv::v_uint32x4 d = cv::v_reinterpret_as_u32(d8);
                const cv::v_uint8x16 m8 = cv::v_max(d8, cv::v_max(cv::v_reinterpret_as_u8(cv::v_shr<8>(d)),
                                                                  cv::v_reinterpret_as_u8(cv::v_shr<16>(d))));
                const cv::v_int32x4 largest = cv::v_reinterpret_as_s32(cv::v_reinterpret_as_u32(m8) & m255);
                // Only pairs that both cover the pixel (a hole's word is 0).
                median |= cv::v_reinterpret_as_u32(largest >= vth[k][l]) & cov[k] & cov[l];
              }
          uint32_t B[4], G[4], Rr[4], M[4], H[4], S[4];
          int32_t SUM[3][4];
          cv::v_store(B, s0);
          cv::v_store(G, s1);
          cv::v_store(Rr, s2);
          cv::v_store(M, median);
          cv::v_store(H, holes);
          uint8_t* o = ws.pre.data() + 3 * i;
          if (cv::v_check_any(cv::v_reinterpret_as_s32(holes))) {
            cv::v_store(S, coverBits);
            for (int c = 0; c < 3; ++c) cv::v_store(SUM[c], sum[c]);
          }
          for (int j = 0; j < 4; ++j) {
            // A pixel some warp does not cover: pixel()'s rule from the same
            // sums (a hole's word is 0, so they hold the covering warps
            // only): the mean renormalised over its mask, the pairs that
            // both cover it, the missing weight's mark.
            if (H[j]) {
              const uint8_t cs = uint8_t(S[j]);
              if (cs == 0 || (occlusion && hidersAt(i + j, cs))) {
                pixel(x + j, y);  // a fill, or the occlusion layer's rule
                continue;
              }
              const int64_t A = maskWeight[cs];
              const uint32_t h = uint32_t(A / 2);
              const uint64_t m = maskReciprocal[cs];
              for (int c = 0; c < 3; ++c)
                o[3 * j + c] = uint8_t((uint64_t(uint32_t(SUM[c][j]) + h) * m) >> kReciprocalBits);
              uint8_t st = uint8_t(cs | (M[j] ? kMedianBit : 0));
              if (scope == MedianScope::kNoise &&
                  (n == 2 || ((int64_t(255) * (kAlphaOne - A)) >> kAlphaBits) > in.options.disagreement))
                st |= kSingleBit;
              if (scope == MedianScope::kFullFrame) st |= kMedianBit;
              rowCovered[size_t(y)] = 1;
              ws.state[i + j] = st;
              marks |= (st & (kMedianBit | kSingleBit)) != 0;
              continue;
            }
            rowCovered[size_t(y)] = 1;
            o[3 * j] = uint8_t(B[j]);
            o[3 * j + 1] = uint8_t(G[j]);
            o[3 * j + 2] = uint8_t(Rr[j]);
            const uint8_t st = uint8_t(all | ((M[j] || scope == MedianScope::kFullFrame) ? kMedianBit : 0));
            ws.state[i + j] = st;
            marks |= (st & kMedianBit) != 0;
          }
        }
      }
#endif
      for (; x < R.width; ++x) pixel(x, y);
    }
    ws.bandMarks[size_t(band)] = marks;
  });
  bool anyMarks = false;
  for (uint8_t m : ws.bandMarks) anyMarks |= m != 0;
  if (stages) {
    for (int y = 0; y < R.height; ++y)
      for (int x = 0; x < R.width; ++x) {
        const size_t i = size_t(y) * R.width + x;
        for (int k = 0; k < n; ++k) {
          const uint32_t v = ws.warp[area * k + i];
          stages->warps[k].at<cv::Vec3b>(R.y + y, R.x + x) =
              (v >> 24) ? cv::Vec3b(uint8_t(v), uint8_t(v >> 8), uint8_t(v >> 16)) : cv::Vec3b(0, 0, 0);
          stages->holes[k].at<uint8_t>(R.y + y, R.x + x) = (v >> 24) ? 0 : 255;
        }
        const bool covered = ws.state[i] & kCoverMask;
        stages->blended.at<cv::Vec3b>(R.y + y, R.x + x) =
            covered ? cv::Vec3b(ws.pre[3 * i], ws.pre[3 * i + 1], ws.pre[3 * i + 2]) : cv::Vec3b(0, 0, 0);
        stages->holesAll.at<uint8_t>(R.y + y, R.x + x) = covered ? 0 : 255;
        if (occlusion && ws.fillShare[i]) stages->layered.at<uint8_t>(R.y + y, R.x + x) = 255;
      }
  }

  // Scanline filling, as the 2-way morph (pair_morph.cc fillHoleRow): rows
  // some warp covers are filled from their own pixels (in bands, one task
  // each); then, in order, each row no warp covers copies the row above it.
  forEach(in.parallel, blendBands, [&](int band) {
    for (int y = R.height * band / blendBands; y < R.height * (band + 1) / blendBands; ++y) {
      if (!rowCovered[size_t(y)]) continue;
      uint8_t* row = ws.pre.data() + size_t(y) * R.width * 3;
      const uint8_t* st = ws.state.data() + size_t(y) * R.width;
      int x = 0;
      while (x < R.width) {
        if (st[x] & kCoverMask) {
          ++x;
          continue;
        }
        const int start = x;
        while (x < R.width && !(st[x] & kCoverMask)) ++x;
        const int left = start - 1, right = x;
        for (int c = 0; c < 3; ++c) {
          if (left >= 0 && right < R.width) {
            for (int k = start; k < right; ++k)
              row[3 * k + c] = interpolate(row[3 * left + c], row[3 * right + c], k - left, right - left);
          } else {
            const uint8_t v = left >= 0 ? row[3 * left + c] : row[3 * right + c];
            for (int k = start; k < right; ++k) row[3 * k + c] = v;
          }
        }
      }
    }
  });
  for (int y = 0; y < R.height; ++y) {
    if (rowCovered[size_t(y)]) continue;
    uint8_t* row = ws.pre.data() + size_t(y) * R.width * 3;
    const uint8_t* above = y > 0 ? row - size_t(R.width) * 3 : images[0].ptr<uint8_t>(R.y) + size_t(R.x) * 3;
    std::memcpy(row, above, size_t(R.width) * 3);
  }

  if (occlusion) mixFill(ws, area);
  const cv::Mat pre(R.height, R.width, CV_8UC3, ws.pre.data());
  cv::Mat roi = out(R);
  pre.copyTo(roi);
  if (!anyMarks) return;
  ws.med.resize(area * 3);
  cv::Mat med(R.height, R.width, CV_8UC3, ws.med.data());
  cv::medianBlur(pre, med, 3);
  forEach(in.parallel, blendBands, [&](int band) {
    for (int y = R.height * band / blendBands; y < R.height * (band + 1) / blendBands; ++y)
      for (int x = 0; x < R.width; ++x) {
        const uint8_t s = ws.state[size_t(y) * R.width + x];
        if (!(s & (kMedianBit | kSingleBit))) continue;
        if (!(s & kMedianBit) && !mixesSources(ws.state, R.size(), x, y)) continue;
        roi.at<cv::Vec3b>(y, x) = med.at<cv::Vec3b>(y, x);
        if (stages) stages->medianed.at<uint8_t>(R.y + y, R.x + x) = 255;
      }
  });
}

void checkImages(const std::vector<cv::Mat>& images) {
  if (images.empty() || images.size() > size_t(kMaxBlend))
    throw Error("The multi-way morph blends 1 to " + std::to_string(kMaxBlend) + " images.",
                std::to_string(images.size()) + " images given");
  for (size_t k = 0; k < images.size(); ++k)
    if (images[k].type() != CV_8UC3 || images[k].size() != images[0].size() || images[k].empty())
      throw Error("The images of a multi-way morph must be CV_8UC3 of one size.",
                  "image " + std::to_string(k) + " (" + describeMat(images[k]) + ")");
}

// Each weight above zero, the sum exactly one (in 1/32768).
void checkQuantizedWeights(const std::vector<int>& quantized) {
  int64_t sum = 0;
  for (size_t k = 0; k < quantized.size(); ++k) {
    if (quantized[k] <= 0)
      throw Error("Each blended image needs a weight above zero; leave out the others.",
                  "image " + std::to_string(k));
    sum += quantized[k];
  }
  if (sum != kAlphaOne) throw Error("The quantized weights must sum to 32768 (use quantizeWeights()).");
}

void checkOcclusion(double px) {
  if (!(px >= 0 && px <= 1000))
    throw Error("The multi-way morph's occlusion threshold must be in [0, 1000] px (0: off).",
                "occlusion " + std::to_string(px) + " px");
}

void checkFloor(double floor) {
  if (!(floor >= 0 && floor <= kMaxWeightFloor))
    throw Error("The multi-way morph's weight floor must be in [0, " + std::to_string(kMaxWeightFloor) + "].",
                "weight floor " + std::to_string(floor));
}

// floorWeights() on merged entries (distinct visemes, weights finite and
// >= 0), in place.
void applyFloor(std::vector<int>& ids, std::vector<double>& w, double floor) {
  const auto heavy = std::count_if(w.begin(), w.end(), [](double x) { return x > 0; });
  if (floor <= 0 || heavy < 3) return;
  double sum = 0;
  for (double& x : w) {
    x *= std::clamp((x - floor) / floor, 0.0, 1.0);
    sum += x;
  }
  std::vector<int> keptIds;
  std::vector<double> kept;
  for (size_t k = 0; k < w.size(); ++k)
    if (w[k] > 0) {
      keptIds.push_back(ids[k]);
      kept.push_back(w[k] / sum);
    }
  ids.swap(keptIds);
  w.swap(kept);
}

// A blend's entry added to (ids, w): a viseme given twice is one entry with
// the weights summed, in the caller's order of first appearance.
void addMerged(std::vector<int>& ids, std::vector<double>& w, const VisemeWeight& vw) {
  const auto it = std::find(ids.begin(), ids.end(), vw.viseme);
  if (it == ids.end()) {
    ids.push_back(vw.viseme);
    w.push_back(vw.weight);
  } else {
    w[size_t(it - ids.begin())] += vw.weight;
  }
}

}  // namespace

std::vector<VisemeWeight> floorWeights(const std::vector<VisemeWeight>& blend, double floor) {
  checkFloor(floor);
  std::vector<int> ids;
  std::vector<double> w;
  for (size_t e = 0; e < blend.size(); ++e) {
    const VisemeWeight& vw = blend[e];
    if (!std::isfinite(vw.weight) || vw.weight < 0)
      throw Error("Blend weights must be finite and not negative.",
                  "blend entry " + std::to_string(e) + " (viseme " + std::to_string(vw.viseme) + ", weight " +
                      std::to_string(vw.weight) + ")");
    addMerged(ids, w, vw);
  }
  applyFloor(ids, w, floor);
  std::vector<VisemeWeight> out;
  for (size_t k = 0; k < ids.size(); ++k) out.push_back({ids[k], w[k]});
  return out;
}

std::vector<int> quantizeWeights(const std::vector<double>& weights) {
  std::vector<int> q(weights.size(), 0);
  if (weights.empty()) return q;
  int rest = kAlphaOne;
  for (size_t k = 1; k < weights.size(); ++k) {
    q[k] = quantizeAlpha(weights[k]);
    rest -= q[k];
  }
  q[0] = rest;
  if (q[0] < 0) {
    const size_t big = size_t(std::max_element(q.begin() + 1, q.end()) - q.begin());
    q[big] += q[0];
    q[0] = 0;
  }
  return q;
}

void multiMorph(const std::vector<cv::Mat>& images, const std::vector<int>& quantized, int r,
                const std::vector<cv::Mat>& toRef, const std::vector<cv::Mat>& fromRef,
                const MorphOptions& options, cv::Mat& out, MultiMorphStages* stages) {
  checkImages(images);
  const int n = int(images.size());
  if (quantized.size() != images.size() || toRef.size() != images.size() || fromRef.size() != images.size())
    throw Error("The multi-way morph needs one weight and one flow each way per image.");
  if (r < 0 || r >= n)
    throw Error("The reference of a multi-way morph must be one of its images.", "r = " + std::to_string(r));
  checkQuantizedWeights(quantized);
  Inputs in;
  in.images = &images;
  in.a = quantized;
  in.r = r;
  in.options = options;
  in.toRef.assign(size_t(n), FlowView());
  in.fromRef.assign(size_t(n), FlowView());
  Bounds b;
  for (int k = 0; k < n; ++k) {
    if (k > 0) b.add(differingBounds(images[0], images[k]));
    if (k == r) continue;
    for (const cv::Mat* f : {&toRef[k], &fromRef[k]})
      if (f->type() != CV_32FC2 || f->size() != images[0].size())
        throw Error("The flows of a multi-way morph must be CV_32FC2 at the images' size.",
                    "flow of image " + std::to_string(k) + " (" + describeMat(*f) + ")");
    b.add(movingBounds(toRef[k], "flow " + std::to_string(k) + " -> reference"));
    b.add(movingBounds(fromRef[k], "flow reference -> " + std::to_string(k)));
    in.toRef[k] = wholeView(toRef[k]);
    in.fromRef[k] = wholeView(fromRef[k]);
  }
  in.moving = b.empty() ? cv::Rect() : cv::Rect(cv::Point(b.x0, b.y0), cv::Point(b.x1 + 1, b.y1 + 1));
  Workspace ws;
  render(in, ws, out, stages);
}

void multiMorphOwnFlows(const std::vector<cv::Mat>& images, const std::vector<int>& quantized,
                        const std::vector<cv::Mat>& flows, const MorphOptions& options, cv::Mat& out,
                        MultiMorphStages* stages, double occlusionPx) {
  checkImages(images);
  checkOcclusion(occlusionPx);
  const int n = int(images.size());
  if (quantized.size() != images.size() || flows.size() != size_t(n) * n)
    throw Error("The multi-way morph with own flows needs one weight per image and n * n flows.",
                std::to_string(images.size()) + " images, " + std::to_string(quantized.size()) +
                    " weights, " + std::to_string(flows.size()) + " flows");
  checkQuantizedWeights(quantized);
  Inputs in;
  in.images = &images;
  in.a = quantized;
  in.options = options;
  in.own = true;
  in.pairs.assign(size_t(n) * n, FlowView());
  Bounds b;
  for (int k = 0; k < n; ++k) {
    if (k > 0) b.add(differingBounds(images[0], images[k]));
    for (int m = 0; m < n; ++m) {
      if (m == k) continue;
      const cv::Mat& f = flows[size_t(k) * n + m];
      if (f.type() != CV_32FC2 || f.size() != images[0].size())
        throw Error("The flows of a multi-way morph must be CV_32FC2 at the images' size.",
                    "flow " + std::to_string(k) + " -> " + std::to_string(m) + " (" + describeMat(f) + ")");
      b.add(movingBounds(f, "flow " + std::to_string(k) + " -> " + std::to_string(m)));
      in.pairs[size_t(k) * n + m] = wholeView(f);
    }
  }
  in.moving = b.empty() ? cv::Rect() : cv::Rect(cv::Point(b.x0, b.y0), cv::Point(b.x1 + 1, b.y1 + 1));
  std::vector<HiddenMask> hidden;
  if (occlusionPx > 0 && n >= 3) {
    hidden.resize(size_t(n) * n);
    for (int k = 0; k < n; ++k)
      for (int m = 0; m < n; ++m) {
        if (m == k) continue;
        hiddenMask(in.pair(k, m), in.pair(m, k), float(occlusionPx), hidden[size_t(k) * n + m]);
        in.hidden[k][m] = &hidden[size_t(k) * n + m];
      }
    in.occlusion = true;
  }
  Workspace ws;
  render(in, ws, out, stages);
}

// ---------------------------------------------------------------------------

namespace {
// A 4-way blend reads 6 flows and 6 composed terms; consecutive frames of a
// coarticulated sentence share most of them, and a long text comes back to
// the same ones: in the bench's 13 s sentence (367 frames of 4 visemes) 200
// distinct flows and about 1000 distinct (k, r, m) triples. Flows are kept
// as the crop around their non-zero values (about 26 000 px, 200 kB, of the
// default model's 184 320: the mouth), so all 240 of the default model fit
// in the budget below (24 whole flows took 35 MB before); a decode (1.5 MB
// written and scanned) costs about what a steady frame does. A composed term
// is about 150 kB over this model's mouth region; the budget holds about 330.
constexpr size_t kFlowBytes = size_t(48) << 20;
constexpr size_t kComposedBytes = size_t(48) << 20;
// A render holds pointers to the 6 flows and 6 terms it uses: never fewer.
constexpr size_t kMinCached = 2 * (kMaxBlend - 1) * (kMaxBlend - 2);
// Rows per task when terms are computed over cv::parallel_for_.
constexpr int kTermRows = 32;

// Rows [y0, y1) of rect of a flow's terms (cover() sizes them). Outside
// the flow's crop the flow is exactly zero (terms 0, the priority of no
// motion); inside, four pixels at a time with OpenCV's universal intrinsics:
// why by hand: every flow's terms are made once per stream over the whole
// region of the sets it is blended in, about 6% of the multi-way morph's
// samples in the bench's 26 s of speech. The same operations as
// quantizeFlow() and motionPriority() (clamp, round to nearest even as
// cvRound, IEEE single precision products, sum and sqrt, truncation), so the
// same integers (MultiMorph.CachedTermsGiveTheDirectMorphsBytes holds them to
// landPixel()'s per-pixel quantization).
void flowTermRows(const FlowView& flow, FlowTerms& t, int y0, int y1) {
  const cv::Rect& rect = t.rect;
  const uint8_t still = motionPriority(0, 0);
  // rect's columns inside the crop: [c0, c1).
  const int c0 = std::clamp(flow.held.x - rect.x, 0, rect.width);
  const int c1 = std::clamp(flow.held.x + flow.held.width - rect.x, c0, rect.width);
  for (int y = y0; y < y1; ++y) {
    int16_t* q = t.q.data() + size_t(y) * rect.width * 2;
    uint8_t* p = t.prio.data() + size_t(y) * rect.width;
    const int Y = rect.y + y;
    const bool inside = Y >= flow.held.y && Y < flow.held.y + flow.held.height;
    const int a = inside ? c0 : rect.width, b = inside ? c1 : rect.width;
    std::memset(q, 0, size_t(a) * 2 * sizeof(int16_t));
    std::memset(p, still, size_t(a));
    std::memset(q + 2 * size_t(b), 0, size_t(rect.width - b) * 2 * sizeof(int16_t));
    std::memset(p + b, still, size_t(rect.width - b));
    int x = a;
#if CV_SIMD128
    const cv::v_float32x4 scale = cv::v_setall_f32(float(1 << kFlowFracBits));
    const cv::v_float32x4 lo = cv::v_setall_f32(-float(kFlowMax)), hi = cv::v_setall_f32(float(kFlowMax));
    const cv::v_float32x4 toPriority = cv::v_setall_f32(4.0f / float(1 << kFlowFracBits));
    const cv::v_int32x4 most = cv::v_setall_s32(254), one = cv::v_setall_s32(1);
    for (; x + 4 <= b; x += 4) {
      cv::v_float32x4 dx, dy;
      cv::v_load_deinterleave(flow.at(rect.x + x, Y), dx, dy);
      const cv::v_int32x4 qx = cv::v_round(cv::v_min(cv::v_max(dx * scale, lo), hi));
      const cv::v_int32x4 qy = cv::v_round(cv::v_min(cv::v_max(dy * scale, lo), hi));
      cv::v_int32x4 z0, z1;
      cv::v_zip(qx, qy, z0, z1);
      cv::v_store(q + 2 * x, cv::v_pack(z0, z1));
      const cv::v_float32x4 fx = cv::v_cvt_f32(qx), fy = cv::v_cvt_f32(qy);
      const cv::v_int32x4 pr = cv::v_min(cv::v_trunc(cv::v_sqrt(fx * fx + fy * fy) * toPriority), most) + one;
      int PR[4];
      cv::v_store(PR, pr);
      for (int j = 0; j < 4; ++j) p[x + j] = uint8_t(PR[j]);
    }
#endif
    for (; x < b; ++x) {
      const float* f = flow.at(rect.x + x, Y);
      q[2 * x] = quantizeFlow(f[0]);
      q[2 * x + 1] = quantizeFlow(f[1]);
      p[x] = motionPriority(q[2 * x], q[2 * x + 1]);
    }
  }
}

// Rows [y0, y1) of the composed terms of C_kr (toRef) and C_rm (fromRefM):
// landPixel()'s lookup and priority. The composed terms of new viseme sets
// were the largest cost of a coarticulated frame (docs/morph.md, Speed), so
// where four pixels in a row lie inside toRef's crop they are done together
// with OpenCV's universal intrinsics: the same float operations in the same
// order as lookup() (IEEE single precision, no fused multiply-add), floor
// and round-to-nearest-even as std::floor and cvRound, so the same integers
// (MultiMorph.CachedTermsGiveTheDirectMorphsBytes holds them to the scalar
// per-pixel path).
void composedRows(const FlowView& toRef, const FlowView& fromRefM, ComposedTerms& c, int y0, int y1) {
  const cv::Rect& rect = c.rect;
  auto scalarPixel = [&](int x, int Y, size_t i) {
    const int X = rect.x + x;
    float fx, fy;
    valueAt(toRef, X, Y, fx, fy);
    const int qx = quantizeFlow(fx), qy = quantizeFlow(fy);
    float lxf, lyf;
    lookup(fromRefM, float(X) + fx, float(Y) + fy, lxf, lyf);
    const int16_t lx = quantizeFlow(lxf), ly = quantizeFlow(lyf);
    c.l[2 * i] = lx;
    c.l[2 * i + 1] = ly;
    c.prio[i] = motionPriority(clamp16(qx + lx), clamp16(qy + ly));
  };
  // Outside toRef's crop C_kr(q) is exactly 0, so the lookup is at q itself,
  // with bilinear weights 1 and 0: C_rm(q), the same floats (up to the sign
  // of a zero, which quantizes alike). Most of a composed rect is outside
  // the crop (the rect is every blended flow's region), and this skips the
  // four-neighbour lookup there.
  auto stillPixel = [&](int x, int Y, size_t i) {
    float lxf, lyf;
    valueAt(fromRefM, rect.x + x, Y, lxf, lyf);
    const int16_t lx = quantizeFlow(lxf), ly = quantizeFlow(lyf);
    c.l[2 * i] = lx;
    c.l[2 * i + 1] = ly;
    c.prio[i] = motionPriority(lx, ly);
  };
#if CV_SIMD128
  const int w = fromRefM.frame.width, h = fromRefM.frame.height;
  const cv::Rect& held = fromRefM.held;
  const cv::v_int32x4 lo = cv::v_setall_s32(0), hiX = cv::v_setall_s32(w - 1), hiY = cv::v_setall_s32(h - 1);
  const cv::v_int32x4 hx0 = cv::v_setall_s32(held.x), hx1 = cv::v_setall_s32(held.x + held.width - 1);
  const cv::v_int32x4 hy0 = cv::v_setall_s32(held.y), hy1 = cv::v_setall_s32(held.y + held.height - 1);
  const cv::v_int32x4 one = cv::v_setall_s32(1), lane(0, 1, 2, 3);
  const cv::v_float32x4 fone = cv::v_setall_f32(1.0f), scale = cv::v_setall_f32(float(1 << kFlowFracBits));
  const cv::v_float32x4 qmax = cv::v_setall_f32(float(kFlowMax)), qmin = cv::v_setall_f32(-float(kFlowMax));
  const cv::v_int32x4 imax = cv::v_setall_s32(kFlowMax), imin = cv::v_setall_s32(-kFlowMax);
  const cv::v_float32x4 quarter = cv::v_setall_f32(4.0f / float(1 << kFlowFracBits));
  const cv::v_int32x4 p254 = cv::v_setall_s32(254);
  auto quantize = [&](const cv::v_float32x4& d) {
    return cv::v_round(cv::v_min(cv::v_max(d * scale, qmin), qmax));
  };
#endif
  for (int y = y0; y < y1; ++y) {
    const int Y = rect.y + y;
    int x = 0;
#if CV_SIMD128
    const bool rowHeld = Y >= toRef.held.y && Y < toRef.held.y + toRef.held.height;
    // The pixels of this row inside toRef's crop: [xa, xb) in rect coordinates.
    const int xa = rowHeld ? std::clamp(toRef.held.x - rect.x, 0, rect.width) : rect.width;
    const int xb = rowHeld ? std::clamp(toRef.held.x + toRef.held.width - rect.x, 0, rect.width) : rect.width;
    for (; x < xa; ++x) stillPixel(x, Y, size_t(y) * rect.width + x);
    const cv::v_float32x4 vY = cv::v_setall_f32(float(Y));
    for (; x + 4 <= xb; x += 4) {
      const int X = rect.x + x;
      cv::v_float32x4 fx, fy;
      cv::v_load_deinterleave(toRef.at(X, Y), fx, fy);
      const cv::v_float32x4 xr = cv::v_cvt_f32(cv::v_setall_s32(X) + lane) + fx, yr = vY + fy;
      const cv::v_int32x4 ix = cv::v_floor(xr), iy = cv::v_floor(yr);
      const cv::v_float32x4 tx = xr - cv::v_cvt_f32(ix), ty = yr - cv::v_cvt_f32(iy);
      const cv::v_float32x4 gx = fone - tx, gy = fone - ty;
      const cv::v_int32x4 x0 = cv::v_min(cv::v_max(cv::v_min(cv::v_max(ix, lo), hiX), hx0), hx1);
      const cv::v_int32x4 x1 = cv::v_min(cv::v_max(cv::v_min(cv::v_max(ix + one, lo), hiX), hx0), hx1);
      const cv::v_int32x4 yy0 = cv::v_min(cv::v_max(cv::v_min(cv::v_max(iy, lo), hiY), hy0), hy1);
      const cv::v_int32x4 yy1 = cv::v_min(cv::v_max(cv::v_min(cv::v_max(iy + one, lo), hiY), hy0), hy1);
      int X0[4], X1[4], Y0[4], Y1[4];
      cv::v_store(X0, x0);
      cv::v_store(X1, x1);
      cv::v_store(Y0, yy0);
      cv::v_store(Y1, yy1);
      // Each neighbour's (dx, dy) is one 8-byte load; two zips sort four of
      // them into a dx and a dy vector. The values are the ones lookup()
      // reads, so the arithmetic below is unchanged.
      auto gather = [&](const int* xs, const int* ys, cv::v_float32x4& dx, cv::v_float32x4& dy) {
        const cv::v_float32x4 p = cv::v_load_halves(fromRefM.at(xs[0], ys[0]), fromRefM.at(xs[1], ys[1]));
        const cv::v_float32x4 q = cv::v_load_halves(fromRefM.at(xs[2], ys[2]), fromRefM.at(xs[3], ys[3]));
        cv::v_float32x4 t0, t1;
        cv::v_zip(p, q, t0, t1);  // x0 x2 y0 y2 | x1 x3 y1 y3
        cv::v_zip(t0, t1, dx, dy);
      };
      cv::v_float32x4 ax, ay, bx, by, cx, cy, dx, dy;
      gather(X0, Y0, ax, ay);
      gather(X1, Y0, bx, by);
      gather(X0, Y1, cx, cy);
      gather(X1, Y1, dx, dy);
      const cv::v_float32x4 ox = (ax * gx + bx * tx) * gy + (cx * gx + dx * tx) * ty;
      const cv::v_float32x4 oy = (ay * gx + by * tx) * gy + (cy * gx + dy * tx) * ty;
      const cv::v_int32x4 qx = quantize(fx), qy = quantize(fy), lx = quantize(ox), ly = quantize(oy);
      const cv::v_float32x4 sx = cv::v_cvt_f32(cv::v_min(cv::v_max(qx + lx, imin), imax));
      const cv::v_float32x4 sy = cv::v_cvt_f32(cv::v_min(cv::v_max(qy + ly, imin), imax));
      const cv::v_int32x4 pr = cv::v_min(cv::v_trunc(cv::v_sqrt(sx * sx + sy * sy) * quarter), p254) + one;
      // lx, ly are within +-kFlowMax (quantize() clamps): the saturating
      // pack keeps them; interleaved as the terms store them.
      const size_t i = size_t(y) * rect.width + x;
      cv::v_int32x4 l0, l1;
      cv::v_zip(lx, ly, l0, l1);
      cv::v_store(c.l.data() + 2 * i, cv::v_pack(l0, l1));
      int PR[4];
      cv::v_store(PR, pr);
      for (int j = 0; j < 4; ++j) c.prio[i + j] = uint8_t(PR[j]);
    }
    for (; x < xb; ++x) scalarPixel(x, Y, size_t(y) * rect.width + x);
    for (; x < rect.width; ++x) stillPixel(x, Y, size_t(y) * rect.width + x);
#endif
    for (; x < rect.width; ++x) scalarPixel(x, Y, size_t(y) * rect.width + x);
  }
}

// Forward-backward error of C_kr with C_rk, summed over rect: what the
// composition C_rm(q + C_kr(q)) of the multi-way geometry loses when r does
// not show k's surface (docs/morph.md, "Reference").
double forwardBackwardError(const FlowView& toRef, const FlowView& fromRef, const cv::Rect& rect) {
  double sum = 0;
  for (int y = rect.y; y < rect.y + rect.height; ++y) {
    for (int x = rect.x; x < rect.x + rect.width; ++x) {
      float fx, fy, bx, by;
      valueAt(toRef, x, y, fx, fy);
      lookup(fromRef, float(x) + fx, float(y) + fy, bx, by);
      sum += std::hypot(double(fx) + bx, double(fy) + by);
    }
  }
  return sum;
}

// The box of a whole flow's non-zero values (-0 counts as zero: it gives
// the same integers); empty when it is all zero.
cv::Rect nonZeroBox(const cv::Mat& flow) {
  Bounds b;
  const int n = flow.cols * 2;
  for (int y = 0; y < flow.rows; ++y) {
    const uint32_t* p = flow.ptr<uint32_t>(y);
    int first = 0;
#if CV_SIMD128
    // Four values at a time up to the first non-zero one: most rows of a
    // stored flow are zero, and this scan was most of a decode's own time
    // (every flow of the model is decoded once per stream).
    while (first + 4 <= n && !cv::v_check_any(cv::v_shl<1>(cv::v_load(p + first)) != cv::v_setzero_u32()))
      first += 4;
#endif
    while (first < n && (p[first] << 1) == 0) ++first;
    if (first == n) continue;
    int last = n - 1;
    while ((p[last] << 1) == 0) --last;
    b.add(first / 2, y);
    b.add(last / 2, y);
  }
  return b.empty() ? cv::Rect() : cv::Rect(cv::Point(b.x0, b.y0), cv::Point(b.x1 + 1, b.y1 + 1));
}
}  // namespace

struct MultiMorpher::Impl {
  struct Flow {
    ScratchBuffer<float> crop;  // CV_32FC2 values over held, rows packed
    cv::Rect held;            // the non-zero box grown by one pixel (a zero ring) within the frame
    cv::Rect moving;
    FlowTerms terms;
    uint64_t lastUse = 0;
    FlowView view(cv::Size frame) const {
      FlowView v;
      v.data = crop.data();
      v.step = size_t(held.width) * 2;
      v.held = held;
      v.frame = frame;
      return v;
    }
  };
  // The cached terms of one render (see TermSource).
  struct Terms : TermSource {
    Impl* impl = nullptr;
    int n = 0, r = 0;
    int ids[kMaxBlend] = {};
    const Flow* toFlow[kMaxBlend] = {};
    const Flow* fromFlow[kMaxBlend] = {};
    const Flow* ownFlow[kMaxBlend][kMaxBlend] = {};
    bool ownMode = false;
    bool parallel = false;
    void cover(const cv::Rect& rect) override {
      // What must be computed afresh: a term whose rect does not hold
      // `rect` is recomputed over the union. The jobs are independent (their
      // own buffers): rows of each, over cv::parallel_for_.
      struct Job {
        FlowView a, b;
        FlowTerms* flow = nullptr;
        ComposedTerms* composed = nullptr;
      };
      std::vector<Job> jobs;
      const cv::Size frame = impl->model->size();
      for (int k = 0; k < n; ++k) {
        std::vector<const Flow*> used;
        if (ownMode) {
          for (int m = 0; m < n; ++m)
            if (m != k) used.push_back(ownFlow[k][m]);
        } else if (k != r) {
          used = {toFlow[k], fromFlow[k]};
        }
        for (const Flow* f : used) {
          FlowTerms& t = const_cast<Flow*>(f)->terms;
          if ((t.rect & rect) == rect) continue;
          if (std::any_of(jobs.begin(), jobs.end(), [&](const Job& j) { return j.flow == &t; })) continue;
          t.rect = t.rect.area() ? t.rect | rect : rect;
          impl->flowBytes -= bytesOf(*f);
          t.q.resizeDiscarding(size_t(t.rect.area()) * 2);
          t.prio.resizeDiscarding(size_t(t.rect.area()));
          impl->flowBytes += bytesOf(*f);
          jobs.push_back({f->view(frame), FlowView(), &t, nullptr});
        }
      }
      for (int k = 0; k < n && !ownMode; ++k)
        for (int m = 0; m < n; ++m) {
          if (k == r || m == r || k == m) continue;
          ComposedTerms& c = impl->composedTerms(ids[k], ids[r], ids[m]);
          composed[k][m] = &c;
          if ((c.rect & rect) == rect) continue;
          c.rect = c.rect.area() ? c.rect | rect : rect;
          impl->composedBytes -= bytesOf(c);
          c.l.resizeDiscarding(size_t(c.rect.area()) * 2);
          c.prio.resizeDiscarding(size_t(c.rect.area()));
          impl->composedBytes += bytesOf(c);
          jobs.push_back({toFlow[k]->view(frame), fromFlow[m]->view(frame), nullptr, &c});
        }
      if (jobs.empty()) return;
      // Tasks: (job, band of kTermRows rows).
      std::vector<std::array<int, 3>> tasks;  // job, y0, y1
      for (size_t j = 0; j < jobs.size(); ++j) {
        const int h = jobs[j].flow ? jobs[j].flow->rect.height : jobs[j].composed->rect.height;
        const int step = parallel ? kTermRows : h;
        for (int y = 0; y < h; y += step) tasks.push_back({int(j), y, std::min(h, y + step)});
      }
      forEach(parallel, int(tasks.size()), [&](int t) {
        const Job& job = jobs[size_t(tasks[size_t(t)][0])];
        if (job.flow)
          flowTermRows(job.a, *job.flow, tasks[size_t(t)][1], tasks[size_t(t)][2]);
        else
          composedRows(job.a, job.b, *job.composed, tasks[size_t(t)][1], tasks[size_t(t)][2]);
      });
    }
  };
  std::map<std::array<int, 3>, ComposedTerms> composed;
  size_t composedBytes = 0;  // what the cached composed terms hold
  static size_t bytesOf(const ComposedTerms& c) { return c.l.capacity() * 2 + c.prio.capacity(); }
  ComposedTerms& composedTerms(int k, int r, int m) {
    auto it = composed.find({k, r, m});
    if (it == composed.end()) {
      ComposedTerms c;
      // The least recently used go while the budget is spent; the first one's
      // buffers serve the new entry. The ones this render uses were just
      // touched, so they are not among them.
      bool reused = false;
      while (composedBytes > kComposedBytes && composed.size() > kMinCached) {
        auto victim = composed.begin();
        for (auto e = composed.begin(); e != composed.end(); ++e)
          if (e->second.lastUse < victim->second.lastUse) victim = e;
        composedBytes -= bytesOf(victim->second);
        if (!reused) {
          c.l = std::move(victim->second.l);
          c.prio = std::move(victim->second.prio);
          composedBytes += bytesOf(c);
          reused = true;
        }
        composed.erase(victim);
      }
      it = composed.emplace(std::array<int, 3>{k, r, m}, std::move(c)).first;
    }
    it->second.lastUse = ++clock;
    return it->second;
  }
  std::shared_ptr<const FaceModel> model;
  MultiMorphOptions options;
  bool parallel = true;
  std::map<std::pair<int, int>, Flow> flows;
  std::map<std::pair<int, int>, cv::Rect> differing;  // image bounds, kept (small)
  uint64_t clock = 0;
  int lastReference = -1;
  Workspace ws;
  std::vector<cv::Mat> images;
  cv::Mat decoded;  // a whole flow as the model gives it, reused for every decode

  size_t flowBytes = 0;  // what the cached crops and their terms hold
  static size_t bytesOf(const Flow& f) {
    return f.crop.capacity() * sizeof(float) + f.terms.q.capacity() * 2 + f.terms.prio.capacity();
  }

  const Flow& flow(int i, int j) {
    auto it = flows.find({i, j});
    if (it == flows.end()) {
      // The least recently used go while the budget is spent (not the ones
      // this render uses: they were just touched).
      while (flowBytes > kFlowBytes && flows.size() > kMinCached) {
        auto victim = flows.begin();
        for (auto e = flows.begin(); e != flows.end(); ++e)
          if (e->second.lastUse < victim->second.lastUse) victim = e;
        flowBytes -= bytesOf(victim->second);
        flows.erase(victim);
      }
      Flow f;
      model->flow(i, j, decoded);
      const cv::Size frame = decoded.size();
      const cv::Rect box = nonZeroBox(decoded);
      f.held = box.empty() ? cv::Rect(0, 0, 1, 1)
                           : cv::Rect(box.x - 1, box.y - 1, box.width + 2, box.height + 2) &
                                 cv::Rect(cv::Point(), frame);
      f.crop.resizeDiscarding(size_t(f.held.area()) * 2);
      cv::Mat crop(f.held.size(), CV_32FC2, f.crop.data());
      decoded(f.held).copyTo(crop);
      f.terms.rect = cv::Rect();
      const auto& names = model->visemes();
      f.moving =
          movingBounds(crop, "flow " + names[size_t(i)] + " -> " + names[size_t(j)], f.held.tl(), frame);
      it = flows.emplace(std::make_pair(i, j), std::move(f)).first;
      flowBytes += bytesOf(it->second);
    }
    it->second.lastUse = ++clock;
    return it->second;
  }

  // The occlusion layer's masks, per ordered pair of visemes (240 at most,
  // each over the two flows' crops: about 30 kB).
  std::map<std::pair<int, int>, HiddenMask> hiddenMasks;
  const HiddenMask& hidden(int k, int m) {
    auto it = hiddenMasks.find({k, m});
    if (it == hiddenMasks.end()) {
      HiddenMask h;
      hiddenMask(flow(k, m).view(model->size()), flow(m, k).view(model->size()), float(options.occlusionPx), h);
      it = hiddenMasks.emplace(std::make_pair(k, m), std::move(h)).first;
    }
    return it->second;
  }

  std::map<std::pair<int, int>, double> consistency;  // E(k, r), kept (240 numbers at most)
  double consistencyError(int k, int r) {
    auto it = consistency.find({k, r});
    if (it == consistency.end()) {
      const Flow& kr = flow(k, r);
      const Flow& rk = flow(r, k);
      // Still pixels outside both flows' moving boxes add (next to) nothing.
      const cv::Rect rect = kr.moving | rk.moving;
      it = consistency.emplace(std::make_pair(k, r), forwardBackwardError(kr.view(model->size()), rk.view(model->size()), rect)).first;
    }
    return it->second;
  }

  cv::Rect differ(int i, int j) {
    if (i > j) std::swap(i, j);
    auto it = differing.find({i, j});
    if (it == differing.end())
      it = differing.emplace(std::make_pair(i, j), differingBounds(model->image(i), model->image(j))).first;
    return it->second;
  }
};

MultiMorpher::MultiMorpher(std::shared_ptr<const FaceModel> model, const MultiMorphOptions& options)
    : impl_(std::make_unique<Impl>()) {
  if (!model) throw Error("MultiMorpher needs a face model; load one with FaceModel::load().");
  checkFloor(options.weightFloor);
  checkOcclusion(options.occlusionPx);
  impl_->model = std::move(model);
  impl_->options = options;
}

MultiMorpher::~MultiMorpher() = default;

int MultiMorpher::lastReference() const { return impl_->lastReference; }
double MultiMorpher::consistencyError(int from, int to) {
  const int nv = int(impl_->model->visemes().size());
  if (from < 0 || to < 0 || from >= nv || to >= nv || from == to)
    throw Error("consistencyError takes two different visemes of the model.",
                std::to_string(from) + " -> " + std::to_string(to));
  return impl_->consistencyError(from, to);
}
const FaceModel& MultiMorpher::model() const { return *impl_->model; }
void MultiMorpher::setParallel(bool allowed) { impl_->parallel = allowed; }

void MultiMorpher::render(const std::vector<VisemeWeight>& blend, cv::Mat& out, MultiMorphStages* stages) {
  const int nv = int(impl_->model->visemes().size());
  if (blend.empty() || blend.size() > size_t(kMaxBlend))
    throw Error("A multi-way morph blends 1 to " + std::to_string(kMaxBlend) + " visemes.",
                std::to_string(blend.size()) + " given");
  // Merge repeats, keep the caller's order of first appearance.
  std::vector<int> ids;
  std::vector<double> w;
  double total = 0;
  for (size_t e = 0; e < blend.size(); ++e) {
    const VisemeWeight& vw = blend[e];
    const std::string where = "blend entry " + std::to_string(e) + " (viseme " + std::to_string(vw.viseme) +
                              ", weight " + std::to_string(vw.weight) + ")";
    if (vw.viseme < 0 || vw.viseme >= nv)
      throw Error("Viseme index out of range; the model has " + std::to_string(nv) + " visemes.", where);
    if (!std::isfinite(vw.weight) || vw.weight < 0)
      throw Error("Blend weights must be finite and not negative.", where);
    total += vw.weight;
    addMerged(ids, w, vw);
  }
  if (!(std::fabs(total - 1.0) <= 1e-6))
    throw Error("Blend weights must sum to 1.", "sum = " + std::to_string(total));
  applyFloor(ids, w, impl_->options.weightFloor);
  std::vector<int> q = quantizeWeights(w);
  // Drop what rounds to nothing.
  std::vector<int> keepIds, keepQ;
  for (size_t k = 0; k < ids.size(); ++k)
    if (q[k] > 0) {
      keepIds.push_back(ids[k]);
      keepQ.push_back(q[k]);
    }
  const int n = int(keepIds.size());
  // With each viseme's own flows there is no reference (r is unused).
  const bool own = impl_->options.flows == WarpFlows::kOwn;
  int r = 0;
  if (own) {
  } else if (impl_->options.reference == ReferenceRule::kFlowConsistency && n > 2) {
    // With two visemes every reference gives the same integers (the 2-way
    // morph's), so only three or more ask for the flows' errors.
    double best = 0;
    for (int c = 0; c < n; ++c) {
      double score = 0;
      for (int k = 0; k < n; ++k)
        if (k != c) score += double(keepQ[k]) * impl_->consistencyError(keepIds[k], keepIds[c]);
      if (c == 0 || score < best || (score == best && keepQ[c] > keepQ[r])) {
        best = score;
        r = c;
      }
    }
  } else {
    for (int k = 1; k < n; ++k) {
      const bool better = impl_->options.reference == ReferenceRule::kSmallestWeight ? keepQ[k] < keepQ[r]
                                                                                     : keepQ[k] > keepQ[r];
      if (better) r = k;
    }
  }
  impl_->lastReference = own ? -1 : keepIds[size_t(r)];
  const FaceModel& model = *impl_->model;
  impl_->images.assign(size_t(n), cv::Mat());
  for (int k = 0; k < n; ++k) impl_->images[k] = model.image(keepIds[k]);
  out.create(model.size(), CV_8UC3);
  if (n == 1 && !stages) {
    impl_->images[0].copyTo(out);
    return;
  }
  Inputs in;
  in.images = &impl_->images;
  in.a = keepQ;
  in.r = r;
  in.options = impl_->options.morph;
  in.parallel = impl_->parallel;
  in.toRef.assign(size_t(n), FlowView());
  in.fromRef.assign(size_t(n), FlowView());
  Bounds b;
  Impl::Terms terms;
  terms.impl = impl_.get();
  terms.n = n;
  terms.r = r;
  terms.parallel = impl_->parallel;
  in.own = terms.ownMode = own;
  if (in.own) {
    in.pairs.assign(size_t(n) * n, FlowView());
    for (int k = 0; k < n; ++k)
      for (int m = 0; m < n; ++m) {
        if (k == m) continue;
        const Impl::Flow& f = impl_->flow(keepIds[k], keepIds[m]);
        in.pairs[size_t(k) * n + m] = f.view(model.size());
        terms.ownFlow[k][m] = &f;
        terms.own[k][m] = &f.terms;
        b.add(f.moving);
      }
    if (impl_->options.occlusionPx > 0 && n >= 3) {
      for (int k = 0; k < n; ++k)
        for (int m = 0; m < n; ++m)
          if (k != m) in.hidden[k][m] = &impl_->hidden(keepIds[k], keepIds[m]);
      in.occlusion = true;
    }
  }
  for (int k = 0; k < n; ++k) {
    terms.ids[k] = keepIds[size_t(k)];
    if (k > 0) b.add(impl_->differ(keepIds[0], keepIds[k]));
    if (k == r || in.own) continue;
    const Impl::Flow& to = impl_->flow(keepIds[k], keepIds[r]);
    const Impl::Flow& from = impl_->flow(keepIds[r], keepIds[k]);
    in.toRef[k] = to.view(model.size());
    in.fromRef[k] = from.view(model.size());
    terms.toFlow[k] = &to;
    terms.fromFlow[k] = &from;
    terms.to[k] = &to.terms;
    terms.from[k] = &from.terms;
    b.add(to.moving);
    b.add(from.moving);
  }
  in.terms = &terms;
  in.moving = b.empty() ? cv::Rect() : cv::Rect(cv::Point(b.x0, b.y0), cv::Point(b.x1 + 1, b.y1 + 1));
  morph::render(in, impl_->ws, out, stages);
}

}  // namespace miketalk::morph
