// SPDX-License-Identifier: LGPL-2.1-or-later
// The multi-way morph: a convex combination of up to four visemes rendered
// from the model's N^2 flows without new ones (docs/morph.md, "Multi-way
// morph"). Coarticulation (lib/timeline/coarticulation.h) asks for it.
//
// A surface point seen at q in viseme k is at q + C_km(q) in each other
// viseme m, so in the blend at q + sum_{m != k} w_m C_km(q): the default
// (WarpFlows::kOwn) forward-warps each viseme's pixels so, along its own
// n - 1 flows (n(n-1) flows in all). The earlier geometry (kThroughReference)
// takes one viseme r as the reference: x_r = q + C_kr(q), then x_m = x_r +
// C_rm(x_r) by bilinear lookup, so viseme k's pixel q is forward-warped by
//   (1 - w_k) C_kr(q) + sum_{m != k, r} w_m C_rm(q + C_kr(q))
// and the reference's own pixels by sum_{m != r} w_m C_rm(q) (2(n-1) flows).
// The warps are blended with the weights; where some warps leave a hole the
// others' weights are renormalised; where all do, the 2-way morph's
// scanline fill and noise median apply.
//
// With two visemes both geometries are the 2-way morph's ((1-alpha) C_10
// for I1, alpha C_01 for I0), and the arithmetic is the same integers, so
// the result is referenceMorph()'s bytes (and so Morpher's); the tests hold
// it to that.
#pragma once

#include <array>
#include <memory>
#include <vector>

#include <opencv2/core.hpp>

#include "model/face_model.h"
#include "morph/pair_morph.h"

namespace miketalk::morph {

constexpr int kMaxBlend = 4;

struct VisemeWeight {
  int viseme = 0;
  double weight = 0;
};

// Which of the blended visemes is the reference (measured in docs/morph.md,
// "Reference").
enum class ReferenceRule {
  // Default: the viseme r whose flows compose best with the others', the
  // smallest sum over k != r of w_k * E(k, r), E(k, r) the forward-backward
  // error of the model's flows, sum over pixels of |C_kr(q) + C_rk(q +
  // C_kr(q))| (0 for consistent flows). A viseme that hides what the others
  // show (the lower lip tucked under the teeth in f, the teeth behind closed
  // lips) has large E to them: its flows cannot carry their pixels. Ties: the
  // larger weight, then the earlier entry.
  kFlowConsistency,
  kLargestWeight,   // the rule before: the heaviest viseme
  kSmallestWeight,  // for the measurement only
};

// How each viseme's pixels reach the blend's geometry (docs/morph.md,
// "Own flows").
enum class WarpFlows {
  // Default: viseme k's pixel q is forward-warped by sum_{m != k} w_m C_km(q),
  // its own flows to every other blended viseme: n(n-1) flows, no reference,
  // no composed lookup. A point of k that another viseme hides is carried by
  // k's own flow (the optical flow's estimate), not by the motion of what a
  // reference shows there; measured the better geometry (+0.1 dB mean, 91.5%
  // of 400 blends 4 dB over the dissolve against 89.2%).
  kOwn,
  // The geometry above the header's top: through a reference r, 2(n-1) flows.
  kThroughReference,
};

// The weight floor of blends of three or four visemes (floorWeights()):
// entries under it are left out, those under twice it tapered, the rest
// renormalised. Why: a light viseme costs a whole warp (its landings, its
// n - 1 flow terms, its scatter, a share of the blend) for a few percent of
// the colour, and its warp is mostly holes. Measured (docs/morph.md, "The
// weight floor"): 0.02 costs 0.07-0.10 dB of the mean of 400 random blends
// and moves the share 4 dB over the dissolve by -0.6 to +0.2 points (four
// sets); 0.05 cost 0.85 dB and 7 points.
constexpr double kDefaultWeightFloor = 0.02;
// The heaviest of up to four entries holds at least 1/4, twice this: it is
// never tapered, so a floored blend keeps a weight above zero.
constexpr double kMaxWeightFloor = 0.125;

// The occlusion layer of blends of three or four visemes (docs/morph.md,
// "The occlusion layer"). A pixel q of viseme k is hidden in viseme m where
// the model's two flows between them disagree by more than this,
// |C_km(q) + C_mk(q + C_km(q))| > occlusionPx (px): m covers what k shows
// there (the cavity behind the lower lip as it rises to the teeth in f).
// Where a warp m leaves a hole and every warp covering the pixel lands one
// hidden in m, m shows new surface there (the lip coming out from under the
// teeth) that the others cannot: m's weight goes to the scanline fill
// (what surrounds the hole) instead of being shared by the others, whose mean
// keep theirs. Measured on four sets of 400 random blends: +0.08 to +0.18 dB
// of the mean, the share 4 dB over the dissolve from 89.0-94.2% to
// 91.5-96.0%. 0: off (the blend before, byte for byte). Two visemes: never
// (the 2-way morph's bytes).
constexpr double kDefaultOcclusionPx = 2.0;

struct MultiMorphOptions {
  MorphOptions morph;  // collisions, median scope, disagreement, region restriction
  WarpFlows flows = WarpFlows::kOwn;
  double occlusionPx = kDefaultOcclusionPx;  // kOwn, three or four visemes; 0: off
  ReferenceRule reference = ReferenceRule::kFlowConsistency;  // kThroughReference only
  // floorWeights()'s floor, [0, kMaxWeightFloor]; 0: every entry rendered.
  double weightFloor = kDefaultWeightFloor;
};

// A blend of three or four visemes with its light entries left out: repeats
// merged (first appearance order kept), then each weight w becomes
// w * clamp((w - floor) / floor, 0, 1) (0 under the floor, w from twice the
// floor up: continuous in w, so a viseme fades out of a sentence's frames
// instead of popping), renormalised to sum 1, zero entries dropped. Blends of
// one or two visemes are returned as they are (the 2-way morph is cheap and
// its bytes are the pairwise path's), as is everything when floor is 0.
// Throws miketalk::Error for a floor outside [0, kMaxWeightFloor] or a
// weight that is not finite and >= 0 (naming the entry).
std::vector<VisemeWeight> floorWeights(const std::vector<VisemeWeight>& blend, double floor);

// Weights quantised to 1/32768 (morph_arith.h), summing to exactly one.
// Entry 0 takes whatever the others' rounding leaves (as the 2-way morph's
// viseme i takes 1 - alpha); if that would fall below zero the largest gives
// up the difference.
std::vector<int> quantizeWeights(const std::vector<double>& weights);

// The intermediate images of one render, full frame (the docs' picture).
struct MultiMorphStages {
  std::vector<cv::Mat> warps;  // CV_8UC3 forward warp of each viseme, holes black
  std::vector<cv::Mat> holes;  // CV_8U 255 where that warp left a hole
  cv::Mat blended;             // CV_8UC3 weighted blend, holes of all warps black
  cv::Mat holesAll;            // CV_8U 255 where no warp covers the pixel
  cv::Mat medianed;            // CV_8U 255 where the median applied
  cv::Mat layered;             // CV_8U 255 where the occlusion layer gave hiders' weight to the fill
};

// The morph of n (1..4) images. images: CV_8UC3 of one size. quantized:
// per image, > 0, summing to 1 << 15 (quantizeWeights). r: the reference.
// toRef[k] = C_kr and fromRef[k] = C_rk (CV_32FC2, pixels) for k != r;
// entries k == r are ignored. Throws miketalk::Error on a mismatch. Outside
// the region where anything moves or differs, out is image 0.
void multiMorph(const std::vector<cv::Mat>& images, const std::vector<int>& quantized, int r,
                const std::vector<cv::Mat>& toRef, const std::vector<cv::Mat>& fromRef,
                const MorphOptions& options, cv::Mat& out, MultiMorphStages* stages = nullptr);

// The morph of n (1..4) images along each one's own flows (WarpFlows::kOwn):
// flows[k * n + m] = C_km (CV_32FC2, pixels) for k != m; entries k == m are
// ignored. The rest as multiMorph().
// occlusionPx: MultiMorphOptions::occlusionPx.
void multiMorphOwnFlows(const std::vector<cv::Mat>& images, const std::vector<int>& quantized,
                        const std::vector<cv::Mat>& flows, const MorphOptions& options, cv::Mat& out,
                        MultiMorphStages* stages = nullptr, double occlusionPx = kDefaultOcclusionPx);

// A face model's visemes through multiMorph() or multiMorphOwnFlows(), with a cache of decoded flows
// (cropped to where they are not zero) and of the terms of the landings that
// do not depend on the weights (quantized flows, composed lookups), so that a
// frame blending the same visemes as an earlier one costs integer sums.
class MultiMorpher {
 public:
  explicit MultiMorpher(std::shared_ptr<const FaceModel> model, const MultiMorphOptions& options = {});
  ~MultiMorpher();
  MultiMorpher(const MultiMorpher&) = delete;
  MultiMorpher& operator=(const MultiMorpher&) = delete;

  // Renders the blend (1..4 entries, weights finite, >= 0, summing to 1
  // within 1e-6; a viseme listed twice has its weights added; the options'
  // weight floor applied, floorWeights()) into out
  // (CV_8UC3 at the model's size). One viseme of weight 1 gives its image.
  // {(i, 1-alpha), (j, alpha)} gives Morpher::render(i, j, alpha)'s bytes.
  // Throws miketalk::Error naming the bad entry.
  void render(const std::vector<VisemeWeight>& blend, cv::Mat& out, MultiMorphStages* stages = nullptr);

  // Whether render() may split its work over cv::parallel_for_ (OpenCV's
  // thread pool, cv::setNumThreads): the warps, row bands of the blend,
  // fill and median, and of the terms it computes afresh. Default: allowed.
  // The result is the same bytes either way (tests/unit/morph).
  void setParallel(bool allowed);

  // The reference viseme of the last render() (-1 before any, and with
  // WarpFlows::kOwn, which has none).
  int lastReference() const;
  // E(from, to) of kFlowConsistency for two visemes of the model, in px
  // summed over the pixels either flow moves (decodes both flows; kept).
  double consistencyError(int from, int to);
  const FaceModel& model() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace miketalk::morph
