// SPDX-License-Identifier: LGPL-2.1-or-later
// Compact storage of one flow field (docs/model-format.md, "Flow encoding"):
// sampled at 1/scale of the image resolution, cropped to the box where it
// moves, and written as fixed-point int16 (dx, dy) pairs. Decoding upsamples
// bilinearly to the full size, with zero flow outside the box.
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace miketalk {

// A rectangle of the reduced-resolution grid (image size / scale).
struct FlowBox {
  int x = 0, y = 0, width = 0, height = 0;
  bool empty() const { return width <= 0 || height <= 0; }
};

struct FlowCodecSettings {
  int scale = 1;                      // reduction factor; must divide the image size
  double still_threshold = 1.0 / 16;  // |d| below this (px) counts as still, outside the box
  int margin = 2;                     // reduced pixels of still flow kept around the moving box
};

struct EncodedFlow {
  FlowBox box;
  int fraction_bits = 0;       // value = int16 / 2^fraction_bits, full-resolution px
  std::vector<uint8_t> bytes;  // box.height rows of box.width (dx, dy) int16 pairs, little-endian
};

// Most fraction bits that still hold `max_abs` in an int16 (0..12).
int fractionBitsFor(double max_abs);

// Encodes a CV_32FC2 flow whose size is divisible by settings.scale.
EncodedFlow encodeFlow(const cv::Mat& flow, const FlowCodecSettings& settings);

// Decodes `bytes` (exactly box.width * box.height * 4 of them) into `out`,
// CV_32FC2 of `full` size, reallocated only when its size or type differ.
void decodeFlow(const FlowBox& box, int fraction_bits, const uint8_t* bytes, cv::Size full, int scale,
                cv::Mat& out);

}  // namespace miketalk
