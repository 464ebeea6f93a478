// SPDX-License-Identifier: LGPL-2.1-or-later
// How the miketalk-bench commands open their model, in one place: a built
// model (the commands that need what only a built model has: expression
// layers, a head mask), and a model checked against the synthetic truth it is
// measured against (the quality commands).
#pragma once

#include <memory>

#include "bench_args.h"
#include "model/face_model.h"
#include "morph/synthetic_truth.h"

namespace miketalk::bench {

// The built model (--model DIR or the default), whatever --flows says: the
// expression layers, head mask and background live only in a built model.
// `truth` is the synthetic subject at the model's size.
std::shared_ptr<const FaceModel> openBuiltModel(const Args& args,
                                                std::unique_ptr<morph::SyntheticTruth>& truth);

// openBuiltModel, refusing a model without expression layers with a
// miketalk::Error that names the model and says how to build them.
std::shared_ptr<const FaceModel> openModelWithLayers(const Args& args,
                                                     std::unique_ptr<morph::SyntheticTruth>& truth);

// openModel (--flows as given), refusing a model whose viseme images are not
// the synthetic truth's renders, byte for byte (morph::checkModelMatchesTruth):
// the figures measure the model against that truth.
std::shared_ptr<const FaceModel> openModelMatchingTruth(const Args& args,
                                                        std::unique_ptr<morph::SyntheticTruth>& truth);

}  // namespace miketalk::bench
