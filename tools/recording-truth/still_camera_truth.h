// SPDX-License-Identifier: LGPL-2.1-or-later
// The measures of from-video --background on a still-camera take
// (make_recording.py --still-camera): the model's head mask against the
// head's true matte in the reference frame, and the compositor's head motion
// against the subject rendered with its head truly moved, both in the model's
// geometry (the bench's `head-motion` compares with the subject in its own
// geometry, which a model from video does not share).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "model/face_model.h"
#include "recording/face_layout.h"
#include "synth/synthetic_face.h"

namespace miketalk {

struct StillCameraTruth {
  const synth::SyntheticFace* face = nullptr;  // at the recording's size
  FaceLayout layout;                           // the report's
  cv::Matx23d reference_pose;                  // the head's pose in the reference frame (render -> frame)
  double gain = 1;                             // the reference frame's brightness
  synth::Articulation reference;               // the reference frame's true articulation
};

// Prints JSON members (each line ending in ",\n"): head_mask_iou,
// head_mask_pixels, head_mask_true_pixels, head_mask_coverage_error (mean
// |model - truth| / 255 over the image), and head_motion_* (mean PSNR over
// motions and mouths: the compositor's frame, the unmoved frame, in the head
// and whole). `mouths`: model viseme name and its exemplar's true articulation.
void printStillCameraMeasures(const std::shared_ptr<const FaceModel>& model, const StillCameraTruth& t,
                              const std::vector<std::pair<std::string, synth::Articulation>>& mouths);

}  // namespace miketalk
