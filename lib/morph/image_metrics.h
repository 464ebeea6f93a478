// SPDX-License-Identifier: LGPL-2.1-or-later
// Image measures for the morph's quality table and tests (docs/morph.md).
#pragma once

#include <opencv2/core.hpp>

namespace miketalk::morph {

// PSNR in dB of two CV_8UC3 images over `roi` (whole image when empty);
// capped at 100 dB for identical images.
double psnr(const cv::Mat& a, const cv::Mat& b, cv::Rect roi = {});

// Mean SSIM (Wang et al. 2004: 11x11 Gaussian window, sigma 1.5, K1 0.01,
// K2 0.03, via OpenCV's quality module) of the luma of two CV_8UC3 images over `roi`.
double ssim(const cv::Mat& a, const cv::Mat& b, cv::Rect roi = {});

// Sharpness: variance of the 3x3 Laplacian of the luma over `roi`; a blur or
// a median over texture lowers it.
double sharpness(const cv::Mat& bgr, cv::Rect roi = {});

// The cross-dissolve the morph is measured against: (1-alpha)*a + alpha*b.
void crossDissolve(const cv::Mat& a, const cv::Mat& b, double alpha, cv::Mat& out);

}  // namespace miketalk::morph
