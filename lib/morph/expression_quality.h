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

// Head motion against its truth (issue 11): viseme `mouth`'s image moved by
// the compositor, against the subject rendered with its head moved by the
// same similarity (synth::SyntheticFace::renderMovedHead). Regions from the
// true moved head's matte: `edge` the pixels within 2 px of its anti-aliased
// outline (0 < matte < 255), `head` the rest of the fully covered pixels.
struct HeadMotionCase {
  std::string mouth;   // a viseme: its model image is the mouth frame
  std::string motion;  // "rotate +2 deg", "shift x +7.2 px", ...
  face::FaceState face;
  double psnr_frame = 0, psnr_head = 0, psnr_edge = 0;  // dB, the compositor's frame
  double psnr_head_still = 0, psnr_edge_still = 0;      // dB, the unmoved frame against the same truth
  int head_pixels = 0, edge_pixels = 0;
};

// Mouths {#, aa, oo} times the largest motions the behaviour allows
// (face::HeadMotion: 2 degrees, 1.5% of the height), each alone and together,
// and a small sway. `model` must have a head mask (the default model).
std::vector<HeadMotionCase> headMotionQuality(const std::shared_ptr<const FaceModel>& model,
                                              const synth::SyntheticFace& face);

}  // namespace miketalk::morph
