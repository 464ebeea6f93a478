// SPDX-License-Identifier: LGPL-2.1-or-later
// A face model (DESIGN.md, Face model): viseme images, the optical flow C_ij
// between every ordered pair, and the phone map it was built for. Interface
// shared by lib/model (implements it), lib/morph and gst/vismorph (use it).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "model/expression_layers.h"
#include "phones/phone_map.h"

namespace miketalk {

class FaceModel {
 public:
  virtual ~FaceModel() = default;

  // Loads and validates the model in `dir` (manifest, images, flow database,
  // checksums, no path outside `dir`). The flow database is memory-mapped and
  // decoded lazily. Throws miketalk::Error naming the file and the problem.
  static std::shared_ptr<const FaceModel> load(const std::string& dir);

  virtual const std::string& directory() const = 0;
  virtual cv::Size size() const = 0;                            // even width and height
  virtual const std::vector<std::string>& visemes() const = 0;  // model order
  virtual int visemeIndex(const std::string& name) const = 0;   // -1 when absent
  virtual const PhoneMap& phoneMap() const = 0;

  // Viseme image v, CV_8UC3 in BGR order, size().
  virtual const cv::Mat& image(int v) const = 0;

  // C_ij: for each pixel p of image i, the displacement (dx, dy) in pixels to
  // its correspondent in image j. Decoded at full size into `out` (CV_32FC2;
  // reallocated only when its size or type differ). Safe to call from several
  // threads at once.
  virtual void flow(int i, int j, cv::Mat& out) const = 0;

  // Largest |C_ij(p)| over the image in pixels, precomputed by the builder.
  virtual double maxDisplacement(int i, int j) const = 0;

  // The model's expression layers (blink, brows, gaze, head mask); empty for
  // a model without them (manifest version 1) and by default.
  virtual const ExpressionLayers& expressions() const;
};

}  // namespace miketalk
