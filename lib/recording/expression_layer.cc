// SPDX-License-Identifier: LGPL-2.1-or-later
#include "recording/expression_layer.h"

#include <opencv2/imgproc.hpp>

#include "recording/static_plate.h"

namespace miketalk {
namespace {

// Grey levels: the frames at the peak (a median of one to a few noisy,
// compressed frames) differ from the still face (a median of many) by a few
// levels everywhere; an expression changes the lids, irises and brows by tens.
constexpr int kChanged = 12;

}  // namespace

ExpressionLayer expressionLayer(const std::vector<cv::Mat>& peak_frames, const cv::Mat& plate,
                                const cv::Mat& rest, const EyeRegions& regions, cv::Rect speech) {
  const cv::Mat peak = medianImage(peak_frames);
  cv::Mat diff, smooth;
  cv::absdiff(peak, plate, diff);
  std::vector<cv::Mat> ch;
  cv::split(diff, ch);
  cv::Mat d = cv::max(cv::max(ch[0], ch[1]), ch[2]);
  cv::GaussianBlur(d, smooth, cv::Size(0, 0), 1.0);
  cv::Mat changed = smooth > kChanged;
  // Only the band of the eyes and brows, never the speech region.
  cv::Mat keep = cv::Mat::zeros(changed.size(), CV_8U);
  keep(regions.band).setTo(255);
  keep(speech & cv::Rect(cv::Point(), keep.size())).setTo(0);
  changed &= keep;
  cv::morphologyEx(changed, changed, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_ELLIPSE, {3, 3}));
  // What moves between the changed edges (the skin between a brow's old and
  // new place, an iris's path) changes little in grey but is moved by the
  // flow: each side's changed parts are joined by their convex hull. Specks
  // (components smaller than a tenth of an eye's box) are left out.
  const int mid = (regions.eye[0].x + regions.eye[0].width + regions.eye[1].x) / 2;
  const double min_area = 0.1 * std::min(regions.eye[0].area(), regions.eye[1].area());
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(changed, labels, stats, centroids, 8, CV_32S);
  std::vector<cv::Point> side[2];
  for (int y = 0; y < labels.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    for (int x = 0; x < labels.cols; ++x) {
      if (l[x] == 0 || stats.at<int>(l[x], cv::CC_STAT_AREA) < min_area) continue;
      side[x < mid ? 0 : 1].push_back({x, y});
    }
  }
  (void)n;
  ExpressionLayer out;
  out.mask = cv::Mat::zeros(changed.size(), CV_8U);
  for (const auto& pts : side) {
    if (pts.size() < 3) continue;
    std::vector<cv::Point> hull;
    cv::convexHull(pts, hull);
    cv::fillConvexPoly(out.mask, hull, cv::Scalar(255));
  }
  cv::dilate(out.mask, out.mask, cv::getStructuringElement(cv::MORPH_ELLIPSE, {7, 7}));
  out.mask(speech & cv::Rect(cv::Point(), out.mask.size())).setTo(0);
  // The image: the rest image, and inside the mask the peak frames, blended
  // over the mask's inner 2 px so that no seam shows; outside it the rest
  // image exactly.
  cv::Mat soft, inner;
  cv::erode(out.mask, inner, cv::getStructuringElement(cv::MORPH_ELLIPSE, {5, 5}));
  inner.convertTo(soft, CV_32F, 1.0 / 255);
  cv::GaussianBlur(soft, soft, cv::Size(0, 0), 1.5);
  cv::Mat m;
  out.mask.convertTo(m, CV_32F, 1.0 / 255);
  soft = soft.mul(m);
  out.image = onPlate(peak, rest, soft);
  return out;
}

}  // namespace miketalk
