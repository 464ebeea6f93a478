// SPDX-License-Identifier: LGPL-2.1-or-later
// Where the face is in a recording and which parts of it to use: OpenCV's
// frontal-face cascade finds the face once (no tracking: head stabilisation
// takes care of the motion after that), and fixed proportions of that box give
// the model's crop, the mouth region (left out of the registration, where the
// exemplars are compared) and the stable region (eyes, brows, nose, forehead)
// that registration uses.
#pragma once

#include <optional>
#include <string>

#include <opencv2/core.hpp>

namespace miketalk {

// The largest frontal face in `bgr`, or none. Throws miketalk::Error when the
// cascade file (opencv-data's haarcascade_frontalface_default.xml) is missing.
std::optional<cv::Rect> detectFace(const cv::Mat& bgr);

// Everything in working coordinates: the frame's `source` rectangle (the crop
// plus a margin, may reach past the frame: replicated there) resampled to
// `working` size. The model's images are the `crop` rectangle of a registered
// working image.
struct FaceLayout {
  cv::Rect face;       // the detected box, in frame pixels
  cv::Rect2d source;   // frame pixels read for a working image
  double scale = 1;    // working pixels per frame pixel
  cv::Size working;    // working image size
  cv::Rect crop;       // the model image inside the working image (even sides)
  cv::Rect mouth;      // mouth and jaw, inside crop coordinates of the working image
  cv::Rect speech;     // all that moves with speech (lower face, full width), crop coordinates
  double feather = 0;  // px over which the speech region blends into the still face
  cv::Rect stable;     // eyes, brows, nose, forehead: registration's region (working coords)

  // The working image of a frame (INTER_AREA when shrinking, linear otherwise).
  cv::Mat working_image(const cv::Mat& frame) const;
  // Working -> frame pixel coordinates, and back.
  cv::Point2d toFrame(cv::Point2d w) const { return {source.x + w.x / scale, source.y + w.y / scale}; }
  cv::Point2d toWorking(cv::Point2d f) const { return {(f.x - source.x) * scale, (f.y - source.y) * scale}; }
};

// The layout for a face box in a frame of `frame_size`, the model image
// `height` px tall (even; its width follows the face's proportions, even).
FaceLayout faceLayout(cv::Rect face, cv::Size frame_size, int height);

}  // namespace miketalk
