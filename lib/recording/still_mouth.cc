// SPDX-License-Identifier: LGPL-2.1-or-later
#include "recording/still_mouth.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace miketalk {

double rmsDifference(const cv::Mat& a, const cv::Mat& b) {
  return cv::norm(a, b, cv::NORM_L2) / std::sqrt(double(a.total() * size_t(a.channels())));
}

std::vector<size_t> sameMouthFrames(const cv::Mat& mouth, const std::vector<cv::Mat>& others, double max_rms,
                                    size_t limit) {
  std::vector<std::pair<double, size_t>> near;
  for (size_t k = 0; k < others.size(); ++k) {
    const double d = rmsDifference(mouth, others[k]);
    if (d <= max_rms) near.push_back({d, k});
  }
  std::stable_sort(near.begin(), near.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
  std::vector<size_t> out;
  for (size_t k = 0; k < near.size() && k < limit; ++k) out.push_back(near[k].second);
  return out;
}

}  // namespace miketalk
