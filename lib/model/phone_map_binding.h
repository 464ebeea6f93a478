// SPDX-License-Identifier: LGPL-2.1-or-later
// A phone map bound to a face model: the one place that turns the map's
// viseme indices (what the frame plan speaks in) into the model's (what its
// images and flows are indexed by), for vismorph and for miketalk-plan.
#pragma once

#include <vector>

#include "model/face_model.h"
#include "phones/phone_map.h"
#include "timeline/frame_plan.h"

namespace miketalk {

struct PhoneMapBinding {
  std::vector<int> to_model;  // phone map viseme index -> model viseme index
  int silence = -1;           // phone map index of the silence viseme, -1 when the map has none

  int model(int map_viseme) const { return to_model.at(static_cast<size_t>(map_viseme)); }
};

enum class NeedSilence { kNo, kYes };

// Binds `map` to `model`. Throws miketalk::Error (where: the model's
// directory) when the model lacks a viseme the map uses, naming them all, or
// when `need_silence` and the map has no silence viseme.
PhoneMapBinding bindPhoneMap(const FaceModel& model, const PhoneMap& map,
                             NeedSilence need_silence = NeedSilence::kNo);

// The model's max-displacement between map visemes i and j, through `binding`;
// holds `model` alive.
MaxDisplacementFn boundDisplacement(std::shared_ptr<const FaceModel> model, PhoneMapBinding binding);

}  // namespace miketalk
