// SPDX-License-Identifier: LGPL-2.1-or-later
// One still face for every model image outside the part that moves with
// speech. A single recorded frame carries sensor noise and compression
// artefacts everywhere; between two such frames optical flow finds motion of
// up to 2 px on the forehead and nose where there is none (measured on the
// synthetic recording, docs/recording.md), and a blink or a glance in one
// exemplar would become part of that viseme. So each model image is its own
// frame in the speech region (mouth, cheeks, jaw, chin: a feathered mask) and,
// outside it, the per-pixel median of many registered frames: noise falls
// with the number of frames, blinks are voted out, and every image shares it.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

namespace miketalk {

// Per-pixel, per-channel median of `images` (CV_8UC3, one size, at least one).
cv::Mat medianImage(const std::vector<cv::Mat>& images);

// CV_32F weights in [0, 1]: 1 inside `region`, falling to 0 over `feather` px
// outside it (a Gaussian-blurred box).
cv::Mat speechMask(cv::Size size, cv::Rect region, double feather);

// mask * frame + (1 - mask) * plate, rounded (CV_8UC3).
cv::Mat onPlate(const cv::Mat& frame, const cv::Mat& plate, const cv::Mat& mask);

}  // namespace miketalk
