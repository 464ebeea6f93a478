// SPDX-License-Identifier: LGPL-2.1-or-later
#include "recording/face_layout.h"

#include <glib.h>

#include <cmath>

#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>

#include "common/error.h"

namespace miketalk {
namespace {

constexpr const char* kCascade = "/usr/share/opencv4/haarcascades/haarcascade_frontalface_default.xml";

// Proportions of the cascade's box (x from its left, y from its top, in box
// sides). The cascade's box runs from the brows to the upper lip; the model
// needs the jaw at its widest opening below it (measured on the synthetic
// subject: the mouth at 0.82, the open chin at 1.17 box heights).
constexpr double kCropLeft = -0.12, kCropRight = 1.12, kCropTop = -0.22, kCropBottom = 1.40;
constexpr double kMouthLeft = 0.18, kMouthRight = 0.82, kMouthTop = 0.62, kMouthBottom = 1.32;
// Everything below the nose moves with speech somewhere (lip raise, cheeks
// with spread and rounding, the jaw to the ears).
constexpr double kSpeechTop = 0.58, kFeather = 0.05;
constexpr double kStableLeft = 0.08, kStableRight = 0.92, kStableTop = -0.08, kStableBottom = 0.58;
constexpr double kMargin = 0.06;  // of the crop's height, on every side: room for head motion

int even(double v) { return std::max(2, int(std::lround(v / 2)) * 2); }

}  // namespace

std::optional<cv::Rect> detectFace(const cv::Mat& bgr) {
  static thread_local std::unique_ptr<cv::CascadeClassifier> cascade;
  if (!cascade) {
    if (!g_file_test(kCascade, G_FILE_TEST_IS_REGULAR))
      throw Error("OpenCV's face cascade is missing; install opencv-data", kCascade);
    cascade = std::make_unique<cv::CascadeClassifier>(kCascade);
    if (cascade->empty())
      throw Error("OpenCV could not load its face cascade; reinstall opencv-data", kCascade);
  }
  // The cascade works on a frame about 480 px tall: faster, and a 4K frame
  // needs no full-size grey copy.
  const double shrink = std::min(1.0, 480.0 / bgr.rows);
  cv::Mat small, grey;
  cv::resize(bgr, small, cv::Size(), shrink, shrink, cv::INTER_AREA);
  cv::cvtColor(small, grey, cv::COLOR_BGR2GRAY);
  cv::equalizeHist(grey, grey);
  std::vector<cv::Rect> faces;
  cascade->detectMultiScale(grey, faces, 1.1, 4, 0, cv::Size(grey.rows / 6, grey.rows / 6));
  if (faces.empty()) return std::nullopt;
  cv::Rect best = faces[0];
  for (const auto& f : faces) {
    if (f.area() > best.area()) best = f;
  }
  return cv::Rect(int(std::lround(best.x / shrink)), int(std::lround(best.y / shrink)),
                  int(std::lround(best.width / shrink)), int(std::lround(best.height / shrink)));
}

FaceLayout faceLayout(cv::Rect face, cv::Size frame_size, int height) {
  (void)frame_size;
  FaceLayout l;
  l.face = face;
  const double fw = face.width, fh = face.height;
  const double crop_w = (kCropRight - kCropLeft) * fw, crop_h = (kCropBottom - kCropTop) * fh;
  l.scale = height / crop_h;
  const int out_w = even(crop_w * l.scale), out_h = even(height);
  const int margin = even(kMargin * out_h);
  l.working = cv::Size(out_w + 2 * margin, out_h + 2 * margin);
  l.crop = cv::Rect(margin, margin, out_w, out_h);
  l.source = cv::Rect2d(face.x + kCropLeft * fw - margin / l.scale, face.y + kCropTop * fh - margin / l.scale,
                        l.working.width / l.scale, l.working.height / l.scale);
  auto box = [&](double x0, double y0, double x1, double y1) {
    const cv::Point2d a = l.toWorking({face.x + x0 * fw, face.y + y0 * fh});
    const cv::Point2d b = l.toWorking({face.x + x1 * fw, face.y + y1 * fh});
    return cv::Rect(cv::Point(int(std::lround(a.x)), int(std::lround(a.y))),
                    cv::Point(int(std::lround(b.x)), int(std::lround(b.y)))) &
           cv::Rect(cv::Point(0, 0), l.working);
  };
  const cv::Rect mouth = box(kMouthLeft, kMouthTop, kMouthRight, kMouthBottom) & l.crop;
  l.mouth = mouth - l.crop.tl();
  const cv::Rect speech = box(kCropLeft - 1, kSpeechTop, kCropRight + 1, kCropBottom + 1) & l.crop;
  l.speech = speech - l.crop.tl();
  l.feather = kFeather * fh * l.scale;
  l.stable = box(kStableLeft, kStableTop, kStableRight, kStableBottom);
  return l;
}

cv::Mat FaceLayout::working_image(const cv::Mat& frame) const {
  // One affine resampling of the source rectangle (which may reach past the
  // frame's edge) into the working size: no full-size copy of a 4K frame.
  const cv::Matx23d m(scale, 0, -source.x * scale, 0, scale, -source.y * scale);
  cv::Mat out;
  if (scale < 1) {
    // Shrinking: area average first (no aliasing of the skin texture), on the
    // source rectangle clipped to the frame.
    const cv::Rect inside = cv::Rect(cv::Point(int(std::floor(source.x)), int(std::floor(source.y))),
                                     cv::Point(int(std::ceil(source.x + source.width)),
                                               int(std::ceil(source.y + source.height)))) &
                            cv::Rect(cv::Point(0, 0), frame.size());
    cv::Mat shrunk;
    const cv::Size target(std::max(1, int(std::lround(inside.width * scale))),
                          std::max(1, int(std::lround(inside.height * scale))));
    cv::resize(frame(inside), shrunk, target, 0, 0, cv::INTER_AREA);
    const double sx = double(target.width) / inside.width, sy = double(target.height) / inside.height;
    const cv::Matx23d m2(scale / sx, 0, (inside.x - source.x) * scale, 0, scale / sy,
                         (inside.y - source.y) * scale);
    cv::warpAffine(shrunk, out, m2, working, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    return out;
  }
  cv::warpAffine(frame, out, m, working, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  return out;
}

}  // namespace miketalk
