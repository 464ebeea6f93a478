// SPDX-License-Identifier: LGPL-2.1-or-later
// The morph of the default model (data/models/default, real OpenCV optical
// flow) against the synthetic subject's truth: endpoints, the region path
// against the reference, and the figures of docs/morph.md held with a small
// margin on 12 of the 240 pairs (`miketalk-bench quality --pairs 12`).
#include <gtest/gtest.h>

#include "common/data_dir.h"
#include "morph/image_metrics.h"
#include "morph/morph_quality.h"
#include "morph/morpher.h"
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

}  // namespace
}  // namespace miketalk::morph
