// SPDX-License-Identifier: LGPL-2.1-or-later
#include "recording/exemplar_choice.h"

#include <limits>

namespace miketalk {

int medoidIndex(const std::vector<cv::Mat>& mouths) {
  const size_t n = mouths.size();
  if (n == 0) return -1;
  std::vector<double> sum(n, 0.0);
  for (size_t a = 0; a < n; ++a) {
    for (size_t b = a + 1; b < n; ++b) {
      const double d = cv::norm(mouths[a], mouths[b], cv::NORM_L2);
      sum[a] += d, sum[b] += d;
    }
  }
  int best = 0;
  for (size_t k = 1; k < n; ++k) {
    if (sum[k] < sum[size_t(best)]) best = int(k);
  }
  return best;
}

cv::Mat meanImage(const std::vector<cv::Mat>& images) {
  cv::Mat sum = cv::Mat::zeros(images.at(0).size(), CV_MAKETYPE(CV_64F, images[0].channels()));
  cv::Mat f;
  for (const cv::Mat& m : images) {
    m.convertTo(f, sum.type());
    sum += f;
  }
  cv::Mat out;
  sum.convertTo(out, CV_MAKETYPE(CV_32F, images[0].channels()), 1.0 / double(images.size()));
  return out;
}

int mostDistinctIndex(const std::vector<cv::Mat>& pool, const cv::Mat& typical, const cv::Mat& mean) {
  if (pool.empty()) return -1;
  cv::Mat t, d;
  typical.convertTo(t, mean.type());
  cv::subtract(t, mean, d);
  const double dn = cv::norm(d);
  if (dn <= 0) return medoidIndex(pool);
  d /= dn;
  int best = -1;
  double best_along = -std::numeric_limits<double>::infinity();
  cv::Mat x;
  for (size_t k = 0; k < pool.size(); ++k) {
    pool[k].convertTo(x, mean.type());
    x -= mean;
    const double along = x.dot(d);
    if (along > best_along) best_along = along, best = int(k);
  }
  return best;
}

}  // namespace miketalk
