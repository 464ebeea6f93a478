// SPDX-License-Identifier: LGPL-2.1-or-later
// The multi-way morph against ground truth (docs/morph.md, "Multi-way
// morph"): random convex blends of 3 and 4 visemes, rendered by the
// multi-way morph, by a cross-dissolve of the same visemes and by the best
// 2-way morph between two of them, each against the synthetic subject's
// render of the same blend of articulatory parameters.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "model/face_model.h"
#include "morph/multi_morph.h"
#include "morph/synthetic_truth.h"

namespace miketalk::morph {

// `count` blends of `visemes` distinct visemes of `model` (uniform), with
// weights drawn uniformly from the simplex (normalised exponentials), from
// a 64-bit Mersenne Twister seeded with `seed`; the same on every platform
// (no std:: distribution, whose algorithms are the library's choice).
std::vector<std::vector<VisemeWeight>> randomBlends(const FaceModel& model, int visemes, size_t count,
                                                    uint64_t seed);

// The true image of a blend: the subject rendered at sum_k w_k pose_k (its
// displacement fields are linear in the pose, so this is the blend's truth).
void trueBlend(const FaceModel& model, const SyntheticTruth& truth, const std::vector<VisemeWeight>& blend,
               cv::Mat& out);

// The cross-dissolve of a blend: sum_k w_k I_k, rounded.
void blendDissolve(const FaceModel& model, const std::vector<VisemeWeight>& blend, cv::Mat& out);

struct MultiQualityRow {
  std::vector<VisemeWeight> blend;
  // Over SyntheticTruth::mouthBox().
  double multiPsnr = 0, multiSsim = 0;
  double dissolvePsnr = 0, dissolveSsim = 0;
  double best2Psnr = 0,
         best2Ssim = 0;        // the 2-way morph of the pair (and alpha = w_l / (w_k + w_l)) that scores best
  // The multi-way morph through a reference (WarpFlows::kThroughReference):
  double throughRefPsnr = 0;   // the flow-consistency reference (the default before own flows)
  double smallestRefPsnr = 0;  // the smallest weight as reference
  double largestRefPsnr = 0;   // the largest weight as reference (the rule before that)
  double unflooredPsnr = 0;    // own flows with every entry rendered (weight floor 0)
  double noLayerPsnr = 0;      // own flows without the occlusion layer (occlusionPx 0)
};

// Every blend in parallel over cv::parallel_for_. progress may be empty.
// weightFloor: the multi-way morphs' (MultiMorphOptions::weightFloor; the
// unfloored column always uses 0). occlusionPx: theirs
// (MultiMorphOptions::occlusionPx; the no-layer column always uses 0).
std::vector<MultiQualityRow> measureMultiQuality(const std::shared_ptr<const FaceModel>& model,
                                                 const SyntheticTruth& truth,
                                                 const std::vector<std::vector<VisemeWeight>>& blends,
                                                 const MorphOptions& options,
                                                 const std::function<void(size_t, size_t)>& progress = {},
                                                 double weightFloor = kDefaultWeightFloor,
                                                 double occlusionPx = kDefaultOcclusionPx);

struct MultiQualitySummary {
  size_t blends = 0;
  double meanMultiPsnr = 0, meanDissolvePsnr = 0, meanBest2Psnr = 0, meanSmallestRefPsnr = 0,
         meanLargestRefPsnr = 0, meanThroughRefPsnr = 0;
  double meanMultiSsim = 0, meanDissolveSsim = 0, meanBest2Ssim = 0;
  double meanGainDb = 0;       // multi minus dissolve
  double fractionGain4Db = 0;  // blends where multi beats the dissolve by >= 4 dB
  double fractionLargestRefGain4Db = 0;  // the same with the largest weight as reference
  double fractionThroughRefGain4Db = 0;  // the same through the flow-consistency reference
  double meanUnflooredPsnr = 0, fractionUnflooredGain4Db = 0;  // own flows, weight floor 0
  double meanNoLayerPsnr = 0, fractionNoLayerGain4Db = 0;      // own flows, no occlusion layer
  double fractionBeatsDissolve = 0, fractionBeatsBest2 = 0;
  double minGainDb = 0;
};
MultiQualitySummary summarizeMulti(const std::vector<MultiQualityRow>& rows);

}  // namespace miketalk::morph
