// SPDX-License-Identifier: LGPL-2.1-or-later
// Renders a FaceState (lib/face/face_state.h) over a mouth frame with a
// model's expression layers (lib/model/expression_layers.h,
// docs/morph.md "Expression layers"):
//
//  1. gaze: a morph (paper 5.3-5.4, the pair morph of pair_morph.h) from rest
//     toward gaze-left (gaze < 0) or gaze-right (gaze > 0) at |gaze|;
//  2. brow, then blink: a morph from the frame so far toward the expression
//     at its amount;
//     each morph runs on the bounding box of the layer's mask only and is
//     blended into the frame through the mask, feathered;
//  3. head motion: a similarity warp (cv::warpAffine, bilinear, sub-pixel) of
//     the head over the model's background, about the head's pivot: the head
//     premultiplied by the frame's matte (the head mask, raised where the
//     frame differs from the background: an open mouth's chin) is warped
//     with it and composited over the background once (docs/living-face.md,
//     "Head motion against the truth"); the whole frame when the model has
//     no head mask. Done by parts for the same bytes (head_warp.h: the
//     background left alone, the solid head one remap), from premultiplied
//     rows kept while the frame's rows hold (head_composite.h).
//
// A FaceState at rest returns the mouth frame unchanged, byte for byte; a
// model without expression layers ignores blink, brow and gaze.
#pragma once

#include <memory>

#include <opencv2/core.hpp>

#include "face/face_state.h"
#include "model/face_model.h"

namespace miketalk {

class ExpressionCompositor {
 public:
  // Keeps the model (its layers are shared, not copied). Throws
  // miketalk::Error when the layers are inconsistent with the model's size.
  explicit ExpressionCompositor(std::shared_ptr<const FaceModel> model);
  ~ExpressionCompositor();
  ExpressionCompositor(const ExpressionCompositor&) = delete;
  ExpressionCompositor& operator=(const ExpressionCompositor&) = delete;

  // Whether the model has layers for blink, brow and gaze (each may be absent).
  bool hasBlink() const;
  bool hasBrow() const;
  bool hasGaze() const;
  bool hasHeadMask() const;

  // The point the head rotates about, in pixels of the model's image: the
  // head mask's centre column at 80% of its height (about the chin), or the
  // frame's centre without a head mask.
  cv::Point2d headPivot() const;

  // out = `mouth` (CV_8UC3 BGR at the model's size, the rendered mouth frame)
  // with `state` applied. `out` may be `mouth` itself (composited in place);
  // at rest it is a copy of `mouth` (or untouched when it is `mouth`).
  // Values are clamped to FaceState's ranges (the head's angle to +-180
  // degrees, its shift to +-the image's size); non-finite values throw
  // miketalk::Error naming the field. Not thread-safe: it keeps workspaces
  // (one compositor per rendering thread; they share the model).
  void compose(const cv::Mat& mouth, const face::FaceState& state, cv::Mat& out);

  // Whether the next compose() may split rows over cv::parallel_for_ (same bytes either way).
  void setParallel(bool allowed);

  // Whether compose() works the plain way: every frame from scratch (no
  // premultiplied head rows or expression pairs kept from earlier frames) and
  // the head's per-pixel loops written out (head_composite.h's *Plain). The
  // same bytes as the default fast way: the specification the tests hold it
  // to, and the bench's baseline (`miketalk-bench living-face`).
  void setPlain(bool plain);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace miketalk
