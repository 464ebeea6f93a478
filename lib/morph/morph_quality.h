// SPDX-License-Identifier: LGPL-2.1-or-later
// The morph against ground truth (docs/morph.md): PSNR and SSIM of
// Morpher frames and of a plain cross-dissolve, both against the true
// in-between of the synthetic subject.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "model/face_model.h"
#include "morph/pair_morph.h"
#include "morph/synthetic_truth.h"

namespace miketalk::morph {

struct QualityRow {
  int i = 0, j = 0;  // model viseme indices
  double alpha = 0;
  double morphPsnr = 0, dissolvePsnr = 0;            // dB, whole frame
  double morphSsim = 0, dissolveSsim = 0;            // whole frame
  double morphSsimMouth = 0, dissolveSsimMouth = 0;  // SyntheticTruth::mouthBox()
  // Sharpness (Laplacian variance) over the mouth box.
  double morphSharpness = 0, truthSharpness = 0, endpointSharpness = 0;  // endpoint: the lower of I0, I1
};

// Every ordered pair of distinct visemes of `model`: N * (N - 1).
std::vector<std::pair<int, int>> allOrderedPairs(const FaceModel& model);

// n of `pairs`, evenly spread over the list (all when n is 0 or too large).
std::vector<std::pair<int, int>> spreadPairs(const std::vector<std::pair<int, int>>& pairs, size_t n);

// Renders every pair at every alpha with a Morpher over `model` (so with its
// flows: true ones from SyntheticTruth::model(), or a built model's) and
// measures it and the cross-dissolve of the same endpoints against
// truth.inBetween(). The model's visemes are looked up in the truth by name.
// Pairs run in parallel over cv::parallel_for_. progress(done, total) may be empty.
std::vector<QualityRow> measureMorphQuality(const std::shared_ptr<const FaceModel>& model,
                                            const SyntheticTruth& truth,
                                            const std::vector<std::pair<int, int>>& pairs,
                                            const std::vector<double>& alphas, const MorphOptions& options,
                                            const std::function<void(size_t, size_t)>& progress = {});

// Throws miketalk::Error unless every viseme image of `model` is the truth's
// render of that viseme, byte for byte: a model built from an older
// synthetic subject would be measured against the wrong truth.
void checkModelMatchesTruth(const FaceModel& model, const SyntheticTruth& truth);

struct QualitySummary {
  size_t pairs = 0, frames = 0;
  double meanMorphPsnr = 0, meanDissolvePsnr = 0;
  double meanMorphSsim = 0, meanDissolveSsim = 0;
  double meanMorphSsimMouth = 0, meanDissolveSsimMouth = 0;
  double pairsMorphBetter = 0;   // fraction of pairs whose mean PSNR over the alphas beats the dissolve's
  double framesMorphBetter = 0;  // the same per (pair, alpha)
  double minGainDb = 0;          // worst pair: morph minus dissolve mean PSNR
  double meanSharpnessVsEndpoints = 0, minSharpnessVsEndpoints = 0;  // morph / lower endpoint
  double meanSharpnessVsTruth = 0;
};

QualitySummary summarize(const std::vector<QualityRow>& rows);

// Pairs ordered worst first by the morph's PSNR gain over the dissolve
// (mean over the alphas): (i, j, gain dB, morph mean PSNR, dissolve mean PSNR).
struct PairGain {
  int i, j;
  double gainDb, morphPsnr, dissolvePsnr;
};
std::vector<PairGain> pairGains(const std::vector<QualityRow>& rows);

}  // namespace miketalk::morph
