// SPDX-License-Identifier: LGPL-2.1-or-later
// The multi-way morph: the 2-way morph's bytes with two visemes, the region
// path equal to the full frame, weights (quantisation, merging, dropping),
// the reference rule, errors, and one blend against the subject's truth.
#include <gtest/gtest.h>

#include <algorithm>

#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "morph/blend_renderer.h"
#include "morph/image_metrics.h"
#include "morph/morph_arith.h"
#include "morph/morpher.h"
#include "morph/multi_morph.h"
#include "morph/multi_quality.h"
#include "morph/reference_morph.h"
#include "morph/synthetic_truth.h"

namespace miketalk::morph {
namespace {

// The smallest subject the renderer allows: true flows in little time.
const SyntheticTruth& truth() {
  static const SyntheticTruth t(cv::Size(192, 240));
  return t;
}
int vis(const char* name) { return truth().model()->visemeIndex(name); }

bool sameBytes(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0.0;
}

// Options with the given geometry, no weight floor (these tests hold the
// render to its per-pixel definition with every entry the blend gives; the
// floor is a step on the weights before it, held by WeightFloor* below), and
// defaults otherwise.
MultiMorphOptions withFlows(WarpFlows flows) {
  MultiMorphOptions o;
  o.flows = flows;
  o.weightFloor = 0;
  return o;
}
constexpr WarpFlows kBothGeometries[] = {WarpFlows::kOwn, WarpFlows::kThroughReference};
const char* geometryName(WarpFlows f) { return f == WarpFlows::kOwn ? "own flows" : "through the reference"; }

std::string expectError(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.describe();
  }
  return "<no error>";
}

// Both geometries: with two visemes each is (1 - alpha) C_10 for I1 and
// alpha C_01 for I0, the 2-way morph's integers.
TEST(MultiMorph, TwoVisemesGiveTheTwoWayMorphsBytes) {
  const auto model = truth().model();
  Morpher pair(model);
  cv::Mat a, b;
  const std::pair<const char*, const char*> pairs[] = {
      {"p", "aa"}, {"f", "oo"}, {"#", "i"}, {"u", "e"}, {"w", "ch"}};
  for (WarpFlows flows : kBothGeometries) {
    MultiMorpher multi(model, withFlows(flows));
    for (const auto& [from, to] : pairs)
      for (double alpha : {0.1, 1.0 / 3.0, 0.5, 0.62, 0.9, 0.999}) {
        multi.render({{vis(from), 1.0 - alpha}, {vis(to), alpha}}, a);
        pair.render(vis(from), vis(to), alpha, b);
        ASSERT_TRUE(sameBytes(a, b)) << geometryName(flows) << ": " << from << " -> " << to << " at " << alpha
                                     << ": PSNR " << psnr(a, b);
      }
  }
}

TEST(MultiMorph, TwoVisemesMatchTheReferenceUnderEveryOption) {
  const auto model = truth().model();
  const int i = vis("p"), j = vis("oo");
  cv::Mat cij, cji, a, b;
  model->flow(i, j, cij);
  model->flow(j, i, cji);
  MorphOptions last, none, full;
  last.collisions = CollisionRule::kLastWriteWins;
  none.median = MedianScope::kNone;
  full.median = MedianScope::kFullFrame;
  for (WarpFlows flows : kBothGeometries)
    for (const MorphOptions& o : {last, none, full}) {
      MultiMorphOptions mo = withFlows(flows);
      mo.morph = o;
      MultiMorpher multi(model, mo);
      for (double alpha : {0.25, 0.7}) {
        multi.render({{i, 1.0 - alpha}, {j, alpha}}, a);
        referenceMorph(model->image(i), model->image(j), cij, cji, alpha, o, b);
        ASSERT_TRUE(sameBytes(a, b)) << geometryName(flows) << ", alpha " << alpha << ": PSNR " << psnr(a, b);
      }
    }
}

TEST(MultiMorph, RegionPathEqualsFullFrame) {
  const auto model = truth().model();
  for (WarpFlows flows : kBothGeometries) {
    MultiMorphOptions whole = withFlows(flows);
    whole.morph.restrictToRegion = false;
    MultiMorpher region(model, withFlows(flows)), full(model, whole);
    cv::Mat a, b;
    const std::vector<std::vector<VisemeWeight>> blends{
        {{vis("aa"), 0.5}, {vis("oo"), 0.3}, {vis("f"), 0.2}},
        {{vis("p"), 0.1}, {vis("i"), 0.2}, {vis("u"), 0.3}, {vis("e"), 0.4}},
        {{vis("#"), 0.34}, {vis("ch"), 0.33}, {vis("w"), 0.33}},
    };
    for (const auto& blend : blends) {
      region.render(blend, a);
      full.render(blend, b);
      ASSERT_TRUE(sameBytes(a, b)) << geometryName(flows) << ": PSNR " << psnr(a, b);
    }
  }
}

// MultiMorpher keeps the weight-independent terms (quantized flows, composed
// lookups) between renders; they must give exactly what multiMorph() and
// multiMorphOwnFlows() compute per pixel from the same flows, over a sequence
// that reuses, grows and evicts them (blends sharing visemes and references,
// weights moving), in both geometries.
TEST(MultiMorph, CachedTermsGiveTheDirectMorphsBytes) {
  const auto model = truth().model();
  for (WarpFlows flows : kBothGeometries) {
    MultiMorpher cached(model, withFlows(flows));
    const std::vector<int> set{vis("aa"), vis("oo"), vis("f"), vis("i"), vis("p"), vis("u")};
    uint64_t seed = 99;
    auto next = [&]() { return (seed = seed * 6364136223846793005ULL + 1442695040888963407ULL) >> 33; };
    cv::Mat a, b;
    for (int frame = 0; frame < 24; ++frame) {
      const int n = 3 + frame % 2;
      std::vector<VisemeWeight> blend;
      double sum = 0;
      for (int k = 0; k < n; ++k) {
        const double w = 1.0 + double(next() % 100);
        blend.push_back({set[size_t((frame / 3 + k) % set.size())], w});
        sum += w;
      }
      for (auto& e : blend) e.weight /= sum;
      cached.render(blend, a);
      std::vector<cv::Mat> images;
      std::vector<double> w;
      for (const auto& e : blend) {
        images.push_back(model->image(e.viseme));
        w.push_back(e.weight);
      }
      const std::vector<int> q = quantizeWeights(w);
      if (flows == WarpFlows::kOwn) {
        EXPECT_EQ(cached.lastReference(), -1);
        std::vector<cv::Mat> all(size_t(n * n));
        for (int k = 0; k < n; ++k)
          for (int m = 0; m < n; ++m)
            if (m != k) model->flow(blend[size_t(k)].viseme, blend[size_t(m)].viseme, all[size_t(k * n + m)]);
        multiMorphOwnFlows(images, q, all, MorphOptions(), b);
      } else {
        std::vector<cv::Mat> to(static_cast<size_t>(n)), from(static_cast<size_t>(n));
        // The reference the morpher chose (its rule is tested on its own below).
        int r = -1;
        for (int k = 0; k < n; ++k)
          if (blend[size_t(k)].viseme == cached.lastReference()) r = k;
        ASSERT_GE(r, 0) << "frame " << frame;
        for (int k = 0; k < n; ++k) {
          if (k == r) continue;
          model->flow(blend[size_t(k)].viseme, blend[size_t(r)].viseme, to[size_t(k)]);
          model->flow(blend[size_t(r)].viseme, blend[size_t(k)].viseme, from[size_t(k)]);
        }
        multiMorph(images, q, r, to, from, MorphOptions(), b);
      }
      ASSERT_TRUE(sameBytes(a, b)) << geometryName(flows) << ", frame " << frame << ": PSNR " << psnr(a, b);
    }
  }
}

// The blend stage, checked pixel by pixel against its rule written out
// plainly (the renderer does most pixels four at a time): where some warps
// cover a pixel it is their weighted mean, weights renormalised, rounded
// half up; where every warp covers it, the noise median applies exactly where
// two warps' largest channel difference times the lesser weight exceeds the
// disagreement threshold. 3 and 4 visemes, weights from even to one viseme at
// 0.9 (a light viseme's warp is full of holes: many partly covered pixels).
// The occlusion layer is off here: it moves a partly covered pixel whose
// covering warps are all hidden in a missing one to the fill (its own rule,
// MultiMorph.TheOcclusionLayerGivesTheHidersWeightToTheFill).
TEST(MultiMorph, TheBlendIsTheRenormalisedMeanAndTheMedianWhereWarpsDisagree) {
  const auto model = truth().model();
  for (WarpFlows flows : kBothGeometries) {
    MultiMorphOptions plain = withFlows(flows);
    plain.occlusionPx = 0;
    MultiMorpher morpher(model, plain);
    const std::vector<int> set{vis("aa"), vis("oo"), vis("f"), vis("i"), vis("p"), vis("u")};
    const std::vector<std::vector<double>> weightSets{{0.4, 0.35, 0.25},
                                                      {0.9, 0.06, 0.04},
                                                      {0.3, 0.3, 0.2, 0.2},
                                                      {0.05, 0.05, 0.85, 0.05},
                                                      {0.1, 0.6, 0.2, 0.1}};
    const int disagreement = MorphOptions().disagreement;
    int partly = 0, full = 0, medianed = 0, partlyDisagree = 0;
    for (size_t b = 0; b < weightSets.size(); ++b) {
      std::vector<double> w = weightSets[b];
      double sum = 0;
      for (double x : w) sum += x;
      for (double& x : w) x /= sum;
      std::vector<VisemeWeight> blend;
      for (size_t k = 0; k < w.size(); ++k) blend.push_back({set[(b + k) % set.size()], w[k]});
      const std::vector<int> q = quantizeWeights(w);
      ASSERT_TRUE(std::all_of(q.begin(), q.end(), [](int x) { return x > 0; })) << "blend " << b;
      cv::Mat out;
      MultiMorphStages st;
      morpher.render(blend, out, &st);
      const size_t n = w.size();
      ASSERT_EQ(st.warps.size(), n);
      for (int y = 0; y < out.rows; ++y)
        for (int x = 0; x < out.cols; ++x) {
          int64_t A = 0, sums[3] = {0, 0, 0};
          size_t covering = 0;
          for (size_t k = 0; k < n; ++k) {
            if (st.holes[k].at<uint8_t>(y, x)) continue;
            ++covering;
            A += q[k];
            const cv::Vec3b c = st.warps[k].at<cv::Vec3b>(y, x);
            for (int ch = 0; ch < 3; ++ch) sums[ch] += int64_t(q[k]) * c[ch];
          }
          if (covering == 0) continue;
          const cv::Vec3b got = st.blended.at<cv::Vec3b>(y, x);
          for (int ch = 0; ch < 3; ++ch)
            ASSERT_EQ(int(got[ch]), int((sums[ch] + A / 2) / A))
                << "blend " << b << " at (" << x << ", " << y << ") channel " << ch;
          // Two covering warps that disagree, weighted by the lesser weight.
          bool disagree = false;
          for (size_t k = 0; k < n; ++k)
            for (size_t l = k + 1; l < n; ++l) {
              if (st.holes[k].at<uint8_t>(y, x) || st.holes[l].at<uint8_t>(y, x)) continue;
              const cv::Vec3b ck = st.warps[k].at<cv::Vec3b>(y, x), cl = st.warps[l].at<cv::Vec3b>(y, x);
              int diff = 0;
              for (int ch = 0; ch < 3; ++ch) diff = std::max(diff, std::abs(int(ck[ch]) - int(cl[ch])));
              disagree |= ((int64_t(diff) * std::min(q[k], q[l])) >> arith::kAlphaBits) > disagreement;
            }
          const bool wasMedianed = st.medianed.at<uint8_t>(y, x) != 0;
          if (covering < n) {
            // Partly covered: the median where two covering warps disagree,
            // or where the missing weight could show and the 3x3
            // neighbourhood holds another coverage class (every hole lies
            // at least two pixels inside the render's region, so its
            // neighbourhood is the frame's, border replicated).
            ++partly;
            const bool missingShows =
                n == 2 || ((255 * (arith::kAlphaOne - A)) >> arith::kAlphaBits) > disagreement;
            auto coverage = [&](int xx, int yy) {
              xx = std::clamp(xx, 0, out.cols - 1);
              yy = std::clamp(yy, 0, out.rows - 1);
              int mask = 0;
              for (size_t k = 0; k < n; ++k) mask |= st.holes[k].at<uint8_t>(yy, xx) ? 0 : 1 << k;
              return mask;
            };
            bool mixes = false;
            for (int dy = -1; dy <= 1; ++dy)
              for (int dx = -1; dx <= 1; ++dx) mixes |= coverage(x + dx, y + dy) != coverage(x, y);
            partlyDisagree += disagree;
            ASSERT_EQ(wasMedianed, disagree || (missingShows && mixes))
                << "blend " << b << " at (" << x << ", " << y << ")";
            continue;
          }
          ++full;
          medianed += disagree;
          ASSERT_EQ(wasMedianed, disagree) << "blend " << b << " at (" << x << ", " << y << ")";
        }
    }
    // The run holds both kinds of pixel, and medians.
    EXPECT_GT(partly, 100) << geometryName(flows);
    EXPECT_GT(full, 1000) << geometryName(flows);
    EXPECT_GT(medianed, 10) << geometryName(flows);
    EXPECT_GT(partlyDisagree, 10) << geometryName(flows);
  }
}

// The occlusion layer on the subject's true flows (consistent wherever both
// visemes show a point, so "hidden" is exactly occlusion): a blend holding f
// (the lower lip up under the teeth) with open visemes. Where f's warp has a
// hole (the lip out from under the teeth) and the open visemes' pixels there
// are all hidden in f (their cavity, which the lip covers in f), f's weight
// goes to the fill: the pixels so marked are partly covered, only blends of
// three or more have them, and only rows holding them (and the median's
// neighbours) change. (Against the truth this blend, with true flows, is
// 33.91 dB with the layer and 34.04 without: 572 pixels marked. The layer
// pays on the model's optical flow, whose flows into f carry the lip short:
// MorphDefaultModel.MultiWayOwnFlowsAsMeasured holds that gain.)
TEST(MultiMorph, TheOcclusionLayerGivesTheHidersWeightToTheFill) {
  const auto model = truth().model();
  MultiMorphOptions plain = withFlows(WarpFlows::kOwn);
  plain.occlusionPx = 0;
  MultiMorpher layered(model, withFlows(WarpFlows::kOwn)), without(model, plain);
  const std::vector<VisemeWeight> blend{{vis("w"), 0.2}, {vis("o-ou"), 0.2}, {vis("f"), 0.6}};
  cv::Mat on, off, real;
  MultiMorphStages st, stOff;
  layered.render(blend, on, &st);
  without.render(blend, off, &stOff);
  EXPECT_EQ(cv::countNonZero(stOff.layered), 0);
  const int marked = cv::countNonZero(st.layered);
  std::vector<uint8_t> rowMarked(size_t(on.rows), 0);
  for (int y = 0; y < on.rows; ++y)
    for (int x = 0; x < on.cols; ++x) {
      if (!st.layered.at<uint8_t>(y, x)) continue;
      rowMarked[size_t(y)] = 1;
      int holes = 0;
      for (const cv::Mat& h : st.holes) holes += h.at<uint8_t>(y, x) != 0;
      EXPECT_GT(holes, 0) << "(" << x << ", " << y << ")";
      EXPECT_LT(holes, 3) << "(" << x << ", " << y << ")";
    }
  for (int y = 0; y < on.rows; ++y) {
    const bool near = rowMarked[size_t(y)] || (y > 0 && rowMarked[size_t(y - 1)]) ||
                      (y + 1 < on.rows && rowMarked[size_t(y + 1)]);
    if (!near) ASSERT_EQ(cv::norm(on.row(y), off.row(y), cv::NORM_INF), 0) << "row " << y;
  }
  trueBlend(*model, truth(), blend, real);
  const double pOn = psnr(on, real, truth().mouthBox()), pOff = psnr(off, real, truth().mouthBox());
  RecordProperty("layer_psnr", std::to_string(pOn));
  RecordProperty("plain_psnr", std::to_string(pOff));
  EXPECT_GT(marked, 100);
  // Two visemes: no layer (the 2-way morph's bytes, held above).
  MultiMorphStages two;
  layered.render({{vis("w"), 0.4}, {vis("f"), 0.6}}, on, &two);
  EXPECT_EQ(cv::countNonZero(two.layered), 0);
}

TEST(MultiMorph, OneVisemeGivesItsImageAndNothingWeighsNothing) {
  const auto model = truth().model();
  MultiMorpher multi(model);
  cv::Mat out;
  multi.render({{vis("aa"), 1.0}}, out);
  EXPECT_TRUE(sameBytes(out, model->image(vis("aa"))));
  // Weights that round to zero in 1/32768 are left out.
  multi.render({{vis("f"), 1.0}, {vis("aa"), 0.0}, {vis("oo"), 1e-6}}, out);
  EXPECT_TRUE(sameBytes(out, model->image(vis("f"))));
  EXPECT_EQ(multi.lastReference(), -1);  // own flows: no reference
  MultiMorpher through(model, withFlows(WarpFlows::kThroughReference));
  through.render({{vis("f"), 1.0}, {vis("aa"), 0.0}, {vis("oo"), 1e-6}}, out);
  EXPECT_TRUE(sameBytes(out, model->image(vis("f"))));
  EXPECT_EQ(through.lastReference(), vis("f"));
}

TEST(MultiMorph, RepeatedVisemesAddTheirWeights) {
  const auto model = truth().model();
  MultiMorpher multi(model);
  cv::Mat a, b;
  multi.render({{vis("p"), 0.3}, {vis("aa"), 0.5}, {vis("p"), 0.2}}, a);
  multi.render({{vis("p"), 0.5}, {vis("aa"), 0.5}}, b);
  EXPECT_TRUE(sameBytes(a, b));
}

TEST(MultiMorph, TheLargestAndSmallestWeightRules) {
  const auto model = truth().model();
  MultiMorphOptions o = withFlows(WarpFlows::kThroughReference);
  o.reference = ReferenceRule::kLargestWeight;
  MultiMorpher largest(model, o);
  o.reference = ReferenceRule::kSmallestWeight;
  MultiMorpher smallest(model, o);
  cv::Mat out;
  const std::vector<VisemeWeight> blend{{vis("e"), 0.25}, {vis("oo"), 0.45}, {vis("t"), 0.3}};
  largest.render(blend, out);
  EXPECT_EQ(largest.lastReference(), vis("oo"));
  smallest.render(blend, out);
  EXPECT_EQ(smallest.lastReference(), vis("e"));
}

// The default rule: the smallest sum over the others of weight times the
// forward-backward error of their flows into the candidate (ties: the larger
// weight). Checked against the scores it is defined by, on blends where it
// and the largest weight agree and where they do not.
TEST(MultiMorph, TheReferenceIsTheVisemeWhoseFlowsComposeBest) {
  const auto model = truth().model();
  MultiMorpher multi(model, withFlows(WarpFlows::kThroughReference));
  const std::vector<std::vector<VisemeWeight>> blends{
      {{vis("f"), 0.5}, {vis("aa"), 0.3}, {vis("oo"), 0.2}},
      {{vis("p"), 0.45}, {vis("i"), 0.3}, {vis("u"), 0.25}},
      {{vis("#"), 0.4}, {vis("e"), 0.35}, {vis("w"), 0.15}, {vis("aa"), 0.1}},
      {{vis("aa"), 0.4}, {vis("@@"), 0.3}, {vis("t"), 0.3}},
  };
  // On the subject's true flows: the largest weight for the first, another
  // viseme for the other three.
  const int expected[] = {vis("f"), vis("i"), vis("w"), vis("@@")};
  cv::Mat out;
  for (size_t b = 0; b < blends.size(); ++b) {
    const auto& blend = blends[b];
    multi.render(blend, out);
    int best = -1;
    double bestScore = 0;
    for (size_t c = 0; c < blend.size(); ++c) {
      double score = 0;
      for (size_t k = 0; k < blend.size(); ++k)
        if (k != c) score += blend[k].weight * multi.consistencyError(blend[k].viseme, blend[c].viseme);
      if (best < 0 || score < bestScore) best = int(c), bestScore = score;
    }
    EXPECT_EQ(multi.lastReference(), blend[size_t(best)].viseme) << "blend " << b;
    EXPECT_EQ(model->visemes()[size_t(multi.lastReference())], model->visemes()[size_t(expected[b])])
        << "blend " << b;
  }
  const int f = vis("f");
  EXPECT_EQ(expectError([&] { multi.consistencyError(f, f); }),
            std::to_string(f) + " -> " + std::to_string(f) +
                ": consistencyError takes two different visemes of the model.");
}

// consistencyError() sums |C_kr(q) + C_rk(q + C_kr(q))| over the flows'
// moving boxes. Here the same sum over the whole frame, computed on its own
// (bilinear lookup, border replicated): outside the boxes the true flows hold
// only sub-pixel noise that rounds to no motion, which adds 0.9 to 1.2 px in
// all over these frames, against sums of 490 to 21600 px (a wrong sign or a
// missing lookup would be off by hundreds).
TEST(MultiMorph, ConsistencyErrorIsTheForwardBackwardSum) {
  const auto model = truth().model();
  MultiMorpher multi(model);
  for (const auto& [k, r] : {std::make_pair(vis("aa"), vis("f")), std::make_pair(vis("f"), vis("aa")),
                             std::make_pair(vis("u"), vis("i"))}) {
    cv::Mat kr, rk;
    model->flow(k, r, kr);
    model->flow(r, k, rk);
    double sum = 0;
    for (int y = 0; y < kr.rows; ++y)
      for (int x = 0; x < kr.cols; ++x) {
        const cv::Vec2f f = kr.at<cv::Vec2f>(y, x);
        const float X = float(x) + f[0], Y = float(y) + f[1];
        const float fx0 = std::floor(X), fy0 = std::floor(Y);
        const int x0 = std::clamp(int(fx0), 0, kr.cols - 1), x1 = std::clamp(int(fx0) + 1, 0, kr.cols - 1);
        const int y0 = std::clamp(int(fy0), 0, kr.rows - 1), y1 = std::clamp(int(fy0) + 1, 0, kr.rows - 1);
        const float ax = X - fx0, ay = Y - fy0;
        const cv::Vec2f back =
            (rk.at<cv::Vec2f>(y0, x0) * (1 - ax) + rk.at<cv::Vec2f>(y0, x1) * ax) * (1 - ay) +
            (rk.at<cv::Vec2f>(y1, x0) * (1 - ax) + rk.at<cv::Vec2f>(y1, x1) * ax) * ay;
        sum += std::hypot(double(f[0]) + back[0], double(f[1]) + back[1]);
      }
    EXPECT_NEAR(multi.consistencyError(k, r), sum, 2.0) << k << " -> " << r;
    EXPECT_GT(sum, 0.0);
  }
}

TEST(MultiMorph, WeightsQuantizeToExactlyOne) {
  EXPECT_EQ(quantizeWeights({0.5, 0.25, 0.25}), (std::vector<int>{16384, 8192, 8192}));
  // Entry 0 takes what rounding leaves: 1/3 is 10922.67, rounded 10923.
  EXPECT_EQ(quantizeWeights({1.0 / 3, 1.0 / 3, 1.0 / 3}), (std::vector<int>{10922, 10923, 10923}));
  // As the 2-way morph: the second entry rounds, the first is the rest.
  EXPECT_EQ(quantizeWeights({0.3, 0.7}),
            (std::vector<int>{32768 - arith::quantizeAlpha(0.7), arith::quantizeAlpha(0.7)}));
  // A first entry below what the others' rounding takes: the largest gives it up.
  EXPECT_EQ(quantizeWeights({0.00001, 0.33333, 0.33333, 0.33333}),
            (std::vector<int>{0, 10922, 10923, 10923}));
}

TEST(MultiMorph, BadBlendsAreRefusedNamingTheEntry) {
  const auto model = truth().model();
  MultiMorpher multi(model);
  cv::Mat out;
  EXPECT_EQ(expectError([&] { multi.render({}, out); }), "0 given: A multi-way morph blends 1 to 4 visemes.");
  EXPECT_EQ(expectError([&] {
              multi.render({{0, 0.2}, {1, 0.2}, {2, 0.2}, {3, 0.2}, {4, 0.2}}, out);
            }),
            "5 given: A multi-way morph blends 1 to 4 visemes.");
  EXPECT_EQ(
      expectError([&] {
        multi.render({{0, 0.5}, {16, 0.5}}, out);
      }),
      "blend entry 1 (viseme 16, weight 0.500000): Viseme index out of range; the model has 16 visemes.");
  EXPECT_EQ(expectError([&] {
              multi.render({{0, 1.5}, {1, -0.5}}, out);
            }),
            "blend entry 1 (viseme 1, weight -0.500000): Blend weights must be finite and not negative.");
  EXPECT_EQ(expectError([&] {
              multi.render({{0, std::nan("")}, {1, 0.5}}, out);
            }),
            "blend entry 0 (viseme 0, weight nan): Blend weights must be finite and not negative.");
  EXPECT_EQ(expectError([&] {
              multi.render({{0, 0.5}, {1, 0.4}}, out);
            }),
            "sum = 0.900000: Blend weights must sum to 1.");
}

TEST(MultiMorph, LowLevelInputsAreChecked) {
  const auto model = truth().model();
  const cv::Mat& i0 = model->image(0);
  cv::Mat out, flow = cv::Mat::zeros(i0.size(), CV_32FC2), small = cv::Mat::zeros(10, 10, CV_32FC2);
  EXPECT_EQ(expectError([&] {
              multiMorph({i0, i0}, {16384, 16383}, 0, {flow, flow}, {flow, flow}, {}, out);
            }),
            "The quantized weights must sum to 32768 (use quantizeWeights()).");
  EXPECT_EQ(expectError([&] {
              multiMorph({i0, i0}, {16384, 16384}, 0, {flow, small}, {flow, flow}, {}, out);
            }),
            "flow of image 1 (10x10 CV_32FC2): The flows of a multi-way morph must be CV_32FC2 at the "
            "images' size.");
  cv::Mat bad = flow.clone();
  bad.at<cv::Vec2f>(5, 7) = cv::Vec2f(std::nanf(""), 0);
  EXPECT_EQ(
      expectError([&] {
        multiMorph({i0, i0}, {16384, 16384}, 0, {flow, bad}, {flow, flow}, {}, out);
      }),
      "flow 1 -> reference at (7, 5): The flow holds a non-finite value; rebuild the model or fix the flow.");
  // Own flows: n * n of them ([k * n + m] = C_km; the diagonal unread).
  EXPECT_EQ(
      expectError([&] {
        multiMorphOwnFlows({i0, i0}, {16384, 16384}, {flow, flow}, {}, out);
      }),
      "2 images, 2 weights, 2 flows: The multi-way morph with own flows needs one weight per image and n * "
      "n flows.");
  EXPECT_EQ(
      expectError([&] {
        multiMorphOwnFlows({i0, i0}, {16384, 16384}, {cv::Mat(), flow, small, cv::Mat()}, {}, out);
      }),
      "flow 1 -> 0 (10x10 CV_32FC2): The flows of a multi-way morph must be CV_32FC2 at the images' size.");
  EXPECT_EQ(expectError([&] {
              multiMorphOwnFlows({i0, i0}, {16384, 16384}, {cv::Mat(), bad, flow, cv::Mat()}, {}, out);
            }),
            "flow 0 -> 1 at (7, 5): The flow holds a non-finite value; rebuild the model or fix the flow.");
  EXPECT_EQ(expectError([&] {
              multiMorphOwnFlows({i0, i0}, {32768, 0}, {cv::Mat(), flow, flow, cv::Mat()}, {}, out);
            }),
            "image 1: Each blended image needs a weight above zero; leave out the others.");
}

// The weight floor (docs/morph.md, "The weight floor"): under it an entry is
// left out, up to twice it tapered linearly, the rest renormalised; blends of
// one or two visemes untouched.
TEST(MultiMorph, WeightFloorDropsLightEntriesAndTapersTheNextOnes) {
  const std::vector<VisemeWeight> blend{{3, 0.6}, {5, 0.3}, {7, 0.04}, {9, 0.06}};
  const std::vector<VisemeWeight> f = floorWeights(blend, 0.05);
  ASSERT_EQ(f.size(), 3u);
  const double sum = 0.6 + 0.3 + 0.06 * 0.2;  // 9 keeps (0.06 - 0.05) / 0.05 of its weight
  EXPECT_EQ(f[0].viseme, 3);
  EXPECT_EQ(f[1].viseme, 5);
  EXPECT_EQ(f[2].viseme, 9);
  EXPECT_DOUBLE_EQ(f[0].weight, 0.6 / sum);
  EXPECT_DOUBLE_EQ(f[1].weight, 0.3 / sum);
  EXPECT_DOUBLE_EQ(f[2].weight, 0.06 * 0.2 / sum);
  // Continuous: just above the floor an entry weighs next to nothing; from
  // twice the floor it keeps its share.
  const auto near = floorWeights({{3, 0.6}, {5, 0.3499}, {7, 0.0501}}, 0.05);
  ASSERT_EQ(near.size(), 3u);
  EXPECT_NEAR(near[2].weight, 0.0501 * 0.002 / (0.9499 + 0.0501 * 0.002), 1e-15);
  const auto twice = floorWeights({{3, 0.6}, {5, 0.3}, {7, 0.1}}, 0.05);
  ASSERT_EQ(twice.size(), 3u);
  EXPECT_DOUBLE_EQ(twice[2].weight, 0.1);
  // Repeats are merged first (3: 0.52), then floored (7 and 8 leave).
  const auto merged = floorWeights({{3, 0.5}, {5, 0.46}, {3, 0.02}, {7, 0.01}, {8, 0.01}}, 0.05);
  ASSERT_EQ(merged.size(), 2u);
  EXPECT_EQ(merged[0].viseme, 3);
  EXPECT_DOUBLE_EQ(merged[0].weight, 0.52 / 0.98);
  EXPECT_DOUBLE_EQ(merged[1].weight, 0.46 / 0.98);
  // Two visemes, or a floor of 0: as given.
  const auto two = floorWeights({{3, 0.97}, {5, 0.03}}, 0.05);
  ASSERT_EQ(two.size(), 2u);
  EXPECT_EQ(two[1].weight, 0.03);
  const auto none = floorWeights(blend, 0.0);
  ASSERT_EQ(none.size(), 4u);
  EXPECT_EQ(none[2].weight, 0.04);
}

TEST(MultiMorph, WeightFloorOutOfRangeIsRefused) {
  const std::vector<VisemeWeight> blend{{0, 0.5}, {1, 0.3}, {2, 0.2}};
  EXPECT_EQ(expectError([&] { floorWeights(blend, 0.2); }),
            "weight floor 0.200000: The multi-way morph's weight floor must be in [0, 0.125000].");
  EXPECT_EQ(expectError([&] { floorWeights(blend, -0.01); }),
            "weight floor -0.010000: The multi-way morph's weight floor must be in [0, 0.125000].");
  EXPECT_EQ(expectError([&] { floorWeights(blend, std::nan("")); }),
            "weight floor nan: The multi-way morph's weight floor must be in [0, 0.125000].");
  EXPECT_EQ(expectError([&] {
              floorWeights({{0, 0.5}, {1, -0.5}, {2, 1.0}}, 0.05);
            }),
            "blend entry 1 (viseme 1, weight -0.500000): Blend weights must be finite and not negative.");
  MultiMorphOptions o;
  o.weightFloor = 0.5;
  EXPECT_EQ(expectError([&] { MultiMorpher m(truth().model(), o); }),
            "weight floor 0.500000: The multi-way morph's weight floor must be in [0, 0.125000].");
}

// MultiMorpher with its default floor renders floorWeights()'s blend with
// every entry: a blend left with two visemes is the 2-way morph's bytes, one
// left with one is its image; BlendRenderer (vismorph's path) gives the same
// bytes, and a 2-way blend with a light entry is still the 2-way morph.
TEST(MultiMorph, WeightFloorRendersTheFlooredBlend) {
  const auto model = truth().model();
  MultiMorpher floored(model), every(model, withFlows(WarpFlows::kOwn));
  Morpher pair(model);
  BlendRenderer blender(model, &pair);
  ASSERT_EQ(MultiMorphOptions().weightFloor, kDefaultWeightFloor);
  const int aa = vis("aa"), oo = vis("oo"), f = vis("f"), i = vis("i"), p = vis("p");
  constexpr double F = kDefaultWeightFloor;
  const std::vector<std::vector<VisemeWeight>> blends{
      {{aa, 0.5}, {oo, 0.3}, {f, 0.2 - 0.5 * F}, {i, 0.5 * F}},      // i leaves
      {{aa, 0.6}, {oo, 0.4 - 2.7 * F}, {f, 1.5 * F}, {i, 1.2 * F}},  // f and i tapered
      {{aa, 0.4}, {oo, 0.35}, {f, 0.25}},                            // untouched
      {{aa, 0.9}, {oo, 0.1 - 1.5 * F}, {f, 0.8 * F}, {i, 0.7 * F}},  // two left: the 2-way morph
      {{p, 1 - 0.9 * F}, {aa, 0.5 * F}, {oo, 0.4 * F}},              // one left: p's image
  };
  cv::Mat a, b, c, d;
  for (size_t k = 0; k < blends.size(); ++k) {
    floored.render(blends[k], a);
    every.render(floorWeights(blends[k], kDefaultWeightFloor), b);
    blender.render(blends[k], c);
    EXPECT_TRUE(sameBytes(a, b)) << "blend " << k;
    EXPECT_TRUE(sameBytes(a, c)) << "blend " << k;
  }
  const auto two = floorWeights(blends[3], kDefaultWeightFloor);
  ASSERT_EQ(two.size(), 2u);
  floored.render(blends[3], a);
  pair.render(aa, oo, two[1].weight, d);
  EXPECT_TRUE(sameBytes(a, d));
  floored.render(blends[4], a);
  EXPECT_TRUE(sameBytes(a, model->image(p)));
  // Untouched: the third blend is the unfloored render.
  floored.render(blends[2], a);
  every.render(blends[2], b);
  EXPECT_TRUE(sameBytes(a, b));
  // The floor changes the others.
  floored.render(blends[0], a);
  every.render(blends[0], b);
  EXPECT_FALSE(sameBytes(a, b));
  // Two visemes, one light: the 2-way morph of the blend as given.
  blender.render({{aa, 1 - 0.5 * F}, {oo, 0.5 * F}}, c);
  pair.render(aa, oo, 0.5 * F, d);
  EXPECT_TRUE(sameBytes(c, d));
  // A bad viseme is named by its entry in the caller's list, though the
  // floor would leave entry 0 out.
  EXPECT_EQ(
      expectError([&] {
        blender.render({{aa, 0.005}, {oo, 0.5}, {99, 0.495}}, c);
      }),
      "blend entry 2 (viseme 99, weight 0.495000): Viseme index out of range; the model has 16 visemes.");
}

// One blend of three visemes against the subject's render of the same
// articulation: the multi-way morph is far nearer than the dissolve.
TEST(MultiMorph, ThreeVisemesBeatTheDissolveOnTheTruth) {
  const auto model = truth().model();
  MultiMorpher multi(model);
  const std::vector<VisemeWeight> blend{{vis("aa"), 0.45}, {vis("oo"), 0.35}, {vis("f"), 0.2}};
  cv::Mat real, morphed, dissolved;
  trueBlend(*model, truth(), blend, real);
  multi.render(blend, morphed);
  blendDissolve(*model, blend, dissolved);
  const cv::Rect mouth = truth().mouthBox();
  const double m = psnr(morphed, real, mouth), d = psnr(dissolved, real, mouth);
  EXPECT_GT(m, d + 4.0) << "multi-way " << m << " dB, dissolve " << d << " dB";
}

TEST(MultiMorph, RandomBlendsAreDeterministicAndConvex) {
  const auto model = truth().model();
  const auto a = randomBlends(*model, 4, 50, 7), b = randomBlends(*model, 4, 50, 7);
  ASSERT_EQ(a.size(), 50u);
  for (size_t k = 0; k < a.size(); ++k) {
    ASSERT_EQ(a[k].size(), 4u);
    double sum = 0;
    for (size_t e = 0; e < 4; ++e) {
      EXPECT_EQ(a[k][e].viseme, b[k][e].viseme);
      EXPECT_EQ(a[k][e].weight, b[k][e].weight);
      EXPECT_GT(a[k][e].weight, 0.0);
      for (size_t f = 0; f < e; ++f) EXPECT_NE(a[k][e].viseme, a[k][f].viseme);
      sum += a[k][e].weight;
    }
    EXPECT_NEAR(sum, 1.0, 1e-12);
  }
}

}  // namespace
}  // namespace miketalk::morph
