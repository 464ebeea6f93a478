// SPDX-License-Identifier: LGPL-2.1-or-later
// A contact sheet of an utterance's frames as vismorph renders them
// (docs/lip-sync.md, "Coarticulation in vismorph"): the mouth of every frame,
// row by row, the pairwise plan (coarticulation 0) above the coarticulated
// one, through the same renderers vismorph uses (Morpher for the pairwise
// frames, BlendRenderer for the blends).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "model/face_model.h"
#include "timeline/frame_plan.h"

namespace miketalk {

// `to_model`: phone map viseme -> model viseme. Throws miketalk::Error when
// the PNG cannot be written.
void drawContactSheet(std::shared_ptr<const FaceModel> model, const std::vector<int>& to_model,
                      const FramePlan& pairwise, const FramePlan& blended, double amount,
                      const std::string& title, const std::string& path);

}  // namespace miketalk
