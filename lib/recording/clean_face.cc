// SPDX-License-Identifier: LGPL-2.1-or-later
#include "recording/clean_face.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>

namespace miketalk {
namespace {

// |blur(image) - blur(still)| per channel, CV_32FC3.
cv::Mat blurredDifference(const cv::Mat& image, const cv::Mat& still, double sigma) {
  cv::Mat a, b, d;
  image.convertTo(a, CV_32FC3);
  still.convertTo(b, CV_32FC3);
  if (sigma > 0) {
    cv::GaussianBlur(a, a, cv::Size(0, 0), sigma, sigma, cv::BORDER_REPLICATE);
    cv::GaussianBlur(b, b, cv::Size(0, 0), sigma, sigma, cv::BORDER_REPLICATE);
  }
  cv::absdiff(a, b, d);
  return d;
}

double noiseOf(const cv::Mat& diff3, const cv::Mat& region) {
  // OpenCV has no masked median; the values are gathered and nth_element'd.
  std::vector<float> v;
  v.reserve(diff3.total() * 3);
  for (int y = 0; y < diff3.rows; ++y) {
    const cv::Vec3f* d = diff3.ptr<cv::Vec3f>(y);
    const uint8_t* m = region.empty() ? nullptr : region.ptr<uint8_t>(y);
    for (int x = 0; x < diff3.cols; ++x)
      if (m == nullptr || m[x] != 0) v.insert(v.end(), {d[x][0], d[x][1], d[x][2]});
  }
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
  return 1.4826 * double(v[v.size() / 2]);
}

}  // namespace

MovingMaskSettings movingMaskSettings(int height) {
  MovingMaskSettings s;
  const double k = height / 360.0;
  s.blur_sigma *= k;
  s.feather_sigma *= k;
  s.grow = int(std::lround(s.grow * k));
  s.min_area = int(std::lround(s.min_area * k * k));
  return s;
}

double stillFaceNoise(const cv::Mat& image, const cv::Mat& still, const cv::Mat& region, double blur_sigma) {
  return noiseOf(blurredDifference(image, still, blur_sigma), region);
}

cv::Mat movingMask(const cv::Mat& image, const cv::Mat& still, const cv::Mat& region,
                   const MovingMaskSettings& s) {
  const cv::Mat diff3 = blurredDifference(image, still, s.blur_sigma);
  // A floor of a tenth of a grey level: identical images (noise 0) move nowhere.
  const double limit = std::max(0.1, s.threshold * noiseOf(diff3, region));
  std::vector<cv::Mat> ch;
  cv::split(diff3, ch);
  cv::Mat largest = cv::max(cv::max(ch[0], ch[1]), ch[2]);
  cv::Mat moved = largest > limit;
  if (!region.empty()) moved &= region != 0;
  // Keep the parts big enough to be the face moving.
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(moved, labels, stats, centroids, 8, CV_32S);
  cv::Mat kept = cv::Mat::zeros(moved.size(), CV_8U);
  for (int k = 1; k < n; ++k)
    if (stats.at<int>(k, cv::CC_STAT_AREA) >= s.min_area) kept.setTo(255, labels == k);
  if (s.grow > 0)
    cv::dilate(kept, kept,
               cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * s.grow + 1, 2 * s.grow + 1)));
  cv::Mat core;
  kept.convertTo(core, CV_32F, 1.0 / 255);
  if (s.feather_sigma <= 0) return core;
  // Grow by twice the feather's sigma first so the moving parts stay at
  // weight ~1 (as speechMask does), blur, and hold them at exactly 1: the
  // weight falls from 1 to 0 outside them.
  const int reach = int(std::ceil(2 * s.feather_sigma));
  cv::Mat grown, mask;
  cv::dilate(kept, grown,
             cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * reach + 1, 2 * reach + 1)));
  grown.convertTo(mask, CV_32F, 1.0 / 255);
  cv::GaussianBlur(mask, mask, cv::Size(0, 0), s.feather_sigma, s.feather_sigma, cv::BORDER_REPLICATE);
  mask = cv::max(mask, core);
  return mask;
}

}  // namespace miketalk
