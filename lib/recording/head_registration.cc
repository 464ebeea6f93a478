// SPDX-License-Identifier: LGPL-2.1-or-later
#include "recording/head_registration.h"

#include <cmath>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

namespace miketalk {
namespace {

cv::Mat grey32(const cv::Mat& bgr) {
  cv::Mat g, f;
  cv::cvtColor(bgr, g, cv::COLOR_BGR2GRAY);
  g.convertTo(f, CV_32F);
  return f;
}

// ECC refinement; false where it did not converge (a frame that is not the face).
bool ecc(const cv::Mat& ref, const cv::Mat& frame, const cv::Mat& mask, cv::Mat& warp, int iterations,
         double* rho) {
  try {
    *rho = cv::findTransformECC(
        ref, frame, warp, cv::MOTION_EUCLIDEAN,
        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, iterations, 1e-6), mask, 5);
    return true;
  } catch (const cv::Exception&) {
    return false;
  }
}

}  // namespace

HeadRegistrar::HeadRegistrar(const cv::Mat& reference_working, const FaceLayout& layout) : layout_(layout) {
  ref_grey_ = grey32(reference_working);
  mask_ = cv::Mat::zeros(reference_working.size(), CV_8U);
  mask_(layout.stable).setTo(255);
  cv::pyrDown(ref_grey_, ref_half_);
  cv::resize(mask_, mask_half_, ref_half_.size(), 0, 0, cv::INTER_NEAREST);
  ref_mean_ = cv::mean(reference_working(layout.stable));
}

HeadRegistration HeadRegistrar::estimate(const cv::Mat& working) const {
  HeadRegistration r;
  const cv::Mat grey = grey32(working);
  // Translation start: phase correlation of the stable region (Hann window),
  // robust to the 10+ px a head moves between takes, where ECC alone could
  // settle in a wrong basin.
  cv::Mat win;
  cv::createHanningWindow(win, layout_.stable.size(), CV_32F);
  const cv::Point2d shift = cv::phaseCorrelate(ref_grey_(layout_.stable), grey(layout_.stable), win);
  cv::Mat warp = (cv::Mat_<float>(2, 3) << 1, 0, float(shift.x / 2), 0, 1, float(shift.y / 2));
  cv::Mat half;
  cv::pyrDown(grey, half);
  double rho = 0;
  bool ok = ecc(ref_half_, half, mask_half_, warp, 60, &rho);
  if (!ok) warp = (cv::Mat_<float>(2, 3) << 1, 0, float(shift.x / 2), 0, 1, float(shift.y / 2));
  warp.at<float>(0, 2) *= 2, warp.at<float>(1, 2) *= 2;
  r.converged = ecc(ref_grey_, grey, mask_, warp, 100, &rho);
  r.ecc = rho;
  cv::Matx23f w;
  warp.copyTo(cv::Mat(w, false));
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 3; ++j) r.warp(i, j) = w(i, j);

  // Gains and residual on the stable region of the registered working image.
  cv::Mat aligned;
  cv::warpAffine(working, aligned, cv::Mat(r.warp), working.size(), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                 cv::BORDER_REPLICATE);
  const cv::Scalar mean = cv::mean(aligned(layout_.stable));
  for (int c = 0; c < 3; ++c) r.gain[c] = mean[c] > 1 ? ref_mean_[c] / mean[c] : 1.0;
  cv::Mat a = grey32(aligned);
  const double g = (r.gain[0] * 0.114 + r.gain[1] * 0.587 + r.gain[2] * 0.299);
  cv::Mat diff = a(layout_.stable) * g - ref_grey_(layout_.stable);
  r.residual = std::sqrt(cv::mean(diff.mul(diff))[0]);
  return r;
}

cv::Mat HeadRegistrar::registered(const cv::Mat& working, const HeadRegistration& r) const {
  // out(q) = working(warp(q + crop origin)): fold the crop's offset into the warp.
  const cv::Point2d o = layout_.crop.tl();
  cv::Matx23d m = r.warp;
  m(0, 2) += r.warp(0, 0) * o.x + r.warp(0, 1) * o.y;
  m(1, 2) += r.warp(1, 0) * o.x + r.warp(1, 1) * o.y;
  cv::Mat out;
  cv::warpAffine(working, out, cv::Mat(m), layout_.crop.size(), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                 cv::BORDER_REPLICATE);
  std::vector<cv::Mat> ch;
  cv::split(out, ch);
  for (int c = 0; c < 3; ++c) ch[size_t(c)].convertTo(ch[size_t(c)], CV_8U, r.gain[c]);
  cv::merge(ch, out);
  return out;
}

cv::Matx23d toFramePixels(const cv::Matx23d& w, const FaceLayout& l) {
  // frame = F(working), F(p) = source + p / s: F . W . F^-1.
  const double s = l.scale;
  const cv::Point2d o(l.source.x, l.source.y);
  cv::Matx23d out;
  out(0, 0) = w(0, 0), out(0, 1) = w(0, 1), out(1, 0) = w(1, 0), out(1, 1) = w(1, 1);
  // W(F^-1(x)) = A (x - o) s + b; then F: o + (A (x - o) s + b) / s = A x + (o - A o + b / s).
  out(0, 2) = o.x - (w(0, 0) * o.x + w(0, 1) * o.y) + w(0, 2) / s;
  out(1, 2) = o.y - (w(1, 0) * o.x + w(1, 1) * o.y) + w(1, 2) / s;
  return out;
}

}  // namespace miketalk
