// SPDX-License-Identifier: LGPL-2.1-or-later
// LabelTimeline: labels on a sample grid, pauses, and utterance slices in the
// exact form of the miketalk/utterance event.
#include <gtest/gtest.h>

#include <tuple>

#include "align/label_formats.h"
#include "align/label_timeline.h"

namespace miketalk {
namespace {

using Phones = std::vector<std::tuple<std::string, int64_t, int64_t>>;

Phones phones(const UtteranceTimeline& t) {
  Phones out;
  for (const auto& p : t.phones) out.emplace_back(p.name, p.start_ns, p.end_ns);
  return out;
}

// hh 0.25-0.33, ah 0.33-0.40 (gap) l 0.45-0.50, then a pause label to 0.7.
LabelTrack track() {
  LabelTrack t = parseLabels("0.25\t0.33\thh\n0.33\t0.40\tah\n0.45\t0.50\tl\n0.50\t0.70\tsil\n", "t.txt",
                             LabelFormat::kAudacity);
  t.words = {{"hello", 250000000, 500000000}};
  return t;
}

TEST(LabelTimeline, PausesAreGapsSilencesAndThePastEnd) {
  LabelTimeline lt(track(), 16000);
  EXPECT_TRUE(lt.isPause(0));
  EXPECT_FALSE(lt.isPause(4000));  // 0.25 s: hh starts
  EXPECT_TRUE(lt.isPause(3999));
  EXPECT_TRUE(lt.isPause(6400));   // 0.40 s: the gap
  EXPECT_FALSE(lt.isPause(7999));  // last sample of l
  EXPECT_TRUE(lt.isPause(8000));   // the sil label
  EXPECT_TRUE(lt.isPause(100000));
  EXPECT_TRUE(lt.hasSpeech(0, 4001));
  EXPECT_FALSE(lt.hasSpeech(0, 4000));
  EXPECT_FALSE(lt.hasSpeech(8000, 20000));
  EXPECT_EQ(lt.lastLabelEnd(), 11200);
}

TEST(LabelTimeline, SliceFillsGapsAndMergesPauses) {
  LabelTimeline lt(track(), 16000);
  UtteranceTimeline t = lt.slice(0, 16000, 7, "speechalign");
  EXPECT_EQ(t.id, 7u);
  EXPECT_EQ(t.samples, 16000);
  EXPECT_EQ(t.sample_rate, 16000);
  EXPECT_EQ(t.phone_set, "radio");
  EXPECT_EQ(phones(t), (Phones{{"pau", 0, 250000000},
                               {"hh", 250000000, 330000000},
                               {"ah", 330000000, 400000000},
                               {"pau", 400000000, 450000000},
                               {"l", 450000000, 500000000},
                               {"pau", 500000000, 1000000000}}));  // sil label and the rest: one pause
  ASSERT_EQ(t.words.size(), 1u);
  EXPECT_EQ(t.words[0].start_ns, 250000000);
  EXPECT_EQ(t.words[0].end_ns, 500000000);
}

TEST(LabelTimeline, SliceClipsAndShiftsOnSampleBoundaries) {
  // At 44.1 kHz 0.33 s is sample 14553; a slice from sample 5000 puts it at
  // relative sample 9553, i.e. floor(9553 * 1e9 / 44100) ns.
  LabelTimeline lt(track(), 44100);
  UtteranceTimeline t = lt.slice(5000, 16000, 0, "speechalign");
  EXPECT_EQ(t.samples, 11000);
  EXPECT_EQ(phones(t), (Phones{{"pau", 0, 136621315},            // 0.25 s = sample 11025; 11025 - 5000 = 6025
                               {"hh", 136621315, 216621315},     // 14553 - 5000 = 9553
                               {"ah", 216621315, 249433106}}));  // the slice ends at 16000 (11000 relative)
  EXPECT_EQ(t.phones.back().end_ns, t.duration_ns());
  ASSERT_EQ(t.words.size(), 1u);  // clipped to the slice
  EXPECT_EQ(t.words[0].start_ns, 136621315);
  EXPECT_EQ(t.words[0].end_ns, t.duration_ns());
}

TEST(LabelTimeline, OpenEndedLastLabelRunsToTheSliceEnd) {
  LabelTrack t = parseLabels("0.00\tA\n0.10\tD\n", "r.tsv", LabelFormat::kRhubarbTsv);
  LabelTimeline lt(t, 1000);
  EXPECT_FALSE(lt.isPause(5000));
  EXPECT_EQ(phones(lt.slice(0, 300, 0, "v")), (Phones{{"p", 0, 100000000}, {"aa", 100000000, 300000000}}));
}

TEST(LabelTimeline, SliceWithNoLabelsIsOnePause) {
  LabelTimeline lt(track(), 16000);
  EXPECT_EQ(phones(lt.slice(20000, 20160, 0, "v")), (Phones{{"pau", 0, 10000000}}));
  EXPECT_EQ(phones(neutralTimeline(160, 16000, 3, "v")), (Phones{{"pau", 0, 10000000}}));
}

}  // namespace
}  // namespace miketalk
