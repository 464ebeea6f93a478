// SPDX-License-Identifier: LGPL-2.1-or-later
// The head warp's per-pixel halves, plainly and vectorised (head_composite.h).
// The vectorised rows compute the very same integer formulas: x / 255 for
// x <= 65152 is (x + 1 + (x >> 8)) >> 8, and n / 24 for n <= 65037 is
// mulhi(n, 43691) >> 4 (both checked for every value by the unit tests'
// exhaustive comparison with the plain rows over random images).
#include "morph/head_composite.h"

#include <algorithm>
#include <cstdint>
#include <cstdlib>

#include <opencv2/core/hal/intrin.hpp>
#include <opencv2/core/utility.hpp>

namespace miketalk::morph {

namespace {

static_assert(kHeadMatteRampLevels == 24, "premultiplyRow's vector division is by 24");

// Rows are cut into bands of this many for cv::parallel_for_ (a band is
// about 0.02-0.05 ms of work: fewer would leave a core idle, more cost
// scheduling).
constexpr int kRowsPerBand = 32;

inline int rampedMatte(int mask, const uint8_t* f, const uint8_t* b) {
  if (mask == 255) return 255;
  const int d = std::max({std::abs(f[0] - b[0]), std::abs(f[1] - b[1]), std::abs(f[2] - b[2])});
  return std::max(mask, std::min(255, (d * 255 + kHeadMatteRampLevels / 2) / kHeadMatteRampLevels));
}

void premultiplyPixels(const uint8_t* f, const uint8_t* m, const uint8_t* b, uint8_t* h, uint8_t* k, int x0,
                       int n) {
  for (int x = x0; x < n; ++x) {
    const int a = rampedMatte(m[x], f + 3 * x, b + 3 * x);
    h[4 * x] = f[3 * x], h[4 * x + 1] = f[3 * x + 1], h[4 * x + 2] = f[3 * x + 2], h[4 * x + 3] = uint8_t(a);
    for (int c = 0; c < 3; ++c) k[3 * x + c] = uint8_t(((255 - a) * b[3 * x + c] + 127) / 255);
  }
}

void compositePixels(const uint8_t* h, const uint8_t* k, uint8_t* o, int x0, int n) {
  for (int x = x0; x < n; ++x) {
    const int m = h[4 * x + 3];
    for (int c = 0; c < 3; ++c) {
      uint8_t& v = o[3 * x + c];
      v = cv::saturate_cast<uint8_t>(h[4 * x + c] - k[3 * x + c] + ((255 - m) * v + 127) / 255);
    }
  }
}

#if CV_SIMD
// x / 255 rounded down, for x <= 65152 (see the file's comment).
inline cv::v_uint16 div255(const cv::v_uint16& x) { return (x + cv::vx_setall_u16(1) + (x >> 8)) >> 8; }

// ((255 - a) * b + 127) / 255 on 8-bit lanes.
inline cv::v_uint8 behindOf(const cv::v_uint8& inv_a, const cv::v_uint8& b) {
  cv::v_uint16 a0, a1, b0, b1;
  cv::v_expand(inv_a, a0, a1);
  cv::v_expand(b, b0, b1);
  const cv::v_uint16 half = cv::vx_setall_u16(127);
  return cv::v_pack(div255(a0 * b0 + half), div255(a1 * b1 + half));
}

// min(255, (d * 255 + 12) / 24) on 8-bit lanes: v_pack saturates at 255.
inline cv::v_uint8 rampOf(const cv::v_uint8& d) {
  cv::v_uint16 d0, d1;
  cv::v_expand(d, d0, d1);
  const cv::v_uint16 s = cv::vx_setall_u16(255), r = cv::vx_setall_u16(12), inv = cv::vx_setall_u16(43691);
  return cv::v_pack(cv::v_mul_hi(d0 * s + r, inv) >> 4, cv::v_mul_hi(d1 * s + r, inv) >> 4);
}

// saturate(h + ((255 - m) * o + 127) / 255 - k) on 8-bit lanes (h + the
// quotient <= 510 fits 16 bits; the unsigned subtraction saturates at 0 and
// v_pack at 255).
inline cv::v_uint8 overOf(const cv::v_uint8& h, const cv::v_uint8& k, const cv::v_uint8& inv_m,
                          const cv::v_uint8& o) {
  cv::v_uint16 h0, h1, k0, k1, m0, m1, o0, o1;
  cv::v_expand(h, h0, h1);
  cv::v_expand(k, k0, k1);
  cv::v_expand(inv_m, m0, m1);
  cv::v_expand(o, o0, o1);
  const cv::v_uint16 half = cv::vx_setall_u16(127);
  return cv::v_pack((h0 + div255(m0 * o0 + half)) - k0, (h1 + div255(m1 * o1 + half)) - k1);
}
#endif

void premultiplyRow(const uint8_t* f, const uint8_t* m, const uint8_t* b, uint8_t* h, uint8_t* k, int n) {
  int x = 0;
#if CV_SIMD
  constexpr int lanes = cv::v_uint8::nlanes;
  const cv::v_uint8 full = cv::vx_setall_u8(255);
  for (; x + lanes <= n; x += lanes) {
    cv::v_uint8 f0, f1, f2, b0, b1, b2;
    cv::v_load_deinterleave(f + 3 * x, f0, f1, f2);
    cv::v_load_deinterleave(b + 3 * x, b0, b1, b2);
    const cv::v_uint8 d =
        cv::v_max(cv::v_max(cv::v_absdiff(f0, b0), cv::v_absdiff(f1, b1)), cv::v_absdiff(f2, b2));
    // max(mask, ramp) is 255 where the mask is: the plain row's shortcut.
    const cv::v_uint8 a = cv::v_max(cv::vx_load(m + x), rampOf(d));
    cv::v_store_interleave(h + 4 * x, f0, f1, f2, a);
    const cv::v_uint8 inv = full - a;
    cv::v_store_interleave(k + 3 * x, behindOf(inv, b0), behindOf(inv, b1), behindOf(inv, b2));
  }
#endif
  premultiplyPixels(f, m, b, h, k, x, n);
}

void compositeRow(const uint8_t* h, const uint8_t* k, uint8_t* o, int n) {
  int x = 0;
#if CV_SIMD
  constexpr int lanes = cv::v_uint8::nlanes;
  const cv::v_uint8 full = cv::vx_setall_u8(255);
  for (; x + lanes <= n; x += lanes) {
    cv::v_uint8 h0, h1, h2, hm, k0, k1, k2, o0, o1, o2;
    cv::v_load_deinterleave(h + 4 * x, h0, h1, h2, hm);
    cv::v_load_deinterleave(k + 3 * x, k0, k1, k2);
    cv::v_load_deinterleave(o + 3 * x, o0, o1, o2);
    const cv::v_uint8 inv = full - hm;
    cv::v_store_interleave(o + 3 * x, overOf(h0, k0, inv, o0), overOf(h1, k1, inv, o1),
                           overOf(h2, k2, inv, o2));
  }
#endif
  compositePixels(h, k, o, x, n);
}

template <typename RowFn>
void forRows(int rows, bool parallel, const RowFn& row) {
  const int bands = (rows + kRowsPerBand - 1) / kRowsPerBand;
  auto run = [&](const cv::Range& r) {
    for (int y = r.start * kRowsPerBand; y < std::min(rows, r.end * kRowsPerBand); ++y) row(y);
  };
  if (parallel && bands > 1)
    cv::parallel_for_(cv::Range(0, bands), run);
  else
    run(cv::Range(0, bands));
}

}  // namespace

void premultiplyHead(const cv::Mat& frame, const cv::Mat& mask, const cv::Mat& background, cv::Mat& head,
                     cv::Mat& behind, bool parallel) {
  head.create(frame.size(), CV_8UC4);
  behind.create(frame.size(), CV_8UC3);
  forRows(frame.rows, parallel, [&](int y) {
    premultiplyRow(frame.ptr<uint8_t>(y), mask.ptr<uint8_t>(y), background.ptr<uint8_t>(y),
                   head.ptr<uint8_t>(y), behind.ptr<uint8_t>(y), frame.cols);
  });
}

void premultiplyHeadPlain(const cv::Mat& frame, const cv::Mat& mask, const cv::Mat& background, cv::Mat& head,
                          cv::Mat& behind) {
  head.create(frame.size(), CV_8UC4);
  behind.create(frame.size(), CV_8UC3);
  for (int y = 0; y < frame.rows; ++y)
    premultiplyPixels(frame.ptr<uint8_t>(y), mask.ptr<uint8_t>(y), background.ptr<uint8_t>(y),
                      head.ptr<uint8_t>(y), behind.ptr<uint8_t>(y), 0, frame.cols);
}

void compositeHeadOver(const cv::Mat& head, const cv::Mat& behind, cv::Mat& out, bool parallel) {
  forRows(out.rows, parallel, [&](int y) {
    compositeRow(head.ptr<uint8_t>(y), behind.ptr<uint8_t>(y), out.ptr<uint8_t>(y), out.cols);
  });
}

void compositeHeadOverPlain(const cv::Mat& head, const cv::Mat& behind, cv::Mat& out) {
  for (int y = 0; y < out.rows; ++y)
    compositePixels(head.ptr<uint8_t>(y), behind.ptr<uint8_t>(y), out.ptr<uint8_t>(y), 0, out.cols);
}

}  // namespace miketalk::morph
