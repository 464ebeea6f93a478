// SPDX-License-Identifier: LGPL-2.1-or-later
// Renders the morph between two visemes of a face model (paper 5.3-5.4).
// Interface shared by lib/morph (implements it) and gst/vismorph (uses it).
#pragma once

#include <memory>

#include <opencv2/core.hpp>

#include "model/face_model.h"
#include "morph/pair_morph.h"

namespace miketalk {

class Morpher {
 public:
  explicit Morpher(std::shared_ptr<const FaceModel> model);
  // The same with another collision rule or median scope (bench, docs/morph.md).
  Morpher(std::shared_ptr<const FaceModel> model, const morph::MorphOptions& options);
  ~Morpher();
  Morpher(const Morpher&) = delete;
  Morpher& operator=(const Morpher&) = delete;

  // Renders I(alpha) of the transition from viseme i to viseme j into `out`
  // (CV_8UC3 BGR at the model's size; allocated on first use only). alpha 0
  // gives viseme i, 1 gives viseme j. Keeps the decoded flows of the last
  // transitions, so consecutive frames of one transition decode nothing.
  // Throws miketalk::Error for a viseme index out of range or alpha outside
  // [0, 1]. i == j gives viseme i.
  void render(int i, int j, double alpha, cv::Mat& out);

  // Whether render() may split its rows over cv::parallel_for_ (OpenCV's
  // thread pool, cv::setNumThreads). Default: allowed. The result is the same
  // bytes either way.
  void setParallel(bool allowed);

  const FaceModel& model() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace miketalk
