// SPDX-License-Identifier: LGPL-2.1-or-later
#include "bench_model.h"

#include "common/error.h"
#include "morph/morph_quality.h"

namespace miketalk::bench {

std::shared_ptr<const FaceModel> openBuiltModel(const Args& args,
                                                std::unique_ptr<morph::SyntheticTruth>& truth) {
  Args built = args;
  built.flows = "model";
  return openModel(built, truth);
}

std::shared_ptr<const FaceModel> openModelWithLayers(const Args& args,
                                                     std::unique_ptr<morph::SyntheticTruth>& truth) {
  auto model = openBuiltModel(args, truth);
  if (model->expressions().layers.empty())
    throw Error("the model has no expression layers; build it with miketalk-model build --expressions",
                model->directory());
  return model;
}

std::shared_ptr<const FaceModel> openModelMatchingTruth(const Args& args,
                                                        std::unique_ptr<morph::SyntheticTruth>& truth) {
  auto model = openModel(args, truth);
  morph::checkModelMatchesTruth(*model, *truth);
  return model;
}

}  // namespace miketalk::bench
