// SPDX-License-Identifier: LGPL-2.1-or-later
#include "recording/static_plate.h"

#include <algorithm>

#include <opencv2/imgproc.hpp>

namespace miketalk {

cv::Mat medianImage(const std::vector<cv::Mat>& images) {
  // OpenCV has no per-pixel median across images; nth_element per pixel.
  const cv::Mat& first = images.at(0);
  cv::Mat out(first.size(), CV_8UC3);
  const size_t n = images.size(), values = first.total() * 3;
  std::vector<const uint8_t*> src(n);
  for (size_t k = 0; k < n; ++k) src[k] = images[k].ptr<uint8_t>();
  uint8_t* dst = out.ptr<uint8_t>();
  std::vector<uint8_t> v(n);
  for (size_t i = 0; i < values; ++i) {
    for (size_t k = 0; k < n; ++k) v[k] = src[k][i];
    std::nth_element(v.begin(), v.begin() + long(n / 2), v.end());
    dst[i] = v[n / 2];
  }
  return out;
}

cv::Mat speechMask(cv::Size size, cv::Rect region, double feather) {
  cv::Mat m = cv::Mat::zeros(size, CV_32F);
  m(region & cv::Rect(cv::Point(), size)).setTo(1.0f);
  if (feather > 0) {
    // Grow by the feather first so the box itself stays at weight ~1.
    const int grow = int(feather);
    cv::Mat grown = cv::Mat::zeros(size, CV_32F);
    const cv::Rect g(region.x - grow, region.y - grow, region.width + 2 * grow, region.height + 2 * grow);
    grown(g & cv::Rect(cv::Point(), size)).setTo(1.0f);
    cv::GaussianBlur(grown, m, cv::Size(0, 0), feather / 2, feather / 2, cv::BORDER_REPLICATE);
  }
  return m;
}

cv::Mat onPlate(const cv::Mat& frame, const cv::Mat& plate, const cv::Mat& mask) {
  cv::Mat f, p, m3;
  frame.convertTo(f, CV_32FC3);
  plate.convertTo(p, CV_32FC3);
  cv::merge(std::vector<cv::Mat>{mask, mask, mask}, m3);
  cv::Mat out = f.mul(m3) + p.mul(cv::Scalar::all(1.0) - m3);
  out.convertTo(out, CV_8UC3);
  return out;
}

}  // namespace miketalk
