// SPDX-License-Identifier: LGPL-2.1-or-later
#include "morph/expression_quality.h"

#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "morph/expression_compositor.h"
#include "morph/image_metrics.h"
#include "morph/morpher.h"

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

}  // namespace miketalk::morph
