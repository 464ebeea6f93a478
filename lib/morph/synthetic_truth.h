// SPDX-License-Identifier: LGPL-2.1-or-later
// Ground truth for the morph from the synthetic subject (lib/synth): a
// FaceModel whose flows are the subject's true correspondences, and the true
// in-between of two visemes, render(lerp(A, B, alpha)).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "face/face_state.h"
#include "model/face_model.h"
#include "synth/synthetic_face.h"

namespace miketalk::morph {

class SyntheticTruth {
 public:
  explicit SyntheticTruth(cv::Size size = {synth::SyntheticFace::kDefaultWidth,
                                           synth::SyntheticFace::kDefaultHeight});

  // The 16 visemes in synth::visemeNames() order, rendered once; flow(i, j)
  // is the true correspondence (computed on each call, as a model decodes).
  std::shared_ptr<const FaceModel> model() const { return model_; }
  const synth::SyntheticFace& face() const { return *face_; }

  // The true in-between of visemes `from` and `to` (by name) at alpha.
  void inBetween(const std::string& from, const std::string& to, double alpha, cv::Mat& out) const;
  // The same over `region` only (out has the region's size): truths compared
  // over the mouth box cost the box (synth::SyntheticFace::renderRegion).
  void inBetween(const std::string& from, const std::string& to, double alpha, cv::Rect region,
                 cv::Mat& out) const;

  // The head motion of a FaceState as the transform of the head's points to
  // the image: a rotation by head_angle_deg counter-clockwise on screen (y
  // down) about `pivot`, then a shift by (head_dx_px, head_dy_px).
  static cv::Matx23d headMotion(const face::FaceState& state, cv::Point2d pivot);
  // Viseme `mouth` with its head moved by `state` about `pivot`, and the
  // moved head's matte: the truth for the compositor's head motion.
  void movedHead(const std::string& mouth, const face::FaceState& state, cv::Point2d pivot, cv::Mat& bgr,
                 cv::Mat& matte) const;

  // The rectangle where any viseme differs from '#', with a margin: the
  // mouth, lips, jaw and chin; everything else is the same in every image.
  cv::Rect mouthBox() const { return mouth_; }

 private:
  std::shared_ptr<const synth::SyntheticFace> face_;
  std::shared_ptr<const FaceModel> model_;
  cv::Rect mouth_;
};

}  // namespace miketalk::morph
