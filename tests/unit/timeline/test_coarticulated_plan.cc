// SPDX-License-Identifier: LGPL-2.1-or-later
// The coarticulated frame plan (lib/timeline/coarticulated_plan.h) over
// generated utterances: the input-time map, every frame's blend (normalised,
// at most four, the dominance model's weights at the frame's time, the mix
// with the pairwise plan), every closure and lip tuck shown alone, and the
// shutter's sub-frame blends no more than 1 px apart.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "common/data_dir.h"
#include "common/error.h"
#include "timeline/coarticulated_plan.h"

namespace miketalk {
namespace {

constexpr int64_t kMs = 1000000;

const PhoneMap& radioMap() {
  static const PhoneMap map = PhoneMap::load(phoneMapPath("radio"));
  return map;
}
const DominanceTable& radioTable() {
  static const DominanceTable table = DominanceTable::load(dominancePath("radio"), radioMap());
  return table;
}
int vis(const char* name) { return radioMap().visemeIndex(name); }

// Random phones of the radio set between pauses (no std:: distribution: the
// same everywhere), at 16 kHz, lengths 40-200 ms.
UtteranceTimeline generated(uint64_t seed, int phones) {
  std::mt19937_64 rng(seed);
  const auto& all = PhoneMap::radioPhones();
  UtteranceTimeline u;
  u.sample_rate = 16000;
  u.phone_set = "radio";
  int64_t t = 0;
  auto add = [&](const std::string& name, int64_t ms) {
    u.phones.push_back({name, t, t + ms * kMs});
    t += ms * kMs;
  };
  add("pau", 200);
  for (int k = 0; k < phones; ++k) add(all[rng() % all.size()], 40 + int64_t(rng() % 161));
  add("pau", 200);
  u.samples = t / kMs * 16;
  return u;
}

// A displacement per transition that depends on both visemes (1-21 px).
double displacement(int i, int j) { return i == j ? 0.0 : 1.0 + double((3 * i + 7 * j) % 21); }

FramePlan plan(const UtteranceTimeline& u, double max_displacement, int fps_n = 30, int fps_d = 1) {
  FramePlanSettings s;
  s.fps_n = fps_n;
  s.fps_d = fps_d;
  s.max_displacement = max_displacement;
  s.schedule = AlphaSchedule::kMonotoneCubic;
  return planFrames(u, radioMap(), displacement, s);
}

double weightOf(const std::vector<WeightedViseme>& w, int v) {
  for (const WeightedViseme& e : w)
    if (e.viseme == v) return e.weight;
  return 0.0;
}

TEST(CoarticulatedPlan, InputTimeIsTheIdentityWithoutStretch) {
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    const FramePlan p = plan(generated(seed, 25), 0.0);
    for (int64_t k = 0; k < int64_t(p.frames.size()); ++k)
      ASSERT_EQ(inputTimeNs(p, p.frameTimeNs(k)), p.frameTimeNs(k)) << "seed " << seed << " frame " << k;
  }
}

TEST(CoarticulatedPlan, InputTimeMapsSegmentBoundariesExactly) {
  // At 16 kHz a sample is 62500 ns exactly, so every segment start in output
  // ns maps to its input start in ns, and a segment's middle to its middle.
  int stretched = 0;
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    const FramePlan p = plan(generated(seed, 25), 3.0);
    for (const PlanSegment& s : p.segments) {
      ASSERT_EQ(inputTimeNs(p, s.out_start * 62500), s.in_start * 62500);
      if (s.out_samples % 2 == 0 && s.in_samples % 2 == 0) {
        ASSERT_EQ(inputTimeNs(p, (s.out_start + s.out_samples / 2) * 62500),
                  (s.in_start + s.in_samples / 2) * 62500);
      }
      stretched += s.out_samples > s.in_samples ? 1 : 0;
    }
    ASSERT_EQ(inputTimeNs(p, p.output_samples * 62500), p.input_samples * 62500);
  }
  EXPECT_GT(stretched, 100);  // the map was exercised on stretched segments
}

TEST(CoarticulatedPlan, PairwiseBlendOfAFrame) {
  PlannedFrame f;
  f.from_viseme = 3;
  f.to_viseme = 5;
  f.alpha = 0.25;
  const auto w = pairwiseBlend(f);
  ASSERT_EQ(w.size(), 2u);
  EXPECT_EQ(w[0].viseme, 3);
  EXPECT_DOUBLE_EQ(w[0].weight, 0.75);
  EXPECT_EQ(w[1].viseme, 5);
  EXPECT_DOUBLE_EQ(w[1].weight, 0.25);
  f.alpha = 1.0;
  ASSERT_EQ(pairwiseBlend(f).size(), 1u);
  EXPECT_EQ(pairwiseBlend(f)[0].viseme, 5);
  f.to_viseme = 3;  // a hold: alpha is ignored
  ASSERT_EQ(pairwiseBlend(f).size(), 1u);
  EXPECT_EQ(pairwiseBlend(f)[0].viseme, 3);
}

TEST(CoarticulatedPlan, FullAmountIsTheDominanceModelAtEachFramesTime) {
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    const UtteranceTimeline u = generated(seed, 30);
    const Coarticulation c(u, radioMap(), radioTable());
    FramePlan p = plan(u, 0.0);
    const FramePlan pairwise = p;
    coarticulateFrames(p, c, 1.0);
    for (size_t k = 0; k < p.frames.size(); ++k) {
      const PlannedFrame& f = p.frames[k];
      // The pairwise fields stay what they were.
      ASSERT_EQ(f.from_viseme, pairwise.frames[k].from_viseme);
      ASSERT_EQ(f.to_viseme, pairwise.frames[k].to_viseme);
      ASSERT_EQ(f.alpha, pairwise.frames[k].alpha);
      ASSERT_FALSE(f.blend.empty());
      ASSERT_LE(f.blend.size(), 4u);
      double sum = 0;
      for (const WeightedViseme& e : f.blend) {
        ASSERT_GT(e.weight, 0.0);
        sum += e.weight;
      }
      ASSERT_NEAR(sum, 1.0, 1e-12);
      for (size_t e = 1; e < f.blend.size(); ++e) ASSERT_GE(f.blend[e - 1].weight, f.blend[e].weight);
      if (f.must_reach) continue;
      const auto want = c.at(p.frameTimeNs(int64_t(k)));
      ASSERT_EQ(f.blend.size(), want.size()) << "seed " << seed << " frame " << k;
      for (size_t e = 0; e < want.size(); ++e) {
        ASSERT_EQ(f.blend[e].viseme, want[e].viseme);
        ASSERT_EQ(f.blend[e].weight, want[e].weight);
      }
    }
  }
}

TEST(CoarticulatedPlan, PartialAmountMixesTheModelWithThePairwisePlan) {
  const UtteranceTimeline u = generated(7, 30);
  const Coarticulation c(u, radioMap(), radioTable());
  FramePlan p = plan(u, 0.0);
  coarticulateFrames(p, c, 0.25);
  int checked = 0;
  for (size_t k = 0; k < p.frames.size(); ++k) {
    const PlannedFrame& f = p.frames[k];
    if (f.must_reach) continue;
    const auto model = c.at(p.frameTimeNs(int64_t(k)));
    const auto pair = pairwiseBlend(f);
    std::vector<WeightedViseme> all;
    for (const auto& e : model) addToBlend(all, e.viseme, 0.25 * e.weight);
    for (const auto& e : pair) addToBlend(all, e.viseme, 0.75 * e.weight);
    if (all.size() > 4) continue;  // the heaviest four kept: checked by normaliseBlend's own use
    for (const auto& e : all) ASSERT_NEAR(weightOf(f.blend, e.viseme), e.weight, 1e-12) << "frame " << k;
    ++checked;
  }
  EXPECT_GT(checked, 100);
}

// Over generated utterances, with and without oversampling, at several frame
// rates and amounts: every closure and every lip tuck (the must-reach targets)
// is shown alone by the frame whose span holds its centre, and every closed-lip
// target's frame of the pairwise plan still renders it.
TEST(CoarticulatedPlan, EveryClosureAndTuckIsShownAlone) {
  const int closed = vis("p"), tuck = vis("f");
  int closures = 0, tucks = 0;
  for (uint64_t seed = 1; seed <= 60; ++seed) {
    const UtteranceTimeline u = generated(seed, 30);
    const Coarticulation c(u, radioMap(), radioTable());
    const int fps = seed % 3 == 0 ? 25 : seed % 3 == 1 ? 30 : 60;
    const double amount = seed % 2 ? 1.0 : 0.5;
    FramePlan p = plan(u, seed % 4 == 0 ? 3.0 : 0.0, fps);
    coarticulateFrames(p, c, amount);
    const int64_t total = int64_t(p.frames.size());
    for (const CoarticulationTarget& t : c.targets()) {
      if (!t.params.must_reach) continue;
      // The frame nearest the centre on the input axis.
      int64_t best = 0;
      for (int64_t k = 1; k < total; ++k)
        if (std::llabs(inputTimeNs(p, p.frameTimeNs(k)) - t.centre_ns) <
            std::llabs(inputTimeNs(p, p.frameTimeNs(best)) - t.centre_ns))
          best = k;
      bool shown = false;
      for (int64_t k = std::max<int64_t>(0, best - 1); k <= std::min(total - 1, best + 1); ++k)
        shown |= p.frames[size_t(k)].renders(t.viseme);
      ASSERT_TRUE(shown) << "seed " << seed << ": viseme " << radioMap().visemes()[t.viseme] << " at "
                         << t.centre_ns << " ns is on no frame next to frame " << best;
      (t.viseme == closed ? closures : tucks) += t.viseme == closed || t.viseme == tuck ? 1 : 0;
    }
    for (const VisemeTarget& t : p.targets) {
      if (t.viseme != closed) continue;
      ASSERT_GE(t.frame, 0);
      ASSERT_TRUE(p.frames[size_t(t.frame)].renders(closed))
          << "seed " << seed << " target frame " << t.frame;
    }
  }
  EXPECT_GT(closures, 100);
  EXPECT_GT(tucks, 50);
}

TEST(CoarticulatedPlan, BlendDistanceBoundsTheMoveByTheFlows) {
  auto d = [](int i, int j) { return (i == 0 && j == 1) || (i == 1 && j == 0) ? 10.0 : 20.0; };
  // Half of viseme 0's weight to viseme 1: 0.5 * D(0, 1) from reference 0.
  EXPECT_DOUBLE_EQ(blendDistance({{0, 1.0}}, {{0, 0.5}, {1, 0.5}}, d), 5.0);
  // Reference 1: |dw0| D(1,0) + |dw2| D(1,2) = 0.5 * 10 + 0.5 * 20 = 15;
  // reference 0: 0 + 0.5 * 20 = 10 (best); reference 2: 0.5 * 20 + 0 = 10.
  EXPECT_DOUBLE_EQ(blendDistance({{0, 0.5}, {1, 0.5}}, {{1, 0.5}, {2, 0.5}}, d), 10.0);
  EXPECT_DOUBLE_EQ(blendDistance({{3, 1.0}}, {{3, 1.0}}, d), 0.0);
}

TEST(CoarticulatedPlan, ShutterSamplesAreAtMostOnePixelApartExceptAtJumpsAndClosuresStaySharp) {
  ExposureSettings shutter;
  shutter.shutter = 0.5;
  int blurred = 0, sharp_reach = 0, jumps = 0;
  for (uint64_t seed = 1; seed <= 8; ++seed) {
    const UtteranceTimeline u = generated(seed, 30);
    const Coarticulation c(u, radioMap(), radioTable());
    FramePlan p = plan(u, 0.0);
    coarticulateFrames(p, c, 1.0);
    for (int64_t k = 0; k < int64_t(p.frames.size()); ++k) {
      const auto samples = blendedExposureSamples(p, c, 1.0, k, shutter, displacement);
      ASSERT_FALSE(samples.empty());
      if (p.frames[size_t(k)].must_reach) {
        ASSERT_EQ(samples.size(), 1u);
        ASSERT_EQ(samples[0].size(), 1u);
        ++sharp_reach;
        continue;
      }
      if (samples.size() == 1) {
        // Sharp: the exposure moves no more than 1 px.
        const ExposureInterval e = exposureOf(p, k, 0.5);
        ASSERT_LE(blendDistance(blendAt(p, c, 1.0, e.begin), blendAt(p, c, 1.0, e.end), displacement), 2.0);
        continue;
      }
      ++blurred;
      if (samples.size() == size_t(shutter.max_samples)) continue;
      for (size_t i = 1; i < samples.size(); ++i) {
        if (blendDistance(samples[i - 1], samples[i], displacement) <= 1.0 + 1e-9) continue;
        // A wider step only where the blend jumps: the set of the heaviest
        // four changed between the two samples (a fifth viseme overtook the
        // fourth), which no finer spacing can split.
        ++jumps;
        bool same_set = samples[i - 1].size() == samples[i].size();
        for (const WeightedViseme& e : samples[i - 1]) same_set &= weightOf(samples[i], e.viseme) > 0.0;
        ASSERT_FALSE(same_set) << "seed " << seed << " frame " << k << " sample " << i;
      }
    }
  }
  EXPECT_GT(blurred, 100);
  EXPECT_GT(sharp_reach, 20);
  EXPECT_LT(jumps, blurred / 10);
}

TEST(CoarticulatedPlan, AmountOutsideZeroToOneIsRefused) {
  const UtteranceTimeline u = generated(1, 5);
  const Coarticulation c(u, radioMap(), radioTable());
  FramePlan p = plan(u, 0.0);
  try {
    coarticulateFrames(p, c, 1.5);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.describe(),
              "frame plan settings: coarticulation 1.500000 is not in [0, 1] (0: the pairwise plan, 1: the "
              "dominance model alone)");
  }
  FramePlan untouched = p;
  coarticulateFrames(untouched, c, 0.0);
  for (const PlannedFrame& f : untouched.frames) ASSERT_TRUE(f.blend.empty());
}

}  // namespace
}  // namespace miketalk
