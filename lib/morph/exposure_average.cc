// SPDX-License-Identifier: LGPL-2.1-or-later
#include "morph/exposure_average.h"

#include <algorithm>

#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>

#include "common/error.h"

namespace miketalk {

void ExposureAverage::sumRun(const RenderFn& render, const std::vector<MorphSample>& samples, size_t begin,
                             size_t end, Part& part) {
  for (size_t i = begin; i < end; ++i) {
    render(samples[i], part.sample);
    if (part.sample.type() != CV_8UC3)
      throw Error("a sub-frame morph is not a BGR image", "exposure average");
    if (i == begin) {
      part.sample.convertTo(part.sum, CV_32SC3);
    } else {
      if (part.sample.size() != part.sum.size())
        throw Error("sub-frame morphs differ in size", "exposure average");
      cv::add(part.sum, part.sample, part.sum, cv::noArray(), CV_32S);
    }
  }
}

void ExposureAverage::render(const RenderFn& render, const std::vector<MorphSample>& samples, cv::Mat& out) {
  this->render(std::vector<RenderFn>{render}, samples, out);
}

void ExposureAverage::render(const std::vector<RenderFn>& renderers, const std::vector<MorphSample>& samples,
                             cv::Mat& out) {
  if (samples.empty()) throw Error("an exposure needs at least one sub-frame morph", "exposure average");
  if (renderers.empty()) throw Error("an exposure needs a renderer", "exposure average");
  if (samples.size() == 1) {
    renderers[0](samples[0], out);
    return;
  }
  const size_t n = samples.size(), parts = std::min(renderers.size(), n);
  parts_.resize(std::max(parts_.size(), parts));
  // Run k is samples [k n / parts, (k + 1) n / parts).
  auto run = [&](size_t k) { sumRun(renderers[k], samples, k * n / parts, (k + 1) * n / parts, parts_[k]); };
  if (parts == 1) {
    run(0);
  } else {
    std::vector<std::exception_ptr> failed(parts);
    cv::parallel_for_(cv::Range(0, int(parts)), [&](const cv::Range& r) {
      for (int k = r.start; k < r.end; ++k) {
        try {
          run(size_t(k));
        } catch (...) {
          failed[size_t(k)] = std::current_exception();
        }
      }
    });
    for (const std::exception_ptr& e : failed)
      if (e) std::rethrow_exception(e);
    for (size_t k = 1; k < parts; ++k) {
      if (parts_[k].sum.size() != parts_[0].sum.size())
        throw Error("sub-frame morphs differ in size", "exposure average");
      cv::add(parts_[0].sum, parts_[k].sum, parts_[0].sum, cv::noArray(), CV_32S);
    }
  }
  // convertTo rounds to nearest and saturates: the rounded mean.
  parts_[0].sum.convertTo(out, CV_8U, 1.0 / static_cast<double>(n));
}

}  // namespace miketalk
