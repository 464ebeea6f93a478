// SPDX-License-Identifier: LGPL-2.1-or-later
#include "synth/expression_set.h"

#include <opencv2/imgproc.hpp>

#include "common/error.h"

namespace miketalk::synth {

Articulation expressionPose(const std::string& name) {
  Articulation a = visemeArticulation("#");
  if (name == "blink")
    a.blink = 1;
  else if (name == "brow")
    a.brow = 1;
  else if (name == "gaze-left")
    a.gaze = -1;
  else if (name == "gaze-right")
    a.gaze = 1;
  else
    throw Error("unknown expression; the synthetic subject has blink, brow, gaze-left and gaze-right", name);
  return a;
}

void changedRegion(const SyntheticFace& face, const Articulation& rest, const Articulation& pose,
                   cv::Mat& mask) {
  cv::Mat a, b, flow, valid, diff;
  face.render(rest, a);
  face.render(pose, b);
  face.correspondence(rest, pose, flow, valid);
  cv::absdiff(a, b, diff);
  std::vector<cv::Mat> ch;
  cv::split(diff, ch);
  cv::Mat changed = cv::max(cv::max(ch[0], ch[1]), ch[2]) > 1;
  for (int y = 0; y < flow.rows; ++y) {
    const auto* f = flow.ptr<cv::Vec2f>(y);
    uint8_t* m = changed.ptr<uint8_t>(y);
    for (int x = 0; x < flow.cols; ++x)
      if (f[x][0] * f[x][0] + f[x][1] * f[x][1] > 0.0625f) m[x] = 255;
  }
  cv::dilate(changed, mask, cv::getStructuringElement(cv::MORPH_ELLIPSE, {5, 5}));
}

}  // namespace miketalk::synth
