// SPDX-License-Identifier: LGPL-2.1-or-later
// The morph on the synthetic subject against its ground truth: endpoints,
// the region path against the reference on real face flows, and the quality
// figures of docs/morph.md held with a small margin. 12 of the 240 ordered
// pairs (evenly spread, the same as `miketalk-bench quality --flows truth
// --pairs 12`) keep the program to about 15 s; the bench runs all 240.
#include <gtest/gtest.h>

#include "morph/image_metrics.h"
#include "morph/morph_quality.h"
#include "morph/morpher.h"
#include "morph/reference_morph.h"
#include "morph/synthetic_truth.h"

namespace miketalk::morph {
namespace {

const SyntheticTruth& truth() {
  static const SyntheticTruth t;
  return t;
}

bool identical(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0.0;
}

TEST(MorphOnTruth, EndpointsGiveBackTheVisemes) {
  const auto model = truth().model();
  Morpher m(model);
  cv::Mat out;
  for (auto [from, to] :
       {std::pair<const char*, const char*>{"p", "aa"}, {"aa", "#"}, {"f", "oo"}, {"i", "u"}}) {
    const int i = model->visemeIndex(from), j = model->visemeIndex(to);
    m.render(i, j, 0.0, out);
    EXPECT_GE(psnr(out, model->image(i)), 40.0);
    EXPECT_TRUE(identical(out, model->image(i))) << from << " -> " << to;
    m.render(i, j, 1.0, out);
    EXPECT_GE(psnr(out, model->image(j)), 40.0);
    EXPECT_TRUE(identical(out, model->image(j))) << from << " -> " << to;
  }
}

TEST(MorphOnTruth, RegionPathEqualsReferenceOnFaceFlows) {
  const auto model = truth().model();
  const int i = model->visemeIndex("p"), j = model->visemeIndex("aa");
  cv::Mat c0, c1;
  model->flow(i, j, c0);
  model->flow(j, i, c1);
  MorphPair pair;
  pair.prepare(model->image(i), model->image(j), c0, c1, MorphOptions());
  // Only the lower face moves: the region is a small part of the frame.
  EXPECT_LT(pair.region().area(), model->size().area() / 4);
  EXPECT_TRUE((pair.region() & truth().mouthBox()).area() > 0);
  MorphRenderer r;
  cv::Mat fast, ref;
  for (double alpha : {0.2, 0.5, 0.9})
    for (bool parallel : {false, true}) {
      r.render(pair, alpha, fast, parallel);
      referenceMorph(model->image(i), model->image(j), c0, c1, alpha, MorphOptions(), ref);
      EXPECT_TRUE(identical(fast, ref)) << alpha << " " << parallel;
    }
}

TEST(MorphOnTruth, BeatsTheCrossDissolveAsMeasured) {
  const auto model = truth().model();
  const auto pairs = spreadPairs(allOrderedPairs(*model), 12);
  ASSERT_EQ(allOrderedPairs(*model).size(), 240u);
  const auto rows = measureMorphQuality(model, truth(), pairs, {0.25, 0.5, 0.75}, MorphOptions());
  ASSERT_EQ(rows.size(), 36u);
  const QualitySummary s = summarize(rows);
  // Measured (docs/morph.md, `miketalk-bench quality --flows truth --pairs 12`):
  // morph 43.79 dB, dissolve 36.10 dB, morph better on 12/12 pairs; SSIM
  // 0.9976 vs 0.9835, mouth box 0.9878 vs 0.9154; sharpness vs the lower
  // endpoint 1.194 (mean), vs the truth 0.994.
  EXPECT_GE(s.meanMorphPsnr, 43.4);
  EXPECT_GE(s.meanMorphPsnr - s.meanDissolvePsnr, 7.3);
  EXPECT_GE(s.pairsMorphBetter, 11.0 / 12.0);
  EXPECT_GE(s.meanMorphSsim, 0.997);
  EXPECT_GE(s.meanMorphSsimMouth, 0.985);
  EXPECT_GT(s.meanMorphSsimMouth, s.meanDissolveSsimMouth + 0.05);
  EXPECT_GE(s.meanSharpnessVsEndpoints, 1.1);  // in-betweens no softer than the endpoints
  EXPECT_GE(s.meanSharpnessVsTruth, 0.95);
}

}  // namespace
}  // namespace miketalk::morph
