// SPDX-License-Identifier: LGPL-2.1-or-later
// The morph of paper 5.3-5.4 written as plainly as possible over the whole
// frame: one full-size image per step, cv::medianBlur for the median. It is
// the specification MorphRenderer (pair_morph.h) is tested against byte for
// byte, and the bench's measure of what the region restriction saves.
#pragma once

#include <opencv2/core.hpp>

#include "morph/pair_morph.h"

namespace miketalk::morph {

// i0, i1 CV_8UC3; c0 = C_01, c1 = C_10 CV_32FC2, all of one size; alpha in [0, 1].
// options.restrictToRegion is ignored (this is the full frame by definition).
void referenceMorph(const cv::Mat& i0, const cv::Mat& i1, const cv::Mat& c0, const cv::Mat& c1, double alpha,
                    const MorphOptions& options, cv::Mat& out, MorphStages* stages = nullptr);

}  // namespace miketalk::morph
