// SPDX-License-Identifier: LGPL-2.1-or-later
#include "morph/blend_renderer.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "common/error.h"
#include "morph/morph_arith.h"

namespace miketalk::morph {

namespace {
// The floor is applied here, before the path is picked (a 4-way blend with
// two light entries is a 2-way morph), so the multi-way morpher must not
// apply it again (the taper is not idempotent).
MultiMorphOptions withoutFloor() {
  MultiMorphOptions o;
  o.weightFloor = 0;
  return o;
}
}  // namespace

BlendRenderer::BlendRenderer(std::shared_ptr<const FaceModel> model, Morpher* pair)
    : model_(model), pair_(pair), multi_(std::move(model), withoutFloor()) {
  if (pair_ == nullptr) throw Error("BlendRenderer needs the model's 2-way Morpher.");
}

void BlendRenderer::render(const std::vector<VisemeWeight>& given, cv::Mat& out) {
  // A bad viseme is named by its entry in the caller's list (the floor may
  // leave entries out before MultiMorpher checks the rest).
  const int nv = int(model_->visemes().size());
  for (size_t e = 0; e < given.size(); ++e)
    if (given[e].viseme < 0 || given[e].viseme >= nv)
      throw Error("Viseme index out of range; the model has " + std::to_string(nv) + " visemes.",
                  "blend entry " + std::to_string(e) + " (viseme " + std::to_string(given[e].viseme) +
                      ", weight " + std::to_string(given[e].weight) + ")");
  // MultiMorpher's default weight floor (blends of 3 or 4 only: a 2-way blend
  // keeps the pairwise path's bytes).
  const std::vector<VisemeWeight> blend = floorWeights(given, MultiMorphOptions().weightFloor);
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
