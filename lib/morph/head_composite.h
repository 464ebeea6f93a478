// SPDX-License-Identifier: LGPL-2.1-or-later
// The per-pixel halves of the expression compositor's head warp
// (expression_compositor.cc, moveHead; docs/living-face.md, "Head motion
// against the truth"): the head premultiplied by the frame's matte before
// the warp, and the warped head composited over the background after it.
//
// Both are exact integer formulas (below), written once plainly (the
// specification the tests compare with) and once with OpenCV's universal
// intrinsics, 16 or more pixels at a time, over row bands on cv::parallel_for_:
// the same bytes. No OpenCV call computes them: the matte's ramp and the
// signed premultiplied sum with its rounding are this compositor's own.
#pragma once

#include <opencv2/core.hpp>

namespace miketalk::morph {

// A pixel this many grey levels from the background (its largest channel) is
// fully head where the head mask says less (an open mouth's chin below the
// rest pose's outline); less in proportion. Measured with `miketalk-bench
// head-motion`: 8 to 48 levels give the same figures within 0.2 dB, 96 loses
// 2 dB on `aa`; 24 stays well above a camera's noise.
constexpr int kHeadMatteRampLevels = 24;

// frame, mask (CV_8U), background: crops of one box (CV_8UC3 but the mask).
// head (CV_8UC4) = the frame's colour and its matte
//   a = max(mask, min(255, (d * 255 + 12) / 24)), d = the largest channel's |frame - background|;
// behind (CV_8UC3) = ((255 - a) * background + 127) / 255 per channel.
// The premultiplied head is head - behind (warping is linear, so the two
// 8-bit images can be warped apart on cv::warpAffine's fixed-point path).
void premultiplyHead(const cv::Mat& frame, const cv::Mat& mask, const cv::Mat& background, cv::Mat& head,
                     cv::Mat& behind, bool parallel);
void premultiplyHeadPlain(const cv::Mat& frame, const cv::Mat& mask, const cv::Mat& background, cv::Mat& head,
                          cv::Mat& behind);

// out (CV_8UC3, the background's crop) = the warped head over it, per channel:
// saturate(head - behind + ((255 - head's matte) * out + 127) / 255).
void compositeHeadOver(const cv::Mat& head, const cv::Mat& behind, cv::Mat& out, bool parallel);
void compositeHeadOverPlain(const cv::Mat& head, const cv::Mat& behind, cv::Mat& out);

}  // namespace miketalk::morph
