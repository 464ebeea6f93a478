// SPDX-License-Identifier: LGPL-2.1-or-later
// The expression compositor's blend of a layer's morph into the frame through
// its feathered mask (expression_compositor.cc, apply), per channel:
//   b = (a * m + b * (255 - m) + 127) / 255.
// Written once plainly (the specification the tests and the compositor's
// plain path use) and once with OpenCV's universal intrinsics, 16 or more
// pixels at a time: the same bytes (x / 255 for x <= 65152 is
// (x + 1 + (x >> 8)) >> 8; the sum is at most 255 * 255 + 127 = 65152). No
// OpenCV call does it: cv::blendLinear takes float weights and rounds
// otherwise, cv::addWeighted has one weight for the whole image.
#pragma once

#include <opencv2/core.hpp>

namespace miketalk::morph {

// a, b: CV_8UC3 of one size; mask: CV_8U of that size. b is blended in place.
void blendThroughMask(const cv::Mat& a, const cv::Mat& mask, cv::Mat& b);
void blendThroughMaskPlain(const cv::Mat& a, const cv::Mat& mask, cv::Mat& b);

}  // namespace miketalk::morph
