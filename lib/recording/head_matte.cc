// SPDX-License-Identifier: LGPL-2.1-or-later
#include "recording/head_matte.h"

#include <algorithm>

#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "recording/static_plate.h"

namespace miketalk {
namespace {

// Largest channel of |a - b| after a 1 px blur of both (sensor noise of a
// few grey levels stays under kPlateDifference).
cv::Mat difference(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat sa, sb, d;
  cv::GaussianBlur(a, sa, cv::Size(0, 0), 1.0);
  cv::GaussianBlur(b, sb, cv::Size(0, 0), 1.0);
  cv::absdiff(sa, sb, d);
  std::vector<cv::Mat> ch;
  cv::split(d, ch);
  return cv::max(cv::max(ch[0], ch[1]), ch[2]);
}

// Background components that do not touch the image's border are holes of
// the head (an eye's white, a tooth the plate's wall matches).
void fillHoles(cv::Mat& fg) {
  cv::Mat bg = fg == 0, labels;
  const int n = cv::connectedComponents(bg, labels, 4, CV_32S);
  std::vector<bool> border(size_t(n), false);
  for (int x = 0; x < labels.cols; ++x)
    border[size_t(labels.at<int>(0, x))] = border[size_t(labels.at<int>(labels.rows - 1, x))] = true;
  for (int y = 0; y < labels.rows; ++y)
    border[size_t(labels.at<int>(y, 0))] = border[size_t(labels.at<int>(y, labels.cols - 1))] = true;
  for (int y = 0; y < labels.rows; ++y)
    for (int x = 0; x < labels.cols; ++x)
      if (bg.at<uint8_t>(y, x) && !border[size_t(labels.at<int>(y, x))]) fg.at<uint8_t>(y, x) = 255;
}

}  // namespace

double differingShare(const cv::Mat& frame, const cv::Mat& plate) {
  const double shrink = std::min(1.0, 480.0 / frame.rows);
  cv::Mat a = frame, b = plate;
  if (shrink < 1) {
    cv::resize(frame, a, cv::Size(), shrink, shrink, cv::INTER_AREA);
    cv::resize(plate, b, a.size(), 0, 0, cv::INTER_AREA);
  }
  return double(cv::countNonZero(difference(a, b) >= kPlateDifference)) / double(a.total());
}

cv::Mat headMatteFromPlate(const cv::Mat& reference, const cv::Mat& plate, cv::Rect sure_head) {
  const cv::Rect all(cv::Point(), reference.size());
  sure_head &= all;
  const cv::Mat diff = difference(reference, plate);
  const cv::Mat changed = diff >= kPlateDifference;
  if (sure_head.empty() || cv::countNonZero(changed(sure_head)) < sure_head.area() / 4)
    throw Error(
        "the background does not differ from the recording where the face is; it must show the scene "
        "without the person (docs/recording.md, the head mask)");
  // GrabCut's seeds: the face's middle is the head for certain; what differs
  // from the plate probably is; what does not differ probably is not, and
  // for certain where it is far (a tenth of the image's height) from
  // anything that differs.
  cv::Mat seeds(reference.size(), CV_8U, cv::Scalar(cv::GC_PR_BGD));
  seeds.setTo(cv::GC_PR_FGD, changed);
  cv::Mat dist;
  cv::distanceTransform(~changed, dist, cv::DIST_L2, 3);
  seeds.setTo(cv::GC_BGD, (dist > 0.1 * reference.rows) & (diff < kPlateDifference / 4));
  seeds(sure_head).setTo(cv::GC_FGD);
  cv::Mat bgd, fgd;
  // GrabCut seeds its colour models by k-means++ from OpenCV's thread-local
  // RNG: a fixed state gives the same matte whatever ran before on the thread.
  cv::theRNG().state = 0x6d61747465ULL;
  cv::grabCut(reference, seeds, cv::Rect(), bgd, fgd, 4, cv::GC_INIT_WITH_MASK);
  cv::Mat head = (seeds == cv::GC_FGD) | (seeds == cv::GC_PR_FGD);
  // Only what is joined to the face: specks of noise and a moved chair are not the head.
  cv::Mat labels;
  cv::connectedComponents(head, labels, 8, CV_32S);
  const int face_label =
      labels.at<int>(sure_head.y + sure_head.height / 2, sure_head.x + sure_head.width / 2);
  head = labels == face_label;
  fillHoles(head);
  // The coverage on the edge: the cut is at whole pixels, the truth is not.
  cv::Mat matte;
  cv::GaussianBlur(head, matte, cv::Size(0, 0), 0.7);
  return matte;
}

cv::Mat differingPixels(const cv::Mat& image, const cv::Mat& plate) {
  return difference(image, plate) >= kPlateDifference;
}

cv::Mat onBackground(const cv::Mat& image, const cv::Mat& plate, const cv::Mat& matte, const cv::Mat& shown) {
  cv::Mat keep;
  cv::dilate(matte > 0, keep, cv::getStructuringElement(cv::MORPH_ELLIPSE, {5, 5}));
  if (!shown.empty()) {
    const int reach = std::max(3, image.rows / 10) | 1;
    cv::Mat near;
    cv::dilate(matte > 0, near, cv::getStructuringElement(cv::MORPH_ELLIPSE, {reach, reach}));
    keep |= shown & near;
  }
  cv::Mat w;
  keep.convertTo(w, CV_32F, 1.0 / 255);
  cv::GaussianBlur(w, w, cv::Size(0, 0), 0.7);
  return onPlate(image, plate, w);
}

}  // namespace miketalk
