// SPDX-License-Identifier: LGPL-2.1-or-later
// GstHarness tests of speechalign (the plugin from the build tree): the audio
// leaves unchanged (the same buffers, PTS, durations and bytes), each
// utterance's miketalk/utterance event comes before its first buffer, and bad
// input warns, names the file, and still lets every sample through.
#include <glib/gstdio.h>
#include <gst/check/gstharness.h>
#include <gst/gst.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <functional>
#include <sstream>
#include <fstream>
#include <string>
#include <vector>

#include "align/sphinx_aligner.h"
#include "timeline-event.h"

namespace {

constexpr int kRate = 16000;
constexpr int kBufferSamples = 1600;  // 100 ms

class TempDir {
 public:
  TempDir() : path_(g_dir_make_tmp("speechalign-test-XXXXXX", nullptr)) {}
  ~TempDir() {
    for (const auto& f : files_) g_remove(f.c_str());
    g_rmdir(path_);
    g_free(path_);
  }
  std::string write(const std::string& name, const std::string& text) {
    std::string p = std::string(path_) + "/" + name;
    std::ofstream(p, std::ios::binary) << text;
    files_.push_back(p);
    return p;
  }

 private:
  gchar* path_;
  std::vector<std::string> files_;
};

// "hello" at 0.25-0.70 s, a pause to 1.2 s (HTK units of 100 ns).
const char* kHelloLab =
    "0 2500000 sil\n2500000 3300000 hh\n3300000 4000000 ax\n4000000 5000000 l\n5000000 7000000 ow\n"
    "7000000 12000000 sil\n";

// The order of what leaves speechalign's src pad, as a pad probe sees it
// (the harness queues events and buffers apart): "E<id>" for an utterance
// event, "T" for a tag event, "B<n>" for the n-th buffer.
GstPadProbeReturn recordOrder(GstPad*, GstPadProbeInfo* info, gpointer data) {
  auto* order = static_cast<std::vector<std::string>*>(data);
  if (GST_PAD_PROBE_INFO_TYPE(info) & GST_PAD_PROBE_TYPE_BUFFER) {
    int n = 0;
    for (const auto& o : *order) n += o[0] == 'B';
    order->push_back("B" + std::to_string(n));
  } else if (GST_PAD_PROBE_INFO_TYPE(info) & GST_PAD_PROBE_TYPE_EVENT_DOWNSTREAM) {
    GstEvent* e = GST_PAD_PROBE_INFO_EVENT(info);
    if (GST_EVENT_TYPE(e) == GST_EVENT_TAG) order->push_back("T");
    if (miketalk::isUtteranceEvent(e)) {
      guint64 id = 0;
      gst_structure_get_uint64(gst_event_get_structure(e), "id", &id);
      order->push_back("E" + std::to_string(id));
    }
  }
  return GST_PAD_PROBE_OK;
}

std::vector<std::string> wordTexts(const miketalk::UtteranceTimeline& t) {
  std::vector<std::string> w;
  for (const auto& x : t.words) w.push_back(x.text);
  return w;
}

// The timeline's words are `expected`, each with a length, in order and not
// overlapping. `what` names the case in a failure.
void expectWordsInOrder(const miketalk::UtteranceTimeline& tl, const std::vector<std::string>& expected,
                        const std::string& what = "") {
  EXPECT_EQ(wordTexts(tl), expected) << what;
  for (size_t i = 0; i < tl.words.size(); ++i) {
    EXPECT_LT(tl.words[i].start_ns, tl.words[i].end_ns) << what << " " << tl.words[i].text;
    if (i > 0) {
      EXPECT_GE(tl.words[i].start_ns, tl.words[i - 1].end_ns) << what;
    }
  }
}

// Appends the samples of `b` to `out` and unrefs it.
void takeSamples(GstBuffer* b, std::vector<int16_t>* out) {
  GstMapInfo map;
  gst_buffer_map(b, &map, GST_MAP_READ);
  out->insert(out->end(), reinterpret_cast<int16_t*>(map.data),
              reinterpret_cast<int16_t*>(map.data + map.size));
  gst_buffer_unmap(b, &map);
  gst_buffer_unref(b);
}

// Takes every event queued at the harness's sink pad; `each` gets each
// utterance event's timeline, stream-start and structure.
void takeUtteranceEvents(
    GstHarness* h,
    const std::function<void(const miketalk::UtteranceTimeline&, GstClockTime, const GstStructure*)>& each) {
  while (GstEvent* e = gst_harness_try_pull_event(h)) {
    if (miketalk::isUtteranceEvent(e)) {
      miketalk::UtteranceTimeline t;
      GstClockTime start = 0;
      std::string error;
      EXPECT_TRUE(miketalk::parseUtteranceEvent(e, &t, &start, &error)) << error;
      each(t, start, gst_event_get_structure(e));
    }
    gst_event_unref(e);
  }
}

// One speechalign in a harness, with a bus of its own and the order probe
// on its src pad. The element (made and set up by Harnessed or
// TextHarnessed) is kept until the harness is torn down.
struct AlignHarness {
  GstElement* element = nullptr;
  GstHarness* h = nullptr;
  GstBus* bus = nullptr;
  std::vector<std::string> order;
  explicit AlignHarness(GstElement* e) : element(e) {
    EXPECT_NE(e, nullptr);
    bus = gst_bus_new();
    gst_element_set_bus(e, bus);
    h = gst_harness_new_with_element(e, "sink", "src");
    GstPad* src = gst_element_get_static_pad(e, "src");
    gst_pad_add_probe(
        src, static_cast<GstPadProbeType>(GST_PAD_PROBE_TYPE_BUFFER | GST_PAD_PROBE_TYPE_EVENT_DOWNSTREAM),
        recordOrder, &order, nullptr);
    gst_object_unref(src);
  }
  AlignHarness(const AlignHarness&) = delete;
  AlignHarness& operator=(const AlignHarness&) = delete;
  ~AlignHarness() {
    teardown();
    gst_object_unref(element);
    // The messages not taken hold the element, which holds the bus: flushing
    // drops them, or neither is freed (the leaks tracer's finding).
    gst_bus_set_flushing(bus, TRUE);
    gst_object_unref(bus);
  }
  void teardown() {
    if (h != nullptr) gst_harness_teardown(h);
    h = nullptr;
  }
  void play() {
    gst_harness_play(h);
    gst_harness_set_src_caps_str(h, "audio/x-raw, format=S16LE, channels=1, rate=16000, layout=interleaved");
  }
  // Pushes `audio` in 100 ms buffers stamped from sample `from`; after each,
  // `after_each` (when set) gets how many are pushed. Returns how many.
  int audio(const std::vector<int16_t>& audio, size_t from = 0,
            const std::function<void(int pushed)>& after_each = nullptr) {
    int n = 0;
    for (size_t at = 0; at < audio.size(); at += kBufferSamples) {
      size_t k = std::min<size_t>(kBufferSamples, audio.size() - at);
      GstBuffer* b = gst_buffer_new_memdup(audio.data() + at, k * sizeof(int16_t));
      GST_BUFFER_PTS(b) = gst_util_uint64_scale_int(from + at, GST_SECOND, kRate);
      GST_BUFFER_DURATION(b) =
          gst_util_uint64_scale_int(from + at + k, GST_SECOND, kRate) - GST_BUFFER_PTS(b);
      EXPECT_EQ(gst_harness_push(h, b), GST_FLOW_OK);
      ++n;
      if (after_each) after_each(n);
    }
    return n;
  }
  // speechalign's answer to a LATENCY query when the harness's upstream
  // answers live with `upstream`.
  struct Latency {
    bool answered = false;
    gboolean live = FALSE;
    GstClockTime min = GST_CLOCK_TIME_NONE, max = GST_CLOCK_TIME_NONE;
  };
  Latency latency(GstClockTime upstream) {
    gst_harness_set_upstream_latency(h, upstream);
    GstQuery* q = gst_query_new_latency();
    Latency out;
    out.answered = gst_pad_peer_query(h->sinkpad, q);
    if (out.answered) gst_query_parse_latency(q, &out.live, &out.min, &out.max);
    gst_query_unref(q);
    return out;
  }
  std::vector<std::string> warnings() {
    std::vector<std::string> out;
    while (GstMessage* m = gst_bus_pop_filtered(bus, GST_MESSAGE_WARNING)) {
      GError* err = nullptr;
      gst_message_parse_warning(m, &err, nullptr);
      out.push_back(err->message);
      g_error_free(err);
      gst_message_unref(m);
    }
    return out;
  }
  int utteranceMessages() {
    int n = 0;
    while (GstMessage* m = gst_bus_pop_filtered(bus, GST_MESSAGE_ELEMENT)) {
      if (gst_structure_has_name(gst_message_get_structure(m), "miketalk/utterance")) ++n;
      gst_message_unref(m);
    }
    return n;
  }
};

GstElement* labelElement(const std::string& labels, const char* format, const char* transcript) {
  GstElement* e = gst_element_factory_make("speechalign", nullptr);
  if (e == nullptr) return nullptr;
  if (!labels.empty()) g_object_set(e, "labels-location", labels.c_str(), nullptr);
  if (format != nullptr) g_object_set(e, "labels-format", format, nullptr);
  if (transcript != nullptr) g_object_set(e, "transcript", transcript, nullptr);
  return e;
}

// speechalign with labels, a labels format or a transcript, playing.
struct Harnessed : AlignHarness {
  explicit Harnessed(const std::string& labels, const char* format = nullptr,
                     const char* transcript = nullptr)
      : AlignHarness(labelElement(labels, format, transcript)) {
    play();
  }
};

// Buffer k: 100 ms of a ramp that differs per buffer, PTS k * 100 ms.
GstBuffer* audioBuffer(int k) {
  std::vector<int16_t> s(kBufferSamples);
  for (int i = 0; i < kBufferSamples; ++i) s[i] = static_cast<int16_t>(k * 1000 + i);
  GstBuffer* b = gst_buffer_new_memdup(s.data(), s.size() * sizeof(int16_t));
  GST_BUFFER_PTS(b) = k * 100 * GST_MSECOND;
  GST_BUFFER_DURATION(b) = 100 * GST_MSECOND;
  return b;
}

// What came out: the utterance timelines and how many buffers are unchanged.
struct Output {
  std::vector<miketalk::UtteranceTimeline> timelines;
  std::vector<GstClockTime> starts;
  int buffers_ok = 0;  // buffers equal to what went in (PTS, duration, bytes)
};

Output drain(GstHarness* h, int pushed) {
  Output out;
  int buffers = 0;
  for (;;) {
    // Events first: everything up to the next buffer.
    takeUtteranceEvents(h,
                        [&](const miketalk::UtteranceTimeline& t, GstClockTime start, const GstStructure*) {
                          out.timelines.push_back(t);
                          out.starts.push_back(start);
                        });
    GstBuffer* b = gst_harness_try_pull(h);
    if (b == nullptr) break;
    GstBuffer* expect = audioBuffer(buffers);
    if (GST_BUFFER_PTS(b) == GST_BUFFER_PTS(expect) &&
        GST_BUFFER_DURATION(b) == GST_BUFFER_DURATION(expect) &&
        gst_buffer_memcmp(
            b, 0,
            [&] {
              static std::vector<int16_t> s;
              s.assign(kBufferSamples, 0);
              gst_buffer_extract(expect, 0, s.data(), s.size() * 2);
              return s.data();
            }(),
            kBufferSamples * 2) == 0)
      ++out.buffers_ok;
    gst_buffer_unref(expect);
    gst_buffer_unref(b);
    ++buffers;
  }
  EXPECT_EQ(buffers, pushed);
  return out;
}

void pushAll(GstHarness* h, int n) {
  for (int k = 0; k < n; ++k) ASSERT_EQ(gst_harness_push(h, audioBuffer(k)), GST_FLOW_OK);
  ASSERT_TRUE(gst_harness_push_event(h, gst_event_new_eos()));
}

TEST(SpeechAlign, LabelModeCutsAtThePauseAndPassesEveryBuffer) {
  TempDir dir;
  Harnessed r(dir.write("hello.lab", kHelloLab));
  pushAll(r.h, 12);
  Output out = drain(r.h, 12);
  // hello ends at 0.7 s, the end of buffer 6: the first utterance is
  // buffers 0-6, the pause after it the second.
  EXPECT_EQ(r.order, (std::vector<std::string>{"E0", "B0", "B1", "B2", "B3", "B4", "B5", "B6", "E1", "B7",
                                               "B8", "B9", "B10", "B11"}));
  EXPECT_EQ(out.buffers_ok, 12);
  ASSERT_EQ(out.timelines.size(), 2u);
  const auto& t = out.timelines[0];
  EXPECT_EQ(out.starts[0], 0u);
  EXPECT_EQ(t.samples, 7 * kBufferSamples);
  EXPECT_EQ(t.sample_rate, kRate);
  EXPECT_EQ(t.phone_set, "radio");
  std::vector<std::string> names;
  for (const auto& p : t.phones) names.push_back(p.name);
  EXPECT_EQ(names, (std::vector<std::string>{"pau", "hh", "ax", "l", "ow"}));
  EXPECT_EQ(t.phones[1].start_ns, 250000000);
  EXPECT_EQ(t.phones.back().end_ns, 700000000);
  EXPECT_EQ(out.starts[1], 700000000u);
  EXPECT_EQ(out.timelines[1].samples, 5 * kBufferSamples);
  EXPECT_EQ(out.timelines[1].phones.size(), 1u);
  EXPECT_EQ(r.utteranceMessages(), 2);
  EXPECT_TRUE(r.warnings().empty());
}

TEST(SpeechAlign, MaxHoldTimeCutsLongSpeech) {
  TempDir dir;
  Harnessed r(dir.write("long.lab", "0 20000000 aa\n"));  // 2 s of one vowel, no pause
  g_object_set(r.h->element, "max-hold-time", static_cast<guint64>(500 * GST_MSECOND), nullptr);
  // The setting is read at caps; send them again so the new hold applies.
  gst_harness_set_src_caps_str(r.h, "audio/x-raw, format=S16LE, channels=1, rate=8000, layout=interleaved");
  gst_harness_set_src_caps_str(r.h, "audio/x-raw, format=S16LE, channels=1, rate=16000, layout=interleaved");
  pushAll(r.h, 12);
  Output out = drain(r.h, 12);
  EXPECT_EQ(r.order, (std::vector<std::string>{"E0", "B0", "B1", "B2", "B3", "B4", "E1", "B5", "B6", "B7",
                                               "B8", "B9", "E2", "B10", "B11"}));
  EXPECT_EQ(out.buffers_ok, 12);
}

TEST(SpeechAlign, BadLabelFileWarnsAndSendsTheMouthAtRest) {
  TempDir dir;
  std::string path = dir.write("bad.lab", "0 2000000 hh\n4000000 5000000 ax\n1000000 2000000 l\n");
  Harnessed r(path);
  std::vector<std::string> w = r.warnings();
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0], path +
                      ":3: the label 'l' starts at 0.100000 s, before the label 'ax' of line 2 (0.400000 s); "
                      "labels must be sorted by time. The audio passes through with the mouth at rest.");
  pushAll(r.h, 5);
  Output out = drain(r.h, 5);
  // Nothing held: each buffer announced as silence.
  EXPECT_EQ(r.order, (std::vector<std::string>{"E0", "B0", "E1", "B1", "E2", "B2", "E3", "B3", "E4", "B4"}));
  EXPECT_EQ(out.buffers_ok, 5);
  for (const auto& t : out.timelines) {
    ASSERT_EQ(t.phones.size(), 1u);
    EXPECT_EQ(t.phones[0].name, "pau");
    EXPECT_EQ(t.samples, kBufferSamples);
  }
}

TEST(SpeechAlign, NoLabelsWarnsSayingWhatToSet) {
  Harnessed r("");
  std::vector<std::string> w = r.warnings();
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(
      w[0],
      "speechalign has no timing to send: set labels-location to a label file, or transcript or "
      "transcript-location to the words spoken (or link its text pad). The audio passes through with the "
      "mouth at rest.");
  pushAll(r.h, 3);
  EXPECT_EQ(drain(r.h, 3).buffers_ok, 3);
}

TEST(SpeechAlign, UnknownFormatNameWarnsAndPassesAudio) {
  TempDir dir;
  std::string path = dir.write("notes.txt", "this is prose\n");
  Harnessed r(path);
  std::vector<std::string> w = r.warnings();
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0],
            path +
                ": speechalign could not tell the format of this label file; set labels-format to one of "
                "auto, textgrid, htk, audacity, festival-segs, polly, azure, rhubarb-tsv, rhubarb-json. The "
                "audio passes through with the mouth at rest.");
  pushAll(r.h, 2);
  EXPECT_EQ(drain(r.h, 2).buffers_ok, 2);
}

TEST(SpeechAlign, BadLabelsFormatPropertyIsRefused) {
  GstElement* e = gst_element_factory_make("speechalign", nullptr);
  GstBus* bus = gst_bus_new();
  gst_element_set_bus(e, bus);
  g_object_set(e, "labels-format", "srt", nullptr);
  gchar* f = nullptr;
  g_object_get(e, "labels-format", &f, nullptr);
  EXPECT_STREQ(f, "auto");
  g_free(f);
  GstMessage* m = gst_bus_pop_filtered(bus, GST_MESSAGE_WARNING);
  ASSERT_NE(m, nullptr);
  GError* err = nullptr;
  gst_message_parse_warning(m, &err, nullptr);
  EXPECT_EQ(std::string(err->message),
            "labels-format 'srt' is not one of auto, textgrid, htk, audacity, festival-segs, polly, azure, "
            "rhubarb-tsv, rhubarb-json; it stays 'auto'.");
  g_error_free(err);
  gst_message_unref(m);
  gst_element_set_bus(e, nullptr);
  gst_object_unref(bus);
  gst_object_unref(e);
}

TEST(SpeechAlign, LabelsPastTheAudiosEndWarnAtEos) {
  TempDir dir;
  std::string path = dir.write("hello.lab", kHelloLab);
  Harnessed r(path);
  pushAll(r.h, 9);  // 0.9 s of audio; the labels go to 1.2 s
  Output out = drain(r.h, 9);
  EXPECT_EQ(out.buffers_ok, 9);
  std::vector<std::string> w = r.warnings();
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0],
            path +
                ": the labels go on to 1.200 s but the audio ends at 0.900 s; the labels past the audio's "
                "end were not used. Are they the labels of this recording?");
}

TEST(SpeechAlign, OtherSerializedEventsKeepTheirPlace) {
  TempDir dir;
  Harnessed r(dir.write("hello.lab", kHelloLab));
  ASSERT_EQ(gst_harness_push(r.h, audioBuffer(0)), GST_FLOW_OK);
  GstTagList* tags = gst_tag_list_new(GST_TAG_TITLE, "voice-over", nullptr);
  ASSERT_TRUE(gst_harness_push_event(r.h, gst_event_new_tag(tags)));
  for (int k = 1; k < 12; ++k) ASSERT_EQ(gst_harness_push(r.h, audioBuffer(k)), GST_FLOW_OK);
  ASSERT_TRUE(gst_harness_push_event(r.h, gst_event_new_eos()));
  // The tag event comes out after buffer 0, before buffer 1.
  drain(r.h, 12);
  EXPECT_EQ(r.order, (std::vector<std::string>{"E0", "B0", "T", "B1", "B2", "B3", "B4", "B5", "B6", "E1",
                                               "B7", "B8", "B9", "B10", "B11"}));
}

TEST(SpeechAlign, LatencyQueryAddsTheHoldBack) {
  TempDir dir;
  Harnessed r(dir.write("hello.lab", kHelloLab));
  const AlignHarness::Latency l = r.latency(0);
  ASSERT_TRUE(l.answered);
  EXPECT_EQ(l.min, 10 * GST_SECOND);
}

}  // namespace

namespace {

// Transcript mode: the whole stream is one utterance, aligned at EOS.
struct TranscriptRun {
  Output out;
  std::vector<std::string> warnings;
  double confidence = -1;               // the event's `confidence` (-1: absent)
  std::vector<double> word_confidence;  // its `word-confidences`
  double message_confidence = -1;       // the bus message's `confidence`
};

// `min_confidence` < 0 keeps the element's default, and so does a null
// `aligner` (sphinx, dtw, auto) or `reference_voice`.
TranscriptRun alignTranscript(const std::vector<int16_t>& audio, const char* transcript,
                              double min_confidence = -1, const char* aligner = nullptr,
                              const char* reference_voice = nullptr) {
  TranscriptRun t;
  Harnessed r("", nullptr, transcript);
  if (min_confidence >= 0) g_object_set(r.h->element, "min-confidence", min_confidence, nullptr);
  if (aligner != nullptr) gst_util_set_object_arg(G_OBJECT(r.h->element), "aligner", aligner);
  if (reference_voice != nullptr) g_object_set(r.h->element, "reference-voice", reference_voice, nullptr);
  const int buffers = r.audio(audio);
  EXPECT_TRUE(gst_harness_push_event(r.h, gst_event_new_eos()));
  // Every buffer comes out after the one event, unchanged.
  std::vector<int16_t> got;
  for (int k = 0; k < buffers; ++k) takeSamples(gst_harness_pull(r.h), &got);
  EXPECT_EQ(got, audio);
  takeUtteranceEvents(r.h, [&](const miketalk::UtteranceTimeline& tl, GstClockTime, const GstStructure* st) {
    t.out.timelines.push_back(tl);
    gst_structure_get_double(st, "confidence", &t.confidence);
    if (const GValue* words = gst_structure_get_value(st, "word-confidences"))
      for (guint i = 0; i < gst_value_array_get_size(words); ++i)
        t.word_confidence.push_back(g_value_get_double(gst_value_array_get_value(words, i)));
  });
  std::vector<std::string> expected_order = {"E0"};
  for (int k = 0; k < buffers; ++k) expected_order.push_back("B" + std::to_string(k));
  EXPECT_EQ(r.order, expected_order);
  // Warnings and element messages in one pass (a filtered pop drops the other kind).
  while (GstMessage* m = gst_bus_pop(r.bus)) {
    if (GST_MESSAGE_TYPE(m) == GST_MESSAGE_WARNING) {
      GError* err = nullptr;
      gst_message_parse_warning(m, &err, nullptr);
      t.warnings.push_back(err->message);
      g_error_free(err);
    } else if (GST_MESSAGE_TYPE(m) == GST_MESSAGE_ELEMENT) {
      gst_structure_get_double(gst_message_get_structure(m), "confidence", &t.message_confidence);
    }
    gst_message_unref(m);
  }
  return t;
}

enum class Match { kWhole, kPart };

// The run was refused: one warning (`warning`, whole or a part of it), and
// one timeline with the mouth at rest (one pau).
void expectRefusedAtRest(const TranscriptRun& t, const std::string& warning, Match match) {
  ASSERT_EQ(t.warnings.size(), 1u);
  if (match == Match::kWhole)
    EXPECT_EQ(t.warnings[0], warning);
  else
    EXPECT_NE(t.warnings[0].find(warning), std::string::npos) << t.warnings[0];
  ASSERT_EQ(t.out.timelines.size(), 1u);
  ASSERT_EQ(t.out.timelines[0].phones.size(), 1u);
  EXPECT_EQ(t.out.timelines[0].phones[0].name, "pau");
}

std::vector<int16_t> goForward() {
  std::ifstream f("/usr/share/pocketsphinx/test/data/goforward.raw", std::ios::binary | std::ios::ate);
  EXPECT_TRUE(f.good()) << "install pocketsphinx-testdata";
  std::vector<int16_t> s(static_cast<size_t>(f.tellg()) / 2);
  f.seekg(0);
  f.read(reinterpret_cast<char*>(s.data()), static_cast<std::streamsize>(s.size() * 2));
  return s;
}

TEST(SpeechAlignTranscript, RealSpeechAlignsWithTheWordsInOrder) {
  // pocketsphinx-testdata's goforward.raw: a person saying "go forward ten meters", 16 kHz.
  TranscriptRun t = alignTranscript(goForward(), "Go forward ten meters.");
  EXPECT_TRUE(t.warnings.empty()) << t.warnings[0];
  ASSERT_EQ(t.out.timelines.size(), 1u);
  const auto& tl = t.out.timelines[0];
  expectWordsInOrder(tl, {"go", "forward", "ten", "meters"});
  EXPECT_EQ(tl.phones[1].name, "g");  // after the leading pause
}

// The samples of a 16-bit mono WAV file (its "data" chunk).
std::vector<int16_t> wavSamples(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  EXPECT_GT(bytes.size(), 44u) << path;
  size_t at = 12;
  while (at + 8 <= bytes.size()) {
    uint32_t size = 0;
    std::memcpy(&size, bytes.data() + at + 4, 4);
    if (bytes.compare(at, 4, "data") == 0) {
      size = std::min<uint32_t>(size, static_cast<uint32_t>(bytes.size() - at - 8));
      std::vector<int16_t> s(size / 2);
      std::memcpy(s.data(), bytes.data() + at + 8, s.size() * 2);
      return s;
    }
    at += 8 + size + (size & 1);
  }
  ADD_FAILURE() << path << ": no data chunk";
  return {};
}

TEST(SpeechAlignTranscript, LibriVoxClipsAlignWithTheirWordsInOrder) {
  // pocketsphinx-testdata's LibriVox clips (Sense and Sensibility, a human
  // reader) with their transcription lines "<s> words </s> (file id)".
  const std::string dir = "/usr/share/pocketsphinx/test/data/librivox/";
  std::ifstream list(dir + "transcription");
  ASSERT_TRUE(list.good()) << "install pocketsphinx-testdata";
  std::string line;
  int clips = 0;
  while (std::getline(list, line)) {
    size_t open = line.rfind('(');
    std::string id = line.substr(open + 1, line.rfind(')') - open - 1);
    std::string text = line.substr(0, open);
    std::vector<std::string> expected;
    std::istringstream words(text);
    for (std::string w; words >> w;)
      if (w != "<s>" && w != "</s>") expected.push_back(w);
    std::string transcript;
    for (const auto& w : expected) transcript += w + " ";
    TranscriptRun t = alignTranscript(wavSamples(dir + id + ".wav"), transcript.c_str());
    EXPECT_TRUE(t.warnings.empty()) << id << ": " << t.warnings[0];
    ASSERT_EQ(t.out.timelines.size(), 1u) << id;
    expectWordsInOrder(t.out.timelines[0], expected, id);
    ++clips;
  }
  EXPECT_EQ(clips, 5);
}

TEST(SpeechAlignTranscript, LongRecordingsAreCutAtPausesAndAlignedPieceByPiece) {
  // goforward.raw, the five LibriVox clips, goforward.raw again and the first
  // clip again: 37.4 s of speech, 101 words. The first piece leaves once 20 s
  // are held and a buffer ends in a pause, before the stream ends.
  const std::string dir = "/usr/share/pocketsphinx/test/data/librivox/";
  std::ifstream list(dir + "transcription");
  ASSERT_TRUE(list.good()) << "install pocketsphinx-testdata";
  std::vector<std::pair<std::string, std::string>> clips;  // id, words
  for (std::string line; std::getline(list, line);) {
    size_t open = line.rfind('(');
    std::string text;
    std::istringstream in(line.substr(0, open));
    for (std::string w; in >> w;)
      if (w != "<s>" && w != "</s>") text += w + " ";
    clips.push_back({line.substr(open + 1, line.rfind(')') - open - 1), text});
  }
  ASSERT_EQ(clips.size(), 5u);
  std::vector<int16_t> audio = goForward();
  std::string transcript = "go forward ten meters ";
  for (const auto& c : clips) {
    std::vector<int16_t> s = wavSamples(dir + c.first + ".wav");
    audio.insert(audio.end(), s.begin(), s.end());
    transcript += c.second;
  }
  std::vector<int16_t> again = goForward();
  audio.insert(audio.end(), again.begin(), again.end());
  std::vector<int16_t> first = wavSamples(dir + clips[0].first + ".wav");
  audio.insert(audio.end(), first.begin(), first.end());
  transcript += "go forward ten meters " + clips[0].second;

  Harnessed r("", nullptr, transcript.c_str());
  size_t pushed_at_first_event = 0;
  const int buffers = r.audio(audio, 0, [&](int pushed) {
    if (pushed_at_first_event == 0 && !r.order.empty()) pushed_at_first_event = static_cast<size_t>(pushed);
  });
  ASSERT_TRUE(gst_harness_push_event(r.h, gst_event_new_eos()));
  // The first utterance left after 20 s (200 buffers) and before the end.
  EXPECT_GE(pushed_at_first_event, 200u);
  EXPECT_LT(pushed_at_first_event, static_cast<size_t>(buffers));
  std::vector<int16_t> got;
  for (int k = 0; k < buffers; ++k) takeSamples(gst_harness_pull(r.h), &got);
  EXPECT_EQ(got, audio);
  std::vector<std::string> words;
  int events = 0;
  takeUtteranceEvents(r.h, [&](const miketalk::UtteranceTimeline& tl, GstClockTime, const GstStructure*) {
    const std::vector<std::string> w = wordTexts(tl);
    words.insert(words.end(), w.begin(), w.end());
    ++events;
  });
  EXPECT_EQ(events, 2);
  EXPECT_EQ(words, miketalk::SphinxAligner::transcriptWords(transcript));
  EXPECT_EQ(words.size(), 101u);
  EXPECT_TRUE(r.warnings().empty());
  // Each event comes before its piece's first buffer, the second after the
  // first piece's last.
  ASSERT_EQ(r.order.front(), "E0");
  EXPECT_EQ(std::count(r.order.begin(), r.order.end(), "E1"), 1);
}

TEST(SpeechAlignTranscript, LatencyQueryAddsTheLongestPiece) {
  // Transcript mode holds up to one 60 s piece (cut at a pause after 20 s).
  Harnessed r("", nullptr, "go forward ten meters");
  const AlignHarness::Latency l = r.latency(0);
  ASSERT_TRUE(l.answered);
  EXPECT_EQ(l.min, 60 * GST_SECOND);
}

TEST(SpeechAlignTranscript, AnotherSentenceIsRefused) {
  // goforward.raw says "go forward ten meters"; the transcript is another sentence.
  TranscriptRun t =
      alignTranscript(goForward(), "Peter picked a peck of pickled peppers in May.", -1, "sphinx");
  expectRefusedAtRest(
      t,
      "was not aligned: the audio does not fit the transcript (the aligner found no path through "
      "all its words). It goes out with the mouth at rest.",
      Match::kPart);
}

TEST(SpeechAlignTranscript, SilenceOnlyIsRefused) {
  TranscriptRun t = alignTranscript(std::vector<int16_t>(32000, 0), "go forward ten meters", -1, "sphinx");
  expectRefusedAtRest(t, "was not aligned: the audio does not fit the transcript", Match::kPart);
  ASSERT_FALSE(::testing::Test::HasFatalFailure());
  EXPECT_EQ(t.warnings[0].rfind("utterance 0 (2.000 s of audio from 0.000 s) was not aligned: ", 0), 0u)
      << t.warnings[0];
}

TEST(SpeechAlignTranscript, WhitespaceTranscriptWarnsAndRests) {
  TranscriptRun t = alignTranscript(goForward(), "  \n\t ", -1, "sphinx");
  expectRefusedAtRest(
      t,
      "was not aligned: the transcript has no words to align (it is empty or only punctuation). "
      "It goes out with the mouth at rest.",
      Match::kPart);
  ASSERT_FALSE(::testing::Test::HasFatalFailure());
  EXPECT_EQ(t.warnings[0].rfind("utterance 0 (", 0), 0u) << t.warnings[0];
}

TEST(SpeechAlignTranscript, WordsInNoDictionaryComeFromFestival) {
  // "forwrd" and "meeterz" are in no CMU dictionary: Festival's
  // letter-to-sound rules say them (f ao er d, m iy t er z); "café" is the
  // dictionary's "cafe" (transliterated). goforward.raw says "go forward ten
  // meters".
  TranscriptRun t = alignTranscript(goForward(), "Go forwrd ten meeterz.");
  EXPECT_TRUE(t.warnings.empty()) << t.warnings[0];
  ASSERT_EQ(t.out.timelines.size(), 1u);
  std::vector<std::string> phones;
  for (const auto& p : t.out.timelines[0].phones) phones.push_back(p.name);
  EXPECT_EQ(wordTexts(t.out.timelines[0]), (std::vector<std::string>{"go", "forwrd", "ten", "meeterz"}));
  EXPECT_EQ(phones, (std::vector<std::string>{"pau", "g", "ow", "f", "ao", "er", "d", "t", "eh", "n", "m",
                                              "iy", "t", "er", "z", "pau"}));
  TranscriptRun accented = alignTranscript(goForward(), "café forward ten meters");
  EXPECT_TRUE(accented.warnings.empty()) << accented.warnings[0];
  ASSERT_EQ(accented.out.timelines.size(), 1u);
  ASSERT_EQ(accented.out.timelines[0].words.size(), 4u);
  EXPECT_EQ(accented.out.timelines[0].words[0].text, "café");
}

TEST(SpeechAlignTranscript, WordsNoOneCanSayAreNamed) {
  // No dictionary word, no ASCII form, and Festival's rules give no phones.
  TranscriptRun t = alignTranscript(goForward(), "Go forward \u65e5\u672c meters.", -1, "sphinx");
  expectRefusedAtRest(
      t,
      "was not aligned: the pronunciation dictionary lacks '\u65e5\u672c' (and Festival's lexicon "
      "and letter-to-sound rules give no phones); spell the word(s) out or use a label file. It "
      "goes out with the mouth at rest.",
      Match::kPart);
}

TEST(SpeechAlignTranscript, ConfidenceIsOnTheEventAndTheMessage) {
  TranscriptRun right = alignTranscript(goForward(), "Go forward ten meters.");
  TranscriptRun near = alignTranscript(goForward(), "Go backward two meters.", 0);
  EXPECT_TRUE(near.warnings.empty()) << near.warnings[0];
  // The same alignment gives the same figure (the decoder keeps no state
  // between utterances), on the event and the bus message alike.
  EXPECT_NEAR(right.confidence, 0.590, 0.0005);
  EXPECT_EQ(right.message_confidence, right.confidence);
  EXPECT_NEAR(near.confidence, 0.428, 0.0005);
  ASSERT_EQ(right.word_confidence.size(), 4u);
  ASSERT_EQ(near.word_confidence.size(), 4u);
  // A word that differs in most of its phones scores lower than the right
  // one (backward / forward); two / ten share their first phone and score
  // alike (0.46 both), so the per-word figure is a hint, not a verdict.
  EXPECT_LT(near.word_confidence[1], right.word_confidence[1] - 0.2);
  for (double c : right.word_confidence) {
    EXPECT_GE(c, 0.0);
    EXPECT_LE(c, 1.0);
  }
}

TEST(SpeechAlignTranscript, LowConfidenceIsRefusedWithItsScore) {
  TranscriptRun t = alignTranscript(goForward(), "Go backward two meters.", 0.5, "sphinx");
  expectRefusedAtRest(
      t,
      "utterance 0 (2.786 s of audio from 0.000 s) was not aligned: its confidence 0.43 is below "
      "min-confidence 0.50 (does the transcript match the audio?). It goes out with the mouth at "
      "rest.",
      Match::kWhole);
  EXPECT_NEAR(t.confidence, 0.428, 0.0005);  // the score still goes out
}

// aligner=dtw: Festival's own audio of a text (festivalsrc, kal_diphone,
// 16 kHz), aligned to the same text with the same voice's rendering as the
// reference, gives back festivalsrc's timeline to the nanosecond (the two
// renderings are the same samples, so the warp is the diagonal).
TEST(SpeechAlignDtw, FestivalsOwnAudioGivesItsExactTimeline) {
  // festivalsrc in a harness of its own (the test's registry holds only
  // this project's plugin).
  GstElement* src = gst_element_factory_make("festivalsrc", nullptr);
  ASSERT_NE(src, nullptr);
  g_object_set(src, "voice", "kal_diphone", "text", "go forward ten meters", nullptr);
  GstHarness* h = gst_harness_new_with_element(src, nullptr, "src");
  gst_object_unref(src);
  gst_harness_play(h);
  std::vector<int16_t> audio;
  GstBuffer* b = nullptr;
  while (gst_harness_pull_until_eos(h, &b) && b != nullptr) takeSamples(b, &audio);
  miketalk::UtteranceTimeline truth;
  int utterances = 0;
  takeUtteranceEvents(h, [&](const miketalk::UtteranceTimeline& t, GstClockTime, const GstStructure*) {
    truth = t;
    ++utterances;
  });
  gst_harness_teardown(h);
  ASSERT_EQ(utterances, 1);
  ASSERT_EQ(truth.sample_rate, kRate);
  ASSERT_EQ(static_cast<size_t>(truth.samples), audio.size());

  TranscriptRun t = alignTranscript(audio, "go forward ten meters", -1, "dtw", "kal_diphone");
  EXPECT_TRUE(t.warnings.empty()) << t.warnings[0];
  ASSERT_EQ(t.out.timelines.size(), 1u);
  const miketalk::UtteranceTimeline& got = t.out.timelines[0];
  EXPECT_EQ(got.voice, "speechalign");
  ASSERT_EQ(got.phones.size(), truth.phones.size());
  for (size_t i = 0; i < got.phones.size(); ++i) {
    EXPECT_EQ(got.phones[i].name, truth.phones[i].name) << i;
    EXPECT_EQ(got.phones[i].start_ns, truth.phones[i].start_ns) << i;
    EXPECT_EQ(got.phones[i].end_ns, truth.phones[i].end_ns) << i;
  }
  ASSERT_EQ(got.words.size(), truth.words.size());
  for (size_t i = 0; i < got.words.size(); ++i) {
    EXPECT_EQ(got.words[i].text, truth.words[i].text);
    EXPECT_EQ(got.words[i].start_ns, truth.words[i].start_ns) << i;
    EXPECT_EQ(got.words[i].end_ns, truth.words[i].end_ns) << i;
  }
  // Scored by the phone loop as PocketSphinx's alignments are.
  EXPECT_GT(t.confidence, 0.35);
  EXPECT_EQ(t.message_confidence, t.confidence);
  EXPECT_EQ(t.word_confidence.size(), 4u);
}

TEST(SpeechAlignDtw, RealSpeechAlignsWithTheWordsInOrder) {
  TranscriptRun t = alignTranscript(goForward(), "Go forward ten meters.", -1, "dtw", "kal_diphone");
  EXPECT_TRUE(t.warnings.empty()) << t.warnings[0];
  ASSERT_EQ(t.out.timelines.size(), 1u);
  const auto& tl = t.out.timelines[0];
  expectWordsInOrder(tl, {"go", "forward", "ten", "meters"});
}

TEST(SpeechAlignDtw, EmptyTranscriptAndSilenceAreRefused) {
  TranscriptRun empty = alignTranscript(goForward(), "  \n\t ", -1, "dtw");
  expectRefusedAtRest(
      empty,
      "utterance 0 (2.786 s of audio from 0.000 s) was not aligned: the transcript has no words to "
      "align (it is empty or only punctuation). It goes out with the mouth at rest.",
      Match::kWhole);
  TranscriptRun silence = alignTranscript(std::vector<int16_t>(32000, 0), "go forward ten meters", -1, "dtw");
  expectRefusedAtRest(
      silence,
      "utterance 0 (2.000 s of audio from 0.000 s) was not aligned: the audio is silent (no sample "
      "above -60 dBFS): there is no speech to align the transcript to. It goes out with the mouth "
      "at rest.",
      Match::kWhole);
}

TEST(SpeechAlignDtw, AnotherSentenceIsRefusedByItsConfidence) {
  // Time warping always finds a path: the phone loop's score refuses it.
  TranscriptRun t =
      alignTranscript(goForward(), "The birch canoe slid on the smooth planks.", -1, "dtw", "kal_diphone");
  expectRefusedAtRest(
      t,
      " is below min-confidence 0.35 (does the transcript match the audio?). It goes out with the "
      "mouth at rest.",
      Match::kPart);
  ASSERT_FALSE(::testing::Test::HasFatalFailure());
  EXPECT_EQ(
      t.warnings[0].rfind("utterance 0 (2.786 s of audio from 0.000 s) was not aligned: its confidence ", 0),
      0u)
      << t.warnings[0];
  EXPECT_LT(t.confidence, 0.35);
}

TEST(SpeechAlignAuto, PocketSphinxsFailureFallsBackToTimeWarping) {
  // PocketSphinx finds no path through another sentence; time warping
  // aligns it and the phone loop refuses it; the warning says both.
  TranscriptRun t =
      alignTranscript(goForward(), "The birch canoe slid on the smooth planks.", -1, "auto", "kal_diphone");
  ASSERT_EQ(t.warnings.size(), 1u);
  EXPECT_NE(t.warnings[0].find(" is below min-confidence 0.35 (does the transcript match the audio?) (time "
                               "warping; before it, PocketSphinx: the audio does not fit the transcript (the "
                               "aligner found no path through all its words)). It goes out with the mouth at "
                               "rest."),
            std::string::npos)
      << t.warnings[0];
  // The right transcript: PocketSphinx's alignment is taken (its score).
  TranscriptRun right = alignTranscript(goForward(), "Go forward ten meters.", -1, "auto");
  EXPECT_TRUE(right.warnings.empty()) << right.warnings[0];
  EXPECT_NEAR(right.confidence, 0.590, 0.0005);
}

}  // namespace

namespace {

// Timed text: speechalign with its `text` pad requested and fed from a
// test-side pad; the harness's upstream answers the LATENCY query as live.
// speechalign with its text pad requested (and linked by TextHarnessed).
GstElement* timedTextElement(guint64 max_hold) {
  GstElement* e = gst_element_factory_make("speechalign", nullptr);
  if (e == nullptr) return nullptr;
  g_object_set(e, "max-hold-time", max_hold, nullptr);
  GstPad* textpad = gst_element_request_pad_simple(e, "text");
  EXPECT_NE(textpad, nullptr);
  if (textpad != nullptr) gst_object_unref(textpad);  // the element keeps it
  return e;
}

// speechalign in timed-text mode, playing: the test pushes texts through
// `textsrc` (linked to the text pad, with stream-start, caps and a TIME
// segment sent) and audio through the harness.
struct TextHarnessed : AlignHarness {
  GstPad* textsrc = nullptr;
  GstPad* textpad = nullptr;
  explicit TextHarnessed(guint64 max_hold = 10 * GST_SECOND,
                         const char* text_caps = "text/x-raw, format=utf8")
      : AlignHarness(timedTextElement(max_hold)) {
    textpad = gst_element_get_static_pad(element, "text");
    textsrc = gst_pad_new("textsrc", GST_PAD_SRC);
    EXPECT_EQ(gst_pad_link(textsrc, textpad), GST_PAD_LINK_OK);
    gst_pad_set_active(textsrc, TRUE);
    play();
    gst_pad_push_event(textsrc, gst_event_new_stream_start("text"));
    GstCaps* caps = gst_caps_from_string(text_caps);
    gst_pad_push_event(textsrc, gst_event_new_caps(caps));
    gst_caps_unref(caps);
    GstSegment seg;
    gst_segment_init(&seg, GST_FORMAT_TIME);
    gst_pad_push_event(textsrc, gst_event_new_segment(&seg));
  }
  ~TextHarnessed() {
    teardown();
    gst_pad_set_active(textsrc, FALSE);
    gst_object_unref(textsrc);
    gst_object_unref(textpad);
  }
  void text(const char* words, GstClockTime pts) {
    GstBuffer* b = gst_buffer_new_memdup(words, std::strlen(words));
    GST_BUFFER_PTS(b) = pts;
    EXPECT_EQ(gst_pad_push(textsrc, b), GST_FLOW_OK);
  }
  // The utterance events that came out, with their stream-start, and the
  // samples of every buffer in order.
  std::vector<std::pair<GstClockTime, miketalk::UtteranceTimeline>> events;
  std::vector<int16_t> out;
  void drain() {
    for (;;) {
      takeUtteranceEvents(h,
                          [&](const miketalk::UtteranceTimeline& t, GstClockTime start, const GstStructure*) {
                            events.push_back({start, t});
                          });
      GstBuffer* b = gst_harness_try_pull(h);
      if (b == nullptr) break;
      takeSamples(b, &out);
    }
  }
  int buffersOut() const {
    return static_cast<int>(
        std::count_if(order.begin(), order.end(), [](const std::string& o) { return o[0] == 'B'; }));
  }
};

// goforward.raw, then quiet up to 3.0 s, then goforward.raw again: two
// utterances, the second from 3.0 s (a buffer boundary).
std::vector<int16_t> twoUtterances() {
  std::vector<int16_t> a = goForward();
  a.resize(3 * kRate, 0);
  std::vector<int16_t> b = goForward();
  a.insert(a.end(), b.begin(), b.end());
  a.resize(a.size() + kRate, 0);  // a second of quiet after
  return a;
}

TEST(SpeechAlignTimedText, LiveTextsCutTheAudioAtTheirPtsAndAlignWhenTheirPauseIsIn) {
  TextHarnessed r;
  const std::vector<int16_t> audio = twoUtterances();
  r.text("Go forward ten meters.", 0);
  r.text("Go forward ten meters.", 3 * GST_SECOND);
  // The first utterance leaves as soon as its audio is in: at the first
  // buffer ending in 300 ms of quiet after its speech, before the second
  // text's audio (from buffer 30) is pushed.
  const std::vector<int16_t> first(audio.begin(), audio.begin() + 3 * kRate);
  r.audio(first);
  EXPECT_EQ(r.order.front(), "E0");
  const int out_before_second = r.buffersOut();
  // goforward.raw's last frame over a tenth of its loud frames' level is
  // at 2.39 s; 300 ms of quiet after it end with buffer 26 (2.6-2.7 s): the
  // utterance, 27 buffers, left as that buffer came in.
  EXPECT_EQ(out_before_second, 27);
  const std::vector<int16_t> second(audio.begin() + 3 * kRate, audio.end());
  r.audio(second, 3 * kRate);
  ASSERT_TRUE(gst_harness_push_event(r.h, gst_event_new_eos()));
  r.drain();
  EXPECT_EQ(r.out, audio);  // every sample, in order
  std::vector<std::string> w = r.warnings();
  EXPECT_TRUE(w.empty()) << w[0];
  // The first text's utterance, then the pause after it at rest, then the
  // second text's from exactly 3.0 s.
  std::vector<std::pair<GstClockTime, miketalk::UtteranceTimeline>> speech;
  for (const auto& ev : r.events)
    if (!ev.second.words.empty()) speech.push_back(ev);
  ASSERT_EQ(speech.size(), 2u);
  EXPECT_EQ(speech[0].first, 0u);
  EXPECT_EQ(speech[1].first, 3 * GST_SECOND);
  EXPECT_EQ(wordTexts(speech[0].second), (std::vector<std::string>{"go", "forward", "ten", "meters"}));
  EXPECT_EQ(wordTexts(speech[1].second), (std::vector<std::string>{"go", "forward", "ten", "meters"}));
  // The same audio from its own start gives the same timeline.
  EXPECT_EQ(speech[0].second.words[0].start_ns, speech[1].second.words[0].start_ns);
  // Every sample is announced once: the events' lengths add up to the audio.
  int64_t samples = 0;
  for (const auto& ev : r.events) samples += ev.second.samples;
  EXPECT_EQ(samples, static_cast<int64_t>(audio.size()));
  for (size_t i = 1; i < r.events.size(); ++i)
    EXPECT_EQ(
        r.events[i].first,
        r.events[i - 1].first + gst_util_uint64_scale_int(r.events[i - 1].second.samples, GST_SECOND, kRate));
}

TEST(SpeechAlignTimedText, SpeechWithNoTextGoesOutAtRestAfterMaxHoldTimeWithAWarning) {
  TextHarnessed r(2 * GST_SECOND);
  std::vector<int16_t> audio = goForward();  // 2.786 s of speech, no text for it
  r.audio(audio);
  // Held up to max-hold-time (2 s: 20 buffers), then sent at rest.
  EXPECT_EQ(r.buffersOut(), 20);
  std::vector<std::string> w = r.warnings();
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(
      w[0],
      "2.000 s of speech from 0.000 s had no text on the text pad within max-hold-time (2.000 s); it goes "
      "out with the mouth at rest.");
  ASSERT_TRUE(gst_harness_push_event(r.h, gst_event_new_eos()));
  r.drain();
  EXPECT_EQ(r.out, audio);
  for (const auto& ev : r.events) {
    ASSERT_EQ(ev.second.phones.size(), 1u);
    EXPECT_EQ(ev.second.phones[0].name, "pau");
  }
}

TEST(SpeechAlignTimedText, ATextAfterItsAudioLeftIsAlignedFromTheAudioHeldWithAWarning) {
  TextHarnessed r(GST_SECOND);
  const std::vector<int16_t> audio = goForward();
  const std::vector<int16_t> first(audio.begin(), audio.begin() + 25 * kBufferSamples);
  r.audio(first);  // 2.5 s: two seconds went out at rest (no text), 0.5 s held
  EXPECT_EQ(r.buffersOut(), 20);
  r.text("Go forward ten meters.", 0);
  const std::vector<int16_t> rest(audio.begin() + 25 * kBufferSamples, audio.end());
  r.audio(rest, 25 * kBufferSamples);
  std::vector<std::string> w = r.warnings();
  ASSERT_EQ(w.size(), 3u);
  EXPECT_EQ(
      w[0],
      "1.000 s of speech from 0.000 s had no text on the text pad within max-hold-time (1.000 s); it goes "
      "out with the mouth at rest.");
  EXPECT_EQ(
      w[1],
      "1.000 s of speech from 1.000 s had no text on the text pad within max-hold-time (1.000 s); it goes "
      "out with the mouth at rest.");
  EXPECT_EQ(
      w[2],
      "text 0 of the text pad (\"Go forward ten meters.\") is timed at 0.000 s, but the audio up to 2.000 s "
      "had already gone out; it is aligned to the audio from 2.000 s on. Raise max-hold-time if the text "
      "comes this late.");
  ASSERT_TRUE(gst_harness_push_event(r.h, gst_event_new_eos()));
  r.drain();
  EXPECT_EQ(r.out, audio);
}

TEST(SpeechAlignTimedText, PangoMarkupIsStrippedToItsWords) {
  TextHarnessed r(10 * GST_SECOND, "text/x-raw, format=pango-markup");
  r.text("<i>Go forward</i> ten &amp; meters.", 0);
  std::vector<int16_t> audio = goForward();
  r.audio(audio);
  ASSERT_TRUE(gst_harness_push_event(r.h, gst_event_new_eos()));
  r.drain();
  EXPECT_EQ(r.out, audio);
  std::vector<std::string> w = r.warnings();
  EXPECT_TRUE(w.empty()) << w[0];  // "&" is no word: go forward ten meters
  ASSERT_FALSE(r.events.empty());
  EXPECT_EQ(wordTexts(r.events[0].second), (std::vector<std::string>{"go", "forward", "ten", "meters"}));
}

TEST(SpeechAlignTimedText, QuietWithNoTextGoesOutAtRestWithoutAWarning) {
  TextHarnessed r(GST_SECOND);
  r.audio(std::vector<int16_t>(3 * kRate, 0));
  EXPECT_EQ(r.buffersOut(), 30);  // each second as it fills max-hold-time
  EXPECT_TRUE(r.warnings().empty());
  r.drain();
  ASSERT_EQ(r.events.size(), 3u);
  EXPECT_EQ(r.events[2].first, 2 * GST_SECOND);
}

TEST(SpeechAlignTimedText, LatencyIsMaxHoldTimeAndAQuarterForTheAlignment) {
  TextHarnessed r(2 * GST_SECOND);
  const AlignHarness::Latency l = r.latency(20 * GST_MSECOND);
  ASSERT_TRUE(l.answered);
  EXPECT_TRUE(l.live);
  EXPECT_EQ(l.min, 20 * GST_MSECOND + 2500 * GST_MSECOND);
  EXPECT_TRUE(!GST_CLOCK_TIME_IS_VALID(l.max) || l.max >= l.min);
}

TEST(SpeechAlignTimedText, TheTextPadIsRequestedReleasedAndRequestedAgain) {
  GstElement* e = gst_element_factory_make("speechalign", nullptr);
  GstPad* first = gst_element_request_pad_simple(e, "text");
  ASSERT_NE(first, nullptr);
  EXPECT_EQ(gst_element_request_pad_simple(e, "words"), nullptr);  // its one name
  gst_element_release_request_pad(e, first);
  gst_object_unref(first);
  GstPad* again = gst_element_request_pad_simple(e, "text");
  EXPECT_NE(again, nullptr);
  gst_object_unref(again);
  gst_object_unref(e);
}

// Non-live: upstream answers the LATENCY query as not live; the audio,
// pushed from its own thread, waits for the texts of its audio, which the
// test pushes only after starting it: the result is the live one.
GstPadProbeReturn answerNotLive(GstPad*, GstPadProbeInfo* info, gpointer) {
  GstQuery* q = GST_PAD_PROBE_INFO_QUERY(info);
  if (GST_QUERY_TYPE(q) != GST_QUERY_LATENCY) return GST_PAD_PROBE_OK;
  gst_query_set_latency(q, FALSE, 0, GST_CLOCK_TIME_NONE);
  return GST_PAD_PROBE_HANDLED;
}

struct AudioPush {
  TextHarnessed* r;
  const std::vector<int16_t>* audio;
};

TEST(SpeechAlignTimedText, NonLiveWaitsForTheTextsOfItsAudio) {
  TextHarnessed r;
  gst_pad_add_probe(r.h->srcpad, GST_PAD_PROBE_TYPE_QUERY_UPSTREAM, answerNotLive, nullptr, nullptr);
  const std::vector<int16_t> audio = twoUtterances();
  AudioPush push{&r, &audio};
  GThread* thread = g_thread_new(
      "audio",
      [](gpointer data) -> gpointer {
        auto* p = static_cast<AudioPush*>(data);
        p->r->audio(*p->audio);
        gst_harness_push_event(p->r->h, gst_event_new_eos());
        return nullptr;
      },
      &push);
  r.text("Go forward ten meters.", 0);
  r.text("Go forward ten meters.", 3 * GST_SECOND);
  gst_pad_push_event(r.textsrc, gst_event_new_eos());
  g_thread_join(thread);
  r.drain();
  EXPECT_EQ(r.out, audio);
  std::vector<std::string> w = r.warnings();
  EXPECT_TRUE(w.empty()) << w[0];
  std::vector<std::pair<GstClockTime, std::vector<std::string>>> speech;
  for (const auto& ev : r.events)
    if (!ev.second.words.empty()) speech.push_back({ev.first, wordTexts(ev.second)});
  const std::vector<std::string> words = {"go", "forward", "ten", "meters"};
  ASSERT_EQ(speech.size(), 2u);
  EXPECT_EQ(speech[0], (std::pair<GstClockTime, std::vector<std::string>>{0, words}));
  EXPECT_EQ(speech[1], (std::pair<GstClockTime, std::vector<std::string>>{3 * GST_SECOND, words}));
}

TEST(SpeechAlignNearMiss, AWordTheAudioLacksIsNamedAndTheOthersAlign) {
  TranscriptRun t = alignTranscript(goForward(), "Go forward yellow ten meters.");
  ASSERT_EQ(t.warnings.size(), 1u);
  EXPECT_EQ(
      t.warnings[0],
      "utterance 0 (2.786 s of audio from 0.000 s) does not quite match its transcript: 'yellow' (word 3) "
      "was not heard (at 1.170 s). Its timeline has the 4 of 5 words that were heard.");
  ASSERT_EQ(t.out.timelines.size(), 1u);
  EXPECT_EQ(wordTexts(t.out.timelines[0]), (std::vector<std::string>{"go", "forward", "ten", "meters"}));
}

TEST(SpeechAlignNearMiss, AWordTheTranscriptLacksIsPlaced) {
  TranscriptRun t = alignTranscript(goForward(), "Go ten meters.");
  ASSERT_EQ(t.warnings.size(), 1u);
  EXPECT_EQ(t.warnings[0],
            "utterance 0 (2.786 s of audio from 0.000 s) does not quite match its transcript: speech the "
            "transcript lacks (0.630 s to 1.150 s) between 'go' and 'ten'. Its timeline has the 3 of 3 words "
            "that were heard.");
  ASSERT_EQ(t.out.timelines.size(), 1u);
  EXPECT_EQ(wordTexts(t.out.timelines[0]), (std::vector<std::string>{"go", "ten", "meters"}));
  // The speech between is in the timeline as the phones heard (the mouth moves).
  size_t between = 0;
  for (const auto& p : t.out.timelines[0].phones)
    if (p.start_ns >= 630000000 && p.end_ns <= 1150000000 && p.name != "pau") ++between;
  EXPECT_GT(between, 2u);
}

TEST(SpeechAlignNearMiss, AChangedWordIsNamedWithWhereItWasSaid) {
  TranscriptRun t = alignTranscript(goForward(), "Go forward ten kilometers.");
  ASSERT_EQ(t.warnings.size(), 1u);
  EXPECT_EQ(
      t.warnings[0],
      "utterance 0 (2.786 s of audio from 0.000 s) does not quite match its transcript: 'kilometers' (word "
      "4) was heard as something else (1.580 s to 2.120 s). Its timeline has the 3 of 4 words that were "
      "heard.");
  ASSERT_EQ(t.out.timelines.size(), 1u);
  EXPECT_EQ(wordTexts(t.out.timelines[0]), (std::vector<std::string>{"go", "forward", "ten"}));
}

}  // namespace

int main(int argc, char** argv) {
  gst_init(&argc, &argv);
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
