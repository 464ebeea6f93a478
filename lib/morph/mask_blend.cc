// SPDX-License-Identifier: LGPL-2.1-or-later
// The mask blend, plainly and vectorised (mask_blend.h).
#include "morph/mask_blend.h"

#include <cstdint>

#include <opencv2/core/hal/intrin.hpp>

namespace miketalk::morph {

namespace {

void blendPixels(const uint8_t* a, const uint8_t* m, uint8_t* b, int x0, int n) {
  for (int x = x0; x < n; ++x) {
    const int w = m[x];
    for (int c = 0; c < 3; ++c) {
      const int i = 3 * x + c;
      b[i] = uint8_t((a[i] * w + b[i] * (255 - w) + 127) / 255);
    }
  }
}

#if CV_SIMD
// (a * m + b * (255 - m) + 127) / 255 on 8-bit lanes (see mask_blend.h).
inline cv::v_uint8 blendOf(const cv::v_uint8& a, const cv::v_uint8& b, const cv::v_uint8& m,
                           const cv::v_uint8& inv_m) {
  cv::v_uint16 a0, a1, b0, b1, m0, m1, i0, i1;
  cv::v_expand(a, a0, a1);
  cv::v_expand(b, b0, b1);
  cv::v_expand(m, m0, m1);
  cv::v_expand(inv_m, i0, i1);
  const cv::v_uint16 half = cv::vx_setall_u16(127), one = cv::vx_setall_u16(1);
  const cv::v_uint16 s0 = a0 * m0 + b0 * i0 + half, s1 = a1 * m1 + b1 * i1 + half;
  return cv::v_pack((s0 + one + (s0 >> 8)) >> 8, (s1 + one + (s1 >> 8)) >> 8);
}
#endif

void blendRow(const uint8_t* a, const uint8_t* m, uint8_t* b, int n) {
  int x = 0;
#if CV_SIMD
  constexpr int lanes = cv::v_uint8::nlanes;
  const cv::v_uint8 full = cv::vx_setall_u8(255);
  for (; x + lanes <= n; x += lanes) {
    const cv::v_uint8 w = cv::vx_load(m + x);
    // Most of a layer's box lies outside its mask: leave those pixels as they are.
    if (cv::v_check_all(w == cv::vx_setzero_u8())) continue;
    cv::v_uint8 a0, a1, a2, b0, b1, b2;
    cv::v_load_deinterleave(a + 3 * x, a0, a1, a2);
    cv::v_load_deinterleave(b + 3 * x, b0, b1, b2);
    const cv::v_uint8 inv = full - w;
    cv::v_store_interleave(b + 3 * x, blendOf(a0, b0, w, inv), blendOf(a1, b1, w, inv),
                           blendOf(a2, b2, w, inv));
  }
#endif
  blendPixels(a, m, b, x, n);
}

}  // namespace

void blendThroughMask(const cv::Mat& a, const cv::Mat& mask, cv::Mat& b) {
  for (int y = 0; y < b.rows; ++y)
    blendRow(a.ptr<uint8_t>(y), mask.ptr<uint8_t>(y), b.ptr<uint8_t>(y), b.cols);
}

void blendThroughMaskPlain(const cv::Mat& a, const cv::Mat& mask, cv::Mat& b) {
  for (int y = 0; y < b.rows; ++y)
    blendPixels(a.ptr<uint8_t>(y), mask.ptr<uint8_t>(y), b.ptr<uint8_t>(y), 0, b.cols);
}

}  // namespace miketalk::morph
