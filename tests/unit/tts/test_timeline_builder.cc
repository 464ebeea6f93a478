// SPDX-License-Identifier: LGPL-2.1-or-later
#include <gtest/gtest.h>

#include "common/error.h"
#include "tts/timeline_builder.h"

using miketalk::buildUtteranceTimeline;
using miketalk::FestivalSegment;
using miketalk::FestivalWord;
using miketalk::sampleToNs;
using miketalk::segmentEndSamples;

TEST(TimelineBuilder, RoundsEndsToSamplesAndEndsAtTheAudio) {
  // kal_diphone style: the audio runs 21 ms past the last segment.
  std::vector<FestivalSegment> segs = {{"pau", 0.22}, {"hh", 0.2870001}, {"ow", 0.40004}, {"pau", 1.349}};
  std::vector<int64_t> ends = segmentEndSamples(segs, 16000, 21923);
  EXPECT_EQ(ends, (std::vector<int64_t>{3520, 4592, 6401, 21923}));
}

TEST(TimelineBuilder, ClampsBackwardsAndPastTheAudio) {
  std::vector<FestivalSegment> segs = {{"a", 0.5}, {"b", 0.25}, {"c", 3.0}, {"d", 2.0}};
  // b goes back: it keeps a's end; c runs past 1 s of audio: clamped; d is last.
  EXPECT_EQ(segmentEndSamples(segs, 1000, 1000), (std::vector<int64_t>{500, 500, 1000, 1000}));
}

TEST(TimelineBuilder, PhonesContiguousAndCoverTheAudio) {
  std::vector<FestivalSegment> segs = {{"pau", 0.1}, {"hh", 0.15}, {"ay", 0.3}, {"pau", 0.35}};
  std::vector<FestivalWord> words = {{"hi", 1, 2}};
  miketalk::UtteranceTimeline t = buildUtteranceTimeline(segs, words, 22050, 7718);
  ASSERT_EQ(t.phones.size(), 4u);
  EXPECT_EQ(t.phones[0].start_ns, 0);
  for (size_t i = 1; i < t.phones.size(); ++i) EXPECT_EQ(t.phones[i].start_ns, t.phones[i - 1].end_ns);
  EXPECT_EQ(t.phones.back().end_ns, t.duration_ns());
  EXPECT_EQ(t.duration_ns(), 350022675);  // 7718 * 1e9 / 22050, rounded down
  // 0.1 s * 22050 = 2205 samples -> 100000000 ns exactly; 0.15 s -> 3308 (3307.5 rounds up).
  EXPECT_EQ(t.phones[0].end_ns, 100000000);
  EXPECT_EQ(t.phones[1].end_ns, sampleToNs(3308, 22050));
  ASSERT_EQ(t.words.size(), 1u);
  EXPECT_EQ(t.words[0].text, "hi");
  EXPECT_EQ(t.words[0].start_ns, t.phones[1].start_ns);
  EXPECT_EQ(t.words[0].end_ns, t.phones[2].end_ns);
}

TEST(TimelineBuilder, WordWithoutSegmentsIsEmptyAtThePreviousEnd) {
  std::vector<FestivalSegment> segs = {{"pau", 0.1}, {"b", 0.2}, {"pau", 0.3}};
  std::vector<FestivalWord> words = {{"x", -1, -1}, {"b", 1, 1}, {"y", -1, -1}};
  miketalk::UtteranceTimeline t = buildUtteranceTimeline(segs, words, 1000, 300);
  EXPECT_EQ(t.words[0].start_ns, 0);
  EXPECT_EQ(t.words[0].end_ns, 0);
  EXPECT_EQ(t.words[1].start_ns, 100000000);
  EXPECT_EQ(t.words[1].end_ns, 200000000);
  EXPECT_EQ(t.words[2].start_ns, 200000000);
  EXPECT_EQ(t.words[2].end_ns, 200000000);
}

TEST(TimelineBuilder, RejectsWhatCannotBeTimed) {
  auto message = [](const std::vector<FestivalSegment>& s, const std::vector<FestivalWord>& w, int rate,
                    int64_t n) {
    try {
      buildUtteranceTimeline(s, w, rate, n);
    } catch (const miketalk::Error& e) {
      return e.describe();
    }
    return std::string("(no error)");
  };
  EXPECT_EQ(
      message({}, {}, 16000, 10),
      "10 samples: Festival returned audio without any segment to time it; the utterance cannot be timed.");
  EXPECT_EQ(
      message({{"a", 1}}, {}, 0, 10),
      "sample rate 0: The utterance's sample rate must be positive; Festival returned a wave without one.");
  EXPECT_EQ(message({{"a", 1}}, {{"w", 0, 1}}, 10, 10),
            "word \"w\" segments 0..1 of 1: A word's segments are outside the utterance's segments.");
  EXPECT_EQ(message({}, {}, 16000, 0), "(no error)");
}

TEST(TimelineBuilder, AccentsTakeTheirSyllablesSpanAndBadOnesAreLeftOut) {
  std::vector<FestivalSegment> segs = {{"pau", 0.1}, {"hh", 0.2}, {"ay", 0.3}, {"y", 0.4}, {"uw", 0.5}};
  std::vector<FestivalWord> words = {{"hi", 1, 2}, {"you", 3, 4}};
  std::vector<miketalk::FestivalAccent> accents = {{"H*", 0, 1, 2},
                                                   {"L+H*", 1, 4, 4},
                                                   {"H*", 2, 1, 1},   // no such word
                                                   {"H*", 1, 3, 9},   // no such segment
                                                   {"H*", 1, 1, 2}};  // outside its word
  miketalk::UtteranceTimeline t = buildUtteranceTimeline(segs, words, 1000, 500, accents);
  ASSERT_EQ(t.accents.size(), 2u);
  EXPECT_EQ(t.accents[0].label, "H*");
  EXPECT_EQ(t.accents[0].word, 0);
  EXPECT_EQ(t.accents[0].start_ns, 100000000);
  EXPECT_EQ(t.accents[0].end_ns, 300000000);
  EXPECT_EQ(t.accents[1].label, "L+H*");
  EXPECT_EQ(t.accents[1].start_ns, 400000000);
  EXPECT_EQ(t.accents[1].end_ns, 500000000);
}

TEST(TimelineBuilder, PitchAccentsAreStarredToBiNamesOrTheSimpleMethodsAccented) {
  EXPECT_TRUE(miketalk::isPitchAccent("H*"));
  EXPECT_TRUE(miketalk::isPitchAccent("L+H*"));
  EXPECT_TRUE(miketalk::isPitchAccent("!H*"));
  EXPECT_TRUE(miketalk::isPitchAccent("Accented"));
  EXPECT_FALSE(miketalk::isPitchAccent("L-L%"));
  EXPECT_FALSE(miketalk::isPitchAccent("H-"));
  EXPECT_FALSE(miketalk::isPitchAccent("NONE"));
}
