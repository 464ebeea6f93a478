// SPDX-License-Identifier: LGPL-2.1-or-later
#include "test_face_model.h"

#include <algorithm>
#include <cmath>
#include <map>

#include <opencv2/imgproc.hpp>

namespace miketalk::test {

namespace {

// Mouth heights: closed lips for p, wide open for aa, the rest in between.
int opennessOf(const std::string& viseme) {
  static const std::map<std::string, int> heights = {
      {"p", 1},   {"f", 3},  {"t", 4},  {"w", 5},   {"ch", 5}, {"k", 6},    {"i", 5},     {"e", 9},
      {"aa", 13}, {"uh", 9}, {"@@", 7}, {"oo", 11}, {"u", 6},  {"w-au", 7}, {"o-ou", 10}, {"#", 2}};
  auto it = heights.find(viseme);
  return it != heights.end() ? it->second : 6;
}

}  // namespace

TestFaceModel::TestFaceModel(const PhoneMap& map, const std::vector<std::string>& drop) : map_(map) {
  for (const auto& v : map.visemes())
    if (std::find(drop.begin(), drop.end(), v) == drop.end()) visemes_.push_back(v);
  for (size_t v = 0; v < visemes_.size(); ++v) {
    int h = opennessOf(visemes_[v]);
    openness_.push_back(h);
    cv::Mat img(size_, CV_8UC3, cv::Scalar(128, 128, 128));
    cv::rectangle(img,
                  cv::Rect(kMouthX - kMouthHalfWidth, kMouthY - h / 2, 2 * kMouthHalfWidth, std::max(h, 1)),
                  cv::Scalar(20, 20, 60), cv::FILLED);
    cv::rectangle(img, cv::Rect(0, 0, 4, 4), cv::Scalar(code(static_cast<int>(v)), 0, 0), cv::FILLED);
    images_.push_back(img);
  }
}

int TestFaceModel::visemeIndex(const std::string& name) const {
  auto it = std::find(visemes_.begin(), visemes_.end(), name);
  return it == visemes_.end() ? -1 : static_cast<int>(it - visemes_.begin());
}

void TestFaceModel::flow(int i, int j, cv::Mat& out) const {
  out.create(size_, CV_32FC2);
  out.setTo(cv::Scalar(0, 0));
  // The mouth band scales vertically about its centre from height h_i to h_j.
  double scale = static_cast<double>(openness(j)) / std::max(openness(i), 1);
  int band = 8;
  for (int y = kMouthY - band; y <= kMouthY + band; ++y) {
    for (int x = kMouthX - kMouthHalfWidth - 2; x < kMouthX + kMouthHalfWidth + 2; ++x) {
      float dy = static_cast<float>((y - kMouthY) * (scale - 1.0));
      dy = std::clamp(dy, -8.0f, 8.0f);
      out.at<cv::Vec2f>(y, x) = cv::Vec2f(0.0f, dy);
    }
  }
}

double TestFaceModel::maxDisplacement(int i, int j) const {
  cv::Mat f;
  flow(i, j, f);
  double best = 0;
  for (int y = 0; y < f.rows; ++y)
    for (int x = 0; x < f.cols; ++x) {
      cv::Vec2f d = f.at<cv::Vec2f>(y, x);
      best = std::max(best, std::hypot(static_cast<double>(d[0]), static_cast<double>(d[1])));
    }
  return best;
}

const PhoneMap& radioMap() {
  static const PhoneMap map = PhoneMap::load(MIKETALK_TEST_PHONEMAP);
  return map;
}

}  // namespace miketalk::test
