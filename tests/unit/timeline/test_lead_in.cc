// SPDX-License-Identifier: LGPL-2.1-or-later
// Shortening the leading pause of a live utterance (lib/timeline/lead_in.h).
#include <gtest/gtest.h>

#include <numeric>

#include "timeline/lead_in.h"

using miketalk::shortenLeadingPause;
using miketalk::UtteranceTimeline;

namespace {

// 16 kHz: pau 0-220 ms (3520 samples), hh to 287.1 ms, ow to the end; samples
// numbered so the test sees which ones were dropped.
UtteranceTimeline hello(std::vector<int16_t>& samples) {
  UtteranceTimeline t;
  t.sample_rate = 16000;
  t.samples = 8003;  // 500.1875 ms: the end is not a whole ns
  t.phones = {{"pau", 0, 220000000}, {"hh", 220000000, 287100000}, {"ow", 287100000, t.duration_ns()}};
  t.words = {{"hello", 220000000, t.duration_ns()}};
  samples.resize(static_cast<size_t>(t.samples));
  std::iota(samples.begin(), samples.end(), int16_t{0});
  return t;
}

}  // namespace

TEST(LeadIn, ShortensThePauseAndMovesEveryBoundaryByTheSameTime) {
  std::vector<int16_t> samples;
  UtteranceTimeline t = hello(samples);
  const int64_t before_ns = t.duration_ns();
  ASSERT_EQ(shortenLeadingPause(t, samples, "pau", 320), 3200);  // keep 20 ms
  EXPECT_EQ(t.samples, 4803);
  ASSERT_EQ(samples.size(), 4803u);
  EXPECT_EQ(samples.front(), 3200);  // the pause's first 200 ms went
  EXPECT_EQ(samples.back(), 8002);
  const int64_t shift = before_ns - t.duration_ns();
  EXPECT_EQ(shift, 200000000);
  EXPECT_EQ(t.phones[0].start_ns, 0);
  EXPECT_EQ(t.phones[0].end_ns, 20000000);
  EXPECT_EQ(t.phones[1].start_ns, 20000000);
  EXPECT_EQ(t.phones[1].end_ns, 87100000);
  EXPECT_EQ(t.phones[2].end_ns, t.duration_ns());  // still covers the audio exactly
  EXPECT_EQ(t.words[0].start_ns, 20000000);
  EXPECT_EQ(t.words[0].end_ns, t.duration_ns());
}

TEST(LeadIn, MovesTheAccentsWithTheirWords) {
  std::vector<int16_t> samples;
  UtteranceTimeline t = hello(samples);
  t.accents = {{"H*", 0, t.words[0].start_ns, t.words[0].end_ns}};
  ASSERT_EQ(shortenLeadingPause(t, samples, "pau", 320), 3200);
  EXPECT_EQ(t.accents[0].start_ns, t.words[0].start_ns);
  EXPECT_EQ(t.accents[0].end_ns, t.words[0].end_ns);
}

TEST(LeadIn, LeavesShortPausesAndOtherPhonesAlone) {
  std::vector<int16_t> samples;
  UtteranceTimeline t = hello(samples);
  EXPECT_EQ(shortenLeadingPause(t, samples, "pau", 3520), 0);  // already that short
  EXPECT_EQ(shortenLeadingPause(t, samples, "h#", 320), 0);    // not a pause of this phone set
  EXPECT_EQ(t.samples, 8003);
  EXPECT_EQ(samples.size(), 8003u);
  EXPECT_EQ(t.phones[1].start_ns, 220000000);

  UtteranceTimeline only_pause;
  only_pause.sample_rate = 16000;
  only_pause.samples = 1600;
  only_pause.phones = {{"pau", 0, only_pause.duration_ns()}};
  std::vector<int16_t> silence(1600);
  EXPECT_EQ(shortenLeadingPause(only_pause, silence, "pau", 0), 0);  // nothing after it to bring forward
}

TEST(LeadIn, KeepsAnOddPauseEndOnTheSampleGrid) {
  std::vector<int16_t> samples;
  UtteranceTimeline t = hello(samples);
  t.phones[0].end_ns = t.phones[1].start_ns = 175031250;  // 2800.5 samples
  ASSERT_EQ(shortenLeadingPause(t, samples, "pau", 0), 2800);
  EXPECT_EQ(samples.front(), 2800);
  EXPECT_EQ(t.phones[0].end_ns, 175031250 - 175000000);
  EXPECT_EQ(t.phones.back().end_ns, t.duration_ns());
}
