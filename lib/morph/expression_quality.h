// SPDX-License-Identifier: LGPL-2.1-or-later
// The expression compositor against the synthetic subject's truth
// (docs/morph.md, "Expression layers"): a mouth frame (a viseme, or the morph
// of a transition) composited with a FaceState, against the subject rendered
// with the mouth pose and the expressions together.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "face/face_state.h"
#include "model/face_model.h"
#include "synth/synthetic_face.h"

namespace miketalk::morph {

struct ExpressionCase {
  std::string mouth;  // "aa", or "aa>i@0.5" for the morph of a transition at alpha
  std::string state;  // "blink 1", "gaze -0.5 + blink 0.6", ...
  face::FaceState face;
  double psnr_frame = 0;        // dB, whole frame
  double psnr_eyes = 0;         // dB, the box of the expressions' masks
  double psnr_eyes_before = 0;  // dB, the same box of the mouth frame without expressions
};

// The cases of the table: mouths {#, p, aa, i, oo, f, aa>i@0.5, oo>e@0.3}
// times blink, brow and gaze states alone and together. `model` must be the
// default model (the synthetic subject's, with expression layers) and `face`
// the subject at its size. Throws miketalk::Error for a model without the
// four expression layers.
std::vector<ExpressionCase> expressionQuality(const std::shared_ptr<const FaceModel>& model,
                                              const synth::SyntheticFace& face);

// The box of all the expressions' masks (where the eyes and brows change).
cv::Rect expressionBox(const FaceModel& model);

}  // namespace miketalk::morph
