// SPDX-License-Identifier: LGPL-2.1-or-later
// The text forms of a timeline: the project's format and Festival labels.
#include <gtest/gtest.h>

#include "plan_test_util.h"
#include "timeline/timeline_text.h"

using miketalk::parseFestivalLabels;
using miketalk::parseTimelineText;
using plan_test::errorOf;

namespace {

// Festival 2.5, kal_diphone, "Hello world." (utt.save.segs)
const char* kHelloLabels =
    "#\n0.2200 100 pau\n0.2871 100 hh\n0.3294 100 ax\n0.4111 100 l\n0.5615 100 ow\n"
    "0.6370 100 w\n0.7374 100 er\n0.8249 100 l\n0.9007 100 d\n1.3495 100 pau\n";

}  // namespace

TEST(TimelineText, ReadsTheFormatAndWritesItBack) {
  const std::string text =
      "# hello\nrate 16000\nsamples 3200\nphone-set radio\n\npau 0 100000000  # silence\nhh 100000000 "
      "200000000\n";
  const auto u = parseTimelineText(text, "t.timeline");
  EXPECT_EQ(u.sample_rate, 16000);
  EXPECT_EQ(u.samples, 3200);
  EXPECT_EQ(u.phone_set, "radio");
  ASSERT_EQ(u.phones.size(), 2u);
  EXPECT_EQ(u.phones[1].name, "hh");
  EXPECT_EQ(u.phones[1].start_ns, 100000000);
  EXPECT_EQ(u.phones[1].end_ns, 200000000);
  EXPECT_EQ(miketalk::formatTimelineText(u),
            "rate 16000\nsamples 3200\nphone-set radio\npau 0 100000000\nhh 100000000 200000000\n");
}

TEST(TimelineText, Errors) {
  EXPECT_EQ(errorOf([] { parseTimelineText("rate 0\n", "t"); }), "t:1: expected 'rate <positive integer>'");
  EXPECT_EQ(errorOf([] { parseTimelineText("rate 16000\nsamples x\n", "t"); }),
            "t:2: expected 'samples <positive integer>'");
  EXPECT_EQ(
      errorOf([] { parseTimelineText("rate 16000\nsamples 10\npau 0\n", "t"); }),
      "t:3: expected '<phone> <start_ns> <end_ns>', 'rate <Hz>', 'samples <count>' or 'phone-set <name>'");
  EXPECT_EQ(errorOf([] { parseTimelineText("rate 16000\nsamples 10\npau 0 -5\n", "t"); }),
            "t:3: phone 'pau' needs start and end as whole nanoseconds");
  EXPECT_EQ(errorOf([] { parseTimelineText("rate 16000\nsamples 10\n0.2200 100 pau\n", "t"); }),
            "t:3: phone '0.2200' needs start and end as whole nanoseconds (is this a Festival label file? "
            "read it as labels)");
  EXPECT_EQ(errorOf([] { parseTimelineText("samples 10\n", "t"); }),
            "t: no 'rate <Hz>' line; add the audio's sample rate");
  EXPECT_EQ(errorOf([] { parseTimelineText("rate 8000\n", "t"); }),
            "t: no 'samples <count>' line; add the audio's length in samples");
}

TEST(FestivalLabels, ExactTimesAndTheAudioLength) {
  // The wave Festival wrote with these labels has 21923 samples at 16 kHz,
  // 20.6 ms more than the last label: the last pau is extended to cover it.
  const auto u = parseFestivalLabels(kHelloLabels, "hello.lab", 16000, 21923);
  ASSERT_EQ(u.phones.size(), 10u);
  EXPECT_EQ(u.phones[0].name, "pau");
  EXPECT_EQ(u.phones[0].start_ns, 0);
  EXPECT_EQ(u.phones[0].end_ns, 220000000);
  EXPECT_EQ(u.phones[1].start_ns, 220000000);
  EXPECT_EQ(u.phones[1].end_ns, 287100000);
  EXPECT_EQ(u.phones[9].start_ns, 900700000);
  EXPECT_EQ(u.phones[9].end_ns, 1370187500);  // 21923 / 16000 s
  EXPECT_EQ(u.samples, 21923);
  const auto from_end = parseFestivalLabels(kHelloLabels, "hello.lab", 16000, -1);
  EXPECT_EQ(from_end.samples, 21592);  // 1.3495 s
  EXPECT_EQ(from_end.phones[9].end_ns, 1349500000);
}

TEST(FestivalLabels, Errors) {
  EXPECT_EQ(errorOf([] { parseFestivalLabels("0.1 100 pau\n", "l", 16000, -1); }),
            "l: no '#' line: not a Festival label file");
  EXPECT_EQ(errorOf([] { parseFestivalLabels("#\n0.1x 100 pau\n", "l", 16000, -1); }),
            "l:2: '0.1x' is not a time in seconds");
  EXPECT_EQ(errorOf([] { parseFestivalLabels("#\n0.1 pau\n", "l", 16000, -1); }),
            "l:2: expected '<end seconds> <colour> <phone>'");
  EXPECT_EQ(errorOf([] { parseFestivalLabels("#\n", "l", 16000, -1); }), "l: the label file lists no phones");
  EXPECT_EQ(errorOf([] { parseFestivalLabels("#\n0.1 100 pau\n", "l", 16000, 1000); }),
            "l: the labels run to sample 1600 but the audio has 1000 samples");
  EXPECT_EQ(errorOf([] { parseFestivalLabels("#\n0.1 100 pau\n", "l", 0, -1); }),
            "l: a label file needs the audio's sample rate (got 0)");
}
