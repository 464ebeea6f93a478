// SPDX-License-Identifier: LGPL-2.1-or-later
#include "morph/exposure_average.h"

#include <opencv2/core.hpp>

#include "common/error.h"

namespace miketalk {

void ExposureAverage::render(const RenderFn& render, const std::vector<MorphSample>& samples, cv::Mat& out) {
  if (samples.empty()) throw Error("an exposure needs at least one sub-frame morph", "exposure average");
  if (samples.size() == 1) {
    render(samples[0], out);
    return;
  }
  for (size_t i = 0; i < samples.size(); ++i) {
    render(samples[i], sample_);
    if (sample_.type() != CV_8UC3) throw Error("a sub-frame morph is not a BGR image", "exposure average");
    if (i == 0) {
      sample_.convertTo(sum_, CV_32SC3);
    } else {
      if (sample_.size() != sum_.size()) throw Error("sub-frame morphs differ in size", "exposure average");
      cv::add(sum_, sample_, sum_, cv::noArray(), CV_32S);
    }
  }
  // convertTo rounds to nearest and saturates: the rounded mean.
  sum_.convertTo(out, CV_8U, 1.0 / static_cast<double>(samples.size()));
}

}  // namespace miketalk
