// SPDX-License-Identifier: LGPL-2.1-or-later
// Timeline writers: exact output of each format, and Rhubarb output read
// back by our own Rhubarb readers.
#include <gtest/gtest.h>

#include <cstdlib>

#include "align/label_formats.h"
#include "align/label_phones.h"
#include "align/timeline_writers.h"

namespace miketalk {
namespace {

WrittenTimeline hello() {
  WrittenTimeline t;
  t.track = parseLabels(
      "0 2500000 sil\n2500000 3300000 hh\n3300000 4000000 ax\n4000000 5000000 l\n5000000 7000000 ow\n",
      "h.lab", LabelFormat::kHtkLab);
  t.track.words = {{"hello", 250000000, 700000000}, {"there", 3723004500, 3723456499}};
  t.duration_ns = 3724000000;
  return t;
}

TEST(TimelineWriters, WebVttAndSrt) {
  // Times round to the nearest ms: 3.7230045 s -> .723, 3.723456499 s -> .723.
  EXPECT_EQ(writeWebVtt(hello()),
            "WEBVTT\n\n00:00:00.250 --> 00:00:00.700\nhello\n\n00:00:03.723 --> 00:00:03.723\nthere\n\n");
  EXPECT_EQ(writeSrt(hello()),
            "1\n00:00:00,250 --> 00:00:00,700\nhello\n\n2\n00:00:03,723 --> 00:00:03,723\nthere\n\n");
}

TEST(TimelineWriters, RhubarbTsvMergesPhonesOfOneShape) {
  // pau X, hh and ax B (one cue), l H, ow F, then the pause to the end X.
  EXPECT_EQ(writeRhubarbTsv(hello()), "0.00\tX\n0.25\tB\n0.40\tH\n0.50\tF\n0.70\tX\n");
}

TEST(TimelineWriters, RhubarbJsonReadsBack) {
  std::string json = writeRhubarbJson(hello());
  EXPECT_EQ(json,
            "{\n  \"metadata\": {\n    \"duration\": 3.72\n  },\n  \"mouthCues\": [\n"
            "    { \"start\": 0.00, \"end\": 0.25, \"value\": \"X\" },\n"
            "    { \"start\": 0.25, \"end\": 0.40, \"value\": \"B\" },\n"
            "    { \"start\": 0.40, \"end\": 0.50, \"value\": \"H\" },\n"
            "    { \"start\": 0.50, \"end\": 0.70, \"value\": \"F\" },\n"
            "    { \"start\": 0.70, \"end\": 3.72, \"value\": \"X\" }\n  ]\n}\n");
  LabelTrack back = parseLabels(json, "back.json", LabelFormat::kAuto);
  ASSERT_EQ(back.phones.size(), 5u);
  EXPECT_EQ(back.phones[2].phone, "l");  // H
  EXPECT_EQ(back.phones[2].start_ns, 400000000);
  LabelTrack tsv = parseLabels(writeRhubarbTsv(hello()), "back.tsv", LabelFormat::kAuto);
  EXPECT_EQ(tsv.format, "rhubarb-tsv");
  EXPECT_EQ(tsv.phones.size(), 5u);
}

TEST(TimelineWriters, EveryPhoneKeepsItsShapeThroughRhubarb) {
  for (const char* shape : {"A", "B", "C", "D", "E", "F", "G", "H", "X"}) {
    std::string phone = radioPhoneForRhubarbShape(shape);
    EXPECT_EQ(std::string(1, rhubarbShapeForPhone(phone)), shape) << phone;
  }
}

TEST(TimelineWriters, JsonHasExactNanoseconds) {
  std::string json = writeTimelineJson(hello());
  EXPECT_NE(json.find("\"duration-ns\" : 3724000000"), std::string::npos) << json;
  EXPECT_NE(json.find("\"phone\" : \"hh\",\n      \"start-ns\" : 250000000,\n      \"end-ns\" : 330000000"),
            std::string::npos)
      << json;
  EXPECT_NE(
      json.find("\"text\" : \"there\",\n      \"start-ns\" : 3723004500,\n      \"end-ns\" : 3723456499"),
      std::string::npos)
      << json;
}

}  // namespace
}  // namespace miketalk
