// SPDX-License-Identifier: LGPL-2.1-or-later
// Expression layers from a recording (docs/recording.md, "Expressions"): where
// the eyes and brows are, how far every registered frame's eyes and brows are
// from the still face's, and which frames show a blink, raised brows and a
// glance to either side, found in those measures or near a time the user
// marks. The layers themselves (the rest image with the expression's region
// from those frames, and that region's mask) are made in expression_layer.h.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "recording/face_layout.h"

namespace miketalk {

// In model-image (crop) coordinates.
struct EyeRegions {
  cv::Rect eye[2];  // the image's left and right eye: lids, sclera, iris
  cv::Rect brows;   // both brows, from the upper lids to the forehead above the brows
  cv::Rect
      band;  // everything an expression may change: eyes and brows with a margin, above the speech region
  bool found = false;  // the eye cascade found both eyes (else fixed proportions of the face box)
};

// The eyes by OpenCV's eye cascade (haarcascade_eye.xml, opencv-data) in the
// upper half of the registered reference image; where it does not find one
// eye on each side, fixed proportions of the face box.
EyeRegions findEyeRegions(const cv::Mat& reference_bgr, const FaceLayout& layout);

// The eyes (grown by the lids' folds) and brows in working coordinates: the
// parts of the stable region that move by themselves (HeadRegistrar leaves
// them out of its first estimate).
std::vector<cv::Rect> movingParts(const EyeRegions& regions, const FaceLayout& layout);

// One frame's eyes and brows against the still face's.
struct ExpressionSample {
  double eye_change = 0;  // mean |grey difference| over both eye boxes, grey levels
  double iris_match = 1;  // normalised correlation of the still face's iris at its best place (1: as at rest)
  double gaze_px = 0;     // the irises' horizontal offset from rest, model px (+: to the image's right)
  double brow_lift_px = 0;  // the brows' upward shift from rest, model px
};

class ExpressionMeter {
 public:
  // `rest_band` is the grey (CV_8U) band of the still face.
  ExpressionMeter(const cv::Mat& rest_band, const EyeRegions& regions);
  ExpressionSample measure(const cv::Mat& band) const;  // a frame's grey band

 private:
  EyeRegions r_;  // boxes relative to the band
  cv::Mat rest_;
  cv::Rect iris_[2];  // the iris template of each eye, in band coordinates
  cv::Mat iris_tpl_[2];
};

// The grey band of a registered model image (CV_8UC3): what is kept per frame.
cv::Mat expressionBand(const cv::Mat& registered_bgr, const EyeRegions& regions);

// The four expressions a model may carry (docs/model-format.md).
const std::vector<std::string>& expressionNames();

struct FoundExpression {
  std::string name;
  int peak = 0;             // frame index (of the samples)
  std::vector<int> frames;  // the frames at (nearly) full strength, peak included: their median is the layer
  double strength = 0;      // blink: the eyes' change (grey levels); others: px of the shift
  bool marked = false;      // near a time the user gave
};

// How strong each expression has to be to count, from the samples' spread
// (the noise of the measures), and the search.
struct ExpressionSearch {
  double fps = 25;
  double blink_max_s = 0.5;    // a longer closure is not a blink (eyes shut on purpose, a look down)
  double mark_window_s = 0.4;  // a marked expression's peak is looked for this far either side of the mark
  std::vector<int> usable;     // frames with a sample (registered); others are skipped
};

// The strongest of each kind in `samples` (indexed by frame; frames not in
// `search.usable` are ignored), or, for `name` with a mark (seconds), the
// peak near the mark. Nothing (and `why` says why) where none stands out of
// the noise.
std::optional<FoundExpression> findExpression(const std::string& name,
                                              const std::vector<ExpressionSample>& samples,
                                              const ExpressionSearch& search, std::optional<double> mark_s,
                                              std::string* why);

}  // namespace miketalk
