// SPDX-License-Identifier: LGPL-2.1-or-later
// The synthetic subject's expression layers (docs/synthetic-subject.md,
// "Expressions"): the rest face with one expression at full strength, and the
// mask of the region it changes, as `miketalk-synth expressions` writes them
// for `miketalk-model build --expressions`.
#pragma once

#include <string>

#include <opencv2/core.hpp>

#include "synth/synthetic_face.h"

namespace miketalk::synth {

// The rest pose ('#') with expression `name` (blink, brow, gaze-left,
// gaze-right) at full strength; throws miketalk::Error for other names.
Articulation expressionPose(const std::string& name);

// CV_8U, 255 where `pose` differs from `rest`: the true correspondence moves
// the pixel by more than 0.25 px or the two renders differ by more than one
// grey level, grown by 2 px.
void changedRegion(const SyntheticFace& face, const Articulation& rest, const Articulation& pose,
                   cv::Mat& mask);

}  // namespace miketalk::synth
