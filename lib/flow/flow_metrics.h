// SPDX-License-Identifier: LGPL-2.1-or-later
// Measures of a flow field against ground truth (docs/optical-flow.md).
#pragma once

#include <opencv2/core.hpp>

namespace miketalk {

struct EndpointError {
  double mean = 0;      // mean |estimate - truth| over the counted pixels, px
  double max = 0;       // largest endpoint error among them, px
  long long count = 0;  // pixels counted
};

// Endpoint error over the pixels where `mask` (CV_8U) is non-zero; an empty
// mask counts every pixel. Flows are CV_32FC2 of one size.
EndpointError endpointError(const cv::Mat& estimate, const cv::Mat& truth, const cv::Mat& mask = {});

// Largest |flow(p)| over the field, px.
double maxDisplacement(const cv::Mat& flow);

}  // namespace miketalk
