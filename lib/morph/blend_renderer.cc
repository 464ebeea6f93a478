// SPDX-License-Identifier: LGPL-2.1-or-later
#include "morph/blend_renderer.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "common/error.h"
#include "morph/morph_arith.h"

namespace miketalk::morph {

BlendRenderer::BlendRenderer(std::shared_ptr<const FaceModel> model, Morpher* pair)
    : model_(model), pair_(pair), multi_(std::move(model)) {
  if (pair_ == nullptr) throw Error("BlendRenderer needs the model's 2-way Morpher.");
}

void BlendRenderer::render(const std::vector<VisemeWeight>& blend, cv::Mat& out) {
  // Entries that quantise to no weight are left out by the multi-way morph
  // too; count what is left to pick the path.
  std::vector<VisemeWeight> kept;
  for (const VisemeWeight& e : blend)
    if (!(std::isfinite(e.weight) && e.weight >= 0) || arith::quantizeAlpha(e.weight) > 0) kept.push_back(e);
  if (kept.size() == 1 && std::fabs(kept[0].weight - 1.0) <= 1e-6) {
    pair_->render(kept[0].viseme, kept[0].viseme, 0.0, out);
    return;
  }
  if (kept.size() == 2 && kept[0].viseme != kept[1].viseme &&
      std::fabs(kept[0].weight + kept[1].weight - 1.0) <= 1e-6) {
    // quantizeWeights gives entry 1 quantizeAlpha(w1) and entry 0 the rest:
    // Morpher's (1 - alpha, alpha) split of the same alpha.
    pair_->render(kept[0].viseme, kept[1].viseme, std::clamp(kept[1].weight, 0.0, 1.0), out);
    return;
  }
  multi_.render(blend, out);
}

}  // namespace miketalk::morph
