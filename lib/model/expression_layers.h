// SPDX-License-Identifier: LGPL-2.1-or-later
// The expression layers of a face model (docs/model-format.md, "Expression
// layers", manifest version 2): images of the face with the mouth at rest and
// one expression at full strength (eyes closed, brows raised, gaze to either
// side), each with its optical flows to and from the model's rest viseme and a
// mask of the region it changes; optionally a head mask and the background
// without the head, for head motion. lib/model loads them, lib/morph's
// ExpressionCompositor renders them over a mouth frame.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace miketalk {

// The expression names a model may carry, in the order they are stored and
// composited (gaze under the lids, so a blink closes over a glance).
constexpr const char* kExpressionGazeLeft = "gaze-left";    // irises to the image's left
constexpr const char* kExpressionGazeRight = "gaze-right";  // irises to the image's right
constexpr const char* kExpressionBrow = "brow";             // brows fully raised
constexpr const char* kExpressionBlink = "blink";           // eyes closed
const std::vector<std::string>& knownExpressions();

struct ExpressionLayer {
  std::string name;        // one of knownExpressions()
  cv::Mat image;           // CV_8UC3 BGR, the model's size: rest face, this expression at full strength
  cv::Mat flow_from_rest;  // CV_32FC2: C(rest -> expression), pixels, full size
  cv::Mat flow_to_rest;    // CV_32FC2: C(expression -> rest)
  cv::Mat mask;            // CV_8U: 255 where the expression changes the face, 0 where it does not
};

struct ExpressionLayers {
  int rest_viseme = -1;                 // index of the viseme the expressions are relative to; -1: no layers
  std::vector<ExpressionLayer> layers;  // in knownExpressions() order, each name at most once
  cv::Mat head_mask;                    // CV_8U, 255 on the head (face, hair, ears); empty: no head mask
  cv::Mat background;  // CV_8UC3: the frame without the head; present exactly when head_mask is

  bool empty() const { return layers.empty() && head_mask.empty(); }
  // The layer called `name`, or nullptr.
  const ExpressionLayer* find(const std::string& name) const;
};

}  // namespace miketalk
