// SPDX-License-Identifier: LGPL-2.1-or-later
// The morph of the default model (data/models/default, real OpenCV optical
// flow) against the synthetic subject's truth: endpoints, the region path
// against the reference, and the figures of docs/morph.md held with a small
// margin on 12 of the 240 pairs (`miketalk-bench quality --pairs 12`).
#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/core/utility.hpp>

#include "common/data_dir.h"
#include "morph/image_metrics.h"
#include "morph/morph_quality.h"
#include "morph/morpher.h"
#include "morph/multi_morph.h"
#include "morph/multi_quality.h"
#include "morph/reference_morph.h"
#include "morph/synthetic_truth.h"

namespace miketalk::morph {
namespace {

std::shared_ptr<const FaceModel> model() {
  static const auto m = FaceModel::load(defaultModelDir());
  return m;
}

bool identical(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0.0;
}

TEST(MorphDefaultModel, EndpointsGiveBackTheVisemes) {
  Morpher m(model());
  cv::Mat out;
  for (const auto& [i, j] : spreadPairs(allOrderedPairs(*model()), 24)) {
    m.render(i, j, 0.0, out);
    EXPECT_GE(psnr(out, model()->image(i)), 40.0);
    EXPECT_TRUE(identical(out, model()->image(i)));
    m.render(i, j, 1.0, out);
    EXPECT_GE(psnr(out, model()->image(j)), 40.0);
    EXPECT_TRUE(identical(out, model()->image(j)));
  }
}

TEST(MorphDefaultModel, RegionPathEqualsReferenceOnRealFlows) {
  const int i = model()->visemeIndex("p"), j = model()->visemeIndex("aa");
  cv::Mat c0, c1;
  model()->flow(i, j, c0);
  model()->flow(j, i, c1);
  MorphPair pair;
  pair.prepare(model()->image(i), model()->image(j), c0, c1, MorphOptions());
  EXPECT_LT(pair.region().area(), model()->size().area() / 3);
  MorphRenderer r;
  cv::Mat fast, ref;
  for (double alpha : {0.0, 0.3, 0.5, 0.8, 1.0})
    for (bool parallel : {false, true}) {
      r.render(pair, alpha, fast, parallel);
      referenceMorph(model()->image(i), model()->image(j), c0, c1, alpha, MorphOptions(), ref);
      EXPECT_TRUE(identical(fast, ref)) << alpha << " " << parallel;
    }
}

TEST(MorphDefaultModel, BeatsTheCrossDissolveAsMeasured) {
  const SyntheticTruth truth(model()->size());
  ASSERT_NO_THROW(checkModelMatchesTruth(*model(), truth));
  const auto rows = measureMorphQuality(model(), truth, spreadPairs(allOrderedPairs(*model()), 12),
                                        {0.25, 0.5, 0.75}, MorphOptions());
  ASSERT_EQ(rows.size(), 36u);
  const QualitySummary s = summarize(rows);
  // Measured (docs/morph.md, `miketalk-bench quality --pairs 12`) on the
  // default model as built at 20:10: morph 44.31 dB, dissolve 36.10 dB,
  // morph better on 12/12 pairs; SSIM 0.9970 vs 0.9835, mouth box 0.9844 vs
  // 0.9154; sharpness vs the lower endpoint 1.112 (mean), vs the truth 0.921.
  // (The model built at 19:50, before its flow settings changed, gave 45.29 dB:
  // these margins leave room for the builder's flow settings, not for the morph.)
  // Required by issue 2: >= 2 dB on the mean, better on >= 90% of pairs.
  EXPECT_GE(s.meanMorphPsnr - s.meanDissolvePsnr, 2.0);
  EXPECT_GE(s.pairsMorphBetter, 0.9);
  EXPECT_GE(s.meanMorphPsnr, 43.0);
  EXPECT_GE(s.meanMorphPsnr - s.meanDissolvePsnr, 7.0);
  EXPECT_GE(s.pairsMorphBetter, 11.0 / 12.0);
  EXPECT_GE(s.meanMorphSsim, 0.996);
  EXPECT_GE(s.meanMorphSsimMouth, 0.98);
  EXPECT_GT(s.meanMorphSsimMouth, s.meanDissolveSsimMouth + 0.05);
  EXPECT_GE(s.meanSharpnessVsEndpoints, 1.0);  // in-betweens no softer than the endpoints
  EXPECT_GE(s.meanSharpnessVsTruth, 0.87);
}

// The multi-way morph as vismorph runs it at coarticulation 0.5: a run of
// frames whose 3 or 4 visemes slide along a sequence with smooth weights, so
// consecutive frames share sets, (through a reference) references change and
// new terms are made. MultiMorpher with its caches (flow crops, quantized and
// composed terms) over cv::parallel_for_ on 4 threads, and single-threaded,
// gives exactly the bytes multiMorphOwnFlows() (the default geometry) and
// multiMorph() (through the reference) compute per pixel from whole flows.
TEST(MorphDefaultModel, CachedParallelMultiMorphGivesTheDirectBytes) {
  const auto m = model();
  const char* names[] = {"p", "aa", "t", "oo", "f", "i", "k", "u", "ch", "e", "#", "w"};
  std::vector<int> seq;
  for (const char* n : names) seq.push_back(m->visemeIndex(n));
  ASSERT_EQ(std::count(seq.begin(), seq.end(), -1), 0);
  const int threadsBefore = cv::getNumThreads();
  cv::setNumThreads(4);
  for (WarpFlows flows : {WarpFlows::kOwn, WarpFlows::kThroughReference}) {
    const bool own = flows == WarpFlows::kOwn;
    MultiMorphOptions o;
    o.flows = flows;
    o.weightFloor = 0;  // every entry rendered, as the direct morphs below (the floor has its own tests)
    MultiMorpher parallel(m, o), serial(m, o);
    serial.setParallel(false);
    cv::Mat a, b, c;
    int references = 0, last = -1;
    for (int frame = 0; frame < 40; ++frame) {
      // Phone centres 3 frames apart; a phone's weight is a bump of 4 frames'
      // half-width around its centre; the strongest 4 (or 3 on odd frames).
      const double t = frame * 0.37;
      std::vector<std::pair<double, int>> bumps;
      for (size_t k = 0; k < seq.size(); ++k) {
        const double d = (t - double(k)) / 1.3;
        bumps.push_back({std::exp(-d * d) + 1e-3 * double(k), int(k)});
      }
      std::sort(bumps.rbegin(), bumps.rend());
      const size_t n = frame % 2 ? 3 : 4;
      double sum = 0;
      for (size_t k = 0; k < n; ++k) sum += bumps[k].first;
      std::vector<VisemeWeight> blend;
      for (size_t k = 0; k < n; ++k) blend.push_back({seq[size_t(bumps[k].second)], bumps[k].first / sum});
      parallel.render(blend, a);
      serial.render(blend, b);
      std::vector<cv::Mat> images;
      std::vector<double> w;
      for (const auto& e : blend) {
        images.push_back(m->image(e.viseme));
        w.push_back(e.weight);
      }
      const std::vector<int> q = quantizeWeights(w);
      ASSERT_EQ(parallel.lastReference(), serial.lastReference());
      if (own) {
        std::vector<cv::Mat> all(n * n);
        for (size_t k = 0; k < n; ++k)
          for (size_t l = 0; l < n; ++l)
            if (l != k) m->flow(blend[k].viseme, blend[l].viseme, all[k * n + l]);
        multiMorphOwnFlows(images, q, all, MorphOptions(), c);
      } else {
        // The reference the morpher chose (its rule: docs/morph.md,
        // "Reference"), the same for both; the direct morph is made with it.
        std::vector<cv::Mat> to(n), from(n);
        int r = -1;
        for (size_t k = 0; k < n; ++k)
          if (blend[k].viseme == parallel.lastReference()) r = int(k);
        ASSERT_GE(r, 0);
        for (size_t k = 0; k < n; ++k) {
          if (int(k) == r) continue;
          m->flow(blend[k].viseme, blend[size_t(r)].viseme, to[k]);
          m->flow(blend[size_t(r)].viseme, blend[k].viseme, from[k]);
        }
        multiMorph(images, q, r, to, from, MorphOptions(), c);
      }
      const char* g = own ? "own flows" : "through the reference";
      ASSERT_TRUE(identical(a, c)) << g << ", frame " << frame << " (parallel): PSNR " << psnr(a, c);
      ASSERT_TRUE(identical(b, c)) << g << ", frame " << frame << " (single thread): PSNR " << psnr(b, c);
      if (parallel.lastReference() != last) ++references;
      last = parallel.lastReference();
    }
    if (!own) {
      EXPECT_GE(references, 8);  // the run does change references (new terms)
    }
  }
  cv::setNumThreads(threadsBefore);
}

// The multi-way table of docs/morph.md ("Own flows") on a subset: the first
// 40 blends of each of the bench's sets (`miketalk-bench multiway`, seeds
// 3003 and 4004), each viseme along its own flows (the default) and through
// the flow-consistency reference (before), against the subject's truth.
TEST(MorphDefaultModel, MultiWayOwnFlowsAsMeasured) {
  constexpr size_t kSubset = 40;
  const SyntheticTruth truth(model()->size());
  ASSERT_NO_THROW(checkModelMatchesTruth(*model(), truth));
  auto blends = randomBlends(*model(), 3, kSubset, 3003);
  const auto b4 = randomBlends(*model(), 4, kSubset, 4004);
  blends.insert(blends.end(), b4.begin(), b4.end());
  MultiMorphOptions through;
  through.flows = WarpFlows::kThroughReference;
  MultiMorphOptions noLayer;
  noLayer.occlusionPx = 0;
  MultiMorpher own(model()), ref(model(), through), plain(model(), noLayer);
  const cv::Rect mouth = truth.mouthBox();
  double sumOwn = 0, sumRef = 0, sumDis = 0, sumPlain = 0;
  int gain4 = 0, gain4Plain = 0;
  cv::Mat real, img;
  for (const auto& blend : blends) {
    trueBlend(*model(), truth, blend, real);
    own.render(blend, img);
    const double o = psnr(img, real, mouth);
    ref.render(blend, img);
    const double r = psnr(img, real, mouth);
    plain.render(blend, img);
    const double pl = psnr(img, real, mouth);
    blendDissolve(*model(), blend, img);
    const double d = psnr(img, real, mouth);
    sumOwn += o;
    sumRef += r;
    sumDis += d;
    gain4 += o - d >= 4.0;
    sumPlain += pl;
    gain4Plain += pl - d >= 4.0;
  }
  const double n = double(blends.size());
  const double meanOwn = sumOwn / n, meanRef = sumRef / n, meanDis = sumDis / n;
  const double fraction = gain4 / n;
  RecordProperty("own_psnr", std::to_string(meanOwn));
  RecordProperty("through_psnr", std::to_string(meanRef));
  RecordProperty("fraction_gain_4db", std::to_string(fraction));
  RecordProperty("no_layer_psnr", std::to_string(sumPlain / n));
  RecordProperty("no_layer_gain4", std::to_string(gain4Plain));
  // Measured at 08:10 UTC on this subset: own 37.20 dB, through the
  // reference 37.06, dissolve 28.71 (gain 8.49 dB); gain >= 4 dB on 0.95 (76
  // of 80). Over the bench's whole sets of 400 (seeds 3003/4004, 11/12,
  // 22/23, 33/34; docs/morph.md, "Own flows, measured"): gain 7.57 to 7.93
  // dB, >= 4 dB on 89.5% to 94.0%, own minus through +0.03 to +0.13 dB.
  // With the weight floor (0.02, the default since; both morphers use it;
  // 11:25 UTC): own 37.08 dB, through 36.95, gain >= 4 dB on 75 of 80; the
  // whole sets: gain 7.47 to 7.84 dB, >= 4 dB on 89.0% to 94.2%
  // (docs/morph.md, "The weight floor").
  // Floors: the gain 0.47 dB below the lowest whole set (1.4 below this
  // subset); the fraction 1.5 points below the lowest whole set (the 4 dB line
  // flips blends whose flows move a little on another build: here 5 of 80
  // are below it, the floor allows 10); own flows lose no more than 0.1 dB
  // of the mean (their lead is small, +0.03 dB on one set: a floor above
  // zero would sit on a knife edge).
  // With the occlusion layer (the default since; branch blend-occlusion,
  // 14:20 UTC): own 37.04 dB, through 36.95, dissolve 28.71, gain >= 4 dB on
  // 74 of 80; without the layer 37.08 dB, 75 of 80. On this subset the layer
  // is -0.04 dB; over the whole sets of 400 it is +0.08 to +0.18 dB and +0.5
  // to +2.5 points of the fraction (91.5% to 96.0%; docs/morph.md, "The
  // occlusion layer"): the floor lets the subset's small loss stand (0.11 dB
  // below it) and fails a layer that costs as much as the sets gain.
  EXPECT_GE(meanOwn - meanDis, 7.0);
  EXPECT_GE(fraction, 0.875);
  EXPECT_GE(meanOwn - meanRef, -0.1);
  EXPECT_GE(meanOwn - sumPlain / n, -0.15);
}

}  // namespace
}  // namespace miketalk::morph
