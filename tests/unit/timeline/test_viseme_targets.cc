// SPDX-License-Identifier: LGPL-2.1-or-later
// Timeline checks (exact messages) and viseme targets.
#include <gtest/gtest.h>

#include "common/data_dir.h"
#include "plan_test_util.h"
#include "timeline/viseme_targets.h"

using namespace plan_test;
using miketalk::planFrames;

namespace {

std::string planError(const miketalk::UtteranceTimeline& u,
                      const miketalk::FramePlanSettings& s = settings(10, 1, 0.0)) {
  const auto map = toyMap();
  return errorOf([&] { planFrames(u, map, constantDisplacement(1.0), s); });
}

}  // namespace

TEST(VisemeTargets, OnePerPhoneAtItsMiddleTwoForADiphthong) {
  const auto map = toyMap();
  // sil [0,200) ai [200,600) m [600,651) sil [651,1000)
  const auto u = timeline({{"sil", 200}, {"ai", 400}, {"m", 51}, {"sil", 349}});
  const auto targets = miketalk::visemeTargets(u, map);
  ASSERT_EQ(targets.size(), 5u);
  const int visemes[] = {kSil, kA, kB, kP, kSil};
  const int64_t at[] = {100, 300, 500, 625, 825};  // 600 + 51/2 = 625 (rounded down)
  const int phone[] = {0, 1, 1, 2, 3};
  for (size_t i = 0; i < targets.size(); ++i) {
    EXPECT_EQ(targets[i].viseme, visemes[i]) << i;
    EXPECT_EQ(targets[i].in_sample, at[i]) << i;
    EXPECT_EQ(targets[i].phone, phone[i]) << i;
  }
}

TEST(VisemeTargets, PhoneTimesRoundToTheNearestSample) {
  const auto map = toyMap();
  miketalk::UtteranceTimeline u;
  u.sample_rate = 16000;
  u.samples = 1600;  // 100 ms
  // 30.03 ms is sample 480.48 -> 480; 30.04 ms is 480.64 -> 481.
  u.phones = {{"A", 0, 30030000}, {"B", 30030000, 100000000}};
  auto targets = miketalk::visemeTargets(u, map);
  EXPECT_EQ(targets[0].in_sample, 240);
  EXPECT_EQ(targets[1].in_sample, 480 + (1600 - 480) / 2);
  u.phones = {{"A", 0, 30040000}, {"B", 30040000, 100000000}};
  targets = miketalk::visemeTargets(u, map);
  EXPECT_EQ(targets[0].in_sample, 240);  // 481 / 2
  EXPECT_EQ(targets[1].in_sample, 481 + (1600 - 481) / 2);
}

TEST(TimelineErrors, ExactMessages) {
  auto u = timeline({{"sil", 100}, {"A", 100}, {"sil", 100}});

  auto bad = u;
  bad.sample_rate = 0;
  EXPECT_EQ(planError(bad), "utterance 7: the utterance's sample rate is 0 Hz; it must be 1 to 1000000 Hz");

  bad = u;
  bad.samples = 0;
  EXPECT_EQ(planError(bad),
            "utterance 7: the utterance has no audio (0 samples); a frame plan needs at least one sample");

  bad = u;
  bad.phones.clear();
  EXPECT_EQ(planError(bad),
            "utterance 7: the utterance has no phones; its timeline must cover the audio with phones");

  bad = u;
  bad.phone_set = "mrpa";
  EXPECT_EQ(planError(bad),
            "utterance 7: the utterance uses phone set 'mrpa' but the phone map is for 'toy'; use a map (or "
            "model) built for the voice's phone set");

  bad = u;
  bad.phones[0].start_ns = 5;
  EXPECT_EQ(planError(bad), "utterance 7: phone 0 ('sil') starts at 5 ns; the first phone must start at 0");

  bad = u;
  bad.phones[1].start_ns = 120000000;  // gap after phone 0
  EXPECT_EQ(
      planError(bad),
      "utterance 7: phone 1 ('A') starts at 120000000 ns but phone 0 ('sil') ends at 100000000 ns: a gap "
      "of 20000000 ns; phones must be contiguous");

  bad = u;
  bad.phones[1].start_ns = 90000000;  // overlap
  EXPECT_EQ(planError(bad),
            "utterance 7: phone 1 ('A') starts at 90000000 ns but phone 0 ('sil') ends at 100000000 ns: an "
            "overlap of 10000000 ns; phones must be contiguous");

  bad = u;
  bad.phones[1].end_ns = 50000000;
  EXPECT_EQ(planError(bad),
            "utterance 7: phone 1 ('A') ends at 50000000 ns, before its start at 100000000 ns");

  bad = u;
  bad.phones[1].name = "qq";
  EXPECT_EQ(planError(bad),
            "utterance 7: phone 1 ('qq') is not in the phone map for phone set 'toy'; add it to the map or "
            "check the voice's phone set");

  bad = u;
  bad.samples = 301;
  EXPECT_EQ(planError(bad),
            "utterance 7: the last phone ('sil') ends at 300000000 ns (sample 300) but the audio has 301 "
            "samples (301000000 ns at 1000 Hz); the phones must cover the audio exactly");
}

TEST(TimelineErrors, LastEndWithinHalfASampleCoversTheAudio) {
  const auto map = toyMap();
  auto u = timeline({{"sil", 100}, {"A", 100}}, 16000);
  u.phones[1].end_ns += 31249;  // 0.49998 sample past the end: still sample 3200
  EXPECT_EQ(planFrames(u, map, nullptr, settings(30, 1, 0.0)).output_samples, 3200);
  u.phones[1].end_ns += 1;  // half a sample: rounds to 3201
  EXPECT_NE(errorOf([&] { planFrames(u, map, nullptr, settings(30, 1, 0.0)); }), "(no error)");
}

TEST(SettingsErrors, ExactMessages) {
  const auto u = timeline({{"sil", 100}, {"A", 100}});
  const auto map = toyMap();
  EXPECT_EQ(planError(u, settings(0, 1, 0.0)),
            "frame plan settings: frame rate 0/1 is not positive; use a rate such as 30/1");
  EXPECT_EQ(planError(u, settings(30, 0, 0.0)),
            "frame plan settings: frame rate 30/0 is not positive; use a rate such as 30/1");
  EXPECT_EQ(planError(u, settings(30, 1, -1.0)),
            "frame plan settings: max-displacement -1.000000 is not a finite number of pixels >= 0 (0 turns "
            "oversampling off)");
  auto s = settings(30, 1, 3.0);
  s.max_stretch = 0.5;
  EXPECT_EQ(planError(u, s), "frame plan settings: max-stretch 0.500000 must be >= 1, or 0 for no limit");
  EXPECT_EQ(errorOf([&] { planFrames(u, map, nullptr, settings(30, 1, 3.0)); }),
            "frame plan settings: oversampling needs the model's maximal displacements but none were given; "
            "pass a MaxDisplacementFn or set max-displacement to 0");
  EXPECT_EQ(
      errorOf([&] { planFrames(u, map, constantDisplacement(-2.0), settings(30, 1, 3.0)); }),
      "frame plan: the maximal displacement from viseme '#' to 'a' is -2.000000 px; it must be a finite "
      "number >= 0 (check the model's flow statistics)");
}

TEST(ClosedLipVisemes, RadioBilabialsAreThePViseme) {
  const auto map = miketalk::PhoneMap::load(miketalk::phoneMapPath("radio"));
  EXPECT_EQ(miketalk::closedLipVisemes(map), std::vector<int>{map.visemeIndex("p")});
  EXPECT_EQ(miketalk::closedLipVisemes(toyMap()), std::vector<int>{kP});
}
