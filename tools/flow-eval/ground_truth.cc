// SPDX-License-Identifier: LGPL-2.1-or-later
#include "ground_truth.h"

#include <cmath>

#include "common/error.h"

namespace miketalk::floweval {

GroundTruth::GroundTruth() : names_(synth::visemeNames()) {
  images_.resize(names_.size());
  for (size_t v = 0; v < names_.size(); ++v) face_.render(synth::visemeArticulation(names_[v]), images_[v]);
}

int GroundTruth::index(const std::string& name) const {
  for (size_t v = 0; v < names_.size(); ++v) {
    if (names_[v] == name) return int(v);
  }
  throw Error("not a viseme of the synthetic subject", name);
}

const Truth& GroundTruth::truth(int from, int to) {
  auto it = truths_.find({from, to});
  if (it != truths_.end()) return it->second;
  Truth t;
  face_.correspondence(synth::visemeArticulation(names_[size_t(from)]),
                       synth::visemeArticulation(names_[size_t(to)]), t.flow, t.valid);
  t.moving = cv::Mat::zeros(t.valid.size(), CV_8U);
  for (int y = 0; y < t.flow.rows; ++y) {
    const cv::Vec2f* f = t.flow.ptr<cv::Vec2f>(y);
    const uchar* v = t.valid.ptr<uchar>(y);
    uchar* m = t.moving.ptr<uchar>(y);
    for (int x = 0; x < t.flow.cols; ++x) {
      if (!v[x]) continue;
      const double d = std::hypot(f[x][0], f[x][1]);
      if (d > 0.5) m[x] = 255;
      t.max_displacement = std::max(t.max_displacement, d);
    }
  }
  return truths_.emplace(std::make_pair(from, to), std::move(t)).first->second;
}

std::vector<cv::Mat> GroundTruth::frames(int from, int to, int n) const {
  const auto& a = synth::visemeArticulation(names_[size_t(from)]);
  const auto& b = synth::visemeArticulation(names_[size_t(to)]);
  std::vector<cv::Mat> out(size_t(n) + 1);
  out[0] = images_[size_t(from)];
  out[size_t(n)] = images_[size_t(to)];
  for (int k = 1; k < n; ++k) face_.render(synth::lerp(a, b, float(k) / float(n)), out[size_t(k)]);
  return out;
}

std::vector<std::pair<int, int>> allPairs(int n) {
  std::vector<std::pair<int, int>> pairs;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      if (i != j) pairs.push_back({i, j});
  return pairs;
}

std::vector<std::pair<int, int>> silencePairs(const GroundTruth& gt) {
  const int s = gt.index("#");
  std::vector<std::pair<int, int>> pairs;
  for (int v = 0; v < int(gt.visemes().size()); ++v) {
    if (v == s) continue;
    pairs.push_back({s, v});
    pairs.push_back({v, s});
  }
  return pairs;
}

}  // namespace miketalk::floweval
