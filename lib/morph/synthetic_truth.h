// SPDX-License-Identifier: LGPL-2.1-or-later
// Ground truth for the morph from the synthetic subject (lib/synth): a
// FaceModel whose flows are the subject's true correspondences, and the true
// in-between of two visemes, render(lerp(A, B, alpha)).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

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

  // The rectangle where any viseme differs from '#', with a margin: the
  // mouth, lips, jaw and chin; everything else is the same in every image.
  cv::Rect mouthBox() const { return mouth_; }

 private:
  std::shared_ptr<const synth::SyntheticFace> face_;
  std::shared_ptr<const FaceModel> model_;
  cv::Rect mouth_;
};

}  // namespace miketalk::morph
