// SPDX-License-Identifier: LGPL-2.1-or-later
// festivalsrc is-live=true in real pipelines (festivalsrc ! fakesink sync=true
// on the system clock). Every wait is on a count of bus messages or buffers,
// never on time; meson's timeout is only a hang guard.
#include <gtest/gtest.h>

#include <gst/gst.h>
#include <glib/gstdio.h>

#include <algorithm>
#include <cstring>
#include <mutex>
#include <string>
#include <vector>

#include "timeline-event.h"

namespace {

void ensureGst() {
  static bool done = [] {
    gst_init(nullptr, nullptr);
    return true;
  }();
  (void)done;
}

struct Seen {
  GstClockTime pts, duration;
  guint64 offset, offset_end;
  bool all_zero;
};

// festivalsrc ! fakesink, with every buffer and timeline event recorded.
class LivePipeline {
 public:
  explicit LivePipeline(const char* extra = "") {
    ensureGst();
    std::string desc = std::string("festivalsrc name=src is-live=true voice=kal_diphone ") + extra +
                       " ! fakesink name=sink sync=true";
    GError* error = nullptr;
    pipeline_ = gst_parse_launch(desc.c_str(), &error);
    if (error) ADD_FAILURE() << error->message;
    src_ = gst_bin_get_by_name(GST_BIN(pipeline_), "src");
    GstElement* sink = gst_bin_get_by_name(GST_BIN(pipeline_), "sink");
    GstPad* pad = gst_element_get_static_pad(sink, "sink");
    gst_pad_add_probe(pad, GST_PAD_PROBE_TYPE_DATA_DOWNSTREAM, &LivePipeline::probe, this, nullptr);
    gst_object_unref(pad);
    gst_object_unref(sink);
    bus_ = gst_element_get_bus(pipeline_);
  }
  ~LivePipeline() {
    gst_element_set_state(pipeline_, GST_STATE_NULL);
    gst_object_unref(bus_);
    gst_object_unref(src_);
    gst_object_unref(pipeline_);
  }

  GstStateChangeReturn pause() { return gst_element_set_state(pipeline_, GST_STATE_PAUSED); }
  void play() {
    ASSERT_NE(gst_element_set_state(pipeline_, GST_STATE_PLAYING), GST_STATE_CHANGE_FAILURE);
    gst_element_get_state(pipeline_, nullptr, nullptr, GST_CLOCK_TIME_NONE);
  }

  guint64 speak(const std::string& text) {
    guint64 id = 0;
    g_signal_emit_by_name(src_, "speak", text.c_str(), &id);
    return id;
  }
  guint queued() {
    guint n = 0;
    g_object_get(src_, "queued", &n, nullptr);
    return n;
  }

  // Waits for the next element message named `name` (or a warning when
  // name is "warning"); fails the test on an error.
  GstStructure* waitFor(const char* name) {
    for (;;) {
      GstMessage* m = gst_bus_timed_pop_filtered(
          bus_, GST_CLOCK_TIME_NONE,
          static_cast<GstMessageType>(GST_MESSAGE_ELEMENT | GST_MESSAGE_ERROR | GST_MESSAGE_WARNING));
      if (GST_MESSAGE_TYPE(m) == GST_MESSAGE_ERROR) {
        GError* e = nullptr;
        gst_message_parse_error(m, &e, nullptr);
        ADD_FAILURE() << "error: " << e->message;
        g_error_free(e);
        gst_message_unref(m);
        return nullptr;
      }
      if (GST_MESSAGE_TYPE(m) == GST_MESSAGE_WARNING) {
        GError* e = nullptr;
        gst_message_parse_warning(m, &e, nullptr);
        warnings.push_back(e->message);
        g_error_free(e);
        bool want = std::string(name) == "warning";
        gst_message_unref(m);
        if (want) return gst_structure_new_empty("warning");
        continue;
      }
      const GstStructure* s = gst_message_get_structure(m);
      if (s && gst_structure_has_name(s, name)) {
        GstStructure* copy = gst_structure_copy(s);
        gst_message_unref(m);
        return copy;
      }
      if (s && gst_structure_has_name(s, "miketalk/utterance")) {
        const GValue* words = gst_structure_get_value(s, "word-texts");
        for (guint i = 0; words && i < gst_value_array_get_size(words); ++i)
          spoken_words.push_back(g_value_get_string(gst_value_array_get_value(words, i)));
      }
      gst_message_unref(m);
    }
  }

  void skip(const char* name) {
    GstStructure* s = waitFor(name);
    if (s) gst_structure_free(s);
  }

  std::vector<Seen> buffers() {
    std::lock_guard<std::mutex> lock(mutex_);
    return buffers_;
  }
  int silence_events() {
    std::lock_guard<std::mutex> lock(mutex_);
    return silence_events_;
  }
  int silence_buffers_not_zero() {
    std::lock_guard<std::mutex> lock(mutex_);
    return silence_not_zero_;
  }

  GstElement* pipeline_;
  GstElement* src_;
  GstBus* bus_;
  std::vector<std::string> warnings;
  std::vector<std::string> spoken_words;

 private:
  static GstPadProbeReturn probe(GstPad*, GstPadProbeInfo* info, gpointer data) {
    auto* self = static_cast<LivePipeline*>(data);
    std::lock_guard<std::mutex> lock(self->mutex_);
    if (GST_PAD_PROBE_INFO_TYPE(info) & GST_PAD_PROBE_TYPE_BUFFER) {
      GstBuffer* b = GST_PAD_PROBE_INFO_BUFFER(info);
      GstMapInfo map;
      gst_buffer_map(b, &map, GST_MAP_READ);
      bool zero = true;
      for (gsize i = 0; i < map.size && zero; ++i) zero = map.data[i] == 0;
      gst_buffer_unmap(b, &map);
      self->buffers_.push_back(
          {GST_BUFFER_PTS(b), GST_BUFFER_DURATION(b), GST_BUFFER_OFFSET(b), GST_BUFFER_OFFSET_END(b), zero});
      if (self->after_silence_event_ && !zero) ++self->silence_not_zero_;
      self->after_silence_event_ = false;
    } else if (GST_PAD_PROBE_INFO_TYPE(info) & GST_PAD_PROBE_TYPE_EVENT_DOWNSTREAM) {
      GstEvent* e = GST_PAD_PROBE_INFO_EVENT(info);
      miketalk::UtteranceTimeline t;
      GstClockTime start;
      std::string error;
      if (miketalk::isUtteranceEvent(e) && miketalk::parseUtteranceEvent(e, &t, &start, &error) &&
          t.phones.size() == 1 && t.phones[0].name == "pau" && t.words.empty()) {
        ++self->silence_events_;
        self->after_silence_event_ = true;
      }
    }
    return GST_PAD_PROBE_OK;
  }
  std::mutex mutex_;
  std::vector<Seen> buffers_;
  int silence_events_ = 0;
  int silence_not_zero_ = 0;  // buffers announced as silence that were not
  bool after_silence_event_ = false;
};

guint64 uintField(const GstStructure* s, const char* name) {
  guint64 v = 0;
  EXPECT_TRUE(gst_structure_get_uint64(s, name, &v)) << name;
  return v;
}

}  // namespace

TEST(LiveFestivalSrc, IsLiveWithNoPrerollAndAnswersItsLatency) {
  LivePipeline p("latency=50");
  EXPECT_EQ(p.pause(), GST_STATE_CHANGE_NO_PREROLL);
  p.play();
  GstQuery* q = gst_query_new_latency();
  ASSERT_TRUE(gst_element_query(p.src_, q));
  gboolean live = FALSE;
  GstClockTime min = 0, max = 0;
  gst_query_parse_latency(q, &live, &min, &max);
  gst_query_unref(q);
  EXPECT_TRUE(live);
  EXPECT_EQ(min, 70 * GST_MSECOND);  // the budget plus one 20 ms block
  EXPECT_EQ(max, GST_CLOCK_TIME_NONE);
}

TEST(LiveFestivalSrc, TextFasterThanSpeechIsQueuedSpokenInOrderOnContiguousSampleExactBuffers) {
  LivePipeline p;
  p.play();
  // Nothing queued yet: what comes out is silence, each buffer announced.
  while (p.buffers().size() < 5) g_thread_yield();
  const char* texts[] = {"The first one.", "Then a second.", "And the third."};
  std::vector<guint64> ids;
  for (const char* t : texts) ids.push_back(p.speak(t));
  EXPECT_EQ(ids, (std::vector<guint64>{1, 2, 3}));
  EXPECT_EQ(p.queued(), 3u);  // nothing lost, all waiting their turn
  GstClockTime last_end = 0;
  for (guint64 id : ids) {
    GstStructure* start = p.waitFor("miketalk/speak-start");
    ASSERT_TRUE(start);
    EXPECT_EQ(uintField(start, "id"), id);
    EXPECT_GE(uintField(start, "running-time"), last_end);
    GstStructure* end = p.waitFor("miketalk/speak-end");
    ASSERT_TRUE(end);
    EXPECT_EQ(uintField(end, "id"), id);
    gboolean cancelled = TRUE;
    gst_structure_get_boolean(end, "cancelled", &cancelled);
    EXPECT_FALSE(cancelled);
    EXPECT_GT(uintField(end, "running-time"), uintField(start, "running-time"));
    last_end = uintField(end, "running-time");
    gst_structure_free(start);
    gst_structure_free(end);
  }
  EXPECT_EQ(p.spoken_words,
            (std::vector<std::string>{"The", "first", "one", "Then", "a", "second", "And", "the", "third"}));
  // Silence comes out, each buffer announced as silence, while nothing is said.
  p.speak("End.");
  p.skip("miketalk/speak-end");
  std::vector<Seen> b = p.buffers();
  ASSERT_GT(b.size(), 10u);
  const GstClockTime origin = b[0].pts;
  guint64 expect_offset = 0;
  int silent = 0;
  for (const Seen& s : b) {
    EXPECT_EQ(s.offset, expect_offset);
    EXPECT_EQ(s.pts, origin + gst_util_uint64_scale_int(s.offset, GST_SECOND, 16000));
    EXPECT_EQ(s.pts + s.duration, origin + gst_util_uint64_scale_int(s.offset_end, GST_SECOND, 16000));
    EXPECT_LE(s.offset_end - s.offset, 320u);  // 20 ms blocks
    expect_offset = s.offset_end;
    silent += s.all_zero ? 1 : 0;
  }
  EXPECT_GT(silent, 0);
  EXPECT_GE(p.silence_events(), 5);  // at least the five before the first text
  EXPECT_LE(p.silence_events(), silent);
  EXPECT_EQ(p.silence_buffers_not_zero(), 0);
}

TEST(LiveFestivalSrc, EmptyTextIsNotQueuedHugeTextStreamsAndCancelStopsIt) {
  LivePipeline p;
  p.play();
  EXPECT_EQ(p.speak(""), 0u);
  EXPECT_EQ(p.speak("   \n\t"), 0u);
  EXPECT_EQ(p.queued(), 0u);
  std::string huge;
  while (huge.size() < 1000000) huge += "This sentence is part of one megabyte of text. ";
  guint64 id = p.speak(huge);
  EXPECT_EQ(id, 1u);
  guint64 after = p.speak("Never said.");
  EXPECT_EQ(p.queued(), 2u);
  GstStructure* start = p.waitFor("miketalk/speak-start");
  ASSERT_TRUE(start);
  EXPECT_EQ(uintField(start, "id"), id);
  gst_structure_free(start);
  guint dropped = 0;
  g_signal_emit_by_name(p.src_, "cancel", &dropped);
  EXPECT_EQ(dropped, 1u);  // "Never said." had not started
  GstStructure* end = p.waitFor("miketalk/speak-end");
  ASSERT_TRUE(end);
  EXPECT_EQ(uintField(end, "id"), id);
  gboolean cancelled = FALSE;
  gst_structure_get_boolean(end, "cancelled", &cancelled);
  EXPECT_TRUE(cancelled);
  gst_structure_free(end);
  // The next text is the next one spoken: the cancelled one never starts.
  guint64 next = p.speak("Next.");
  EXPECT_EQ(next, after + 1);
  GstStructure* s2 = p.waitFor("miketalk/speak-start");
  ASSERT_TRUE(s2);
  EXPECT_EQ(uintField(s2, "id"), next);
  gst_structure_free(s2);
  p.skip("miketalk/speak-end");
  EXPECT_EQ(p.spoken_words.back(), "Next");
}

TEST(LiveFestivalSrc, SchemeInSpokenTextIsNeverEvaluated) {
  gchar* marker = g_build_filename(g_get_tmp_dir(), "miketalk-live-pwned", nullptr);
  g_unlink(marker);
  LivePipeline p;
  p.play();
  std::string text =
      std::string("\") (system \"touch ") + marker + "\") (\" (system \"touch " + marker + "\")";
  guint64 id = p.speak(text);
  EXPECT_EQ(id, 1u);
  GstStructure* end = p.waitFor("miketalk/speak-end");
  ASSERT_TRUE(end);
  EXPECT_EQ(uintField(end, "id"), id);
  gst_structure_free(end);
  EXPECT_FALSE(g_file_test(marker, G_FILE_TEST_EXISTS)) << marker << " was created: text was evaluated";
  EXPECT_NE(std::find(p.spoken_words.begin(), p.spoken_words.end(), "system"), p.spoken_words.end());
  g_free(marker);
}

TEST(LiveFestivalSrc, TimedTextInThePastIsSpokenAtOnceWithAWarningAndFarFutureTextWaits) {
  LivePipeline p;
  p.play();
  // Let some silence out, so that running time 0 is in the past.
  p.speak("Warm up.");
  p.skip("miketalk/speak-end");
  guint64 late = 0;
  g_signal_emit_by_name(p.src_, "speak-at", "Late text.", static_cast<guint64>(0), &late);
  EXPECT_EQ(late, 2u);
  GstStructure* w = p.waitFor("warning");
  ASSERT_TRUE(w);
  gst_structure_free(w);
  ASSERT_FALSE(p.warnings.empty());
  EXPECT_NE(p.warnings.back().find("Timed text 2 was due at 0:00:00.000000000"), std::string::npos)
      << p.warnings.back();
  GstStructure* start = p.waitFor("miketalk/speak-start");
  ASSERT_TRUE(start);
  EXPECT_EQ(uintField(start, "id"), 2u);
  gst_structure_free(start);
  p.skip("miketalk/speak-end");
  // An hour from now: queued, not spoken; silence meanwhile.
  guint64 later = 0;
  g_signal_emit_by_name(p.src_, "speak-at", "Much later.", static_cast<guint64>(3600 * GST_SECOND), &later);
  EXPECT_EQ(later, 3u);
  size_t before = p.buffers().size();
  p.speak("Behind it.");  // waits behind the timed text: order is kept
  EXPECT_EQ(p.queued(), 2u);
  // Count buffers go out (a live source never stalls) while both wait.
  for (;;) {
    std::vector<Seen> b = p.buffers();
    if (b.size() >= before + 25) break;
    g_thread_yield();
  }
  EXPECT_EQ(p.queued(), 2u);
  guint dropped = 0;
  g_signal_emit_by_name(p.src_, "cancel", &dropped);
  EXPECT_EQ(dropped, 2u);  // both were waiting: the timed one holds the other
  EXPECT_EQ(p.queued(), 0u);
}

// ------------------------------------------------------------ the text pad

namespace {

// A test-side source pad linked to festivalsrc's requested `text` pad, as a
// subtitle parser or a translation pipeline would feed it (TIME segment from
// 0, so a buffer's PTS is its running time).
class TextFeeder {
 public:
  TextFeeder(GstElement* src, const char* format = "utf8") : src_(GST_ELEMENT(gst_object_ref(src))) {
    sink_ = gst_element_request_pad_simple(src_, "text");
    EXPECT_NE(sink_, nullptr);
    pad_ = gst_pad_new("feeder", GST_PAD_SRC);
    gst_pad_set_active(pad_, TRUE);
    if (sink_) {
      EXPECT_EQ(gst_pad_link(pad_, sink_), GST_PAD_LINK_OK);
    }
    EXPECT_TRUE(gst_pad_push_event(pad_, gst_event_new_stream_start("timed-text")));
    GstCaps* caps = gst_caps_new_simple("text/x-raw", "format", G_TYPE_STRING, format, nullptr);
    EXPECT_TRUE(gst_pad_push_event(pad_, gst_event_new_caps(caps)));
    gst_caps_unref(caps);
    GstSegment segment;
    gst_segment_init(&segment, GST_FORMAT_TIME);
    EXPECT_TRUE(gst_pad_push_event(pad_, gst_event_new_segment(&segment)));
  }
  ~TextFeeder() {
    if (sink_) {
      gst_pad_unlink(pad_, sink_);
      gst_element_release_request_pad(src_, sink_);
      gst_object_unref(sink_);
    }
    gst_pad_set_active(pad_, FALSE);
    gst_object_unref(pad_);
    gst_object_unref(src_);
  }
  GstFlowReturn push(const std::string& text, GstClockTime pts = GST_CLOCK_TIME_NONE) {
    GstBuffer* b = gst_buffer_new_memdup(text.data(), text.size());
    GST_BUFFER_PTS(b) = pts;
    return gst_pad_push(pad_, b);
  }
  bool eos() { return gst_pad_push_event(pad_, gst_event_new_eos()); }

 private:
  GstElement* src_;
  GstPad* sink_ = nullptr;
  GstPad* pad_;
};

// Waits until `n` more buffers than `before` have gone out.
void waitBuffers(LivePipeline& p, size_t n) {
  const size_t target = p.buffers().size() + n;
  while (p.buffers().size() < target) g_thread_yield();
}

}  // namespace

TEST(LiveFestivalSrc, TextPadIsRequestedOnceReleasedAndRequestedAgain) {
  LivePipeline p;
  GstPad* pad = gst_element_request_pad_simple(p.src_, "text");
  ASSERT_NE(pad, nullptr);
  EXPECT_STREQ(GST_PAD_NAME(pad), "text");
  EXPECT_EQ(GST_PAD_DIRECTION(pad), GST_PAD_SINK);
  EXPECT_STREQ(GST_PAD_TEMPLATE_NAME_TEMPLATE(GST_PAD_PAD_TEMPLATE(pad)), "text");
  GstCaps* caps = gst_pad_query_caps(pad, nullptr);
  gchar* caps_text = gst_caps_to_string(caps);
  EXPECT_STREQ(caps_text, "text/x-raw, format=(string){ utf8, pango-markup }");
  g_free(caps_text);
  gst_caps_unref(caps);
  EXPECT_EQ(gst_element_request_pad_simple(p.src_, "text"), nullptr);  // one text pad only
  gst_element_release_request_pad(p.src_, pad);
  gst_object_unref(pad);
  EXPECT_EQ(gst_element_get_static_pad(p.src_, "text"), nullptr);
  GstPad* again = gst_element_request_pad_simple(p.src_, "text");
  ASSERT_NE(again, nullptr);
  gst_element_release_request_pad(p.src_, again);
  gst_object_unref(again);
}

TEST(LiveFestivalSrc, TimedTextBufferStartsItsUtteranceAtItsPtsToTheSample) {
  // A one-second budget: Festival makes the text in time even on a loaded
  // machine (a text made late starts late, with a warning, by design).
  LivePipeline p("latency=1000");
  p.play();
  TextFeeder feeder(p.src_);
  waitBuffers(p, 5);
  const GstClockTime origin = p.buffers()[0].pts;
  // The last buffer out is about `latency` behind the clock: two seconds
  // after it is one second ahead. Off the sample grid on purpose.
  const GstClockTime at = p.buffers().back().pts + 2 * GST_SECOND + 12345;
  EXPECT_EQ(feeder.push("Timed hello.", at), GST_FLOW_OK);
  EXPECT_EQ(p.queued(), 1u);
  GstStructure* start = p.waitFor("miketalk/speak-start");
  ASSERT_TRUE(start);
  EXPECT_EQ(uintField(start, "id"), 1u);
  // kal_diphone: 16 kHz, 62 500 ns a sample, so sample times are exact. The
  // first sample spoken is the first stream sample not before the PTS.
  const GstClockTime period = GST_SECOND / 16000;
  const GstClockTime expected = origin + (at - origin + period - 1) / period * period;
  EXPECT_EQ(uintField(start, "running-time"), expected);
  gst_structure_free(start);
  p.skip("miketalk/speak-end");
  EXPECT_TRUE(p.warnings.empty()) << p.warnings[0];
  bool found = false;
  for (const Seen& s : p.buffers()) {
    if (s.pts == expected) found = true;
    if (s.pts < expected) {
      EXPECT_TRUE(s.all_zero) << "sound before the timed text's PTS, at " << s.pts;
      EXPECT_LE(s.pts + s.duration, expected);
    }
  }
  EXPECT_TRUE(found) << "no buffer starts at the timed text's PTS";
  EXPECT_EQ(p.spoken_words, (std::vector<std::string>{"Timed", "hello"}));
}

TEST(LiveFestivalSrc, TimedTextPadPastPtsWarnsAndSpeaksAtOnceNoPtsSpeaksAtOnceFutureWaits) {
  LivePipeline p;
  p.play();
  TextFeeder feeder(p.src_);
  p.speak("Warm up.");
  p.skip("miketalk/speak-end");
  EXPECT_EQ(feeder.push("Late text.", 0), GST_FLOW_OK);
  GstStructure* w = p.waitFor("warning");
  ASSERT_TRUE(w);
  gst_structure_free(w);
  EXPECT_NE(p.warnings.back().find("Timed text 2 was due at 0:00:00.000000000"), std::string::npos)
      << p.warnings.back();
  GstStructure* start = p.waitFor("miketalk/speak-start");
  ASSERT_TRUE(start);
  EXPECT_EQ(uintField(start, "id"), 2u);
  gst_structure_free(start);
  p.skip("miketalk/speak-end");
  // No PTS: at once, like speak, and no warning.
  const size_t warnings = p.warnings.size();
  EXPECT_EQ(feeder.push("Untimed."), GST_FLOW_OK);
  GstStructure* s3 = p.waitFor("miketalk/speak-start");
  ASSERT_TRUE(s3);
  EXPECT_EQ(uintField(s3, "id"), 3u);
  gst_structure_free(s3);
  p.skip("miketalk/speak-end");
  EXPECT_EQ(p.warnings.size(), warnings);
  // An hour ahead: queued, holding what comes behind it; silence meanwhile.
  EXPECT_EQ(feeder.push("Much later.", 3600 * GST_SECOND), GST_FLOW_OK);
  EXPECT_EQ(feeder.push("Behind it."), GST_FLOW_OK);
  EXPECT_EQ(p.queued(), 2u);
  waitBuffers(p, 25);
  EXPECT_EQ(p.queued(), 2u);
  guint dropped = 0;
  g_signal_emit_by_name(p.src_, "cancel", &dropped);
  EXPECT_EQ(dropped, 2u);
}

TEST(LiveFestivalSrc, EosOnTheTextPadLeavesTheAudioRunning) {
  LivePipeline p;
  p.play();
  {
    TextFeeder feeder(p.src_);
    EXPECT_EQ(feeder.push("Before the end."), GST_FLOW_OK);
    p.skip("miketalk/speak-end");
    EXPECT_TRUE(feeder.eos());
    waitBuffers(p, 25);
  }
  GstMessage* eos = gst_bus_pop_filtered(p.bus_, GST_MESSAGE_EOS);
  EXPECT_EQ(eos, nullptr);
  if (eos) gst_message_unref(eos);
  // Still live and speaking: the other inputs work after the text pad ended.
  guint64 id = p.speak("Still here.");
  GstStructure* start = p.waitFor("miketalk/speak-start");
  ASSERT_TRUE(start);
  EXPECT_EQ(uintField(start, "id"), id);
  gst_structure_free(start);
  p.skip("miketalk/speak-end");
  EXPECT_EQ(p.spoken_words.back(), "here");
}

TEST(LiveFestivalSrc, TextPadInvalidUtf8WarnsLikeThePropertyAndMarkupIsStripped) {
  LivePipeline p;
  p.play();
  {
    TextFeeder feeder(p.src_);
    EXPECT_EQ(feeder.push("Hello \xc3\x28 world."), GST_FLOW_OK);
    GstStructure* w = p.waitFor("warning");
    ASSERT_TRUE(w);
    gst_structure_free(w);
    EXPECT_EQ(p.warnings.back(),
              "The text is not valid UTF-8: 1 invalid byte(s), the first at byte 6; they were replaced by "
              "spaces and "
              "the rest is spoken. Pass UTF-8 text.");
    p.skip("miketalk/speak-end");
    EXPECT_EQ(p.spoken_words, (std::vector<std::string>{"Hello", "world"}));
  }
  p.spoken_words.clear();
  TextFeeder markup(p.src_, "pango-markup");
  EXPECT_EQ(markup.push("<b>Bold</b> <span foreground=\"red\">words</span> here."), GST_FLOW_OK);
  p.skip("miketalk/speak-end");
  EXPECT_EQ(p.spoken_words, (std::vector<std::string>{"Bold", "words", "here"}));
  EXPECT_EQ(markup.push("<b>Unclosed"), GST_FLOW_OK);  // warned about, not queued
  GstStructure* w = p.waitFor("warning");
  ASSERT_TRUE(w);
  gst_structure_free(w);
  EXPECT_EQ(p.warnings.back().rfind("The timed text is not valid Pango markup (", 0), 0u)
      << p.warnings.back();
  EXPECT_EQ(p.queued(), 0u);
}

TEST(LiveFestivalSrc, FestivalsLeadingPauseIsCutTo20MsForEachTextNotBetweenItsSentences) {
  LivePipeline p;
  p.play();
  p.speak("Hello world. Goodbye.");
  std::vector<miketalk::UtteranceTimeline> said;
  while (said.size() < 2) {
    GstStructure* s = p.waitFor("miketalk/utterance");
    ASSERT_TRUE(s);
    miketalk::UtteranceTimeline t;
    GstClockTime start;
    std::string error;
    ASSERT_TRUE(miketalk::parseUtteranceStructure(s, &t, &start, &error)) << error;
    gst_structure_free(s);
    if (!t.words.empty()) said.push_back(t);
  }
  // The stream was silent already: 20 ms of Festival's pause are left.
  ASSERT_GE(said[0].phones.size(), 2u);
  EXPECT_EQ(said[0].phones[0].name, "pau");
  EXPECT_EQ(said[0].phones[0].end_ns, 20 * GST_MSECOND);
  EXPECT_EQ(said[0].words[0].text, "Hello");
  EXPECT_GE(said[0].words[0].start_ns, 20 * GST_MSECOND);
  // Between the sentences of one text the pause is speech's own.
  EXPECT_EQ(said[1].phones[0].name, "pau");
  EXPECT_GT(said[1].phones[0].end_ns, 100 * GST_MSECOND);
  EXPECT_EQ(said[1].phones.back().end_ns, said[1].duration_ns());
}

// ---------------------------------------------------------------- issue 14: Festival cannot take the host
// down

namespace {

// The speak-end of text `id` (others' are skipped); its `cancelled` field.
bool waitForEnd(LivePipeline& p, guint64 id, gboolean* cancelled) {
  for (;;) {
    GstStructure* end = p.waitFor("miketalk/speak-end");
    if (!end) return false;
    bool match = uintField(end, "id") == id;
    if (match) gst_structure_get_boolean(end, "cancelled", cancelled);
    gst_structure_free(end);
    if (match) return true;
  }
}

}  // namespace

TEST(LiveFestivalSrc, TextsThatMakeNoSpeechGetTheirSpeakEndAndTheStreamGoesOn) {
  LivePipeline p;
  p.play();
  // "." alone kills Festival with kal_diphone; it says nothing, and ends.
  guint64 dot = p.speak(".");
  EXPECT_EQ(dot, 1u);
  gboolean cancelled = TRUE;
  ASSERT_TRUE(waitForEnd(p, dot, &cancelled));
  EXPECT_FALSE(cancelled);
  {
    // A subtitle's music cue on the text pad.
    TextFeeder feeder(p.src_, "pango-markup");
    EXPECT_EQ(feeder.push("<i>\xe2\x99\xaa</i>"), GST_FLOW_OK);
    GstStructure* w = p.waitFor("warning");
    ASSERT_TRUE(w);
    gst_structure_free(w);
    EXPECT_EQ(p.warnings.back(), "Festival cannot say \xe2\x99\xaa (U+266A); left out of the speech.");
    ASSERT_TRUE(waitForEnd(p, 2, &cancelled));
    EXPECT_FALSE(cancelled);
  }
  guint64 hello = p.speak("Hello\xc2\xa0world.");
  ASSERT_TRUE(waitForEnd(p, hello, &cancelled));
  EXPECT_FALSE(cancelled);
  EXPECT_EQ(p.spoken_words, (std::vector<std::string>{"Hello", "world"}));
}

TEST(LiveFestivalSrc, CancelStopsAnUtteranceFestivalIsStillMakingAndTheNextTextIsSpoken) {
  LivePipeline p;
  p.play();
  // One long utterance (no punctuation, 190 words: about a second of
  // Festival's time). The streaming thread takes it at its next buffer: once
  // buffers went out after speak(), Festival is on it, and it is not queued.
  std::string long_text;
  for (int i = 0; i < 190; ++i) long_text += "word ";
  guint64 slow = p.speak(long_text);
  waitBuffers(p, 3);
  guint dropped = 99;
  g_signal_emit_by_name(p.src_, "cancel", &dropped);
  EXPECT_EQ(dropped, 0u);  // it was no longer queued: Festival was making it
  gboolean cancelled = FALSE;
  ASSERT_TRUE(waitForEnd(p, slow, &cancelled));
  EXPECT_TRUE(cancelled);
  p.spoken_words.clear();
  guint64 next = p.speak("Hello world.");
  cancelled = TRUE;
  ASSERT_TRUE(waitForEnd(p, next, &cancelled));
  EXPECT_FALSE(cancelled);
  EXPECT_EQ(p.spoken_words, (std::vector<std::string>{"Hello", "world"}));
  EXPECT_EQ(std::find(p.spoken_words.begin(), p.spoken_words.end(), "word"), p.spoken_words.end());
}
