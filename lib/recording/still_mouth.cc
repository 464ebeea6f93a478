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
  SameMouthSearch search(mouth, max_rms, limit);
  for (size_t k = 0; k < others.size(); ++k) search.offer(others[k], k);
  return search.found();
}

SameMouthSearch::SameMouthSearch(const cv::Mat& mouth, double max_rms, size_t limit)
    : mouth_(mouth), max_rms_(max_rms), limit_(limit) {}

void SameMouthSearch::offer(const cv::Mat& other, size_t id) {
  const double d = rmsDifference(mouth_, other);
  if (d > max_rms_) return;
  // After every one offered before with a difference no larger: the order a
  // stable sort of all of them would give.
  const auto at = std::upper_bound(near_.begin(), near_.end(), d,
                                   [](double x, const std::pair<double, size_t>& e) { return x < e.first; });
  if (size_t(at - near_.begin()) >= limit_) return;
  near_.insert(at, {d, id});
  if (near_.size() > limit_) near_.pop_back();
}

std::vector<size_t> SameMouthSearch::found() const {
  std::vector<size_t> out;
  for (const auto& [d, id] : near_) out.push_back(id);
  return out;
}

}  // namespace miketalk
