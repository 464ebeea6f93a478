// SPDX-License-Identifier: LGPL-2.1-or-later
// The frame plan on small utterances whose frames are worked out by hand
// (1000 Hz audio, so a sample is a millisecond).
#include <gtest/gtest.h>

#include "common/data_dir.h"
#include "plan_test_util.h"

using namespace plan_test;
using miketalk::FramePlan;
using miketalk::planFrames;

namespace {

// sil [0,200) A [200,400) B [400,800) sil [800,1000): targets at 100, 300, 600, 900.
miketalk::UtteranceTimeline fourPhones() {
  return timeline({{"sil", 200}, {"A", 200}, {"B", 400}, {"sil", 200}});
}

struct Expected {
  int from, to;
  double alpha;
  int segment;
};

void expectFrames(const FramePlan& plan, const std::vector<Expected>& expected) {
  ASSERT_EQ(plan.frames.size(), expected.size());
  for (size_t k = 0; k < expected.size(); ++k) {
    EXPECT_EQ(plan.frames[k].from_viseme, expected[k].from) << "frame " << k;
    EXPECT_EQ(plan.frames[k].to_viseme, expected[k].to) << "frame " << k;
    EXPECT_EQ(plan.frames[k].alpha, expected[k].alpha) << "frame " << k;
    EXPECT_EQ(plan.frames[k].segment, expected[k].segment) << "frame " << k;
  }
}

}  // namespace

TEST(FramePlan, SegmentsAreHoldsAndTransitionsBetweenTargetMiddles) {
  const auto plan = planFrames(fourPhones(), toyMap(), nullptr, settings(10, 1, 0.0));
  ASSERT_EQ(plan.segments.size(), 5u);
  const int from[] = {kSil, kSil, kA, kB, kSil}, to[] = {kSil, kA, kB, kSil, kSil};
  const int64_t start[] = {0, 100, 300, 600, 900}, length[] = {100, 200, 300, 300, 100};
  for (size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(plan.segments[i].from_viseme, from[i]) << i;
    EXPECT_EQ(plan.segments[i].to_viseme, to[i]) << i;
    EXPECT_EQ(plan.segments[i].in_start, start[i]) << i;
    EXPECT_EQ(plan.segments[i].in_samples, length[i]) << i;
    EXPECT_EQ(plan.segments[i].out_start, start[i]) << i;
    EXPECT_EQ(plan.segments[i].out_samples, length[i]) << i;
    EXPECT_FALSE(plan.segments[i].oversampled) << i;
  }
  EXPECT_EQ(plan.output_samples, 1000);
  EXPECT_EQ(plan.input_samples, 1000);
}

TEST(FramePlan, TenFramesPerSecondAlphaByEquation10) {
  const auto plan = planFrames(fourPhones(), toyMap(), nullptr, settings(10, 1, 0.0));
  // A frame on a segment boundary starts the next transition (alpha 0), the
  // condition of eq. 10.
  expectFrames(plan, {{kSil, kSil, 0.0, 0},
                      {kSil, kA, 0.0, 1},
                      {kSil, kA, 0.5, 1},
                      {kA, kB, 0.0, 2},
                      {kA, kB, 1.0 / 3, 2},
                      {kA, kB, 2.0 / 3, 2},
                      {kB, kSil, 0.0, 3},
                      {kB, kSil, 1.0 / 3, 3},
                      {kB, kSil, 2.0 / 3, 3},
                      {kSil, kSil, 0.0, 4}});
  EXPECT_EQ(plan.segments[2].first_frame, 3);
  EXPECT_EQ(plan.segments[2].frame_count, 3);
}

TEST(FramePlan, FramesBetweenSamples) {
  // 3 fps: frames start at 0, 333 1/3 and 666 2/3 ms.
  const auto plan = planFrames(fourPhones(), toyMap(), nullptr, settings(3, 1, 0.0));
  expectFrames(plan, {{kSil, kSil, 0.0, 0}, {kA, kB, 1.0 / 9, 2}, {kB, kSil, 2.0 / 9, 3}});
  EXPECT_EQ(plan.frameSample(1), 333);
  EXPECT_EQ(plan.frameSample(2), 666);
  EXPECT_EQ(plan.frameTimeNs(1), 333333333);
  EXPECT_EQ(plan.frameTimeNs(2), 666666666);
  EXPECT_EQ(plan.outputDurationNs(), 1000000000);
}

TEST(FramePlan, FrameCountCoversTheOutputAndNoFrameStartsAtItsEnd) {
  const auto map = toyMap();
  // 1000 samples at 10 fps: exactly 10 frames; one more sample needs an 11th.
  EXPECT_EQ(planFrames(fourPhones(), map, nullptr, settings(10, 1, 0.0)).frames.size(), 10u);
  auto u = timeline({{"sil", 200}, {"A", 200}, {"B", 400}, {"sil", 201}});
  EXPECT_EQ(planFrames(u, map, nullptr, settings(10, 1, 0.0)).frames.size(), 11u);
  // 30000/1001 fps over 1001 ms: frames at k * 1001/30 ms, k = 0..29 (k = 30 is at the end).
  u = timeline({{"sil", 500}, {"A", 501}});
  const auto ntsc = planFrames(u, map, nullptr, settings(30000, 1001, 0.0));
  EXPECT_EQ(ntsc.frames.size(), 30u);
  EXPECT_EQ(ntsc.frameTimeNs(1), 33366666);
  EXPECT_EQ(ntsc.frameTimeNs(30), 1001000000);
  EXPECT_EQ(ntsc.frameTimeNs(30000), 1001000000000);
}

TEST(FramePlan, LongUtteranceTimesStayExact) {
  // Ten hours at 48 kHz and 30000/1001 fps: products far beyond 2^63 of
  // ns * rate are done in 128 bits.
  miketalk::UtteranceTimeline u;
  u.sample_rate = 48000;
  u.samples = int64_t{48000} * 36000;
  u.phones = {{"sil", 0, int64_t{36000} * 1000000000}};
  const auto plan = planFrames(u, toyMap(), nullptr, settings(30000, 1001, 0.0));
  EXPECT_EQ(plan.frames.size(), 1078922u);               // ceil(36000 * 30000 / 1001)
  EXPECT_EQ(plan.frameTimeNs(1078921), 35999997366666);  // floor(1078921 * 1001e9 / 30000)
  EXPECT_EQ(plan.frameSample(1078921), 1727999873);      // floor(1078921 * 48000 * 1001 / 30000)
}

TEST(FramePlan, OversampledTransitionsGetFramesAndAudio) {
  // 10 fps: one frame is 100 samples. With at most 3 px per frame, a 12 px
  // transition needs 12 / 3 = 4 frame steps (400 samples), 6 px needs 200
  // (it has 300) and 3 px needs 100 (it has 300).
  auto disp = [](int from, int to) {
    if ((from == kSil && to == kA) || (from == kA && to == kSil)) return 12.0;
    if (from == kA || to == kA) return 6.0;
    return 3.0;
  };
  const auto plan = planFrames(fourPhones(), toyMap(), disp, settings(10, 1, 3.0));
  const int64_t out_start[] = {0, 100, 500, 800, 1100}, out_len[] = {100, 400, 300, 300, 100};
  for (size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(plan.segments[i].out_start, out_start[i]) << i;
    EXPECT_EQ(plan.segments[i].out_samples, out_len[i]) << i;
    EXPECT_EQ(plan.segments[i].oversampled, i == 1) << i;
    EXPECT_EQ(plan.segments[i].closure_samples, 0) << i;
  }
  EXPECT_EQ(plan.segments[1].max_displacement, 12.0);
  EXPECT_EQ(plan.segments[0].max_displacement, 0.0);  // a hold moves nothing
  EXPECT_EQ(plan.segments[1].frame_count, 4);
  EXPECT_EQ(plan.output_samples, 1200);
  expectFrames(plan, {{kSil, kSil, 0.0, 0},
                      {kSil, kA, 0.0, 1},
                      {kSil, kA, 0.25, 1},
                      {kSil, kA, 0.5, 1},
                      {kSil, kA, 0.75, 1},
                      {kA, kB, 0.0, 2},
                      {kA, kB, 1.0 / 3, 2},
                      {kA, kB, 2.0 / 3, 2},
                      {kB, kSil, 0.0, 3},
                      {kB, kSil, 1.0 / 3, 3},
                      {kB, kSil, 2.0 / 3, 3},
                      {kSil, kSil, 0.0, 4}});
  // Targets move with the stretched audio.
  const int64_t target_out[] = {100, 500, 800, 1100};
  for (size_t j = 0; j < 4; ++j) EXPECT_EQ(plan.targets[j].out_sample, target_out[j]) << j;
}

TEST(FramePlan, DisplacementRoundsUpToWholeSamples) {
  // 30 fps at 1000 Hz: a frame is 33 1/3 samples. 10 px at 3 px per frame
  // needs 10/3 frame steps = 111.11 samples -> 112.
  const auto u = timeline({{"sil", 100}, {"A", 100}, {"sil", 100}});
  const auto plan = planFrames(u, toyMap(), constantDisplacement(10.0), settings(30, 1, 3.0));
  EXPECT_EQ(plan.segments[1].in_samples, 100);
  EXPECT_EQ(plan.segments[1].out_samples, 112);
}

TEST(FramePlan, MaxStretchCapsTheDisplacementRule) {
  const auto u = timeline({{"sil", 200}, {"A", 200}, {"B", 400}, {"sil", 200}});
  auto s = settings(10, 1, 3.0);
  s.max_stretch = 1.5;
  const auto plan = planFrames(u, toyMap(), constantDisplacement(12.0), s);
  EXPECT_EQ(plan.segments[1].out_samples, 300);  // wants 400, capped at 1.5 * 200
  EXPECT_EQ(plan.segments[2].out_samples, 400);  // wants 400, cap 450
}

TEST(FramePlan, IdentityPlanWithoutOversampling) {
  const auto map = toyMap();
  const auto u =
      timeline({{"sil", 130}, {"A", 77}, {"m", 23}, {"ai", 190}, {"p", 41}, {"B", 99}, {"sil", 87}});
  const auto plan = planFrames(u, map, constantDisplacement(50.0), settings(30, 1, 0.0));
  EXPECT_EQ(plan.output_samples, u.samples);
  for (const auto& s : plan.segments) {
    EXPECT_EQ(s.out_samples, s.in_samples);
    EXPECT_EQ(s.out_start, s.in_start);
    EXPECT_FALSE(s.oversampled);
  }
}

TEST(FramePlan, ZeroLengthPhonesLeaveNoEmptySegments) {
  miketalk::UtteranceTimeline u = timeline({{"sil", 100}, {"A", 0}, {"B", 0}, {"sil", 100}});
  const auto plan = planFrames(u, toyMap(), nullptr, settings(10, 1, 0.0));
  // Targets at 50, 100, 100, 150: the a -> b transition has no samples.
  ASSERT_EQ(plan.segments.size(), 4u);
  EXPECT_EQ(plan.segments[1].from_viseme, kSil);
  EXPECT_EQ(plan.segments[1].to_viseme, kA);
  EXPECT_EQ(plan.segments[2].from_viseme, kB);
  EXPECT_EQ(plan.segments[2].in_start, 100);
}

// ---- closed lips ----

// sil [0,200) A [200,400) m [400,450) B [450,800) sil [800,1000):
// targets 100 #, 300 a, 425 p, 625 b, 900 #. At 10 fps frames fall at 400
// (a->p, alpha 0.8) and 500 (p->b, alpha 0.375): none shows the p target.
miketalk::UtteranceTimeline shortClosure() {
  return timeline({{"sil", 200}, {"A", 200}, {"m", 50}, {"B", 350}, {"sil", 200}});
}

TEST(ClosedLips, WithoutOversamplingTheNearestFrameSnapsToP) {
  const auto plan = planFrames(shortClosure(), toyMap(), nullptr, settings(10, 1, 0.0));
  EXPECT_EQ(plan.output_samples, 1000);  // the audio is left alone
  // Frame 4 (400 ms, 25 ms before the target) is nearer than frame 5 (75 ms after).
  EXPECT_EQ(plan.frames[4].from_viseme, kA);
  EXPECT_EQ(plan.frames[4].to_viseme, kP);
  EXPECT_EQ(plan.frames[4].alpha, 1.0);
  EXPECT_TRUE(plan.frames[4].closed_lip);
  EXPECT_EQ(plan.frames[5].alpha, 0.375);
  EXPECT_FALSE(plan.frames[5].closed_lip);
  EXPECT_EQ(plan.targets[2].viseme, kP);
  EXPECT_EQ(plan.targets[2].frame, 4);
  int snapped = 0;
  for (const auto& f : plan.frames) snapped += f.closed_lip ? 1 : 0;
  EXPECT_EQ(snapped, 1);
}

TEST(ClosedLips, AfterTheTargetSnapsToAlphaZero) {
  // m [400,480): target 440; frames 400 (40 ms before) and 500 (60 ms after)
  // -> 400. m [400,540): target 470, frame 500 is 30 ms after -> alpha 0 of p->b.
  const auto plan = planFrames(timeline({{"sil", 200}, {"A", 200}, {"m", 140}, {"B", 260}, {"sil", 200}}),
                               toyMap(), nullptr, settings(10, 1, 0.0));
  EXPECT_EQ(plan.frames[5].from_viseme, kP);
  EXPECT_EQ(plan.frames[5].to_viseme, kB);
  EXPECT_EQ(plan.frames[5].alpha, 0.0);
  EXPECT_TRUE(plan.frames[5].closed_lip);
  EXPECT_FALSE(plan.frames[4].closed_lip);
  EXPECT_EQ(plan.targets[2].frame, 5);
}

TEST(ClosedLips, ATieGoesToTheEarlierFrame) {
  // m [400,500): target 450, frames at 400 and 500 equally far.
  const auto plan = planFrames(timeline({{"sil", 200}, {"A", 200}, {"m", 100}, {"B", 300}, {"sil", 200}}),
                               toyMap(), nullptr, settings(10, 1, 0.0));
  EXPECT_TRUE(plan.frames[4].closed_lip);
  EXPECT_EQ(plan.frames[4].alpha, 1.0);
  EXPECT_FALSE(plan.frames[5].closed_lip);
}

TEST(ClosedLips, WithOversamplingTheClosureMovesOntoAFrame) {
  // No transition moves (0 px), so only the closure rule adds audio: the
  // a->p transition is lengthened from 125 to 200 samples so that frame 5
  // (500 ms) starts exactly on the p target, alpha 0 of p->b, unsnapped.
  const auto plan = planFrames(shortClosure(), toyMap(), constantDisplacement(0.0), settings(10, 1, 3.0));
  ASSERT_EQ(plan.segments[2].to_viseme, kP);
  EXPECT_EQ(plan.segments[2].in_samples, 125);
  EXPECT_EQ(plan.segments[2].out_samples, 200);
  EXPECT_EQ(plan.segments[2].closure_samples, 75);
  EXPECT_TRUE(plan.segments[2].oversampled);
  EXPECT_EQ(plan.output_samples, 1075);
  EXPECT_EQ(plan.frames.size(), 11u);
  EXPECT_EQ(plan.frames[4].alpha, 0.5);
  EXPECT_FALSE(plan.frames[4].closed_lip);
  EXPECT_EQ(plan.frames[5].from_viseme, kP);
  EXPECT_EQ(plan.frames[5].to_viseme, kB);
  EXPECT_EQ(plan.frames[5].alpha, 0.0);
  EXPECT_FALSE(plan.frames[5].closed_lip);
  EXPECT_EQ(plan.targets[2].out_sample, 500);
  EXPECT_EQ(plan.targets[2].frame, 5);
}

TEST(ClosedLips, AlignmentBetweenSamplesSnapsLessThanOneSample) {
  // 3 fps at 1000 Hz: frames at 333 1/3 ms steps. The a->p transition
  // [300,425) ends on no frame; the next frame after 424 is frame 2 at
  // 666 2/3, so the transition grows to end at sample 667 and frame 2
  // (1/3 sample before it) snaps to alpha 1.
  const auto plan = planFrames(shortClosure(), toyMap(), constantDisplacement(0.0), settings(3, 1, 3.0));
  EXPECT_EQ(plan.segments[2].out_start, 300);
  EXPECT_EQ(plan.segments[2].out_samples, 367);
  EXPECT_EQ(plan.frames[2].segment, 2);
  EXPECT_EQ(plan.frames[2].alpha, 1.0);
  EXPECT_TRUE(plan.frames[2].closed_lip);
  EXPECT_EQ(plan.targets[2].frame, 2);
}

TEST(ClosedLips, AFrameInsideAClosureNeedsNothing) {
  // Two bilabials in a row (p p): the p->p stretch [425, 500) holds p; frame
  // 5 at 500 starts p->b, frame... choose lengths so a frame falls inside.
  const auto u = timeline({{"sil", 200}, {"A", 200}, {"m", 50}, {"p", 150}, {"B", 200}, {"sil", 200}});
  // targets 100 #, 300 a, 425 p, 525 p, 700 b, 900 #; frame 5 at 500 is in p->p.
  for (double max_disp : {0.0, 3.0}) {
    const auto plan = planFrames(u, toyMap(), constantDisplacement(0.0), settings(10, 1, max_disp));
    EXPECT_EQ(plan.output_samples, 1000) << max_disp;
    EXPECT_EQ(plan.frames[5].from_viseme, kP);
    EXPECT_EQ(plan.frames[5].to_viseme, kP);
    EXPECT_FALSE(plan.frames[5].closed_lip);
    for (const auto& f : plan.frames) EXPECT_FALSE(f.closed_lip);
    EXPECT_EQ(plan.targets[2].frame, 5);
    EXPECT_EQ(plan.targets[3].frame, 5);
  }
}

TEST(ClosedLips, AClosureAtTheStartIsShownByFrameZero) {
  const auto plan = planFrames(timeline({{"m", 60}, {"A", 200}, {"sil", 100}}), toyMap(),
                               constantDisplacement(0.0), settings(10, 1, 3.0));
  EXPECT_EQ(plan.output_samples, 360);
  EXPECT_EQ(plan.frames[0].from_viseme, kP);
  EXPECT_EQ(plan.frames[0].to_viseme, kP);
  EXPECT_EQ(plan.targets[0].frame, 0);
}

TEST(RadioMap, HelloWorldTargets) {
  const auto map = miketalk::PhoneMap::load(miketalk::phoneMapPath("radio"));
  miketalk::UtteranceTimeline u;
  u.phone_set = "radio";
  u.sample_rate = 16000;
  const std::vector<std::pair<std::string, int>> phones = {{"pau", 200}, {"hh", 60},  {"ax", 50},  {"l", 70},
                                                           {"ow", 180},  {"w", 60},   {"er", 120}, {"l", 80},
                                                           {"d", 70},    {"pau", 200}};
  int64_t t = 0;
  for (const auto& [name, ms] : phones) {
    u.phones.push_back({name, t * 1000000, (t + ms) * 1000000});
    t += ms;
  }
  u.samples = t * 16;
  const auto plan = planFrames(u, map, nullptr, settings(30, 1, 0.0));
  std::vector<std::string> names;
  for (const auto& target : plan.targets) names.push_back(map.visemes()[target.viseme]);
  EXPECT_EQ(names, (std::vector<std::string>{"#", "k", "uh", "k", "o-ou", "u", "w", "@@", "k", "t", "#"}));
  // ow [380,560) ms: its halves' middles at 425 and 515 ms.
  EXPECT_EQ(plan.targets[4].in_sample, 425 * 16);
  EXPECT_EQ(plan.targets[5].in_sample, 515 * 16);
  EXPECT_EQ(plan.frames.size(), 33u);  // 1090 ms at 30 fps: ceil(32.7)
}
