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
         double* rho, int motion = cv::MOTION_EUCLIDEAN) {
  try {
    *rho = cv::findTransformECC(
        ref, frame, warp, motion,
        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, iterations, 1e-6), mask, 5);
    return true;
  } catch (const cv::Exception&) {
    return false;
  }
}

// The similarity (scaled rotation and translation) nearest an affine warp.
// OpenCV's ECC has no similarity model (translation, Euclidean, affine,
// homography), and a head that comes closer to the camera is scaled, not
// sheared: the affine estimate's linear part is projected to the nearest
// scaled rotation (Frobenius norm: p = (a + d) / 2, q = (b - c) / 2), and the
// translation refitted so that `centre` (the stable region's centre) maps
// where the affine maps it. In place, CV_32F 2x3.
void projectToSimilarity(cv::Mat& w, cv::Point2d centre) {
  const double a = w.at<float>(0, 0), b = w.at<float>(0, 1), c = w.at<float>(1, 0), d = w.at<float>(1, 1);
  const double p = (a + d) / 2, q = (b - c) / 2;
  const double cx = a * centre.x + b * centre.y + w.at<float>(0, 2);
  const double cy = c * centre.x + d * centre.y + w.at<float>(1, 2);
  w.at<float>(0, 0) = float(p), w.at<float>(0, 1) = float(q);
  w.at<float>(1, 0) = float(-q), w.at<float>(1, 1) = float(p);
  w.at<float>(0, 2) = float(cx - (p * centre.x + q * centre.y));
  w.at<float>(1, 2) = float(cy - (-q * centre.x + p * centre.y));
}

}  // namespace

HeadRegistrar::HeadRegistrar(const cv::Mat& reference_working, const FaceLayout& layout,
                             const RegistrationSettings& settings, const std::vector<cv::Rect>& moving)
    : layout_(layout), settings_(settings) {
  ref_grey_ = grey32(reference_working);
  mask_ = cv::Mat::zeros(reference_working.size(), CV_8U);
  mask_(layout.stable).setTo(255);
  first_mask_ = mask_.clone();
  if (settings.robust)
    for (const auto& m : moving) first_mask_(m & cv::Rect(cv::Point(), first_mask_.size())).setTo(0);
  cv::pyrDown(ref_grey_, ref_half_);
  // What the reference can show under a shift of up to half a pixel: half
  // way from each pixel to the least and the greatest of its 3x3
  // neighbourhood (bilinear resampling at a half-pixel shift averages a pixel
  // with a neighbour). See `beyondShift` in estimate().
  const cv::Mat k3 = cv::getStructuringElement(cv::MORPH_RECT, {3, 3});
  cv::erode(ref_grey_, ref_lo_, k3);
  cv::dilate(ref_grey_, ref_hi_, k3);
  ref_lo_ = (ref_grey_ + ref_lo_) * 0.5;
  ref_hi_ = (ref_grey_ + ref_hi_) * 0.5;
  cv::resize(first_mask_, mask_half_, ref_half_.size(), 0, 0, cv::INTER_NEAREST);
  ref_mean_ = cv::mean(reference_working(layout.stable));
  ref_bgr_ = reference_working;
}

cv::Mat HeadRegistrar::startWarp(const cv::Mat& grey, double* rho) const {
  cv::Mat win;
  cv::createHanningWindow(win, layout_.stable.size(), CV_32F);
  const cv::Point2d shift = cv::phaseCorrelate(ref_grey_(layout_.stable), grey(layout_.stable), win);
  cv::Mat warp = (cv::Mat_<float>(2, 3) << 1, 0, float(shift.x / 2), 0, 1, float(shift.y / 2));
  cv::Mat half;
  cv::pyrDown(grey, half);
  if (!ecc(ref_half_, half, mask_half_, warp, 60, rho))
    warp = (cv::Mat_<float>(2, 3) << 1, 0, float(shift.x / 2), 0, 1, float(shift.y / 2));
  warp.at<float>(0, 2) *= 2, warp.at<float>(1, 2) *= 2;
  return warp;
}

void HeadRegistrar::measure(const cv::Mat& working, const cv::Mat& warp32, const cv::Mat& mask,
                            HeadRegistration& r, cv::Mat* shown) const {
  cv::Matx23f w;
  warp32.copyTo(cv::Mat(w, false));
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 3; ++j) r.warp(i, j) = w(i, j);
  cv::Mat aligned;
  cv::warpAffine(working, aligned, cv::Mat(r.warp), working.size(), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                 cv::BORDER_REPLICATE);
  const cv::Mat still = mask.empty() ? cv::Mat() : cv::Mat(mask(layout_.stable) & first_mask_(layout_.stable));
  const cv::Scalar mean = cv::mean(aligned(layout_.stable), still);
  const cv::Scalar ref_mean = mask.empty() ? ref_mean_ : cv::mean(ref_bgr_(layout_.stable), still);
  for (int c = 0; c < 3; ++c) r.gain[c] = mean[c] > 1 ? ref_mean[c] / mean[c] : 1.0;
  cv::Mat a = grey32(aligned);
  const double g = (r.gain[0] * 0.114 + r.gain[1] * 0.587 + r.gain[2] * 0.299);
  // Without `shown` in one expression (addWeighted, one rounding), with it
  // from the kept gained grey: each as its estimate always computed it, so
  // that the residuals (and the choices made on them) stay bit for bit.
  cv::Mat diff;
  if (shown != nullptr) {
    *shown = a(layout_.stable) * g;
    diff = *shown - ref_grey_(layout_.stable);
  } else {
    diff = a(layout_.stable) * g - ref_grey_(layout_.stable);
  }
  const cv::Mat over = mask.empty() ? cv::Mat() : mask(layout_.stable);
  r.residual = std::sqrt(cv::mean(diff.mul(diff), over)[0]);
}

HeadRegistration HeadRegistrar::estimateRigid(const cv::Mat& working) const {
  HeadRegistration r;
  const cv::Mat grey = grey32(working);
  double rho = 0;
  cv::Mat warp = startWarp(grey, &rho);
  r.converged = ecc(ref_grey_, grey, mask_, warp, 100, &rho);
  r.ecc = rho;
  measure(working, warp, cv::Mat(), r, nullptr);
  return r;
}

HeadRegistration HeadRegistrar::estimate(const cv::Mat& working, const HeadRegistration* near) const {
  if (!settings_.robust) return estimateRigid(working);
  HeadRegistration r;
  const cv::Mat grey = grey32(working);
  const cv::Point2d centre(layout_.stable.x + layout_.stable.width / 2.0,
                           layout_.stable.y + layout_.stable.height / 2.0);

  // The warp, gains and residual of `w32` over `mask` (measure): into r.
  // `shown`: the registered grey of the stable region, gain applied.
  cv::Mat shown;
  auto compare = [&](const cv::Mat& w32, const cv::Mat& mask) { measure(working, w32, mask, r, &shown); };
  // A head's motion: scale within 0.8..1.25, the region's centre within 10%
  // of its width of where `start` put it.
  auto plausible = [&](const cv::Mat& w, const cv::Mat& start) {
    const double scale = std::hypot(w.at<float>(0, 0), w.at<float>(0, 1));
    auto at = [&](const cv::Mat& m, int row) {
      return m.at<float>(row, 0) * centre.x + m.at<float>(row, 1) * centre.y + m.at<float>(row, 2);
    };
    const double moved = std::hypot(at(w, 0) - at(start, 0), at(w, 1) - at(start, 1));
    return scale > 0.8 && scale < 1.25 && moved < 0.1 * layout_.stable.width;
  };
  // The scale at full resolution from a start: affine ECC (OpenCV's ECC has
  // no similarity model) projected to a similarity; rigid where that fails.
  auto refine = [&](const cv::Mat& start, cv::Mat& w, double* rho) {
    w = start.clone();
    if (settings_.scale && ecc(ref_grey_, grey, first_mask_, w, 100, rho, cv::MOTION_AFFINE)) {
      projectToSimilarity(w, centre);
      if (plausible(w, start)) return true;
    }
    w = start.clone();
    return ecc(ref_grey_, grey, first_mask_, w, 100, rho);
  };

  // Two starts, the better kept (lower residual): (1) phase correlation of
  // the stable region (Hann window) for the translation, robust to the 10+ px
  // a head moves between takes, then rigid ECC at half resolution; (2) the
  // warp of a frame just before, where there is one (a head moves little in a
  // frame; a rigid start 5% off in scale sometimes settles in a wrong basin
  // where this does not, and the other way round).
  double rho = 0;
  cv::Mat warp = startWarp(grey, &rho);
  cv::Mat best;
  r.converged = refine(warp.clone(), best, &rho);
  double best_residual = 1e30;
  if (r.converged) compare(best, first_mask_), best_residual = r.residual;
  if (near != nullptr && near->converged) {
    cv::Mat other;
    double rho2 = 0;
    if (refine(cv::Mat(cv::Matx23f(near->warp), true), other, &rho2)) {
      compare(other, first_mask_);
      if (r.residual < best_residual) best = other, rho = rho2, r.converged = true;
    }
  }
  warp = best;
  compare(warp, mask_);
  r.ecc = rho;

  // The eyes and brows move by themselves (blinks, glances, raised brows):
  // ECC fits that as head motion (raised brows look like a smaller head, a
  // glance like a turn; measured on the synthetic recording: scale off by 1%,
  // some frames lost), so the estimate so far leaves them out. Now the whole
  // stable region, less what changed: where the registered frame lies outside
  // what the reference shows under a shift of up to half a pixel
  // (`beyondShift`), smoothed, by more than kChanged grey levels, grown by
  // 5 px. Up to three rounds, as a better estimate shows the changed parts
  // better. The plain difference (before: over 10 grey levels) also flagged
  // the edges of the eyes, brows and nose wherever the first estimate was a
  // little off (0.3 px on an edge of 100 grey levels is 30), and with them
  // left out the scale stayed where the first estimate put it: measured on
  // the synthetic recording with 5% scale changes (seed 1, 178 frames, every
  // frame), mean error at the mouth 0.20 px, max 1.67 px, 29 frames over
  // 0.5 px; with this measure 0.11 / 0.62 px, 1 frame (docs/recording.md,
  // "Scale"). With a whole-pixel tolerance partial glances and brow raises
  // were not flagged (max 0.90 px); at 8 grey levels max 0.74 px. The
  // gains are measured on the parts that do not move by themselves (the
  // first estimate's region, less what changed): a raised brow in the mean
  // put the gain 3% off, and every pixel over the threshold.
  auto beyondShift = [&](const cv::Mat& s) {
    const cv::Mat lo = ref_lo_(layout_.stable), hi = ref_hi_(layout_.stable);
    cv::Mat over = cv::max(s - hi, 0), under = cv::max(lo - s, 0);
    return cv::Mat(cv::max(over, under));
  };
  constexpr double kChanged = 5;
  cv::Mat robust = mask_.clone();
  for (int round = 0; round < 3 && r.converged; ++round) {
    cv::Mat ad = beyondShift(shown), smooth;
    cv::GaussianBlur(ad, smooth, cv::Size(0, 0), 2.0);
    cv::Mat outliers = smooth > kChanged;
    cv::dilate(outliers, outliers, cv::getStructuringElement(cv::MORPH_ELLIPSE, {11, 11}));
    outliers &= mask_(layout_.stable);
    const int n = cv::countNonZero(outliers);
    const double before = r.outlier_fraction;
    r.outlier_fraction = double(n) / layout_.stable.area();
    // More than half of the region changed: not the face (keep the estimate
    // without the eyes and brows); no more changed than last round: done.
    if (r.outlier_fraction > 0.5 || (round > 0 && r.outlier_fraction <= before + 0.002)) break;
    robust = mask_.clone();
    robust(layout_.stable).setTo(0, outliers);
    cv::Mat again = warp.clone();
    double rho2 = 0;
    if (!ecc(ref_grey_, grey, robust, again, 100, &rho2,
             settings_.scale ? cv::MOTION_AFFINE : cv::MOTION_EUCLIDEAN))
      break;
    if (settings_.scale) projectToSimilarity(again, centre);
    if (!plausible(again, warp)) break;
    warp = again, r.ecc = rho2;
    compare(warp, robust);
  }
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
