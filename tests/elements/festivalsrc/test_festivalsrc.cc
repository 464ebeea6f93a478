// SPDX-License-Identifier: LGPL-2.1-or-later
// festivalsrc through GstHarness, with the plugin loaded from the build tree
// (element_test_env). Every item the element pushes is logged in order by a
// probe on the harness's sink pad, so that event/buffer order is checked.
#include <gtest/gtest.h>

#include <gst/check/gstharness.h>
#include <gst/gst.h>
#include <glib/gstdio.h>
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <cstring>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "timeline-event.h"

namespace {

const char* kThree = "The first sentence is here. The second sentence is here. The third sentence ends it.";

// GStreamer is initialised once for the whole binary, before any test, so
// that each test also runs alone (--gtest_filter).
class GstEnvironment : public ::testing::Environment {
 public:
  void SetUp() override { gst_init(nullptr, nullptr); }
};
const ::testing::Environment* const kGstEnvironment = ::testing::AddGlobalTestEnvironment(new GstEnvironment);

struct Item {
  enum Kind { kBuffer, kUtterance, kCaps, kSegment, kFlushStop, kEos, kOther } kind = kOther;
  // kBuffer
  GstClockTime pts = GST_CLOCK_TIME_NONE, duration = GST_CLOCK_TIME_NONE;
  guint64 offset = 0, offset_end = 0;
  std::vector<int16_t> samples;
  // kUtterance
  miketalk::UtteranceTimeline timeline;
  GstClockTime stream_start = 0;
  // kCaps
  int rate = 0;
  // kSegment
  GstClockTime segment_start = 0;
};

class Recorder {
 public:
  explicit Recorder(GstHarness* h) {
    gst_pad_add_probe(h->sinkpad, GST_PAD_PROBE_TYPE_DATA_DOWNSTREAM, &Recorder::probe, this, nullptr);
    bus_ = gst_bus_new();
    gst_element_set_bus(h->element, bus_);
  }
  // May outlive the harness: the element keeps its own reference to the bus.
  // The messages a test did not take hold the element that posted them, and
  // the element holds the bus: flushing drops them, or neither is ever freed
  // (the leaks tracer found every harness's bin alive at exit).
  ~Recorder() {
    gst_bus_set_flushing(bus_, TRUE);
    gst_object_unref(bus_);
  }

  std::vector<Item> items() {
    std::lock_guard<std::mutex> lock(mutex_);
    return items_;
  }
  void clear() {
    std::lock_guard<std::mutex> lock(mutex_);
    items_.clear();
  }
  // Waits until `count` EOS events have passed since the start (the
  // harness's own pull_until_eos only knows the first one).
  bool waitEos(size_t count) {
    std::unique_lock<std::mutex> lock(mutex_);
    return changed_.wait_for(lock, std::chrono::seconds(60), [&] { return eos_seen_ >= count; });
  }
  // Waits until more than `count` buffers have passed since the start.
  bool waitBuffersAbove(size_t count) {
    std::unique_lock<std::mutex> lock(mutex_);
    return changed_.wait_for(lock, std::chrono::seconds(60), [&] { return buffers_seen_ > count; });
  }
  size_t buffersSeen() {
    std::lock_guard<std::mutex> lock(mutex_);
    return buffers_seen_;
  }
  // Utterance events seen since the start (clear() does not reset it).
  size_t utteranceCount() {
    std::lock_guard<std::mutex> lock(mutex_);
    return utterances_seen_;
  }
  // Messages of `type` on the element's bus, taken off the bus.
  std::vector<GstMessage*> messages(GstMessageType type) {
    std::vector<GstMessage*> out;
    while (GstMessage* m = gst_bus_pop_filtered(bus_, type)) out.push_back(m);
    return out;
  }
  std::string parseErrors() {
    std::lock_guard<std::mutex> lock(mutex_);
    return parse_errors_;
  }

 private:
  static GstPadProbeReturn probe(GstPad*, GstPadProbeInfo* info, gpointer data) {
    Recorder* self = static_cast<Recorder*>(data);
    Item item;
    if (GST_PAD_PROBE_INFO_TYPE(info) & GST_PAD_PROBE_TYPE_BUFFER) {
      GstBuffer* b = GST_PAD_PROBE_INFO_BUFFER(info);
      item.kind = Item::kBuffer;
      item.pts = GST_BUFFER_PTS(b);
      item.duration = GST_BUFFER_DURATION(b);
      item.offset = GST_BUFFER_OFFSET(b);
      item.offset_end = GST_BUFFER_OFFSET_END(b);
      item.samples.resize(gst_buffer_get_size(b) / 2);
      gst_buffer_extract(b, 0, item.samples.data(), item.samples.size() * 2);
    } else if (GST_PAD_PROBE_INFO_TYPE(info) & GST_PAD_PROBE_TYPE_EVENT_DOWNSTREAM) {
      GstEvent* e = GST_PAD_PROBE_INFO_EVENT(info);
      switch (GST_EVENT_TYPE(e)) {
        case GST_EVENT_CAPS: {
          GstCaps* caps;
          gst_event_parse_caps(e, &caps);
          item.kind = Item::kCaps;
          gst_structure_get_int(gst_caps_get_structure(caps, 0), "rate", &item.rate);
          break;
        }
        case GST_EVENT_SEGMENT: {
          const GstSegment* segment;
          gst_event_parse_segment(e, &segment);
          item.kind = Item::kSegment;
          item.segment_start = segment->start;
          break;
        }
        case GST_EVENT_FLUSH_STOP:
          item.kind = Item::kFlushStop;
          break;
        case GST_EVENT_EOS:
          item.kind = Item::kEos;
          break;
        default:
          if (miketalk::isUtteranceEvent(e)) {
            std::string error;
            item.kind = Item::kUtterance;
            if (!miketalk::parseUtteranceEvent(e, &item.timeline, &item.stream_start, &error)) {
              std::lock_guard<std::mutex> lock(self->mutex_);
              self->parse_errors_ += error + "\n";
            }
          }
          break;
      }
    }
    std::lock_guard<std::mutex> lock(self->mutex_);
    if (item.kind == Item::kUtterance) ++self->utterances_seen_;
    if (item.kind == Item::kEos) ++self->eos_seen_;
    if (item.kind == Item::kBuffer) ++self->buffers_seen_;
    self->items_.push_back(std::move(item));
    self->changed_.notify_all();
    return GST_PAD_PROBE_OK;
  }

  GstBus* bus_;
  std::mutex mutex_;
  std::vector<Item> items_;
  std::string parse_errors_;
  size_t utterances_seen_ = 0;
  size_t eos_seen_ = 0;
  size_t buffers_seen_ = 0;
  std::condition_variable changed_;
};

// The festivalsrc inside the harness's bin (borrowed: the bin holds it).
GstElement* el(GstHarness* h) {
  GstElement* e = gst_bin_get_by_name(GST_BIN(h->element), "festival");
  gst_object_unref(e);
  return e;
}

// festivalsrc has a request sink pad template (`text`), and GstHarness sets
// any element with a sink template PLAYING as soon as it is added, before a
// test could set the text. Wrapped in a bin (which has no pad templates, and
// only a ghost src pad), it waits for gst_harness_play() as a source should.
GstHarness* newSource(const char* text, const char* voice = "kal_diphone") {
  GstHarness* h = gst_harness_new_parse("festivalsrc name=festival");
  g_object_set(el(h), "text", text, nullptr);
  if (voice) g_object_set(el(h), "voice", voice, nullptr);
  return h;
}

// Pulls until EOS; false on the harness's 60 s timeout.
bool drainToEos(GstHarness* h) {
  for (;;) {
    GstBuffer* b = nullptr;
    if (!gst_harness_pull_until_eos(h, &b)) return false;
    if (b == nullptr) return true;
    gst_buffer_unref(b);
  }
}

struct Stream {
  int rate = 0;
  std::vector<Item> utterances;  // the events
  std::vector<int16_t> samples;  // every buffer, in order
};

// The utterances and audio of a log from its last segment on.
Stream streamOf(const std::vector<Item>& items) {
  Stream s;
  for (const Item& i : items) {
    if (i.kind == Item::kCaps) s.rate = i.rate;
    if (i.kind == Item::kUtterance) s.utterances.push_back(i);
    if (i.kind == Item::kBuffer) s.samples.insert(s.samples.end(), i.samples.begin(), i.samples.end());
  }
  return s;
}

Stream referenceRun(const char* text, const char* voice = "kal_diphone") {
  GstHarness* h = newSource(text, voice);
  Recorder rec(h);
  gst_harness_play(h);
  EXPECT_TRUE(drainToEos(h));
  Stream s = streamOf(rec.items());
  gst_harness_teardown(h);
  return s;
}

GstClockTime sampleTime(guint64 sample, int rate) {
  return gst_util_uint64_scale_int(sample, GST_SECOND, rate);
}

std::string errorText(GstMessage* m) {
  GError* error = nullptr;
  gchar* debug = nullptr;
  if (GST_MESSAGE_TYPE(m) == GST_MESSAGE_ERROR)
    gst_message_parse_error(m, &error, &debug);
  else
    gst_message_parse_warning(m, &error, &debug);
  std::string text = error ? error->message : "";
  g_clear_error(&error);
  g_free(debug);
  return text;
}

size_t residentBytes() {
  long pages = 0, resident = 0;
  FILE* f = fopen("/proc/self/statm", "r");
  if (f) {
    if (fscanf(f, "%ld %ld", &pages, &resident) != 2) resident = 0;
    fclose(f);
  }
  return static_cast<size_t>(resident) * static_cast<size_t>(sysconf(_SC_PAGESIZE));
}

void unrefAll(std::vector<GstMessage*>& messages) {
  for (GstMessage* m : messages) gst_message_unref(m);
  messages.clear();
}

}  // namespace

TEST(FestivalSrc, BuffersAreSampleExactAndEachUtteranceIsAnnouncedFirst) {
  GstHarness* h = newSource(kThree);
  Recorder rec(h);
  gst_harness_play(h);
  ASSERT_TRUE(drainToEos(h));
  std::vector<Item> items = rec.items();
  EXPECT_EQ(rec.parseErrors(), "");

  int rate = 0;
  bool segment_seen = false;
  guint64 next_offset = 0;
  std::vector<Item> events;
  std::optional<Item> open_utterance;  // the last event, until its samples are all seen
  int64_t samples_of_open = 0;
  for (size_t i = 0; i < items.size(); ++i) {
    const Item& it = items[i];
    if (it.kind == Item::kCaps) rate = it.rate;
    if (it.kind == Item::kSegment) {
      segment_seen = true;
      EXPECT_EQ(it.segment_start, 0u);
    }
    if (it.kind == Item::kUtterance) {
      ASSERT_TRUE(segment_seen) << "the utterance event comes after the segment";
      ASSERT_NE(rate, 0) << "and after the caps";
      if (open_utterance) {
        EXPECT_EQ(samples_of_open, open_utterance->timeline.samples);
      }
      // The very next item is the utterance's first buffer, at its first sample.
      ASSERT_LT(i + 1, items.size());
      ASSERT_EQ(items[i + 1].kind, Item::kBuffer);
      EXPECT_EQ(items[i + 1].offset, next_offset);
      EXPECT_EQ(it.stream_start, sampleTime(next_offset, rate));
      EXPECT_EQ(it.timeline.sample_rate, rate);
      EXPECT_EQ(it.timeline.id, events.size());
      EXPECT_EQ(it.timeline.voice, "kal_diphone");
      EXPECT_EQ(it.timeline.phone_set, "radio");
      // Phones contiguous and covering the utterance's audio to the sample.
      ASSERT_FALSE(it.timeline.phones.empty());
      EXPECT_EQ(it.timeline.phones.front().start_ns, 0);
      for (size_t p = 1; p < it.timeline.phones.size(); ++p)
        EXPECT_EQ(it.timeline.phones[p].start_ns, it.timeline.phones[p - 1].end_ns);
      EXPECT_EQ(it.timeline.phones.back().end_ns,
                static_cast<int64_t>(sampleTime(it.timeline.samples, rate)));
      events.push_back(it);
      open_utterance = it;
      samples_of_open = 0;
    }
    if (it.kind == Item::kBuffer) {
      ASSERT_TRUE(open_utterance.has_value()) << "no buffer before the first utterance event";
      EXPECT_EQ(it.offset, next_offset);
      EXPECT_EQ(it.offset_end, it.offset + it.samples.size());
      EXPECT_EQ(it.pts, sampleTime(it.offset, rate));
      EXPECT_EQ(it.duration, sampleTime(it.offset_end, rate) - sampleTime(it.offset, rate));
      samples_of_open += static_cast<int64_t>(it.samples.size());
      EXPECT_LE(samples_of_open, open_utterance->timeline.samples) << "a buffer never spans two utterances";
      next_offset = it.offset_end;
    }
  }
  EXPECT_EQ(rate, 16000);
  ASSERT_EQ(events.size(), 3u);
  EXPECT_EQ(samples_of_open, events.back().timeline.samples);
  ASSERT_EQ(items.back().kind, Item::kEos);
  EXPECT_EQ(events[1].timeline.words[1].text, "second");

  // The same structures as element messages, in order (after the one that
  // said Festival was up).
  std::vector<GstMessage*> messages = rec.messages(GST_MESSAGE_ELEMENT);
  ASSERT_FALSE(messages.empty());
  EXPECT_TRUE(gst_message_has_name(messages.front(), "miketalk/festival-ready"));
  gst_message_unref(messages.front());
  messages.erase(messages.begin());
  ASSERT_EQ(messages.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    miketalk::UtteranceTimeline t;
    GstClockTime start = 0;
    std::string error;
    ASSERT_TRUE(miketalk::parseUtteranceStructure(gst_message_get_structure(messages[i]), &t, &start, &error))
        << error;
    EXPECT_EQ(start, events[i].stream_start);
    EXPECT_EQ(t.samples, events[i].timeline.samples);
    EXPECT_EQ(t.phones.size(), events[i].timeline.phones.size());
  }
  unrefAll(messages);
  std::vector<GstMessage*> errors =
      rec.messages(static_cast<GstMessageType>(GST_MESSAGE_ERROR | GST_MESSAGE_WARNING));
  EXPECT_TRUE(errors.empty());
  unrefAll(errors);

  // The last utterance's event stays on the pad for pads linked later.
  GstPad* src = gst_element_get_static_pad(el(h), "src");
  GstEvent* sticky = gst_pad_get_sticky_event(src, GST_EVENT_CUSTOM_DOWNSTREAM_STICKY, 0);
  ASSERT_NE(sticky, nullptr);
  miketalk::UtteranceTimeline last;
  std::string sticky_error;
  EXPECT_TRUE(miketalk::parseUtteranceEvent(sticky, &last, nullptr, &sticky_error)) << sticky_error;
  EXPECT_EQ(last.id, 2u);
  gst_event_unref(sticky);
  gst_object_unref(src);

  // Duration and position in TIME once the whole text is known.
  gint64 duration = -1, position = -1;
  EXPECT_TRUE(gst_element_query_duration(el(h), GST_FORMAT_TIME, &duration));
  EXPECT_EQ(duration, static_cast<gint64>(sampleTime(next_offset, rate)));
  EXPECT_TRUE(gst_element_query_position(el(h), GST_FORMAT_TIME, &position));
  EXPECT_EQ(position, duration);
  gst_harness_teardown(h);
}

TEST(FestivalSrc, DefaultVoiceIsAutoResolvedToTheUsHtsVoiceAt32kHzAndListsTheVoices) {
  GstHarness* h = newSource("Hello world.", nullptr);
  gchar* voice = nullptr;
  gchar* voices = nullptr;
  g_object_get(el(h), "voice", &voice, "voices", &voices, nullptr);
  EXPECT_STREQ(voice, "auto");
  EXPECT_STREQ(voices, "cmu_us_slt_arctic_hts,kal_diphone");
  g_free(voice);
  g_free(voices);
  Recorder rec(h);
  gst_harness_play(h);
  ASSERT_TRUE(drainToEos(h));
  Stream s = streamOf(rec.items());
  EXPECT_EQ(s.rate, 32000);
  ASSERT_EQ(s.utterances.size(), 1u);
  EXPECT_EQ(s.utterances[0].timeline.voice, "cmu_us_slt_arctic_hts");
  EXPECT_EQ(static_cast<int64_t>(s.samples.size()), s.utterances[0].timeline.samples);
  gst_harness_teardown(h);
}

TEST(FestivalSrc, EmptyAndWhitespaceTextGiveEosWithoutError) {
  for (const char* text : {"", "   \n\t  "}) {
    GstHarness* h = newSource(text);
    Recorder rec(h);
    gst_harness_play(h);
    ASSERT_TRUE(drainToEos(h));
    Stream s = streamOf(rec.items());
    EXPECT_TRUE(s.samples.empty());
    EXPECT_TRUE(s.utterances.empty());
    std::vector<GstMessage*> errors =
        rec.messages(static_cast<GstMessageType>(GST_MESSAGE_ERROR | GST_MESSAGE_WARNING));
    EXPECT_TRUE(errors.empty());
    unrefAll(errors);
    gst_harness_teardown(h);
  }
}

TEST(FestivalSrc, SchemeInTheTextIsSpokenNeverEvaluated) {
  gchar* dir = g_dir_make_tmp("festivalsrc-XXXXXX", nullptr);
  const std::string marker = std::string(dir) + "/pwned";
  g_free(dir);
  const std::vector<std::string> texts = {
      "\") (system \"touch " + marker + "\") (\"",
      "(system \"touch " + marker + "\"",
      "\\\") (system \\\"touch " + marker + "\\\") (\\\"",
      "))))) (system \"touch " + marker + "\") (((((",
  };
  for (const std::string& text : texts) {
    GstHarness* h = newSource(text.c_str());
    Recorder rec(h);
    gst_harness_play(h);
    ASSERT_TRUE(drainToEos(h));
    Stream s = streamOf(rec.items());
    EXPECT_FALSE(s.samples.empty()) << text;  // spoken as text
    EXPECT_FALSE(g_file_test(marker.c_str(), G_FILE_TEST_EXISTS)) << text;
    gst_harness_teardown(h);
  }
}

TEST(FestivalSrc, InvalidUtf8WarnsAndSpeaksTheValidPart) {
  GstHarness* h = newSource("Hello \xc3\x28 world.");
  Recorder rec(h);
  gst_harness_play(h);
  ASSERT_TRUE(drainToEos(h));
  std::vector<GstMessage*> warnings = rec.messages(GST_MESSAGE_WARNING);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_EQ(
      errorText(warnings[0]),
      "The text is not valid UTF-8: 1 invalid byte(s), the first at byte 6; they were replaced by spaces and "
      "the rest is spoken. Pass UTF-8 text.");
  unrefAll(warnings);
  Stream s = streamOf(rec.items());
  ASSERT_EQ(s.utterances.size(), 1u);
  std::vector<std::string> words;
  for (const auto& w : s.utterances[0].timeline.words) words.push_back(w.text);
  // U+0028 after the stray 0xC3 is valid: "(", which Festival drops as punctuation.
  EXPECT_EQ(words, (std::vector<std::string>{"Hello", "world"}));
  gst_harness_teardown(h);
}

TEST(FestivalSrc, UnknownOrSchemeVoiceFailsTheStateChangeListingTheVoices) {
  for (const char* voice : {"nope", "kal_diphone) (system \"true\""}) {
    GstHarness* h = newSource("Hello.", voice);
    Recorder rec(h);
    EXPECT_EQ(gst_element_set_state(h->element, GST_STATE_PAUSED), GST_STATE_CHANGE_FAILURE);
    // Ours, then GstBaseSrc's generic "Failed to start" fallback.
    std::vector<GstMessage*> errors = rec.messages(GST_MESSAGE_ERROR);
    ASSERT_GE(errors.size(), 1u);
    EXPECT_EQ(errorText(errors[0]),
              std::string("Unknown voice \"") + voice +
                  "\". Installed voices: cmu_us_slt_arctic_hts, kal_diphone. Set the voice to "
                  "one of them.");
    unrefAll(errors);
    gst_element_set_state(h->element, GST_STATE_NULL);
    gst_harness_teardown(h);
  }
}

namespace {
// Into the test's own vector (a global one kept the last run's lines under --gtest_repeat).
void captureLog(const gchar*, GLogLevelFlags, const gchar* message, gpointer logged) {
  static_cast<std::vector<std::string>*>(logged)->push_back(message);
}
}  // namespace

TEST(FestivalSrc, RateOutOfRangeIsRefusedByThePropertyRange) {
  GstHarness* h = newSource("Hello.");
  std::vector<std::string> logged;
  guint handler = g_log_set_handler("GLib-GObject", G_LOG_LEVEL_WARNING, captureLog, &logged);
  g_object_set(el(h), "rate", 5.0, nullptr);
  g_object_set(el(h), "rate", 0.1, nullptr);
  g_log_remove_handler("GLib-GObject", handler);
  ASSERT_EQ(logged.size(), 2u);
  EXPECT_EQ(logged[0],
            "value \"5.000000\" of type 'gdouble' is invalid or out of range for property 'rate' of type "
            "'gdouble'");
  EXPECT_EQ(logged[1],
            "value \"0.100000\" of type 'gdouble' is invalid or out of range for property 'rate' of type "
            "'gdouble'");
  gdouble rate = 0;
  g_object_get(el(h), "rate", &rate, nullptr);
  EXPECT_EQ(rate, 1.0);
  GParamSpecDouble* spec =
      G_PARAM_SPEC_DOUBLE(g_object_class_find_property(G_OBJECT_GET_CLASS(el(h)), "rate"));
  EXPECT_EQ(spec->minimum, 0.25);
  EXPECT_EQ(spec->maximum, 4.0);
  gst_harness_teardown(h);
}

TEST(FestivalSrc, FlushingSeeksRestartAtTheRightSampleOfTheRightUtterance) {
  Stream ref = referenceRun(kThree);
  ASSERT_EQ(ref.utterances.size(), 3u);
  const int rate = ref.rate;

  GstHarness* h = newSource(kThree);
  Recorder rec(h);
  gst_harness_play(h);
  gst_buffer_unref(gst_harness_pull(h));

  // Into the middle of the second utterance, at a time between two samples.
  const GstClockTime target = ref.utterances[1].stream_start + 300 * GST_MSECOND + 12345;
  rec.clear();
  ASSERT_TRUE(gst_harness_push_upstream_event(
      h, gst_event_new_seek(1.0, GST_FORMAT_TIME, static_cast<GstSeekFlags>(GST_SEEK_FLAG_FLUSH),
                            GST_SEEK_TYPE_SET, target, GST_SEEK_TYPE_NONE, -1)));
  ASSERT_TRUE(drainToEos(h));
  std::vector<Item> items = rec.items();
  size_t i = 0;
  while (i < items.size() && items[i].kind != Item::kSegment) ++i;
  ASSERT_LT(i + 2, items.size());
  EXPECT_EQ(items[i].segment_start, target);
  ASSERT_EQ(items[i + 1].kind, Item::kUtterance);
  EXPECT_EQ(items[i + 1].timeline.id, 1u);
  EXPECT_EQ(items[i + 1].stream_start, ref.utterances[1].stream_start);
  ASSERT_EQ(items[i + 2].kind, Item::kBuffer);
  const guint64 first = gst_util_uint64_scale_int_ceil(target, rate, GST_SECOND);
  EXPECT_EQ(items[i + 2].offset, first);
  EXPECT_EQ(items[i + 2].pts, sampleTime(first, rate));
  EXPECT_GE(items[i + 2].pts, target);
  // From there on the audio is the reference's, to the end.
  Stream after = streamOf(std::vector<Item>(items.begin() + static_cast<long>(i), items.end()));
  ASSERT_EQ(after.samples.size(), ref.samples.size() - first);
  EXPECT_TRUE(
      std::equal(after.samples.begin(), after.samples.end(), ref.samples.begin() + static_cast<long>(first)));
  EXPECT_EQ(after.utterances.size(), 2u);

  // After EOS, back to the exact start of the third utterance.
  rec.clear();
  const GstClockTime third = ref.utterances[2].stream_start;
  ASSERT_TRUE(gst_harness_push_upstream_event(
      h, gst_event_new_seek(1.0, GST_FORMAT_TIME, static_cast<GstSeekFlags>(GST_SEEK_FLAG_FLUSH),
                            GST_SEEK_TYPE_SET, third, GST_SEEK_TYPE_NONE, -1)));
  ASSERT_TRUE(rec.waitEos(2));
  Stream last = streamOf(rec.items());
  ASSERT_EQ(last.utterances.size(), 1u);
  EXPECT_EQ(last.utterances[0].timeline.id, 2u);
  EXPECT_EQ(static_cast<int64_t>(last.samples.size()), ref.utterances[2].timeline.samples);
  gst_harness_teardown(h);
}

TEST(FestivalSrc, SeekBeyondWhatIsSynthesisedSoFar) {
  Stream ref = referenceRun(kThree);
  ASSERT_EQ(ref.utterances.size(), 3u);
  GstHarness* h = newSource(kThree);
  Recorder rec(h);
  gst_harness_play(h);
  const GstClockTime target = ref.utterances[2].stream_start + 100 * GST_MSECOND;
  ASSERT_TRUE(gst_harness_push_upstream_event(
      h, gst_event_new_seek(1.0, GST_FORMAT_TIME, static_cast<GstSeekFlags>(GST_SEEK_FLAG_FLUSH),
                            GST_SEEK_TYPE_SET, target, GST_SEEK_TYPE_NONE, -1)));
  ASSERT_TRUE(drainToEos(h));
  std::vector<Item> items = rec.items();
  // The last segment is the seek's; what follows it is the third utterance from the target on.
  size_t seg = items.size();
  for (size_t i = 0; i < items.size(); ++i)
    if (items[i].kind == Item::kSegment) seg = i;
  ASSERT_LT(seg, items.size());
  Stream after = streamOf(std::vector<Item>(items.begin() + static_cast<long>(seg), items.end()));
  const guint64 first = gst_util_uint64_scale_int_ceil(target, ref.rate, GST_SECOND);
  ASSERT_EQ(after.utterances.size(), 1u);
  EXPECT_EQ(after.utterances[0].timeline.id, 2u);
  ASSERT_EQ(after.samples.size(), ref.samples.size() - first);
  EXPECT_TRUE(
      std::equal(after.samples.begin(), after.samples.end(), ref.samples.begin() + static_cast<long>(first)));
  gst_harness_teardown(h);
}

TEST(FestivalSrc, StateCyclingNullPlayingNullManyTimes) {
  std::string text;
  for (int i = 0; i < 200; ++i) text += "This text is much longer than anyone will hear. ";
  GstHarness* h = newSource(text.c_str());
  Recorder rec(h);
  for (int i = 0; i < 25; ++i) {
    rec.clear();
    size_t seen = rec.buffersSeen();
    gst_harness_play(h);
    ASSERT_TRUE(rec.waitBuffersAbove(seen)) << "cycle " << i;
    ASSERT_EQ(gst_element_set_state(h->element, GST_STATE_NULL), GST_STATE_CHANGE_SUCCESS);
    // Each run starts from the beginning: utterance 0's event, then sample 0.
    std::vector<Item> items = rec.items();
    size_t first = 0;
    while (first < items.size() && items[first].kind != Item::kUtterance) ++first;
    ASSERT_LT(first + 1, items.size()) << "cycle " << i;
    EXPECT_EQ(items[first].timeline.id, 0u) << "cycle " << i;
    EXPECT_EQ(items[first + 1].kind, Item::kBuffer) << "cycle " << i;
    EXPECT_EQ(items[first + 1].offset, 0u) << "cycle " << i;
    while (GstBuffer* b = gst_harness_try_pull(h)) gst_buffer_unref(b);
  }
  gst_harness_teardown(h);
  // Still right afterwards.
  Stream again = referenceRun(kThree);
  EXPECT_EQ(again.utterances.size(), 3u);
}

namespace {

// An application's bus on `element` whose sync handler stops the element
// (set_state NULL, in the thread that posts) on each miketalk/festival-ready;
// it counts the messages, keeps what each stop returned, and may count the
// buffers through a pad.
class StopOnFestivalReady {
 public:
  explicit StopOnFestivalReady(GstElement* element) : element_(element), bus_(gst_bus_new()) {
    gst_bus_set_sync_handler(bus_, &StopOnFestivalReady::onMessage, this, nullptr);
    gst_element_set_bus(element_, bus_);
  }
  ~StopOnFestivalReady() {
    if (probed_pad_) gst_pad_remove_probe(probed_pad_, probe_);
    gst_element_set_bus(element_, nullptr);
    gst_object_unref(bus_);
  }
  StopOnFestivalReady(const StopOnFestivalReady&) = delete;
  StopOnFestivalReady& operator=(const StopOnFestivalReady&) = delete;

  void countBuffersOn(GstPad* pad) {
    probed_pad_ = pad;
    probe_ = gst_pad_add_probe(
        pad, GST_PAD_PROBE_TYPE_BUFFER,
        [](GstPad*, GstPadProbeInfo*, gpointer data) {
          auto* self = static_cast<StopOnFestivalReady*>(data);
          std::lock_guard<std::mutex> lock(self->mutex_);
          ++self->buffers_;
          return GST_PAD_PROBE_OK;
        },
        this, nullptr);
  }
  void waitForReady(int count) {
    std::unique_lock<std::mutex> lock(mutex_);
    cond_.wait(lock, [&] { return ready_ == count; });
  }
  std::vector<GstStateChangeReturn> stops() {
    std::lock_guard<std::mutex> lock(mutex_);
    return stops_;
  }
  int buffers() {
    std::lock_guard<std::mutex> lock(mutex_);
    return buffers_;
  }

 private:
  static GstBusSyncReply onMessage(GstBus*, GstMessage* m, gpointer data) {
    auto* self = static_cast<StopOnFestivalReady*>(data);
    if (GST_MESSAGE_TYPE(m) == GST_MESSAGE_ELEMENT && gst_message_has_name(m, "miketalk/festival-ready")) {
      const GstStateChangeReturn stop = gst_element_set_state(self->element_, GST_STATE_NULL);
      std::lock_guard<std::mutex> lock(self->mutex_);
      ++self->ready_;
      self->stops_.push_back(stop);
      self->cond_.notify_all();
    }
    gst_message_unref(m);  // a sync handler that drops a message owns it
    return GST_BUS_DROP;
  }

  GstElement* element_;
  GstBus* bus_;
  GstPad* probed_pad_ = nullptr;
  gulong probe_ = 0;
  std::mutex mutex_;
  std::condition_variable cond_;
  int ready_ = 0;
  int buffers_ = 0;
  std::vector<GstStateChangeReturn> stops_;
};

GstState currentState(GstElement* element) {
  GstState state = GST_STATE_VOID_PENDING;
  EXPECT_EQ(gst_element_get_state(element, &state, nullptr, 0), GST_STATE_CHANGE_SUCCESS);
  return state;
}

}  // namespace

// miketalk/festival-ready comes once per NULL->READY, from another thread;
// an application may stop the element from a bus sync handler of that very
// message (READY->NULL waits for the announcement, but not in its own
// thread: that wait was a deadlock).
TEST(FestivalSrc, FestivalReadyComesEachTimeAndASyncHandlerMayStopTheElement) {
  GstElement* src = gst_element_factory_make("festivalsrc", nullptr);
  ASSERT_NE(src, nullptr);
  gst_object_ref_sink(src);
  {
    StopOnFestivalReady app(src);
    for (int k = 1; k <= 3; ++k) {
      ASSERT_EQ(gst_element_set_state(src, GST_STATE_READY), GST_STATE_CHANGE_SUCCESS);
      app.waitForReady(k);
    }
    EXPECT_EQ(app.stops(), std::vector<GstStateChangeReturn>(3, GST_STATE_CHANGE_SUCCESS));
    EXPECT_EQ(currentState(src), GST_STATE_NULL);
  }
  gst_object_unref(src);
}

// The same handler while another thread's state change is in progress: the
// application sets the pipeline PLAYING and the sync handler of
// festival-ready stops it. The handler's set_state waits for the pipeline's
// state lock, which the PLAYING change holds while festivalsrc's start()
// waits for the announcement: start() waited for the whole post, sync
// handler included, and neither thread ever went on. start() (and
// READY->NULL) wait only while Festival is asked, never for the post; the
// stream's first buffer still waits for it, so festival-ready stays the
// element's first message.
TEST(FestivalSrc, ASyncHandlerMayStopThePipelineOnFestivalReadyWhileItGoesToPlaying) {
  GstHarness* h = newSource(kThree);
  {
    StopOnFestivalReady app(h->element);
    app.countBuffersOn(h->sinkpad);
    EXPECT_EQ(gst_element_set_state(h->element, GST_STATE_PLAYING), GST_STATE_CHANGE_SUCCESS);
    app.waitForReady(1);
    EXPECT_EQ(app.stops(), std::vector<GstStateChangeReturn>{GST_STATE_CHANGE_SUCCESS});
    EXPECT_EQ(currentState(h->element), GST_STATE_NULL);
    // Stopped before its first buffer: the buffer waited for the message.
    EXPECT_EQ(app.buffers(), 0);
  }
  gst_harness_teardown(h);
}

TEST(FestivalSrc, TwoInstancesAtOnceEachGetTheirOwnSpeech) {
  Stream ref_a = referenceRun(kThree);
  Stream ref_b = referenceRun("Hello world. Two voices at once.", "cmu_us_slt_arctic_hts");
  GstHarness* a = newSource(kThree);
  GstHarness* b = newSource("Hello world. Two voices at once.", "cmu_us_slt_arctic_hts");
  Recorder rec_a(a), rec_b(b);
  gst_harness_play(a);
  gst_harness_play(b);
  bool a_done = false, b_done = false;
  while (!a_done || !b_done) {
    for (auto [h, done] : {std::pair<GstHarness*, bool*>{a, &a_done}, {b, &b_done}}) {
      if (*done) continue;
      GstBuffer* buf = nullptr;
      ASSERT_TRUE(gst_harness_pull_until_eos(h, &buf));
      if (buf)
        gst_buffer_unref(buf);
      else
        *done = true;
    }
  }
  Stream sa = streamOf(rec_a.items()), sb = streamOf(rec_b.items());
  EXPECT_EQ(sa.rate, 16000);
  EXPECT_EQ(sb.rate, 32000);
  EXPECT_TRUE(sa.samples == ref_a.samples);
  EXPECT_TRUE(sb.samples == ref_b.samples);
  gst_harness_teardown(a);
  gst_harness_teardown(b);
}

TEST(FestivalSrc, OneMegabyteOfTextStreamsWithMemoryBoundedByAFewUtterances) {
  std::string text;
  while (text.size() < (1u << 20))
    text += "A megabyte of text is streamed one utterance at a time, as it is made. ";
  GstHarness* h = newSource(text.c_str());
  Recorder rec(h);
  gst_harness_play(h);
  size_t baseline = 0;
  while (rec.utteranceCount() < 16) {
    GstBuffer* b = gst_harness_pull(h);
    ASSERT_NE(b, nullptr);
    gst_buffer_unref(b);
    if (baseline == 0 && rec.utteranceCount() >= 4) baseline = residentBytes();
    rec.clear();  // the log itself holds audio; keep it empty
  }
  // Far from the end of the text, its duration is not known yet.
  gint64 duration = -1;
  EXPECT_FALSE(gst_element_query_duration(el(h), GST_FORMAT_TIME, &duration));
  const size_t grown = residentBytes() - std::min(residentBytes(), baseline);
  printf("resident memory: %zu bytes after 4 utterances, grew %zu bytes over the next 12\n", baseline, grown);
  // Each utterance here is about 5 s of 16 kHz audio (160 KB); the source
  // holds at most the current one plus the engine's two of lookahead. 16 MB
  // would be 100 utterances' worth: growth with the text would exceed it.
  EXPECT_LT(grown, 16u << 20) << "grew " << grown << " bytes over 12 utterances";
  // Stopping mid-text returns at once (the rest is cancelled, not synthesised).
  EXPECT_EQ(gst_element_set_state(h->element, GST_STATE_NULL), GST_STATE_CHANGE_SUCCESS);
  gst_harness_teardown(h);
}

// ---------------------------------------------------------------- Festival cannot take the host down
// (issue 14, 6.1/6.2/6.6): each reproduction, with the exact outcome.

namespace {

// Runs `text` to EOS; the warnings' texts, in order.
struct HardRun {
  bool eos = false;
  Stream stream;
  std::vector<std::string> warnings;
  size_t errors = 0;
};

HardRun hardRun(const std::string& text, const char* voice = "kal_diphone") {
  HardRun r;
  GstHarness* h = newSource(text.c_str(), voice);
  Recorder rec(h);
  gst_harness_play(h);
  r.eos = drainToEos(h);
  r.stream = streamOf(rec.items());
  std::vector<GstMessage*> warnings = rec.messages(GST_MESSAGE_WARNING);
  for (GstMessage* m : warnings) r.warnings.push_back(errorText(m));
  unrefAll(warnings);
  std::vector<GstMessage*> errors = rec.messages(GST_MESSAGE_ERROR);
  r.errors = errors.size();
  unrefAll(errors);
  gst_harness_teardown(h);
  return r;
}

std::vector<std::string> wordTexts(const Stream& s) {
  std::vector<std::string> words;
  for (const Item& u : s.utterances)
    for (const auto& w : u.timeline.words) words.push_back(w.text);
  return words;
}

}  // namespace

TEST(FestivalSrcHardening, ALoneFullStopWithKalDiphoneEndsWithoutSpeechOrCrash) {
  // Festival's own text2wave dies on this (SIGSEGV in targets_to_f0).
  for (const char* text : {".", "--", "?!", " . , ; "}) {
    HardRun r = hardRun(text);
    EXPECT_TRUE(r.eos) << text;
    EXPECT_EQ(r.errors, 0u) << text;
    EXPECT_EQ(r.warnings, std::vector<std::string>()) << text;
    EXPECT_EQ(r.stream.samples.size(), 0u) << text;
  }
  // The process is still here and Festival still speaks.
  HardRun after = hardRun("Hello world.");
  EXPECT_TRUE(after.eos);
  EXPECT_EQ(wordTexts(after.stream), (std::vector<std::string>{"Hello", "world"}));
}

TEST(FestivalSrcHardening, NoBreakSpacesAreSpacesAndAloneSayNothing) {
  HardRun alone = hardRun("\xc2\xa0");
  EXPECT_TRUE(alone.eos);
  EXPECT_EQ(alone.errors, 0u);
  EXPECT_EQ(alone.stream.samples.size(), 0u);
  HardRun r = hardRun("Hello\xc2\xa0world.");
  EXPECT_TRUE(r.eos);
  EXPECT_EQ(r.warnings, std::vector<std::string>());
  EXPECT_EQ(wordTexts(r.stream), (std::vector<std::string>{"Hello", "world"}));
}

TEST(FestivalSrcHardening, SymbolsFestivalCannotSayAreLeftOutWithAWarning) {
  HardRun r = hardRun("\xe2\x99\xaa");  // ♪, a subtitle's music cue
  EXPECT_TRUE(r.eos);
  EXPECT_EQ(r.errors, 0u);
  EXPECT_EQ(r.warnings,
            (std::vector<std::string>{"Festival cannot say \xe2\x99\xaa (U+266A); left out of the speech."}));
  EXPECT_EQ(r.stream.samples.size(), 0u);
}

TEST(FestivalSrcHardening, NonAsciiWordsKeepTheirSpellingInTheWordTexts) {
  HardRun r = hardRun("A caf\xc3\xa9 in Z\xc3\xbcrich.");
  EXPECT_TRUE(r.eos);
  EXPECT_EQ(r.warnings, std::vector<std::string>());
  EXPECT_EQ(wordTexts(r.stream), (std::vector<std::string>{"A", "caf\xc3\xa9", "in", "Z\xc3\xbcrich"}));
}

TEST(FestivalSrcHardening, AnOverlongWordIsLeftOutAndDoesNotStallAnotherSource) {
  // Two sources of one process: the 8000-character word must not hold up
  // the other's "Hello world" (it used to stall both for minutes).
  std::string long_word(8000, 'a');
  GstHarness* a = newSource(("Before " + long_word + " after.").c_str());
  GstHarness* b = newSource("Hello world.");
  Recorder rec_a(a), rec_b(b);
  gst_harness_play(a);
  gst_harness_play(b);
  EXPECT_TRUE(drainToEos(b));
  EXPECT_TRUE(drainToEos(a));
  EXPECT_EQ(wordTexts(streamOf(rec_b.items())), (std::vector<std::string>{"Hello", "world"}));
  EXPECT_EQ(wordTexts(streamOf(rec_a.items())), (std::vector<std::string>{"Before", "after"}));
  std::vector<GstMessage*> warnings = rec_a.messages(GST_MESSAGE_WARNING);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_EQ(
      errorText(warnings[0]),
      "A word of 8000 characters (\"aaaaaaaaaaaaaaaaaaaa...\") was left out: Festival speaks words of up to "
      "100 characters. Put spaces in it to have it spoken.");
  unrefAll(warnings);
  gst_harness_teardown(a);
  gst_harness_teardown(b);
}

TEST(FestivalSrcHardening, AHundredThousandDigitsAreBoundedToAWarning) {
  HardRun r = hardRun(std::string(100000, '7'));
  EXPECT_TRUE(r.eos);
  EXPECT_EQ(r.errors, 0u);
  EXPECT_EQ(r.warnings,
            (std::vector<std::string>{"A word of 100000 characters (\"77777777777777777777...\") was "
                                      "left out: Festival speaks words of up to 100 characters. Put "
                                      "spaces in it to have it spoken."}));
  EXPECT_EQ(r.stream.samples.size(), 0u);
}
