// SPDX-License-Identifier: LGPL-2.1-or-later
#include "morph/expression_quality.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "face/head_motion.h"
#include "morph/expression_compositor.h"
#include "morph/image_metrics.h"
#include "morph/morpher.h"
#include "morph/synthetic_truth.h"

namespace miketalk::morph {

namespace {

struct Mouth {
  std::string from, to;
  double alpha;
};

struct State {
  const char* name;
  face::FaceState face;
};

face::FaceState fs(double blink, double brow, double gaze) {
  face::FaceState s;
  s.blink = blink;
  s.brow = brow;
  s.gaze = gaze;
  return s;
}

// PSNR (dB) of a against b over the pixels where mask is set, over all three
// channels, as morph::psnr computes it over a rectangle (100 when equal).
double maskedPsnr(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask) {
  const int n = cv::countNonZero(mask);
  if (n == 0) throw Error("the measured region is empty");
  const double err = cv::norm(a, b, cv::NORM_L2SQR, mask);
  if (err == 0.0) return 100.0;
  return std::min(100.0, 10.0 * std::log10(255.0 * 255.0 * 3.0 * n / err));
}

}  // namespace

cv::Rect expressionBox(const FaceModel& model) {
  cv::Rect box;
  for (const auto& l : model.expressions().layers) box |= cv::boundingRect(l.mask);
  return box;
}

std::vector<ExpressionCase> expressionQuality(const std::shared_ptr<const FaceModel>& model,
                                              const synth::SyntheticFace& face) {
  for (const char* n : {"blink", "brow", "gaze-left", "gaze-right"})
    if (!model->expressions().find(n))
      throw Error(std::string("the model has no expression layer '") + n +
                      "'; measure the default model (built with miketalk-synth expressions)",
                  model->directory());
  const std::vector<Mouth> mouths = {{"#", "#", 0},   {"p", "p", 0}, {"aa", "aa", 0},  {"i", "i", 0},
                                     {"oo", "oo", 0}, {"f", "f", 0}, {"aa", "i", 0.5}, {"oo", "e", 0.3}};
  const std::vector<State> states = {
      {"blink 0.5", fs(0.5, 0, 0)},
      {"blink 1", fs(1, 0, 0)},
      {"brow 0.5", fs(0, 0.5, 0)},
      {"brow 1", fs(0, 1, 0)},
      {"gaze -1", fs(0, 0, -1)},
      {"gaze 0.5", fs(0, 0, 0.5)},
      {"gaze -0.7 + blink 0.6", fs(0.6, 0, -0.7)},
      {"brow 1 + blink 1", fs(1, 1, 0)},
      {"brow 0.6 + gaze 0.8", fs(0, 0.6, 0.8)},
  };
  Morpher morpher(model);
  ExpressionCompositor compositor(model);
  const cv::Rect eyes = expressionBox(*model);
  std::vector<ExpressionCase> out;
  cv::Mat mouth, composed, truth;
  for (const auto& m : mouths) {
    const int i = model->visemeIndex(m.from), j = model->visemeIndex(m.to);
    if (i < 0 || j < 0)
      throw Error("the model lacks viseme '" + m.from + "' or '" + m.to + "'", model->directory());
    morpher.render(i, j, m.alpha, mouth);
    const synth::Articulation pose =
        synth::lerp(synth::visemeArticulation(m.from), synth::visemeArticulation(m.to), float(m.alpha));
    for (const auto& s : states) {
      compositor.compose(mouth, s.face, composed);
      synth::Articulation p = pose;
      p.blink = float(s.face.blink);
      p.brow = float(s.face.brow);
      p.gaze = float(s.face.gaze);
      face.render(p, truth);
      ExpressionCase c;
      char label[64];
      if (m.from == m.to)
        std::snprintf(label, sizeof label, "%s", m.from.c_str());
      else
        std::snprintf(label, sizeof label, "%s>%s@%.1f", m.from.c_str(), m.to.c_str(), m.alpha);
      c.mouth = label;
      c.state = s.name;
      c.face = s.face;
      c.psnr_frame = psnr(composed, truth);
      c.psnr_eyes = psnr(composed, truth, eyes);
      c.psnr_eyes_before = psnr(mouth, truth, eyes);
      out.push_back(c);
    }
  }
  return out;
}

std::vector<HeadMotionCase> headMotionQuality(const std::shared_ptr<const FaceModel>& model,
                                              const synth::SyntheticFace& face) {
  if (model->expressions().head_mask.empty())
    throw Error("the model has no head mask; measure the default model (built with miketalk-synth expressions)",
                model->directory());
  if (face.size() != model->size())
    throw Error("the synthetic subject and the model differ in size", model->directory());
  const double shift = face::HeadMotion::kMaxShift * model->size().height;  // px
  const double angle = face::HeadMotion::kMaxAngleDeg;
  struct Motion {
    std::string name;
    face::FaceState s;
  };
  auto move = [](double a, double dx, double dy) {
    face::FaceState s;
    s.head_angle_deg = a;
    s.head_dx_px = dx;
    s.head_dy_px = dy;
    return s;
  };
  char text[96];
  std::vector<Motion> motions;
  auto add = [&](double a, double dx, double dy) {
    std::snprintf(text, sizeof text, "rotate %+.1f deg, shift (%+.2f, %+.2f) px", a, dx, dy);
    motions.push_back({text, move(a, dx, dy)});
  };
  add(angle, 0, 0);
  add(-angle, 0, 0);
  add(0, shift, 0);
  add(0, 0, shift);
  // Both at once, the shift at its largest (down and to the side: a nod during sway).
  add(angle, -shift * 0.6, shift * 0.8);
  add(0.4, 0.7, -0.3);  // a small sub-pixel sway
  // One ExpressionCompositor, as vismorph has; the pivot is its own.
  ExpressionCompositor compositor(model);
  const cv::Point2d pivot = compositor.headPivot();
  // The truth's renderer: the model's own subject at the model's size.
  std::vector<HeadMotionCase> out;
  cv::Mat composed, truth, matte, edge, head, soft;
  for (const char* mouth : {"#", "aa", "oo"}) {
    const int v = model->visemeIndex(mouth);
    if (v < 0) throw Error(std::string("the model lacks viseme '") + mouth + "'", model->directory());
    const cv::Mat& frame = model->image(v);
    for (const Motion& m : motions) {
      compositor.compose(frame, m.s, composed);
      const cv::Matx23d t = SyntheticTruth::headMotion(m.s, pivot);
      face.renderMovedHead(synth::visemeArticulation(mouth), t, truth);
      face.movedHeadMatte(synth::visemeArticulation(mouth), t, matte);
      soft = (matte > 0) & (matte < 255);
      cv::dilate(soft, edge, cv::getStructuringElement(cv::MORPH_RECT, {5, 5}));
      head = (matte == 255) & ~edge;
      HeadMotionCase c;
      c.mouth = mouth;
      c.motion = m.name;
      c.face = m.s;
      c.psnr_frame = psnr(composed, truth);
      c.psnr_head = maskedPsnr(composed, truth, head);
      c.psnr_edge = maskedPsnr(composed, truth, edge);
      c.psnr_head_still = maskedPsnr(frame, truth, head);
      c.psnr_edge_still = maskedPsnr(frame, truth, edge);
      c.head_pixels = cv::countNonZero(head);
      c.edge_pixels = cv::countNonZero(edge);
      out.push_back(c);
    }
  }
  return out;
}

}  // namespace miketalk::morph
