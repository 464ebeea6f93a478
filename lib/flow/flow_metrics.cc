// SPDX-License-Identifier: LGPL-2.1-or-later
#include "flow/flow_metrics.h"

#include <algorithm>
#include <cmath>

namespace miketalk {

EndpointError endpointError(const cv::Mat& estimate, const cv::Mat& truth, const cv::Mat& mask) {
  CV_Assert(estimate.type() == CV_32FC2 && truth.type() == CV_32FC2 && estimate.size() == truth.size());
  CV_Assert(mask.empty() || (mask.type() == CV_8U && mask.size() == truth.size()));
  EndpointError e;
  double sum = 0;
  for (int y = 0; y < truth.rows; ++y) {
    const cv::Vec2f* a = estimate.ptr<cv::Vec2f>(y);
    const cv::Vec2f* b = truth.ptr<cv::Vec2f>(y);
    const uchar* m = mask.empty() ? nullptr : mask.ptr<uchar>(y);
    for (int x = 0; x < truth.cols; ++x) {
      if (m != nullptr && m[x] == 0) continue;
      const double err = std::hypot(double(a[x][0]) - b[x][0], double(a[x][1]) - b[x][1]);
      sum += err;
      e.max = std::max(e.max, err);
      ++e.count;
    }
  }
  e.mean = e.count > 0 ? sum / e.count : 0;
  return e;
}

double maxDisplacement(const cv::Mat& flow) {
  CV_Assert(flow.type() == CV_32FC2);
  double best = 0;
  for (int y = 0; y < flow.rows; ++y) {
    const cv::Vec2f* f = flow.ptr<cv::Vec2f>(y);
    for (int x = 0; x < flow.cols; ++x)
      best = std::max(best, double(f[x][0]) * f[x][0] + double(f[x][1]) * f[x][1]);
  }
  return std::sqrt(best);
}

}  // namespace miketalk
