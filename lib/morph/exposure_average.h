// SPDX-License-Identifier: LGPL-2.1-or-later
// A motion-blurred frame: the mean of several sub-frame morphs (the shutter,
// docs/lip-sync.md "Shutter"). One sample is rendered as it is, so a sharp
// frame costs one morph and no more.
#pragma once

#include <functional>
#include <vector>

#include <opencv2/core.hpp>

#include "morph/multi_morph.h"

namespace miketalk {

struct MorphSample {
  int from = 0;
  int to = 0;
  double alpha = 0.0;
  // Coarticulation: when not empty, this blend instead of from -> to at alpha.
  std::vector<morph::VisemeWeight> blend;
};

class ExposureAverage {
 public:
  // Renders one sample into a CV_8UC3 image of the frame's size.
  using RenderFn = std::function<void(const MorphSample& sample, cv::Mat& out)>;

  // out = the rounded per-channel mean of the samples' images (CV_8UC3);
  // one sample renders straight into out. Throws miketalk::Error for no
  // samples or images of different sizes.
  void render(const RenderFn& render, const std::vector<MorphSample>& samples, cv::Mat& out);

 private:
  cv::Mat sample_;  // one sub-frame morph
  cv::Mat sum_;     // CV_32SC3 running sum
};

}  // namespace miketalk
