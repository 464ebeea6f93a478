// SPDX-License-Identifier: LGPL-2.1-or-later
// One expression layer from recorded frames (docs/model-format.md,
// "Expression layers"): the region the expression changes (where the frames
// at its peak differ from the still face, above the speech region) and the
// rest image with that region taken from those frames, so that outside the
// mask the expression image is the rest image exactly.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "recording/expression_finder.h"

namespace miketalk {

struct ExpressionLayer {
  cv::Mat image;  // CV_8UC3, the rest image's size
  cv::Mat mask;   // CV_8U, 255 where the expression changes the face
};

// `peak_frames`: the registered model images (CV_8UC3) of the expression's
// frames at full strength; `plate`: the still face (median of many frames);
// `rest`: the rest viseme's model image; `speech`: the region that moves with
// speech (crop coordinates), which the mask never reaches.
ExpressionLayer expressionLayer(const std::vector<cv::Mat>& peak_frames, const cv::Mat& plate,
                                const cv::Mat& rest, const EyeRegions& regions, cv::Rect speech);

}  // namespace miketalk
