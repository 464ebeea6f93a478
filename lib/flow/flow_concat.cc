// SPDX-License-Identifier: LGPL-2.1-or-later
#include "flow/flow_concat.h"

#include <opencv2/imgproc.hpp>

#include "common/error.h"

namespace miketalk {
namespace {

// Sampling positions p + d(p) as the absolute map cv::remap wants.
void absoluteMap(const cv::Mat& along, cv::Mat& map) {
  map.create(along.size(), CV_32FC2);
  for (int y = 0; y < along.rows; ++y) {
    const cv::Vec2f* d = along.ptr<cv::Vec2f>(y);
    cv::Vec2f* m = map.ptr<cv::Vec2f>(y);
    for (int x = 0; x < along.cols; ++x) m[x] = cv::Vec2f(x + d[x][0], y + d[x][1]);
  }
}

void checkSteps(const std::vector<cv::Mat>& steps) {
  if (steps.empty()) throw Error("flow concatenation needs at least one flow");
  for (const cv::Mat& s : steps) {
    if (s.type() != CV_32FC2 || s.size() != steps[0].size()) {
      throw Error("flow concatenation needs CV_32FC2 flows of one size");
    }
  }
}

}  // namespace

void backwardWarp(const cv::Mat& field, const cv::Mat& along, cv::Mat& out) {
  CV_Assert(along.type() == CV_32FC2 && field.size() == along.size());
  cv::Mat map;
  absoluteMap(along, map);
  // remap is OpenCV's BILINEAR backward warp; `out` must not alias `field`.
  cv::Mat result;
  cv::remap(field, result, map, cv::noArray(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  out = result;
}

void concatenatePair(const cv::Mat& c_ab, const cv::Mat& c_bc, cv::Mat& c_ac) {
  cv::Mat warped;
  backwardWarp(c_bc, c_ab, warped);
  cv::add(c_ab, warped, c_ac);
}

void concatenateFlows(const std::vector<cv::Mat>& steps, ConcatOrder order, cv::Mat& c_0n) {
  checkSteps(steps);
  const int n = static_cast<int>(steps.size());
  cv::Mat acc = steps[order == ConcatOrder::kDown ? n - 1 : 0].clone();
  if (order == ConcatOrder::kDown) {
    // acc = C_(i+1)n; C_in = C_i(i+1) + warp(C_(i+1)n along C_i(i+1)).
    for (int i = n - 2; i >= 0; --i) concatenatePair(steps[i], acc, acc);
  } else {
    // acc = C_0(i-1); C_0i = C_0(i-1) + warp(C_(i-1)i along C_0(i-1)).
    for (int i = 1; i < n; ++i) concatenatePair(acc, steps[i], acc);
  }
  c_0n = acc;
}

void concatenatedFlow(const std::vector<cv::Mat>& frames, FlowEstimator& estimator, ConcatOrder order,
                      cv::Mat& c_0n) {
  if (frames.size() < 2) throw Error("flow concatenation needs at least two frames");
  std::vector<cv::Mat> steps(frames.size() - 1);
  for (size_t k = 0; k + 1 < frames.size(); ++k) estimator.compute(frames[k], frames[k + 1], steps[k]);
  concatenateFlows(steps, order, c_0n);
}

void mixedFlow(const std::vector<cv::Mat>& frames, int split, FlowEstimator& direct_estimator,
               FlowEstimator& step_estimator, ConcatOrder order, cv::Mat& c_0n) {
  const int n = static_cast<int>(frames.size()) - 1;
  if (n < 1 || split < 1 || split > n) {
    throw Error("mixed flow needs 1 <= split <= n (frames " + std::to_string(n + 1) + ", split " +
                std::to_string(split) + ")");
  }
  cv::Mat direct;
  (split == 1 ? step_estimator : direct_estimator).compute(frames[0], frames[split], direct);
  if (split == n) {
    c_0n = direct;
    return;
  }
  cv::Mat rest;
  std::vector<cv::Mat> tail(frames.begin() + split, frames.end());
  concatenatedFlow(tail, step_estimator, order, rest);
  concatenatePair(direct, rest, c_0n);
}

}  // namespace miketalk
