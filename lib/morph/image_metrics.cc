// SPDX-License-Identifier: LGPL-2.1-or-later
#include "morph/image_metrics.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>
#include <opencv2/quality/qualityssim.hpp>

#include "common/error.h"

namespace miketalk::morph {

namespace {

cv::Rect wholeOr(const cv::Mat& m, cv::Rect roi) {
  const cv::Rect frame(0, 0, m.cols, m.rows);
  if (roi.area() == 0) return frame;
  if ((roi & frame) != roi) throw Error("The measured rectangle leaves the image.");
  return roi;
}

void checkPair(const cv::Mat& a, const cv::Mat& b) {
  if (a.empty() || a.type() != CV_8UC3 || b.type() != CV_8UC3 || a.size() != b.size())
    throw Error("Image measures compare two CV_8UC3 images of one size.");
}

cv::Mat luma(const cv::Mat& bgr) {
  cv::Mat grey;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  return grey;
}

}  // namespace

double psnr(const cv::Mat& a, const cv::Mat& b, cv::Rect roi) {
  checkPair(a, b);
  roi = wholeOr(a, roi);
  const double err = cv::norm(a(roi), b(roi), cv::NORM_L2SQR);
  if (err == 0.0) return 100.0;
  const double mse = err / (double(roi.area()) * 3.0);
  return std::min(100.0, 10.0 * std::log10(255.0 * 255.0 / mse));
}

double ssim(const cv::Mat& a, const cv::Mat& b, cv::Rect roi) {
  checkPair(a, b);
  roi = wholeOr(a, roi);
  return cv::quality::QualitySSIM::compute(luma(a(roi)), luma(b(roi)), cv::noArray())[0];
}

double sharpness(const cv::Mat& bgr, cv::Rect roi) {
  if (bgr.empty() || bgr.type() != CV_8UC3) throw Error("sharpness() measures a CV_8UC3 image.");
  roi = wholeOr(bgr, roi);
  cv::Mat lap;
  cv::Laplacian(luma(bgr), lap, CV_32F, 1);
  cv::Scalar mean, dev;
  cv::meanStdDev(lap(roi), mean, dev);
  return dev[0] * dev[0];
}

void crossDissolve(const cv::Mat& a, const cv::Mat& b, double alpha, cv::Mat& out) {
  cv::addWeighted(a, 1.0 - alpha, b, alpha, 0.0, out);
}

}  // namespace miketalk::morph
