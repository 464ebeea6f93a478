// SPDX-License-Identifier: LGPL-2.1-or-later
// Renders a frame's viseme blend (coarticulation) by the cheapest morph that
// gives its exact bytes: one viseme is its image, two are the 2-way morph
// (Morpher: {(i, 1 - a), (j, a)} is Morpher::render(i, j, a), the same bytes
// as the multi-way morph, docs/morph.md), three or four the multi-way morph.
// Why not the multi-way morph for all: the 2-way path is packed and
// vectorised, about 8 times cheaper per frame (docs/morph.md, Speed).
#pragma once

#include <memory>
#include <vector>

#include <opencv2/core.hpp>

#include "morph/morpher.h"
#include "morph/multi_morph.h"

namespace miketalk::morph {

class BlendRenderer {
 public:
  // `pair`: the 2-way morpher of the same model (shared with the pairwise
  // path, so its pair cache serves both).
  BlendRenderer(std::shared_ptr<const FaceModel> model, Morpher* pair);

  // Model viseme indices; weights as MultiMorpher::render() takes them.
  // Throws miketalk::Error naming the bad entry.
  void render(const std::vector<VisemeWeight>& blend, cv::Mat& out);

  // Whether the multi-way morph may split its work over cv::parallel_for_
  // (MultiMorpher::setParallel; the 2-way morpher is set by its owner). The
  // same bytes either way.
  void setParallel(bool allowed) { multi_.setParallel(allowed); }

 private:
  std::shared_ptr<const FaceModel> model_;
  Morpher* pair_;
  MultiMorpher multi_;
};

}  // namespace miketalk::morph
