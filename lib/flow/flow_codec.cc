// SPDX-License-Identifier: LGPL-2.1-or-later
#include "flow/flow_codec.h"

#include <glib.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include <opencv2/imgproc.hpp>

#include "flow/flow_metrics.h"

namespace miketalk {
namespace {

constexpr int kMaxFractionBits = 12;

// The bounding box of the reduced pixels that move, grown by `margin`.
FlowBox movingBox(const cv::Mat& small, double threshold, int margin) {
  int x0 = small.cols, y0 = small.rows, x1 = -1, y1 = -1;
  const double t2 = threshold * threshold;
  for (int y = 0; y < small.rows; ++y) {
    const cv::Vec2f* f = small.ptr<cv::Vec2f>(y);
    for (int x = 0; x < small.cols; ++x) {
      if (double(f[x][0]) * f[x][0] + double(f[x][1]) * f[x][1] <= t2) continue;
      x0 = std::min(x0, x);
      x1 = std::max(x1, x);
      y0 = std::min(y0, y);
      y1 = std::max(y1, y);
    }
  }
  FlowBox box;
  if (x1 < 0) return box;
  box.x = std::max(0, x0 - margin);
  box.y = std::max(0, y0 - margin);
  box.width = std::min(small.cols, x1 + 1 + margin) - box.x;
  box.height = std::min(small.rows, y1 + 1 + margin) - box.y;
  return box;
}

}  // namespace

int fractionBitsFor(double max_abs) {
  int bits = kMaxFractionBits;
  while (bits > 0 && std::ldexp(max_abs, bits) > 32767.0) --bits;
  return bits;
}

EncodedFlow encodeFlow(const cv::Mat& flow, const FlowCodecSettings& settings) {
  CV_Assert(flow.type() == CV_32FC2 && settings.scale >= 1);
  CV_Assert(flow.cols % settings.scale == 0 && flow.rows % settings.scale == 0);
  cv::Mat small;
  if (settings.scale == 1)
    small = flow;
  else
    cv::resize(flow, small, cv::Size(flow.cols / settings.scale, flow.rows / settings.scale), 0, 0,
               cv::INTER_AREA);

  EncodedFlow enc;
  enc.box = movingBox(small, settings.still_threshold, settings.margin);
  if (enc.box.empty()) return enc;
  const cv::Mat roi = small(cv::Rect(enc.box.x, enc.box.y, enc.box.width, enc.box.height));
  double lo = 0, hi = 0;
  cv::minMaxLoc(roi.reshape(1), &lo, &hi);
  enc.fraction_bits = fractionBitsFor(std::max(std::abs(lo), std::abs(hi)));
  const float unit = static_cast<float>(std::ldexp(1.0, enc.fraction_bits));

  enc.bytes.resize(size_t(enc.box.width) * enc.box.height * 4);
  uint8_t* out = enc.bytes.data();
  for (int y = 0; y < roi.rows; ++y) {
    const float* f = roi.ptr<float>(y);
    for (int x = 0; x < roi.cols * 2; ++x) {
      const long q = std::lround(f[x] * unit);
      const uint16_t v = static_cast<uint16_t>(static_cast<int16_t>(std::clamp<long>(q, -32767, 32767)));
      *out++ = static_cast<uint8_t>(v & 0xff);
      *out++ = static_cast<uint8_t>(v >> 8);
    }
  }
  return enc;
}

void decodeFlow(const FlowBox& box, int fraction_bits, const uint8_t* bytes, cv::Size full, int scale,
                cv::Mat& out) {
  out.create(full, CV_32FC2);
  out.setTo(cv::Scalar::all(0));
  if (box.empty()) return;

  // The stored pairs are little-endian int16; on a little-endian host they
  // are used in place, elsewhere swapped once into a scratch copy.
  cv::Mat q(box.height, box.width, CV_16SC2, const_cast<uint8_t*>(bytes));
  cv::Mat swapped;
  if (G_BYTE_ORDER != G_LITTLE_ENDIAN) {
    swapped.create(q.size(), q.type());
    const uint8_t* src = bytes;
    int16_t* dst = swapped.ptr<int16_t>();
    for (size_t k = 0; k < q.total() * 2; ++k, src += 2)
      dst[k] = int16_t(uint16_t(src[0]) | uint16_t(src[1]) << 8);
    q = swapped;
  }
  const cv::Rect target(box.x * scale, box.y * scale, box.width * scale, box.height * scale);
  CV_Assert(target.x + target.width <= full.width && target.y + target.height <= full.height);
  cv::Mat small;
  q.convertTo(small, CV_32F, std::ldexp(1.0, -fraction_bits));
  if (scale == 1) {
    small.copyTo(out(target));
  } else {
    // Upsampling the box alone samples exactly the positions a resize of the
    // whole reduced field would (the box starts on the reduced grid), except
    // that its outer ring clamps instead of reading the still flow beyond.
    cv::Mat dst = out(target);
    cv::resize(small, dst, target.size(), 0, 0, cv::INTER_LINEAR);
  }
}

}  // namespace miketalk
