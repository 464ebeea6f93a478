// SPDX-License-Identifier: LGPL-2.1-or-later
#include "morph/reference_morph.h"

#include <algorithm>

#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "morph/morph_arith.h"

namespace miketalk::morph {

namespace {

using namespace arith;

// Figure 6 with a hole mask and, for the largest-motion rule, a z-buffer.
void forwardWarp(const cv::Mat& img, const cv::Mat& flow, int a, CollisionRule rule, cv::Mat& warped,
                 cv::Mat& covered) {
  warped = cv::Mat::zeros(img.size(), CV_8UC3);
  covered = cv::Mat::zeros(img.size(), CV_8U);
  cv::Mat depth = cv::Mat::zeros(img.size(), CV_8U);
  for (int j = 0; j < img.rows; ++j) {
    for (int i = 0; i < img.cols; ++i) {
      const cv::Vec2f d = flow.at<cv::Vec2f>(j, i);
      const int dx = quantizeFlow(d[0]), dy = quantizeFlow(d[1]);
      const int x = i + landingOffset(dx, a), y = j + landingOffset(dy, a);
      if (x < 0 || y < 0 || x >= img.cols || y >= img.rows) continue;
      const uint8_t prio = rule == CollisionRule::kLargestMotion ? motionPriority(dx, dy) : 1;
      if (prio < depth.at<uint8_t>(y, x)) continue;
      depth.at<uint8_t>(y, x) = prio;
      warped.at<cv::Vec3b>(y, x) = img.at<cv::Vec3b>(j, i);
      covered.at<uint8_t>(y, x) = 255;
    }
  }
}

}  // namespace

void referenceMorph(const cv::Mat& i0, const cv::Mat& i1, const cv::Mat& c0, const cv::Mat& c1, double alpha,
                    const MorphOptions& options, cv::Mat& out, MorphStages* stages) {
  if (i0.type() != CV_8UC3 || i1.type() != CV_8UC3 || c0.type() != CV_32FC2 || c1.type() != CV_32FC2 ||
      i1.size() != i0.size() || c0.size() != i0.size() || c1.size() != i0.size())
    throw Error("referenceMorph needs two CV_8UC3 images and two CV_32FC2 flows of one size.");
  if (!(alpha >= 0.0 && alpha <= 1.0))
    throw Error("The morph parameter alpha must lie in [0, 1].", "alpha = " + std::to_string(alpha));
  const int a = quantizeAlpha(alpha);
  cv::Mat w0, has0, w1, has1;
  forwardWarp(i0, c0, a, options.collisions, w0, has0);
  forwardWarp(i1, c1, kAlphaOne - a, options.collisions, w1, has1);

  // Three-case blend; `candidate` collects where the median may apply.
  cv::Mat morph(i0.size(), CV_8UC3, cv::Scalar::all(0));
  cv::Mat covered(i0.size(), CV_8U, cv::Scalar(0));
  cv::Mat candidate(i0.size(), CV_8U, cv::Scalar(0));
  cv::Mat single(i0.size(), CV_8U, cv::Scalar(0));  // one warp alone, the other weighted
  cv::Mat source(i0.size(), CV_8U, cv::Scalar(0));  // 0 hole, 1 W0 only, 2 W1 only, 3 both
  const int weight = std::min(a, kAlphaOne - a);
  for (int y = 0; y < i0.rows; ++y) {
    for (int x = 0; x < i0.cols; ++x) {
      const bool h0 = has0.at<uint8_t>(y, x), h1 = has1.at<uint8_t>(y, x);
      const cv::Vec3b p = w0.at<cv::Vec3b>(y, x), q = w1.at<cv::Vec3b>(y, x);
      bool noisy = false;
      if (h0 && h1) {
        int diff = 0;
        for (int c = 0; c < 3; ++c) {
          morph.at<cv::Vec3b>(y, x)[c] = blend(p[c], q[c], a);
          diff = std::max(diff, std::abs(int(p[c]) - int(q[c])));
        }
        noisy = ((diff * weight) >> kAlphaBits) > options.disagreement;
      } else if (h0) {
        morph.at<cv::Vec3b>(y, x) = p;
        single.at<uint8_t>(y, x) = a > 0;
      } else if (h1) {
        morph.at<cv::Vec3b>(y, x) = q;
        single.at<uint8_t>(y, x) = a < kAlphaOne;
      } else {
        noisy = true;
      }
      covered.at<uint8_t>(y, x) = (h0 || h1) ? 255 : 0;
      candidate.at<uint8_t>(y, x) = noisy ? 255 : 0;
      source.at<uint8_t>(y, x) = uint8_t((h0 ? 1 : 0) | (h1 ? 2 : 0));
    }
  }
  // A single-source pixel is a candidate where its 3x3 neighbourhood mixes sources.
  for (int y = 0; y < i0.rows; ++y)
    for (int x = 0; x < i0.cols; ++x) {
      if (!single.at<uint8_t>(y, x)) continue;
      for (int k = 0; k < 9; ++k) {
        const int yy = std::clamp(y + k / 3 - 1, 0, i0.rows - 1),
                  xx = std::clamp(x + k % 3 - 1, 0, i0.cols - 1);
        if (source.at<uint8_t>(yy, xx) != source.at<uint8_t>(y, x)) candidate.at<uint8_t>(y, x) = 255;
      }
    }
  if (stages) {
    stages->warp0 = w0;
    stages->warp1 = w1;
    cv::compare(has0, 0, stages->hole0, cv::CMP_EQ);
    cv::compare(has1, 0, stages->hole1, cv::CMP_EQ);
    stages->blended = morph.clone();
    cv::compare(covered, 0, stages->holes, cv::CMP_EQ);
  }

  // Scanline hole filling, rows in order (an uncovered row copies the one above).
  for (int y = 0; y < morph.rows; ++y) {
    const uint8_t* cov = covered.ptr<uint8_t>(y);
    if (std::none_of(cov, cov + morph.cols, [](uint8_t v) { return v != 0; })) {
      (y > 0 ? morph.row(y - 1) : i0.row(0)).copyTo(morph.row(y));
      continue;
    }
    for (int x = 0; x < morph.cols;) {
      if (cov[x]) {
        ++x;
        continue;
      }
      int end = x;
      while (end < morph.cols && !cov[end]) ++end;
      const int left = x - 1, right = end;
      for (int k = x; k < end; ++k) {
        for (int c = 0; c < 3; ++c) {
          uint8_t v;
          if (left >= 0 && right < morph.cols)
            v = interpolate(morph.at<cv::Vec3b>(y, left)[c], morph.at<cv::Vec3b>(y, right)[c], k - left,
                            right - left);
          else
            v = left >= 0 ? morph.at<cv::Vec3b>(y, left)[c] : morph.at<cv::Vec3b>(y, right)[c];
          morph.at<cv::Vec3b>(y, k)[c] = v;
        }
      }
      x = end;
    }
  }
  if (stages) stages->filled = morph.clone();

  if (options.median == MedianScope::kNone) {
    out = morph;
    if (stages) stages->medianed = cv::Mat::zeros(i0.size(), CV_8U);
    return;
  }
  cv::Mat median;
  cv::medianBlur(morph, median, 3);
  if (options.median == MedianScope::kFullFrame) {
    out = median;
    if (stages) stages->medianed = cv::Mat(i0.size(), CV_8U, cv::Scalar(255));
    return;
  }
  out = morph.clone();
  median.copyTo(out, candidate);
  if (stages) stages->medianed = candidate;
}

}  // namespace miketalk::morph
