// SPDX-License-Identifier: LGPL-2.1-or-later
// A motion-blurred frame: the mean of several sub-frame morphs (the shutter,
// docs/lip-sync.md "Shutter"). One sample is rendered as it is, so a sharp
// frame costs one morph and no more.
#pragma once

#include <exception>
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

  // The same bytes with the samples cut into as many runs in order as there
  // are renderers (at most one run a sample), run k rendered by renderers[k]
  // on cv::parallel_for_: each renderer keeps its own caches and is called
  // by one thread at a time, so renderers that are not thread-safe work as
  // long as each is given once. The sum is of integers, so the order of the
  // parts does not change the mean. An exception from a renderer is
  // rethrown here, after the others have finished.
  void render(const std::vector<RenderFn>& renderers, const std::vector<MorphSample>& samples, cv::Mat& out);

 private:
  struct Part {
    cv::Mat sample;  // one sub-frame morph
    cv::Mat sum;     // CV_32SC3 running sum
  };
  // Adds samples [begin, end) rendered by `render` into part.sum.
  static void sumRun(const RenderFn& render, const std::vector<MorphSample>& samples, size_t begin,
                     size_t end, Part& part);
  std::vector<Part> parts_;
};

}  // namespace miketalk
