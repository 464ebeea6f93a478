// SPDX-License-Identifier: LGPL-2.1-or-later
// The head's matte from an empty plate (docs/recording.md, "The head mask"):
// the recording alone cannot tell the head from what is behind it (a still
// head over a flat wall differs from it nowhere over time), but a still image
// or short video of the empty scene, shot from the same camera position, can:
// the head is where the reference frame differs from the plate. The
// difference alone has holes where the head's colour meets the background's
// and specks where noise crosses the threshold, so it seeds OpenCV's GrabCut,
// whose colour models and smoothness term close them along the real edges.
#pragma once

#include <opencv2/core.hpp>

namespace miketalk {

// Grey levels (largest channel, after a 1 px blur of both): a pixel of the
// reference that differs from the plate by this much shows something that is
// not in the empty scene.
constexpr int kPlateDifference = 20;

// The share of `frame`'s pixels (CV_8UC3) that differ from `plate` (the same
// size) by kPlateDifference or more, measured at most 480 rows tall.
double differingShare(const cv::Mat& frame, const cv::Mat& plate);

// The head's matte in a model-sized reference image: `reference` and `plate`
// are CV_8UC3 of one size (the model's crop of the reference frame and of the
// empty plate); `sure_head` a box certainly on the head (the registration's
// stable region: eyes, brows, nose, forehead). Returns CV_8U: 255 on the head
// (everything connected to `sure_head` that is not in the plate, holes
// filled), 0 elsewhere, the coverage on its 1-2 px edge. Throws
// miketalk::Error when the reference does not differ from the plate at the
// head (the plate shows the person, or is not the scene).
cv::Mat headMatteFromPlate(const cv::Mat& reference, const cv::Mat& plate, cv::Rect sure_head);

// Where `image` (CV_8UC3) differs from `plate` (its size) by
// kPlateDifference or more: what of the person one frame shows (CV_8U, 255),
// an open mouth's chin below the rest pose's matte included.
cv::Mat differingPixels(const cv::Mat& image, const cv::Mat& plate);

// A model image with the plate behind the head: the image where the matte is
// (grown by 2 px) or where its own frame showed the person (`shown`: that
// frame's differingPixels, registered as the image was) within a tenth of the
// image's height of the matte, the plate elsewhere, blended over 1 px. With
// a still camera the registered frames carry what is behind the head moved
// against it (the neck, the shoulders, the wall); the model's images must
// show it where background.png has it, or head motion would move it too.
// `shown` may be empty (the matte alone).
cv::Mat onBackground(const cv::Mat& image, const cv::Mat& plate, const cv::Mat& matte, const cv::Mat& shown);

}  // namespace miketalk
