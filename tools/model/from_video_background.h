// SPDX-License-Identifier: LGPL-2.1-or-later
// from-video --background EMPTY (docs/recording.md, "The head mask"): the
// empty scene, shot from the camera position of the recording, gives the
// model a head mask and a background, so that the head can move over it as
// the default model's does.
#pragma once

#include <string>

#include <opencv2/core.hpp>

#include "recording/face_layout.h"
#include "recording/head_registration.h"

namespace miketalk {

struct EmptyPlate {
  cv::Mat background;          // CV_8UC3, the model's crop of the empty scene
  cv::Mat working;             // CV_8UC3, the empty scene's whole working image (FaceLayout::working_image)
  cv::Mat matte;               // CV_8U, the head's matte in the reference (model geometry)
  double differing_share = 0;  // of the whole frame that differs from the plate
};

// Reads `path` (a still image, or a video of which up to 25 frames' median is
// taken: less noise) and makes the matte against the reference frame
// (full-size, as decoded). Throws miketalk::Error naming `path` for a file
// OpenCV cannot read, a size other than the recording's, a scene that is not
// the recording's (it differs almost everywhere) or one with the person in it.
EmptyPlate emptyPlate(const std::string& path, const cv::Mat& reference_frame, const FaceLayout& layout);

// What of the person a frame shows (its working image, its registration's
// gain applied, against the plate's), registered as its image is: CV_8U in
// model geometry, for onBackground.
cv::Mat shownPerson(const cv::Mat& working, const HeadRegistration& reg, const HeadRegistrar& registrar,
                    const EmptyPlate& plate);

}  // namespace miketalk
