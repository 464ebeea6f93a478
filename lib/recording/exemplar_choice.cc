// SPDX-License-Identifier: LGPL-2.1-or-later
#include "recording/exemplar_choice.h"

#include <limits>

namespace miketalk {
namespace {

ImageAt from(const std::vector<cv::Mat>& images) {
  return [&images](size_t k) { return images.at(k); };
}

}  // namespace

int medoidIndex(const std::vector<cv::Mat>& mouths) { return medoidIndex(mouths.size(), from(mouths)); }

int medoidIndex(size_t n, const ImageAt& at) {
  if (n == 0) return -1;
  std::vector<double> sum(n, 0.0);
  for (size_t a = 0; a < n; ++a) {
    const cv::Mat ma = at(a);
    for (size_t b = a + 1; b < n; ++b) {
      const double d = cv::norm(ma, at(b), cv::NORM_L2);
      sum[a] += d, sum[b] += d;
    }
  }
  int best = 0;
  for (size_t k = 1; k < n; ++k) {
    if (sum[k] < sum[size_t(best)]) best = int(k);
  }
  return best;
}

cv::Mat meanImage(const std::vector<cv::Mat>& images) { return meanImage(images.size(), from(images)); }

cv::Mat meanImage(size_t n, const ImageAt& at) {
  const cv::Mat first = at(0);
  const int channels = first.channels();
  cv::Mat sum = cv::Mat::zeros(first.size(), CV_MAKETYPE(CV_64F, channels));
  cv::Mat f;
  for (size_t k = 0; k < n; ++k) {
    (k == 0 ? first : at(k)).convertTo(f, sum.type());
    sum += f;
  }
  cv::Mat out;
  sum.convertTo(out, CV_MAKETYPE(CV_32F, channels), 1.0 / double(n));
  return out;
}

int mostDistinctIndex(const std::vector<cv::Mat>& pool, const cv::Mat& typical, const cv::Mat& mean) {
  return mostDistinctIndex(pool.size(), from(pool), typical, mean);
}

int mostDistinctIndex(size_t n, const ImageAt& at, const cv::Mat& typical, const cv::Mat& mean) {
  if (n == 0) return -1;
  cv::Mat t, d;
  typical.convertTo(t, mean.type());
  cv::subtract(t, mean, d);
  const double dn = cv::norm(d);
  if (dn <= 0) return medoidIndex(n, at);
  d /= dn;
  int best = -1;
  double best_along = -std::numeric_limits<double>::infinity();
  cv::Mat x;
  for (size_t k = 0; k < n; ++k) {
    at(k).convertTo(x, mean.type());
    x -= mean;
    const double along = x.dot(d);
    if (along > best_along) best_along = along, best = int(k);
  }
  return best;
}

}  // namespace miketalk
