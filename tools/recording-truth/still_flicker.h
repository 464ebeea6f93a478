// SPDX-License-Identifier: LGPL-2.1-or-later
// Flicker of the still face in a rendered sentence: the mean absolute change
// from frame to frame over the pixels that do not move with speech. A model
// whose images each carry their own recorded noise there shimmers as the
// morph cross-fades from one image to the next; a model with one clean still
// face there does not (docs/recording.md, "A clean face"). Which pixels are
// still comes from the truth, not from the model: those where the true
// renders of all the exemplars' poses agree.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace miketalk {

struct StillFlicker {
  int frames = 0;               // frames read
  int still_pixels = 0;         // pixels of the whole image counted
  int still_speech_pixels = 0;  // of those, the ones inside the speech region
  double whole = 0;             // mean |frame t - frame t-1| (grey levels, all channels) over still pixels
  double speech = 0;            // the same over the still pixels of the speech region
};

// The still pixels: where every one of `true_stills` (CV_8UC3, the model's
// size) is within 1 grey level of the first in every channel, less 2 px at
// their edges.
cv::Mat stillPixels(const std::vector<cv::Mat>& true_stills);

// `raw`: BGR frames of `size`, one after the other (vismorph's output through
// videoconvert to BGR, written by filesink). Throws miketalk::Error when the
// file is not a whole number of frames or has fewer than two.
StillFlicker measureStillFlicker(const std::string& raw, cv::Size size, const cv::Mat& still,
                                 cv::Rect speech);

}  // namespace miketalk
