// SPDX-License-Identifier: LGPL-2.1-or-later
#include "still_camera_truth.h"

#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "face/face_state.h"
#include "face/head_motion.h"
#include "morph/expression_compositor.h"
#include "morph/image_metrics.h"
#include "morph/synthetic_truth.h"

namespace miketalk {
namespace {

cv::Matx33d full(const cv::Matx23d& m) {
  return cv::Matx33d(m(0, 0), m(0, 1), m(0, 2), m(1, 0), m(1, 1), m(1, 2), 0, 0, 1);
}
cv::Matx23d part(const cv::Matx33d& m) {
  return cv::Matx23d(m(0, 0), m(0, 1), m(0, 2), m(1, 0), m(1, 1), m(1, 2));
}

double maskedPsnr(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask) {
  cv::Mat d;
  cv::absdiff(a, b, d);
  d.convertTo(d, CV_32FC3);
  d = d.mul(d);
  const cv::Scalar m = cv::mean(d, mask);
  const double mse = (m[0] + m[1] + m[2]) / 3;
  return mse <= 0 ? 99.0 : 10 * std::log10(255.0 * 255.0 / mse);
}

}  // namespace

void printStillCameraMeasures(const std::shared_ptr<const FaceModel>& model, const StillCameraTruth& t,
                              const std::vector<std::pair<std::string, synth::Articulation>>& mouths) {
  const FaceLayout& l = t.layout;
  const cv::Mat& head_mask = model->expressions().head_mask;
  if (head_mask.empty())
    throw Error("the model has no head mask; build it with from-video --background", model->directory());
  // The frame -> model map (working image, then the crop) and back.
  const cv::Matx33d to_model(l.scale, 0, -l.source.x * l.scale - l.crop.x, 0, l.scale,
                             -l.source.y * l.scale - l.crop.y, 0, 0, 1);
  const cv::Matx33d to_frame = to_model.inv();
  auto inModel = [&](const cv::Mat& frame_img) { return l.working_image(frame_img)(l.crop).clone(); };

  // The matte.
  cv::Mat tm;
  t.face->movedHeadMatte(t.reference, t.reference_pose, tm);
  const cv::Mat truth_matte = inModel(tm);
  const cv::Mat a = head_mask > 127, b = truth_matte > 127;
  const double iou = double(cv::countNonZero(a & b)) / std::max(1, cv::countNonZero(a | b));
  cv::Mat diff;
  cv::absdiff(head_mask, truth_matte, diff);
  std::printf(
      "  \"head_mask_iou\": %.4f, \"head_mask_pixels\": %d, \"head_mask_true_pixels\": %d, "
      "\"head_mask_coverage_error\": %.4f,\n",
      iou, cv::countNonZero(a), cv::countNonZero(b), cv::mean(diff)[0] / 255);

  // Head motion: the bench's motions (the behaviour's largest rotation and
  // shift, both, and a small sway) about the compositor's pivot, in model px.
  ExpressionCompositor compositor(model);
  const cv::Point2d pivot = compositor.headPivot();
  const double angle = face::HeadMotion::kMaxAngleDeg,
               shift = face::HeadMotion::kMaxShift * model->size().height;
  const double motions[][3] = {
      {angle, 0, 0},   {-angle, 0, 0}, {0, shift, 0}, {0, 0, shift}, {angle, -shift * 0.6, shift * 0.8},
      {0.4, 0.7, -0.3}};
  double sum_frame = 0, sum_still = 0, sum_head = 0, sum_head_still = 0, worst_head = 1e9;
  int n = 0;
  cv::Mat composed, truth, matte, soft, edge, head;
  for (const auto& [name, art] : mouths) {
    const int v = model->visemeIndex(name);
    if (v < 0) throw Error("the model lacks viseme '" + name + "'", model->directory());
    const cv::Mat& image = model->image(v);
    for (const auto& m : motions) {
      face::FaceState s;
      s.head_angle_deg = m[0], s.head_dx_px = m[1], s.head_dy_px = m[2];
      compositor.compose(image, s, composed);
      // The head's motion in frame px, after its reference pose.
      const cv::Matx23d moved = part(to_frame * full(morph::SyntheticTruth::headMotion(s, pivot)) * to_model *
                                     full(t.reference_pose));
      cv::Mat frame;
      t.face->renderMovedHead(art, moved, frame);
      frame.convertTo(frame, CV_8UC3, t.gain);
      truth = inModel(frame);
      t.face->movedHeadMatte(art, moved, tm);
      matte = inModel(tm);
      soft = (matte > 0) & (matte < 255);
      cv::dilate(soft, edge, cv::getStructuringElement(cv::MORPH_RECT, {5, 5}));
      head = (matte == 255) & ~edge;
      const double ph = maskedPsnr(composed, truth, head);
      sum_frame += morph::psnr(composed, truth), sum_still += morph::psnr(image, truth);
      sum_head += ph, sum_head_still += maskedPsnr(image, truth, head), worst_head = std::min(worst_head, ph);
      ++n;
    }
  }
  std::printf(
      "  \"head_motion_cases\": %d, \"head_motion_psnr\": %.3f, \"head_motion_psnr_unmoved\": %.3f, "
      "\"head_motion_psnr_head\": %.3f, \"head_motion_psnr_head_unmoved\": %.3f, "
      "\"head_motion_psnr_head_min\": %.3f,\n",
      n, sum_frame / n, sum_still / n, sum_head / n, sum_head_still / n, worst_head);
}

}  // namespace miketalk
