// SPDX-License-Identifier: LGPL-2.1-or-later
// Flow concatenation (paper 5.2 and appendix): correspondence across a
// sequence of frames I0..In whose consecutive motions are small, built from
// the flows between neighbours instead of one direct flow across the whole
// (possibly large) displacement.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "flow/flow_estimator.h"

namespace miketalk {

// BACKWARD WARP (paper Figure 9): out(p) = BILINEAR(field, p + along(p)).
// `field` may have any number of float channels; `along` is CV_32FC2 of the
// same size. Points that land outside take the nearest border value (the
// face's border does not move, so its flow continues the edge).
void backwardWarp(const cv::Mat& field, const cv::Mat& along, cv::Mat& out);

// The 3-frame base case, equation 11: C_ac = C_ab + C_bc warped back along C_ab.
void concatenatePair(const cv::Mat& c_ab, const cv::Mat& c_bc, cv::Mat& c_ac);

// Which way the appendix's iteration runs. Both give C_0n.
enum class ConcatOrder {
  kDown,  // CONCATENATION-DOWN (Figure 10): C_(n-1)n, C_(n-2)n, ..., C_0n
  kUp,    // CONCATENATION-UP (Figure 11): C_01, C_02, ..., C_0n
};

// C_0n from the consecutive flows steps[k] = C_k(k+1), k = 0..n-1.
void concatenateFlows(const std::vector<cv::Mat>& steps, ConcatOrder order, cv::Mat& c_0n);

// C_0n of frames[0]..frames[n] (n >= 1) by concatenating the consecutive
// flows computed with `estimator`.
void concatenatedFlow(const std::vector<cv::Mat>& frames, FlowEstimator& estimator, ConcatOrder order,
                      cv::Mat& c_0n);

// The mixed scheme of 5.2: direct flow from frames[0] to frames[split], then
// concatenated flow from frames[split] on to frames[n], joined by equation 11.
// split = n is the plain direct flow; split = 1 is full concatenation.
// `direct` computes the first (possibly large) flow, `steps` the small ones
// between consecutive frames; they may be the same estimator.
void mixedFlow(const std::vector<cv::Mat>& frames, int split, FlowEstimator& direct, FlowEstimator& steps,
               ConcatOrder order, cv::Mat& c_0n);

}  // namespace miketalk
