// SPDX-License-Identifier: LGPL-2.1-or-later
#include "model/phone_map_binding.h"

#include <string>
#include <utility>

#include "common/error.h"

namespace miketalk {

PhoneMapBinding bindPhoneMap(const FaceModel& model, const PhoneMap& map, NeedSilence need_silence) {
  const std::vector<std::string> missing = map.missingVisemes(model.visemes());
  if (!missing.empty()) {
    std::string names;
    for (const auto& n : missing) names += (names.empty() ? "" : ", ") + n;
    throw Error(
        "the face model in " + model.directory() + " lacks visemes its phone map uses: " + names +
            ". Give the model an image for each (rebuild it), or use a model made for this phone map.",
        model.directory());
  }
  if (need_silence == NeedSilence::kYes && map.silenceViseme() < 0) {
    throw Error(
        "the face model in " + model.directory() +
            " has a phone map without a silence viseme; vismorph needs one for audio without a timeline.",
        model.directory());
  }
  PhoneMapBinding b;
  for (const auto& name : map.visemes()) b.to_model.push_back(model.visemeIndex(name));
  b.silence = map.silenceViseme();
  return b;
}

MaxDisplacementFn boundDisplacement(std::shared_ptr<const FaceModel> model, PhoneMapBinding binding) {
  return [model = std::move(model), binding = std::move(binding)](int i, int j) {
    return model->maxDisplacement(binding.model(i), binding.model(j));
  };
}

}  // namespace miketalk
