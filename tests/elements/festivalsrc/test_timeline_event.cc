// SPDX-License-Identifier: LGPL-2.1-or-later
// The miketalk/utterance wire format: exact round trip, and every malformed
// field rejected with a message naming it.
#include <gtest/gtest.h>

#include <gst/gst.h>

#include <algorithm>
#include <functional>
#include <string>
#include <vector>

#include "timeline-event.h"
#include "timeline/timeline_rules.h"

namespace {

miketalk::UtteranceTimeline sample() {
  miketalk::UtteranceTimeline t;
  t.id = 7;
  t.voice = "kal_diphone";
  t.phone_set = "radio";
  t.sample_rate = 16000;
  t.samples = 8000;  // 0.5 s
  t.phones = {{"pau", 0, 100000000}, {"hh", 100000000, 250000000}, {"ay", 250000000, 500000000}};
  t.words = {{"hi", 100000000, 500000000}};
  return t;
}

std::string parseError(const std::function<void(GstStructure*)>& damage) {
  gst_init(nullptr, nullptr);
  GstStructure* s = miketalk::utteranceStructureNew(sample(), 3 * GST_SECOND);
  damage(s);
  miketalk::UtteranceTimeline out;
  GstClockTime start = 0;
  std::string error;
  bool ok = miketalk::parseUtteranceStructure(s, &out, &start, &error);
  gst_structure_free(s);
  return ok ? "(parsed)" : error;
}

void setInt64Array(GstStructure* s, const char* field, std::initializer_list<gint64> values) {
  GValue array = G_VALUE_INIT;
  g_value_init(&array, GST_TYPE_ARRAY);
  for (gint64 v : values) {
    GValue e = G_VALUE_INIT;
    g_value_init(&e, G_TYPE_INT64);
    g_value_set_int64(&e, v);
    gst_value_array_append_and_take_value(&array, &e);
  }
  gst_structure_take_value(s, field, &array);
}

}  // namespace

TEST(TimelineEvent, RoundTripsExactly) {
  gst_init(nullptr, nullptr);
  GstEvent* event = miketalk::utteranceEventNew(sample(), 3 * GST_SECOND);
  EXPECT_EQ(GST_EVENT_TYPE(event), GST_EVENT_CUSTOM_DOWNSTREAM_STICKY);
  EXPECT_TRUE(GST_EVENT_IS_STICKY(event));
  EXPECT_TRUE(GST_EVENT_IS_SERIALIZED(event));
  EXPECT_TRUE(miketalk::isUtteranceEvent(event));
  miketalk::UtteranceTimeline out;
  GstClockTime start = 0;
  std::string error;
  ASSERT_TRUE(miketalk::parseUtteranceEvent(event, &out, &start, &error)) << error;
  miketalk::UtteranceTimeline in = sample();
  EXPECT_EQ(start, 3 * GST_SECOND);
  EXPECT_EQ(out.id, in.id);
  EXPECT_EQ(out.voice, in.voice);
  EXPECT_EQ(out.phone_set, in.phone_set);
  EXPECT_EQ(out.sample_rate, in.sample_rate);
  EXPECT_EQ(out.samples, in.samples);
  ASSERT_EQ(out.phones.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(out.phones[i].name, in.phones[i].name);
    EXPECT_EQ(out.phones[i].start_ns, in.phones[i].start_ns);
    EXPECT_EQ(out.phones[i].end_ns, in.phones[i].end_ns);
  }
  ASSERT_EQ(out.words.size(), 1u);
  EXPECT_EQ(out.words[0].text, "hi");
  EXPECT_EQ(out.words[0].start_ns, 100000000);
  EXPECT_EQ(out.words[0].end_ns, 500000000);
  // The documented field types (docs/timeline-event.md).
  const GstStructure* s = gst_event_get_structure(event);
  EXPECT_STREQ(gst_structure_get_name(s), "miketalk/utterance");
  EXPECT_EQ(gst_structure_get_field_type(s, "version"), G_TYPE_INT);
  EXPECT_EQ(gst_structure_get_field_type(s, "id"), G_TYPE_UINT64);
  EXPECT_EQ(gst_structure_get_field_type(s, "stream-start"), G_TYPE_UINT64);
  EXPECT_EQ(gst_structure_get_field_type(s, "duration"), G_TYPE_UINT64);
  EXPECT_EQ(gst_structure_get_field_type(s, "sample-rate"), G_TYPE_INT);
  EXPECT_EQ(gst_structure_get_field_type(s, "samples"), G_TYPE_INT64);
  EXPECT_EQ(gst_structure_get_field_type(s, "phone-names"), GST_TYPE_ARRAY);
  guint64 duration = 0;
  EXPECT_TRUE(gst_structure_get_uint64(s, "duration", &duration));
  EXPECT_EQ(duration, 500000000u);
  gst_event_unref(event);
}

TEST(TimelineEvent, RejectsMalformedFieldsNamingThem) {
  const std::string p = "miketalk/utterance: ";
  EXPECT_EQ(parseError([](GstStructure*) {}), "(parsed)");
  EXPECT_EQ(parseError([](GstStructure* s) { gst_structure_set_name(s, "other/thing"); }),
            p + "structure is named 'other/thing'");
  EXPECT_EQ(parseError([](GstStructure* s) { gst_structure_set(s, "version", G_TYPE_INT, 2, nullptr); }),
            p + "version 2 is not the supported version 1");
  EXPECT_EQ(parseError([](GstStructure* s) { gst_structure_remove_field(s, "id"); }),
            p + "field 'id' is missing or not a guint64");
  EXPECT_EQ(parseError([](GstStructure* s) { gst_structure_set(s, "samples", G_TYPE_INT, 8000, nullptr); }),
            p + "field 'samples' is missing or not a gint64");
  EXPECT_EQ(parseError([](GstStructure* s) { gst_structure_set(s, "sample-rate", G_TYPE_INT, 0, nullptr); }),
            p + "the utterance's sample rate is 0 Hz; it must be 1 to 1000000 Hz");
  EXPECT_EQ(parseError([](GstStructure* s) {
              gst_structure_set(s, "samples", G_TYPE_INT64, G_GINT64_CONSTANT(-1), nullptr);
            }),
            p + "the utterance has -1 samples; it cannot be negative");
  EXPECT_EQ(parseError([](GstStructure* s) {
              gst_structure_set(s, "duration", G_TYPE_UINT64, G_GUINT64_CONSTANT(1), nullptr);
            }),
            p + "field 'duration' 1 ns is not samples/sample-rate = 500000000 ns");
  EXPECT_EQ(parseError([](GstStructure* s) {
              gst_structure_set(s, "stream-start", G_TYPE_UINT64, GST_CLOCK_TIME_NONE, nullptr);
            }),
            p + "field 'stream-start' is GST_CLOCK_TIME_NONE");
  EXPECT_EQ(parseError([](GstStructure* s) { gst_structure_set(s, "voice", G_TYPE_STRING, "", nullptr); }),
            p + "field 'voice' is missing, not a string or empty");
  EXPECT_EQ(parseError([](GstStructure* s) {
              setInt64Array(s, "phone-starts", {0, 100000000});
            }),
            p + "phone-names, phone-starts and phone-ends have 3, 2 and 3 elements");
  EXPECT_EQ(
      parseError([](GstStructure* s) {
        setInt64Array(s, "phone-starts", {0, 100000001, 250000000});
      }),
      p + "phone 1 ('hh') starts at 100000001 ns but phone 0 ('pau') ends at 100000000 ns: a gap of 1 ns; "
          "phones must be contiguous");
  EXPECT_EQ(parseError([](GstStructure* s) {
              setInt64Array(s, "phone-starts", {0, 100000000, 250000000});
              setInt64Array(s, "phone-ends", {100000000, 250000000, 400000000});
            }),
            p + "the last phone ('ay') ends at 400000000 ns (sample 6400) but the audio has 8000 samples "
                "(500000000 ns at 16000 Hz); the phones must cover the audio exactly");
  EXPECT_EQ(parseError([](GstStructure* s) {
              setInt64Array(s, "phone-ends", {100000000, 250000000, 600000000});
            }),
            p + "phone 2 ('ay') ends at 600000000 ns, after the audio's end at 500000000 ns (sample 8000)");
  EXPECT_EQ(parseError([](GstStructure* s) { setInt64Array(s, "word-ends", {50000000}); }),
            p + "word 0 ('hi') ends at 50000000 ns, before its start at 100000000 ns");
  EXPECT_EQ(
      parseError([](GstStructure* s) { gst_structure_set(s, "phone-names", G_TYPE_STRING, "pau", nullptr); }),
      p + "field 'phone-names' is missing or not a GstValueArray");
  EXPECT_EQ(parseError([](GstStructure* s) {
              GValue array = G_VALUE_INIT, e = G_VALUE_INIT;
              g_value_init(&array, GST_TYPE_ARRAY);
              g_value_init(&e, G_TYPE_INT);
              g_value_set_int(&e, 3);
              gst_value_array_append_and_take_value(&array, &e);
              gst_structure_take_value(s, "word-texts", &array);
            }),
            p + "field 'word-texts': element 0 is not a string");
}

miketalk::UtteranceTimeline accented() {
  miketalk::UtteranceTimeline t = sample();
  t.phones = {{"pau", 0, 100000000},
              {"hh", 100000000, 250000000},
              {"ay", 250000000, 300000000},
              {"y", 300000000, 400000000},
              {"uw", 400000000, 500000000}};
  t.words = {{"hi", 100000000, 300000000}, {"you", 300000000, 500000000}};
  t.accents = {{"H*", 0, 100000000, 300000000}, {"L+H*", 1, 300000000, 500000000}};
  return t;
}

// Parses `accented()` damaged by `damage`: the utterance must still parse;
// returns the warnings, or "(no accents)" / "(accents)".
std::string accentWarning(const std::function<void(GstStructure*)>& damage) {
  gst_init(nullptr, nullptr);
  GstStructure* s = miketalk::utteranceStructureNew(accented(), 0);
  damage(s);
  miketalk::UtteranceTimeline out;
  std::string error;
  std::vector<std::string> warnings;
  bool ok = miketalk::parseUtteranceStructure(s, &out, nullptr, &error, &warnings);
  gst_structure_free(s);
  if (!ok) return "(rejected: " + error + ")";
  if (out.phones.size() != 5 || out.words.size() != 2) return "(damaged)";
  if (warnings.empty()) return out.accents.empty() ? "(no accents)" : "(accents)";
  if (!out.accents.empty()) return "(warned but kept accents)";
  std::string all;
  for (const std::string& w : warnings) all += w;
  return all;
}

void setIntArray(GstStructure* s, const char* field, std::initializer_list<gint> values) {
  GValue array = G_VALUE_INIT;
  g_value_init(&array, GST_TYPE_ARRAY);
  for (gint v : values) {
    GValue e = G_VALUE_INIT;
    g_value_init(&e, G_TYPE_INT);
    g_value_set_int(&e, v);
    gst_value_array_append_and_take_value(&array, &e);
  }
  gst_structure_take_value(s, field, &array);
}

TEST(TimelineEvent, AccentsRoundTripAndAreOptional) {
  gst_init(nullptr, nullptr);
  GstStructure* s = miketalk::utteranceStructureNew(accented(), 0);
  EXPECT_EQ(gst_structure_get_field_type(s, "accent-labels"), GST_TYPE_ARRAY);
  EXPECT_EQ(gst_structure_get_field_type(s, "accent-words"), GST_TYPE_ARRAY);
  miketalk::UtteranceTimeline out;
  std::string error;
  std::vector<std::string> warnings;
  ASSERT_TRUE(miketalk::parseUtteranceStructure(s, &out, nullptr, &error, &warnings)) << error;
  EXPECT_TRUE(warnings.empty());
  ASSERT_EQ(out.accents.size(), 2u);
  EXPECT_EQ(out.accents[1].label, "L+H*");
  EXPECT_EQ(out.accents[1].word, 1);
  EXPECT_EQ(out.accents[1].start_ns, 300000000);
  EXPECT_EQ(out.accents[1].end_ns, 500000000);
  gst_structure_free(s);
  // No accents: no accent fields at all (the version 1 structure as before).
  GstStructure* plain = miketalk::utteranceStructureNew(sample(), 0);
  EXPECT_FALSE(gst_structure_has_field(plain, "accent-labels"));
  EXPECT_FALSE(gst_structure_has_field(plain, "accent-ends"));
  gst_structure_free(plain);
  EXPECT_EQ(accentWarning([](GstStructure*) {}), "(accents)");
  EXPECT_EQ(accentWarning([](GstStructure* s) {
              for (const char* f : {"accent-labels", "accent-words", "accent-starts", "accent-ends"})
                gst_structure_remove_field(s, f);
            }),
            "(no accents)");
}

TEST(TimelineEvent, MalformedAccentsAreIgnoredWithAWarningNamingTheField) {
  const std::string p = "miketalk/utterance: ";
  const std::string q = "; the accents are ignored";
  EXPECT_EQ(accentWarning([](GstStructure* s) { gst_structure_remove_field(s, "accent-words"); }),
            p + "field 'accent-words' is missing or not a GstValueArray" + q);
  EXPECT_EQ(accentWarning([](GstStructure* s) {
              setInt64Array(s, "accent-words", {0, 1});
            }),
            p + "field 'accent-words': element 0 is not a gint" + q);
  EXPECT_EQ(
      accentWarning([](GstStructure* s) { setInt64Array(s, "accent-starts", {100000000}); }),
      p +
          "fields 'accent-labels', 'accent-words', 'accent-starts' and 'accent-ends' have 2, 2, 1 and 2 "
          "elements" +
          q);
  EXPECT_EQ(accentWarning([](GstStructure* s) {
              setIntArray(s, "accent-words", {0, 2});
            }),
            p + "field 'accent-words': accent 1 names word 2 of 2" + q);
  EXPECT_EQ(
      accentWarning([](GstStructure* s) {
        setInt64Array(s, "accent-ends", {350000000, 500000000});
      }),
      p +
          "fields 'accent-starts'/'accent-ends': accent 0 [100000000, 350000000] ns is not inside its word 0 "
          "[100000000, 300000000] ns" +
          q);
  EXPECT_EQ(accentWarning([](GstStructure* s) {
              setIntArray(s, "accent-words", {1, 0});
              setInt64Array(s, "accent-starts", {300000000, 100000000});
              setInt64Array(s, "accent-ends", {500000000, 300000000});
            }),
            p + "field 'accent-starts': accent 1 starts before the accent before it" + q);
  EXPECT_EQ(
      accentWarning([](GstStructure* s) { gst_structure_set(s, "accent-ends", G_TYPE_INT64, 5, nullptr); }),
      p + "field 'accent-ends' is missing or not a GstValueArray" + q);
}

TEST(TimelineEvent, OtherEventsAreNotUtteranceEvents) {
  gst_init(nullptr, nullptr);
  GstEvent* eos = gst_event_new_eos();
  EXPECT_FALSE(miketalk::isUtteranceEvent(eos));
  miketalk::UtteranceTimeline out;
  std::string error;
  EXPECT_FALSE(miketalk::parseUtteranceEvent(eos, &out, nullptr, &error));
  EXPECT_EQ(error, "miketalk/utterance: not a sticky custom downstream event of that name");
  gst_event_unref(eos);
  // The right name on a non-sticky event is refused too.
  GstEvent* oob =
      gst_event_new_custom(GST_EVENT_CUSTOM_DOWNSTREAM_OOB, miketalk::utteranceStructureNew(sample(), 0));
  EXPECT_FALSE(miketalk::isUtteranceEvent(oob));
  gst_event_unref(oob);
}

// The parser applies lib's one rule of a well-formed timeline
// (lib/timeline/timeline_rules.h), the one the frame planner applies: at the
// last phone's end, half a sample (31250 ns at 16 kHz) either side of the
// utterance's end, it takes and refuses what the rule does, with its words.
TEST(TimelineEvent, LastPhoneEndBoundaryIsLibsRule) {
  const std::string p = "miketalk/utterance: ";
  const std::pair<gint64, std::string> cases[] = {
      {500000000, "(parsed)"},
      {500031249, "(parsed)"},
      {500031250,
       p + "phone 2 ('ay') ends at 500031250 ns, after the audio's end at 500000000 ns (sample 8000)"},
      {499968750, "(parsed)"},
      {499968749,
       p + "the last phone ('ay') ends at 499968749 ns (sample 7999) but the audio has 8000 samples "
           "(500000000 ns at 16000 Hz); the phones must cover the audio exactly"},
  };
  for (const auto& c : cases) {
    // Not a structured binding: C++17 lambdas cannot capture one (clang refuses).
    const gint64 end = c.first;
    const std::string& expected = c.second;
    EXPECT_EQ(parseError([&](GstStructure* s) {
                setInt64Array(s, "phone-ends", {100000000, 250000000, end});
                setInt64Array(s, "word-ends", {std::min<gint64>(end, 500000000)});
              }),
              expected)
        << end;
    miketalk::UtteranceTimeline t = sample();
    t.phones[2].end_ns = end;
    t.words[0].end_ns = std::min<gint64>(end, 500000000);
    const std::string rule = miketalk::timelineShapeProblem(t);
    EXPECT_EQ(expected, rule.empty() ? "(parsed)" : p + rule) << end;
  }
}
