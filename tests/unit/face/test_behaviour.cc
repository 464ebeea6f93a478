// SPDX-License-Identifier: LGPL-2.1-or-later
// The behaviour planner's exact properties: blink intervals and shape, the
// pose's bounds, determinism and continuity (lib/face/behaviour.h).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "face/behaviour.h"

namespace miketalk::face {
namespace {

constexpr int64_t kMs = 1000000;
constexpr int64_t kS = 1000000000;

TEST(Pulse, ShapeAtItsBoundaries) {
  const Pulse p{1000, 100, 50, 200, 0.8};
  EXPECT_EQ(p.at(999), 0.0);
  EXPECT_EQ(p.at(1000), 0.0);
  EXPECT_DOUBLE_EQ(p.at(1050), 0.4);
  EXPECT_EQ(p.at(1100), 0.8);
  EXPECT_EQ(p.at(1149), 0.8);
  EXPECT_EQ(p.at(1150), 0.8);
  EXPECT_DOUBLE_EQ(p.at(1250), 0.4);
  EXPECT_EQ(p.at(1350), 0.0);
  EXPECT_EQ(p.endNs(), 1350);
}

TEST(Blinks, ShapeClosesIn100msHolds40msOpensIn150ms) {
  const Pulse b = BlinkPlanner::blinkAt(10 * kS);
  EXPECT_EQ(b.at(10 * kS), 0.0);
  EXPECT_GT(b.at(10 * kS + 1), 0.0);
  EXPECT_LT(b.at(10 * kS + 100 * kMs - 1), 1.0);
  EXPECT_EQ(b.at(10 * kS + 100 * kMs), 1.0);
  EXPECT_EQ(b.at(10 * kS + 140 * kMs - 1), 1.0);
  EXPECT_LT(b.at(10 * kS + 140 * kMs + 1), 1.0);
  EXPECT_GT(b.at(10 * kS + 290 * kMs - 1), 0.0);
  EXPECT_EQ(b.at(10 * kS + 290 * kMs), 0.0);
  EXPECT_EQ(BlinkPlanner::kDurationNs, 290 * kMs);
}

std::vector<int64_t> blinkStarts(BlinkPlanner& planner, int64_t until, int64_t step) {
  std::vector<int64_t> starts;
  uint64_t seen = 0;
  for (int64_t t = 0; t <= until; t += step) {
    planner.advanceTo(t);
    while (seen < planner.count()) {
      starts.push_back(planner.starts()[planner.starts().size() - (planner.count() - seen)]);
      ++seen;
    }
  }
  return starts;
}

double meanInterval(const std::vector<int64_t>& starts) {
  return static_cast<double>(starts.back() - starts.front()) / static_cast<double>(starts.size() - 1) / kS;
}

TEST(Blinks, AtRestNeverCloserThanMinimumAndMeanNearRestRate) {
  for (uint64_t seed : {1u, 2u, 3u}) {
    BlinkPlanner planner(seed, 0);
    const std::vector<int64_t> starts = blinkStarts(planner, 1800 * kS, 40 * kMs);
    ASSERT_GT(starts.size(), 100u);
    for (size_t i = 1; i < starts.size(); ++i)
      EXPECT_GE(starts[i] - starts[i - 1], BlinkPlanner::kMinIntervalNs);
    EXPECT_NEAR(meanInterval(starts), BlinkPlanner::kRestMeanS, 0.25) << "seed " << seed;
  }
}

TEST(Blinks, WhileSpeakingTheMeanIsTheSpeakingRate) {
  BlinkPlanner planner(7, 0);
  planner.addSpeech(0, 3600 * kS);
  const std::vector<int64_t> starts = blinkStarts(planner, 1800 * kS, 40 * kMs);
  for (size_t i = 1; i < starts.size(); ++i)
    EXPECT_GE(starts[i] - starts[i - 1], BlinkPlanner::kMinIntervalNs);
  EXPECT_NEAR(meanInterval(starts), BlinkPlanner::kSpeakingMeanS, 0.15);
}

TEST(Blinks, SentenceEndsTakeMostBlinksThatMayComeThere) {
  BlinkPlanner planner(11, 0);
  std::vector<int64_t> ends;
  for (int64_t t = 3 * kS; t < 1200 * kS; t += 3 * kS + 170 * kMs) {
    ends.push_back(t);
    planner.addCue(t, CueKind::kSentenceEnd);
  }
  const std::vector<int64_t> starts = blinkStarts(planner, 1200 * kS, 20 * kMs);
  for (size_t i = 1; i < starts.size(); ++i)
    EXPECT_GE(starts[i] - starts[i - 1], BlinkPlanner::kMinIntervalNs);
  // A sentence end may take the blink when it comes at least the minimum
  // interval after the blink before it; then a blink starts exactly
  // kCueDelayNs after it with probability kSentenceEndTakes.
  size_t eligible = 0, taken = 0;
  for (int64_t e : ends) {
    const int64_t b = e + BlinkPlanner::kCueDelayNs;
    int64_t before = -BlinkPlanner::kMinIntervalNs;
    bool at = false;
    for (int64_t s : starts) {
      if (s < b) before = s;
      if (s == b) at = true;
    }
    if (b - before < BlinkPlanner::kMinIntervalNs) {
      EXPECT_FALSE(at);
      continue;
    }
    ++eligible;
    taken += at ? 1 : 0;
  }
  ASSERT_GT(eligible, 100u);
  EXPECT_NEAR(static_cast<double>(taken) / static_cast<double>(eligible), BlinkPlanner::kSentenceEndTakes,
              0.07);
}

TEST(Blinks, ABlinkDueJustBeforeAPauseWaitsForIt) {
  // Speech with a pause every 2.5 s: many blinks come kCueDelayNs after a
  // pause (measured: 180 of 428 with seed 3), where without pauses none do.
  for (bool pauses : {true, false}) {
    BlinkPlanner planner(3, 0);
    planner.addSpeech(0, 1000 * kS);
    std::vector<int64_t> cues;
    for (int64_t t = 2 * kS; t < 1000 * kS; t += 2500 * kMs) {
      cues.push_back(t);
      if (pauses) planner.addCue(t, CueKind::kPause);
    }
    const std::vector<int64_t> starts = blinkStarts(planner, 1000 * kS, 20 * kMs);
    size_t at_cue = 0;
    for (int64_t s : starts) at_cue += (s - 2 * kS - BlinkPlanner::kCueDelayNs) % (2500 * kMs) == 0 ? 1 : 0;
    for (size_t i = 1; i < starts.size(); ++i)
      EXPECT_GE(starts[i] - starts[i - 1], BlinkPlanner::kMinIntervalNs);
    const double share = static_cast<double>(at_cue) / static_cast<double>(starts.size());
    if (pauses)
      EXPECT_GT(share, 0.35);  // a pause takes a blink on a coin of kPauseTakes = 0.5
    else
      EXPECT_LT(share, 0.05);
  }
}

TEST(Blinks, ACueInThePastChangesNothing) {
  BlinkPlanner a(5, 0), b(5, 0);
  a.advanceTo(20 * kS);
  b.advanceTo(20 * kS);
  b.addCue(19 * kS, CueKind::kSentenceEnd);  // known too late
  a.advanceTo(60 * kS);
  b.advanceTo(60 * kS);
  ASSERT_EQ(a.count(), b.count());
  EXPECT_EQ(std::vector<int64_t>(a.starts().begin(), a.starts().end()),
            std::vector<int64_t>(b.starts().begin(), b.starts().end()));
}

BehaviourSettings allOn(uint32_t seed) {
  BehaviourSettings s;
  s.seed = seed;
  s.image_height = 240;
  return s;
}

// Accented words every 700 ms (some closer), pauses, sentence ends.
SpeechCues talk(int64_t start) {
  SpeechCues c;
  c.start_ns = start;
  c.end_ns = start + 6 * kS;
  for (int64_t t = start + 200 * kMs; t < c.end_ns - 400 * kMs; t += 700 * kMs)
    c.accents.push_back({t, t + 300 * kMs, t + 50 * kMs});
  c.accents.push_back({start + 5400 * kMs, start + 5500 * kMs, start + 5400 * kMs});
  c.pauses_ns = {start + 3 * kS};
  c.sentence_end_ns = c.end_ns - 100 * kMs;
  return c;
}

std::vector<FaceState> run(const BehaviourSettings& s, int64_t until, int64_t step) {
  FaceBehaviour face(s, 0);
  std::vector<FaceState> states;
  for (int64_t t = 0; t < until; t += step) {
    if (t % (10 * kS) == 2 * kS) face.addSpeech(talk(t + 100 * kMs));
    states.push_back(face.stateAt(t));
  }
  return states;
}

bool same(const FaceState& a, const FaceState& b) {
  return a.blink == b.blink && a.brow == b.brow && a.gaze == b.gaze && a.head_angle_deg == b.head_angle_deg &&
         a.head_dx_px == b.head_dx_px && a.head_dy_px == b.head_dy_px;
}

TEST(Behaviour, SameSeedSameStatesOtherSeedOtherStates) {
  const int64_t step = 1000000000LL / 30;
  const std::vector<FaceState> a = run(allOn(3), 120 * kS, step);
  const std::vector<FaceState> b = run(allOn(3), 120 * kS, step);
  const std::vector<FaceState> c = run(allOn(4), 120 * kS, step);
  ASSERT_EQ(a.size(), b.size());
  size_t differ = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_TRUE(same(a[i], b[i])) << "frame " << i;
    differ += same(a[i], c[i]) ? 0 : 1;
  }
  EXPECT_GT(differ, a.size() / 2);
}

TEST(Behaviour, AllOffIsAlwaysAtRest) {
  BehaviourSettings s = allOn(9);
  s.blinks = s.brows = s.gaze = false;
  s.head_motion = 0;
  FaceBehaviour face(s, 0);
  EXPECT_TRUE(face.still());
  for (int64_t t = 0; t < 60 * kS; t += 10 * kMs) {
    if (t == 2 * kS) face.addSpeech(talk(t));
    EXPECT_TRUE(face.stateAt(t).atRest()) << t;
  }
}

TEST(Behaviour, ComponentsAreIndependent) {
  BehaviourSettings only_blinks = allOn(21);
  only_blinks.brows = only_blinks.gaze = false;
  only_blinks.head_motion = 0;
  const std::vector<FaceState> all = run(allOn(21), 60 * kS, 10 * kMs);
  const std::vector<FaceState> blinks = run(only_blinks, 60 * kS, 10 * kMs);
  for (size_t i = 0; i < all.size(); ++i) {
    EXPECT_EQ(all[i].blink, blinks[i].blink);
    EXPECT_EQ(blinks[i].brow, 0.0);
    EXPECT_EQ(blinks[i].gaze, 0.0);
    EXPECT_EQ(blinks[i].head_angle_deg, 0.0);
  }
}

TEST(Behaviour, ContinuousAtOneMillisecondWithSpeechArrivingLate) {
  FaceBehaviour face(allOn(5), 0);
  FaceState prev = face.stateAt(0);
  double max_blink = 0, max_brow = 0, max_gaze = 0, max_angle = 0, max_dy = 0;
  for (int64_t t = kMs; t < 120 * kS; t += kMs) {
    // Utterances announced exactly when their first accent is due (a live
    // source), or just after it: nothing may start in the past.
    if (t % (7 * kS) == 1 * kS) face.addSpeech(talk(t - 200 * kMs));
    const FaceState s = face.stateAt(t);
    max_blink = std::max(max_blink, std::abs(s.blink - prev.blink));
    max_brow = std::max(max_brow, std::abs(s.brow - prev.brow));
    max_gaze = std::max(max_gaze, std::abs(s.gaze - prev.gaze));
    max_angle = std::max(max_angle, std::abs(s.head_angle_deg - prev.head_angle_deg));
    max_dy = std::max(max_dy, std::abs(s.head_dy_px - prev.head_dy_px));
    prev = s;
  }
  // The fastest each may move in 1 ms: a raised cosine of height h over d
  // ms moves at most h * pi / 2 / d per ms.
  EXPECT_LE(max_blink, M_PI / 2 / 100 + 1e-9);
  EXPECT_LE(max_brow, BrowPlanner::kMaxPeak * M_PI / 2 / 50 + 1e-9);
  EXPECT_LE(max_gaze, GlancePlanner::kMaxTarget * M_PI / 2 / 60 + 1e-9);
  EXPECT_LE(max_angle, 2 * M_PI * HeadMotion::kMaxSwayHz * HeadMotion::kSwayAngleDeg / 1000 + 1e-9);
  EXPECT_LE(max_dy, HeadMotion::kNodDepth * 240 * M_PI / 2 / 50 + 0.01);
  EXPECT_GT(max_blink, 0.0);
  EXPECT_GT(max_brow, 0.0);
  EXPECT_GT(max_gaze, 0.0);
}

TEST(Behaviour, HeadStaysWithinTwoDegreesAndOnePointFivePercent) {
  for (double amplitude : {1.0, 0.5}) {
    BehaviourSettings s = allOn(13);
    s.head_motion = amplitude;
    FaceBehaviour face(s, 0);
    double angle = 0, dx = 0, dy = 0;
    for (int64_t t = 0; t < 900 * kS; t += 5 * kMs) {
      if (t % (6 * kS) == 0) face.addSpeech(talk(t));
      const FaceState st = face.stateAt(t);
      angle = std::max(angle, std::abs(st.head_angle_deg));
      dx = std::max(dx, std::abs(st.head_dx_px));
      dy = std::max(dy, std::abs(st.head_dy_px));
    }
    EXPECT_LE(angle, 2.0 * amplitude);
    EXPECT_LE(dx, 0.015 * 240 * amplitude);
    EXPECT_LE(dy, 0.015 * 240 * amplitude);
    EXPECT_GT(angle, 0.5 * amplitude);  // it does move
    EXPECT_GT(dy, 0.5 * HeadMotion::kNodDepth * 240 * amplitude);
  }
}

TEST(Behaviour, BrowsRiseOnAccentedWordsAndRestElsewhere) {
  BehaviourSettings s = allOn(1);
  FaceBehaviour face(s, 0);
  face.stateAt(0);
  SpeechCues c;
  c.start_ns = 1 * kS;
  c.end_ns = 8 * kS;
  c.sentence_end_ns = 8 * kS;
  c.accents = {{2 * kS, 2300 * kMs, 2 * kS},  // alone
               {5 * kS, 5200 * kMs, 5 * kS},  // and two close ones: one raise
               {5300 * kMs, 5600 * kMs, 5300 * kMs}};
  face.addSpeech(c);
  EXPECT_EQ(face.brows().raises().size(), 2u);
  for (int64_t t = 0; t < 9 * kS; t += 10 * kMs) {
    const double brow = face.stateAt(t).brow;
    const bool in_word = (t >= 2 * kS && t < 2300 * kMs) || (t >= 5 * kS && t < 5600 * kMs);
    const bool near = (t >= 1850 * kMs && t < 2600 * kMs) || (t >= 4850 * kMs && t < 5900 * kMs);
    if (in_word) {
      EXPECT_GE(brow, BrowPlanner::kMinPeak) << t;
    }
    if (!near) {
      EXPECT_EQ(brow, 0.0) << t;
    }
  }
}

TEST(Behaviour, NodsOnAccentedSyllablesAtLeast600msApart) {
  BehaviourSettings s = allOn(1);
  FaceBehaviour face(s, 0);
  SpeechCues c;
  c.start_ns = 1 * kS;
  c.end_ns = 5 * kS;
  c.accents = {
      {2 * kS, 2200 * kMs, 2 * kS}, {2300 * kMs, 2500 * kMs, 2300 * kMs}, {3 * kS, 3200 * kMs, 3 * kS}};
  face.addSpeech(c);
  ASSERT_EQ(face.head().nods().size(), 2u);
  EXPECT_EQ(face.head().nods()[0].start_ns, 2 * kS - HeadMotion::kNodLeadNs);
  EXPECT_EQ(face.head().nods()[1].start_ns, 3 * kS - HeadMotion::kNodLeadNs);
  EXPECT_DOUBLE_EQ(face.head().nods()[0].peak, HeadMotion::kNodDepth * 240);
}

TEST(Behaviour, LiveSilenceKeepsBlinkingGlancingAndSwaying) {
  FaceBehaviour face(allOn(2), 0);
  int glance_frames = 0;
  double min_angle = 0, max_angle = 0;
  for (int64_t t = 0; t < 120 * kS; t += 1000000000LL / 30) {
    const FaceState s = face.stateAt(t);
    glance_frames += s.gaze != 0 ? 1 : 0;
    min_angle = std::min(min_angle, s.head_angle_deg);
    max_angle = std::max(max_angle, s.head_angle_deg);
  }
  EXPECT_GE(face.blinks().count(), 120 / 5u);
  EXPECT_LE(face.blinks().count(), 120 / 2u);
  EXPECT_GT(glance_frames, 30 * 5);
  EXPECT_GT(max_angle - min_angle, 0.5);
}

}  // namespace
}  // namespace miketalk::face
