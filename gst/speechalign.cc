// SPDX-License-Identifier: LGPL-2.1-or-later
// speechalign (docs/speechalign.md). The element holds the audio of one
// utterance at a time (up to max-hold-time), cut at buffer boundaries that
// fall in a pause of the labels, so every buffer leaves exactly as it came
// (same memory, PTS, duration, flags) and the utterance's event goes out
// before its first buffer. All timing decisions are lib/align's
// (LabelTimeline); this file only moves buffers and events.
//
// Locks: Settings (the properties) under the object lock. State belongs to
// the streaming thread (chain and serialized events); it is replaced by a
// fresh value on READY->PAUSED (after the labels are read) and PAUSED->READY,
// when no streaming thread runs. The `text` request pad's texts reach the
// audio's streaming thread through TextInput (its own GMutex and GCond: the
// text pad's streaming thread adds, the audio's takes; a non-live audio
// thread waits on it for the texts of its audio).
#include "speechalign.h"

#include <glib/gstdio.h>
#include <gst/audio/audio.h>

#include <deque>
#include <memory>
#include <optional>
#include <string>

#include "align/dtw_aligner.h"
#include "align/label_formats.h"
#include "align/label_timeline.h"
#include "align/pause_finder.h"
#include "align/sphinx_aligner.h"
#include "align/text_cut.h"
#include "callback-guard.h"
#include "common/error.h"
#include "locks.h"
#include "text-pad.h"
#include "timeline-event.h"
#include "timeline/integer_time.h"
#include "tts/festival_engine.h"

GST_DEBUG_CATEGORY_STATIC(speechalign_debug);
#define GST_CAT_DEFAULT speechalign_debug

namespace {

constexpr guint64 kDefaultMaxHold = 10 * GST_SECOND;
constexpr const char* kVoice = "speechalign";  // the event's `voice`: no Festival voice spoke this

// Transcript mode cuts the stream into pieces aligned one by one (so memory
// stays bounded and the first utterance leaves early): a piece ends at the
// first buffer that ends in a pause (kPauseMs of quiet, lib/align's
// PauseFinder) once kMinPiece of audio is held, or at kMaxPiece without a
// pause; EOS ends the last. Each piece but the last takes the longest prefix
// of the words left that it holds (SphinxAligner::alignPrefix), from a window
// of kWindowWordsPerSecond words per second of audio (plus kWindowSlack).
constexpr guint64 kMinPiece = 20 * GST_SECOND;
constexpr guint64 kMaxPiece = 60 * GST_SECOND;
constexpr int kPauseMs = 300;
constexpr int kWindowWordsPerSecond = 8;  // fast speech is 4-5 words a second
constexpr size_t kWindowSlack = 16;
// The DTW aligner's window is narrower: Festival renders every word of it
// (about 0.1 s per second of speech with the HTS voice), so a wide window
// costs time where PocketSphinx's grammar costs next to nothing.
constexpr int kDtwWindowWordsPerSecond = 5;
constexpr gsize kMaxTranscriptBytes = 1 << 20;
// Timed text: an utterance is aligned when its audio is in, so its first
// sample leaves after up to max-hold-time of audio plus the alignment, which
// takes up to a quarter of the audio's time (docs/speechalign.md, "Timed
// text": measured on this 2-core machine, loaded).
constexpr guint64 kAlignTimeDivisor = 4;

// Below this phone agreement an alignment is refused (docs/speechalign.md,
// "Confidence": the measured spread of right and wrong transcripts).
constexpr double kDefaultMinConfidence = 0.35;

enum {
  PROP_0,
  PROP_LABELS_LOCATION,
  PROP_LABELS_FORMAT,
  PROP_MAX_HOLD_TIME,
  PROP_TRANSCRIPT,
  PROP_TRANSCRIPT_LOCATION,
  PROP_MIN_CONFIDENCE,
  PROP_ALIGNER,
  PROP_REFERENCE_VOICE
};

// Which forced aligner transcript mode uses (docs/speechalign.md, "Sphinx
// or DTW": the measured comparison that chose the default).
enum class Aligner { kSphinx = 0, kDtw = 1, kAuto = 2 };
constexpr Aligner kDefaultAligner = Aligner::kSphinx;

GType alignerType() {
  static GType type = 0;
  if (g_once_init_enter(&type)) {
    static const GEnumValue values[] = {
        {static_cast<gint>(Aligner::kSphinx), "PocketSphinx: a grammar of the transcript's phones", "sphinx"},
        {static_cast<gint>(Aligner::kDtw),
         "Dynamic time warping against Festival's rendering of the transcript", "dtw"},
        {static_cast<gint>(Aligner::kAuto),
         "PocketSphinx, then time warping where PocketSphinx finds no path or scores below min-confidence",
         "auto"},
        {0, nullptr, nullptr}};
    g_once_init_leave(&type, g_enum_register_static("GstSpeechAlignAligner", values));
  }
  return type;
}

// The text pad's side: texts in arrival order, for the audio's streaming
// thread to take. Under `lock`; the audio thread waits on `cond` (non-live)
// until the texts of its audio are in.
struct TextInput {
  GMutex lock;
  GCond cond;
  struct Pending {
    uint64_t id;
    GstClockTime running_time;  // NONE: at once (no PTS)
    std::string text;
  };
  std::deque<Pending> pending;
  GstClockTime horizon = 0;  // every text before this running time is in
  bool ended = false;        // EOS on the text pad
  bool flushing = false;     // the audio pad flushes or the element stops: no waiting
  uint64_t next_id = 0;
  TextInput() {
    g_mutex_init(&lock);
    g_cond_init(&cond);
  }
  ~TextInput() {
    g_cond_clear(&cond);
    g_mutex_clear(&lock);
  }
};

// A text of the text pad on the audio's sample grid.
struct TimedText {
  uint64_t id;
  int64_t start;  // sample index of its first sample
  std::string text;
  std::vector<std::string> words;
  size_t next_word = 0;
  bool done = false;  // its words are placed (or its audio is over)
};

struct Settings {
  std::string transcript;
  std::string transcript_location;
  std::string labels_location;
  std::string labels_format = "auto";
  guint64 max_hold = kDefaultMaxHold;
  double min_confidence = kDefaultMinConfidence;
  Aligner aligner = kDefaultAligner;
  std::string reference_voice;  // Festival voice of the DTW reference; empty: Festival's default
};

struct State {
  std::shared_ptr<const miketalk::LabelTrack> labels;  // null: every utterance neutral
  std::optional<miketalk::LabelTimeline> timeline;     // labels at the negotiated rate
  std::optional<std::string> transcript;               // aligned piece by piece when set (and no labels)
  std::vector<std::string> words;                      // the transcript's words (transcriptWords)
  size_t next_word = 0;                                // the first word no piece has taken yet
  std::optional<miketalk::PauseFinder> pauses;         // transcript mode: the held piece's levels
  std::unique_ptr<miketalk::SphinxAligner> aligner;    // made at the first alignment, reused after
  std::unique_ptr<miketalk::DtwAligner> dtw;           // the same, for aligner=dtw and auto's fallback
  int rate = 0;
  int64_t max_hold_samples = 0;
  // Timed text (the text pad was requested, no labels): the texts taken
  // from TextInput, the audio's segment (to read their running times), and
  // whether upstream is live (asked at the first buffer).
  bool text_mode = false;
  std::deque<TimedText> texts;
  GstSegment segment;
  std::optional<bool> live;
  int64_t last_buffer_samples = 0;
  int64_t position = -1;  // sample index of the next input sample; -1 before the first buffer
  // Held back: the current utterance's buffers and the serialized events
  // between them, in arrival order.
  std::deque<GstMiniObject*> held;
  int64_t held_begin = 0;  // sample index of the first held buffer's first sample
  GstClockTime held_pts = GST_CLOCK_TIME_NONE;
  bool held_has_buffer = false;
  uint64_t next_id = 0;
  bool warned_past_end = false;

  State() { gst_segment_init(&segment, GST_FORMAT_TIME); }
  State(const State&) = delete;
  State& operator=(const State&) = delete;
  State& operator=(State&& o) noexcept {
    clearHeld();
    labels = std::move(o.labels);
    timeline = std::move(o.timeline);
    transcript = std::move(o.transcript);
    words = std::move(o.words);
    next_word = o.next_word;
    pauses = std::move(o.pauses);
    aligner = std::move(o.aligner);
    dtw = std::move(o.dtw);
    rate = o.rate;
    max_hold_samples = o.max_hold_samples;
    text_mode = o.text_mode;
    texts = std::move(o.texts);
    segment = o.segment;
    live = o.live;
    last_buffer_samples = o.last_buffer_samples;
    position = o.position;
    held.swap(o.held);
    held_begin = o.held_begin;
    held_pts = o.held_pts;
    held_has_buffer = o.held_has_buffer;
    next_id = o.next_id;
    warned_past_end = o.warned_past_end;
    return *this;
  }
  ~State() { clearHeld(); }
  void clearHeld() {
    for (GstMiniObject* m : held) gst_mini_object_unref(m);
    held.clear();
    held_has_buffer = false;
    held_pts = GST_CLOCK_TIME_NONE;
  }
};

}  // namespace

struct _GstSpeechAlign {
  GstElement parent;
  GstPad* sinkpad;
  GstPad* srcpad;
  Settings* settings;  // object lock
  State* state;        // streaming thread
  // The text pad's glue (gst/text-pad.h); its pad(), null until requested,
  // under the object lock.
  miketalk::TimedTextPad* textpad;
  TextInput* text;  // its own lock
};

G_DEFINE_TYPE_WITH_CODE(GstSpeechAlign, gst_speech_align, GST_TYPE_ELEMENT,
                        GST_DEBUG_CATEGORY_INIT(speechalign_debug, "speechalign", 0,
                                                "speech audio + labels -> miketalk/utterance events"))
GST_ELEMENT_REGISTER_DEFINE(speechalign, "speechalign", GST_RANK_NONE, GST_TYPE_SPEECH_ALIGN)

namespace {

GstStaticPadTemplate sink_template = GST_STATIC_PAD_TEMPLATE(
    "sink", GST_PAD_SINK, GST_PAD_ALWAYS,
    GST_STATIC_CAPS("audio/x-raw, format=(string)S16LE, channels=(int)1, rate=(int)[1, 1000000], "
                    "layout=(string)interleaved"));
GstStaticPadTemplate text_template =
    GST_STATIC_PAD_TEMPLATE("text", GST_PAD_SINK, GST_PAD_REQUEST,
                            GST_STATIC_CAPS("text/x-raw, format = (string) { utf8, pango-markup }"));
GstStaticPadTemplate src_template = GST_STATIC_PAD_TEMPLATE(
    "src", GST_PAD_SRC, GST_PAD_ALWAYS,
    GST_STATIC_CAPS("audio/x-raw, format=(string)S16LE, channels=(int)1, rate=(int)[1, 1000000], "
                    "layout=(string)interleaved"));

// The labels the settings name, read now (READY->PAUSED, before any data
// flows). A problem is a warning and the stream goes on with neutral
// timelines: the audio always passes.
std::shared_ptr<const miketalk::LabelTrack> loadLabels(GstSpeechAlign* self) {
  Settings s;
  {
    miketalk::ObjectLockGuard lock(self);
    s = *self->settings;
  }
  bool text_pad;
  {
    miketalk::ObjectLockGuard lock(self);
    text_pad = self->textpad->pad() != nullptr;
  }
  try {
    if (s.labels_location.empty() && (text_pad || !s.transcript.empty() || !s.transcript_location.empty()))
      return nullptr;
    if (s.labels_location.empty())
      throw miketalk::Error(
          "speechalign has no timing to send: set labels-location to a label file, or transcript or "
          "transcript-location to the words spoken (or link its text pad)");
    auto format = miketalk::labelFormatFromName(s.labels_format);
    if (!format)
      throw miketalk::Error("labels-format '" + s.labels_format + "' is not one of " +
                            miketalk::labelFormatNames());
    return std::make_shared<const miketalk::LabelTrack>(miketalk::readLabelFile(s.labels_location, *format));
  } catch (const miketalk::Error& e) {
    GST_ELEMENT_WARNING(
        self, RESOURCE, READ, ("%s. The audio passes through with the mouth at rest.", e.describe().c_str()),
        ("labels-location=%s labels-format=%s", s.labels_location.c_str(), s.labels_format.c_str()));
  } catch (const std::exception& e) {
    GST_ELEMENT_WARNING(self, RESOURCE, READ,
                        ("%s. The audio passes through with the mouth at rest.", e.what()),
                        ("labels-location=%s", s.labels_location.c_str()));
  }
  return nullptr;
}

// The transcript the settings give (transcript-location read now), or
// nullopt (with a warning when the file cannot be used).
std::optional<std::string> loadTranscript(GstSpeechAlign* self) {
  Settings s;
  {
    miketalk::ObjectLockGuard lock(self);
    s = *self->settings;
  }
  if (!s.labels_location.empty() || (s.transcript.empty() && s.transcript_location.empty()))
    return std::nullopt;
  if (s.transcript_location.empty()) return s.transcript;
  GStatBuf st;
  gchar* text = nullptr;
  gsize length = 0;
  GError* error = nullptr;
  std::string problem;
  if (g_stat(s.transcript_location.c_str(), &st) != 0)
    problem = "the transcript file cannot be opened; check transcript-location";
  else if (static_cast<guint64>(st.st_size) > kMaxTranscriptBytes)
    problem = "the transcript file is " + std::to_string(static_cast<guint64>(st.st_size)) +
              " bytes; transcripts over 1 MiB are refused (is this the audio?)";
  else if (!g_file_get_contents(s.transcript_location.c_str(), &text, &length, &error))
    problem = std::string("the transcript file cannot be read (") + error->message + ")";
  else if (!g_utf8_validate(text, static_cast<gssize>(length), nullptr))
    problem = "the transcript file is not UTF-8 text; save it as UTF-8";
  g_clear_error(&error);
  if (!problem.empty()) {
    g_free(text);
    GST_ELEMENT_WARNING(self, RESOURCE, READ,
                        ("%s: %s. The audio passes through with the mouth at rest.",
                         s.transcript_location.c_str(), problem.c_str()),
                        (nullptr));
    return std::nullopt;
  }
  std::string t(text, length);
  g_free(text);
  return t;
}

void pushEvent(GstSpeechAlign* self, GstEvent* event) {
  gst_pad_push_event(self->srcpad, event);  // a refused event is not an error: the audio still goes
}

// Festival's pronunciations (its lexicon, then letter-to-sound rules) of
// the words the aligner's dictionary lacks, with the default voice's lexicon
// when it speaks the radio phone set the aligner reads. The words go to
// Festival as data (FestivalEngine::pronunciations), never to its evaluator.
// Festival missing or failing leaves the words unknown (the warning names them).
miketalk::Pronunciations festivalPronunciations(GstSpeechAlign* self, const std::vector<std::string>& words) {
  miketalk::Pronunciations out;
  if (words.empty()) return out;
  try {
    miketalk::FestivalEngine& engine = miketalk::FestivalEngine::instance();
    const std::string voice = engine.defaultVoice();
    std::string phone_set;
    engine.phoneSetPhones(voice, &phone_set);
    if (phone_set != "radio") {
      GST_INFO_OBJECT(self, "Festival's voice %s uses phone set %s, not radio: no fallback pronunciations",
                      voice.c_str(), phone_set.c_str());
      return out;
    }
    std::vector<std::vector<std::string>> phones = engine.pronunciations(voice, words);
    for (size_t i = 0; i < words.size() && i < phones.size(); ++i) out[words[i]] = phones[i];
  } catch (const miketalk::Error& e) {
    GST_INFO_OBJECT(self, "no fallback pronunciations from Festival: %s", e.describe().c_str());
  }
  return out;
}

// Aligns the held audio to the transcript; on failure a warning naming the
// utterance and why, and the neutral timeline.
miketalk::UtteranceTimeline alignHeld(GstSpeechAlign* self, bool last, double* confidence,
                                      std::vector<double>* word_confidence) {
  State& st = *self->state;
  const uint64_t id = st.next_id++;
  std::vector<int16_t> samples;
  samples.reserve(static_cast<size_t>(st.position - st.held_begin));
  for (GstMiniObject* m : st.held) {
    if (!GST_IS_BUFFER(m)) continue;
    GstMapInfo map;
    if (!gst_buffer_map(GST_BUFFER(m), &map, GST_MAP_READ)) continue;
    const auto* d = reinterpret_cast<const int16_t*>(map.data);
    samples.insert(samples.end(), d, d + map.size / sizeof(int16_t));
    gst_buffer_unmap(GST_BUFFER(m), &map);
  }
  if (!st.words.empty() && st.next_word == st.words.size()) {
    // Every word is placed: what is left (trailing silence, applause) rests.
    GST_DEBUG_OBJECT(self, "utterance %" G_GUINT64_FORMAT ": no words left, the mouth rests", id);
    return miketalk::neutralTimeline(static_cast<int64_t>(samples.size()), st.rate, id, kVoice);
  }
  Settings set;
  {
    miketalk::ObjectLockGuard lock(self);
    set = *self->settings;
  }
  // Why auto's first choice (PocketSphinx) was not taken, for the warning
  // when the fallback fails too.
  std::string before;
  try {
    if (!st.aligner || st.aligner->sampleRate() != st.rate)
      st.aligner.reset(new miketalk::SphinxAligner(st.rate));
    // The last piece takes every word left; an earlier one the prefix it holds.
    std::vector<std::string> words(st.words.begin() + static_cast<std::ptrdiff_t>(st.next_word), st.words.end());
    if (!last) {
      const size_t window =
          kWindowSlack + static_cast<size_t>(kWindowWordsPerSecond * (samples.size() / st.rate + 1));
      if (words.size() > window) words.resize(window);
    }
    const auto* data = samples.data();
    const auto count = static_cast<int64_t>(samples.size());
    struct Attempt {
      miketalk::UtteranceTimeline timeline;
      double confidence = 0;
      std::vector<double> words;
      size_t words_used = 0;  // of `words` (the transcript's), heard or not
      std::vector<miketalk::TranscriptMismatch> mismatches;  // PocketSphinx's near misses
    };
    auto sphinx = [&] {
      std::string joined;
      for (const auto& w : words) joined += w + " ";
      miketalk::Pronunciations fallback = festivalPronunciations(self, st.aligner->missingWords(joined));
      miketalk::SphinxAlignment a = last ? st.aligner->align(data, count, joined, id, fallback)
                                         : st.aligner->alignPrefix(data, count, words, id, fallback);
      return Attempt{std::move(a.timeline), a.confidence, std::move(a.word_confidence), a.words_used,
                     std::move(a.mismatches)};
    };
    // Time warping against Festival's rendering, scored by the same phone
    // loop, so min-confidence means the same for both aligners.
    auto dtw = [&] {
      if (!st.dtw || st.dtw->sampleRate() != st.rate)
        st.dtw.reset(new miketalk::DtwAligner(st.rate, set.reference_voice));
      std::vector<std::string> window = words;
      const size_t most =
          kWindowSlack + static_cast<size_t>(kDtwWindowWordsPerSecond * (samples.size() / st.rate + 1));
      if (!last && window.size() > most) window.resize(most);
      miketalk::DtwAlignment d = st.dtw->align(data, count, window, id, !last);
      Attempt a{std::move(d.timeline), 0, {}, 0, {}};
      a.words_used = a.timeline.words.size();
      a.confidence = st.aligner->scoreTimeline(data, count, a.timeline, &a.words);
      return a;
    };
    Attempt a;
    bool have = false;
    if (set.aligner != Aligner::kDtw) {
      try {
        a = sphinx();
        have = set.aligner == Aligner::kSphinx || a.confidence >= set.min_confidence;
        if (!have) {
          char score[32];
          g_snprintf(score, sizeof score, "%.2f", a.confidence);
          before = std::string("PocketSphinx's alignment scored ") + score;
        }
      } catch (const miketalk::Error& e) {
        if (set.aligner == Aligner::kSphinx) throw;
        before = "PocketSphinx: " + e.describe();
      }
    }
    if (!have) a = dtw();
    *confidence = a.confidence;
    *word_confidence = a.words;
    if (a.confidence >= set.min_confidence) {
      if (!a.mismatches.empty()) {
        // A near miss: the words heard go out, the warning says where the
        // transcript and the audio part.
        const std::vector<std::string> used(words.begin(),
                                            words.begin() + static_cast<std::ptrdiff_t>(a.words_used));
        GST_ELEMENT_WARNING(
            self, STREAM, FAILED,
            ("utterance %" G_GUINT64_FORMAT " (%.3f s of audio from %.3f s) does not quite match its "
                                            "transcript: %s. Its timeline has the %zu "
             "of %zu words that were heard.",
             id, static_cast<double>(samples.size()) / st.rate, static_cast<double>(st.held_begin) / st.rate,
             miketalk::describeMismatches(a.mismatches, used,
                                          miketalk::scaleFloor(st.held_begin, GST_SECOND, st.rate))
                 .c_str(),
             a.timeline.words.size(), a.words_used),
            ("transcript: %s", st.transcript->c_str()));
      }
      st.next_word += a.words_used;
      return a.timeline;
    }
    GST_ELEMENT_WARNING(
        self, STREAM, FAILED,
        ("utterance %" G_GUINT64_FORMAT
         " (%.3f s of audio from %.3f s) was not aligned: its confidence %.2f is "
         "below min-confidence %.2f (does the transcript match the audio?)%s. It goes out with the mouth at "
         "rest.",
         id, static_cast<double>(samples.size()) / st.rate, static_cast<double>(st.held_begin) / st.rate,
         a.confidence, set.min_confidence,
         before.empty() ? "" : (" (time warping; before it, " + before + ")").c_str()),
        ("transcript: %s", st.transcript->c_str()));
    return miketalk::neutralTimeline(static_cast<int64_t>(samples.size()), st.rate, id, kVoice);
  } catch (const std::exception& e) {
    const auto* me = dynamic_cast<const miketalk::Error*>(&e);
    GST_ELEMENT_WARNING(
        self, STREAM, FAILED,
        ("utterance %" G_GUINT64_FORMAT " (%.3f s of audio from %.3f s) was not aligned: %s%s. It goes "
         "out with the mouth at rest.",
         id, static_cast<double>(samples.size()) / st.rate, static_cast<double>(st.held_begin) / st.rate,
         me != nullptr ? me->describe().c_str() : e.what(),
         before.empty() ? "" : (" (time warping; before it, " + before + ")").c_str()),
        ("transcript: %s", st.transcript->c_str()));
  }
  return miketalk::neutralTimeline(static_cast<int64_t>(samples.size()), st.rate, id, kVoice);
}

// The alignment's confidence on the utterance's event and message
// (docs/speechalign.md): `confidence` (double, 0..1) and, when the words went
// out, `word-confidences` (one double per entry of `words`).
void addConfidence(GstStructure* s, double confidence, const std::vector<double>& words,
                   const miketalk::UtteranceTimeline& t) {
  gst_structure_set(s, "confidence", G_TYPE_DOUBLE, confidence, nullptr);
  if (words.empty() || words.size() != t.words.size()) return;
  GValue array = G_VALUE_INIT;
  gst_value_array_init(&array, static_cast<guint>(words.size()));
  for (double c : words) {
    GValue v = G_VALUE_INIT;
    g_value_init(&v, G_TYPE_DOUBLE);
    g_value_set_double(&v, c);
    gst_value_array_append_and_take_value(&array, &v);
  }
  gst_structure_take_value(s, "word-confidences", &array);
}

// Sends the held utterance: its event (and bus message), then what was held.
// `last`: the stream ends here (a transcript's piece takes every word left).
// `neutral`: with the mouth at rest, whatever the mode.
GstFlowReturn flushHeld(GstSpeechAlign* self, bool last = true, bool neutral = false) {
  State& st = *self->state;
  GstFlowReturn ret = GST_FLOW_OK;
  if (st.held_has_buffer && (st.timeline || st.transcript || st.text_mode)) {
    double confidence = -1;  // label mode: none
    std::vector<double> word_confidence;
    miketalk::UtteranceTimeline t =
        neutral || (st.text_mode && !st.transcript)
            ? miketalk::neutralTimeline(st.position - st.held_begin, st.rate, st.next_id++, kVoice)
        : st.timeline ? st.timeline->slice(st.held_begin, st.position, st.next_id++, kVoice)
                      : alignHeld(self, last, &confidence, &word_confidence);
    GstClockTime start = GST_CLOCK_TIME_IS_VALID(st.held_pts)
                             ? st.held_pts
                             : miketalk::scaleFloor(st.held_begin, GST_SECOND, st.rate);
    GstStructure* message = miketalk::utteranceStructureNew(t, start);
    GstEvent* event = miketalk::utteranceEventNew(t, start);
    if (confidence >= 0) {
      addConfidence(message, confidence, word_confidence, t);
      addConfidence(gst_event_writable_structure(event), confidence, word_confidence, t);
    }
    gst_element_post_message(GST_ELEMENT(self), gst_message_new_element(GST_OBJECT(self), message));
    pushEvent(self, event);
  }
  while (!st.held.empty()) {
    GstMiniObject* m = st.held.front();
    st.held.pop_front();
    if (GST_IS_BUFFER(m)) {
      GstFlowReturn r = gst_pad_push(self->srcpad, GST_BUFFER(m));
      if (r != GST_FLOW_OK && ret == GST_FLOW_OK) ret = r;
    } else {
      gst_pad_push_event(self->srcpad, GST_EVENT(m));
    }
  }
  st.held_has_buffer = false;
  st.held_pts = GST_CLOCK_TIME_NONE;
  if (st.pauses) st.pauses->reset();
  return ret;
}

// ---------------------------------------------------------------- timed text

GstFlowReturn cutByTexts(GstSpeechAlign* self, bool audio_ended);

// The held audio ends here (a discontinuity, new caps, EOS): sent now.
GstFlowReturn endHeld(GstSpeechAlign* self) {
  State& st = *self->state;
  if (!st.text_mode) return flushHeld(self);
  GstFlowReturn ret = st.held_has_buffer ? cutByTexts(self, /*audio_ended=*/true) : GST_FLOW_OK;
  if (st.held_has_buffer) flushHeld(self, true, true);  // flushing: nothing may stay held
  return ret;
}

// Sends the held audio before sample `cut` (a buffer boundary) as one
// utterance and keeps the rest held.
GstFlowReturn sendHead(GstSpeechAlign* self, int64_t cut, bool last, bool neutral) {
  State& st = *self->state;
  std::deque<GstMiniObject*> tail;
  int64_t at = st.held_begin;
  GstClockTime tail_pts = GST_CLOCK_TIME_NONE;
  for (auto it = st.held.begin(); it != st.held.end(); ++it) {
    if (!GST_IS_BUFFER(*it)) continue;
    if (at >= cut) {
      tail_pts = GST_BUFFER_PTS(GST_BUFFER(*it));
      tail.assign(it, st.held.end());
      st.held.erase(it, st.held.end());
      break;
    }
    at += static_cast<int64_t>(gst_buffer_get_size(GST_BUFFER(*it)) / sizeof(int16_t));
  }
  const int64_t end = st.position;
  st.position = cut;
  GstFlowReturn ret = flushHeld(self, last, neutral);
  st.position = end;
  if (!tail.empty()) {
    st.held.swap(tail);
    st.held_begin = cut;
    st.held_pts = tail_pts;
    st.held_has_buffer = true;
    for (GstMiniObject* m : st.held) {
      GstMapInfo map;
      if (!GST_IS_BUFFER(m) || !gst_buffer_map(GST_BUFFER(m), &map, GST_MAP_READ)) continue;
      st.pauses->add(reinterpret_cast<const int16_t*>(map.data),
                     static_cast<int64_t>(map.size / sizeof(int16_t)));
      gst_buffer_unmap(GST_BUFFER(m), &map);
    }
  }
  return ret;
}

// Whether upstream is live (its LATENCY answer), asked once per stream.
bool upstreamIsLive(GstSpeechAlign* self) {
  GstQuery* q = gst_query_new_latency();
  gboolean live = FALSE;
  if (gst_pad_peer_query(self->sinkpad, q)) gst_query_parse_latency(q, &live, nullptr, nullptr);
  gst_query_unref(q);
  return live != FALSE;
}

// Non-live: waits until every text that starts before the held audio's end
// is in (a text at or after it, a gap past it, or EOS on the text pad).
// False when flushing.
bool waitForTexts(GstSpeechAlign* self) {
  State& st = *self->state;
  GstClockTime end_pts = miketalk::scaleFloor(st.position, GST_SECOND, st.rate);
  GstClockTime end_rt = gst_segment_to_running_time(&st.segment, GST_FORMAT_TIME, end_pts);
  bool linked;
  {
    miketalk::ObjectLockGuard lock(self);
    linked = self->textpad->pad() != nullptr && gst_pad_is_linked(self->textpad->pad());
  }
  TextInput& in = *self->text;
  miketalk::MutexGuard lock(&in.lock);
  while (linked && GST_CLOCK_TIME_IS_VALID(end_rt) && !in.flushing && !in.ended && in.horizon < end_rt)
    g_cond_wait(&in.cond, &in.lock);
  return !in.flushing;
}

// Moves the texts that came on the text pad onto the audio's sample grid.
void takeTexts(GstSpeechAlign* self) {
  State& st = *self->state;
  std::deque<TextInput::Pending> pending;
  {
    miketalk::MutexGuard lock(&self->text->lock);
    pending.swap(self->text->pending);
  }
  const int64_t first_unsent = st.held_has_buffer ? st.held_begin : std::max<int64_t>(st.position, 0);
  for (auto& p : pending) {
    int64_t start = first_unsent;
    if (GST_CLOCK_TIME_IS_VALID(p.running_time)) {
      guint64 pts = gst_segment_position_from_running_time(&st.segment, GST_FORMAT_TIME, p.running_time);
      if (GST_CLOCK_TIME_IS_VALID(pts))
        start = miketalk::nsToNearestSample(static_cast<int64_t>(pts), st.rate);
    }
    if (!st.texts.empty()) start = std::max(start, st.texts.back().start);  // texts come in order
    // A text timed inside audio that already left starts at the first audio
    // held; more than the pause that ends an utterance (and a buffer) late
    // is news: its speech is likely gone.
    const int64_t tolerance =
        miketalk::scaleCeil(kPauseMs * GST_MSECOND, st.rate, GST_SECOND) + st.last_buffer_samples;
    if (start < first_unsent - tolerance) {
      GST_ELEMENT_WARNING(
          self, STREAM, FAILED,
          ("text %" G_GUINT64_FORMAT " of the text pad (\"%s\") is timed at %.3f s, but the "
           "audio up to %.3f s had already gone out; it is aligned to the audio from %.3f s on. "
           "Raise max-hold-time if the text comes this late.",
           p.id, p.text.c_str(), static_cast<double>(start) / st.rate,
           static_cast<double>(first_unsent) / st.rate, static_cast<double>(first_unsent) / st.rate),
          (nullptr));
    }
    start = std::max(start, first_unsent);
    TimedText t{p.id, start, p.text, miketalk::SphinxAligner::transcriptWords(p.text)};
    GST_DEBUG_OBJECT(self, "text %" G_GUINT64_FORMAT " from sample %" G_GINT64_FORMAT ": %s", t.id, t.start,
                     t.text.c_str());
    st.texts.push_back(std::move(t));
  }
}

// Cuts and sends the held audio by the texts (lib/align/text_cut.h), until
// it must wait for more audio or text.
GstFlowReturn cutByTexts(GstSpeechAlign* self, bool audio_ended) {
  State& st = *self->state;
  if (!st.live) st.live = upstreamIsLive(self);
  if (!*st.live && !waitForTexts(self)) return GST_FLOW_FLUSHING;
  takeTexts(self);
  bool text_ended;
  {
    miketalk::MutexGuard lock(&self->text->lock);
    text_ended = self->text->ended;
  }
  while (st.held_has_buffer) {
    miketalk::TextCutInput in;
    int64_t at = st.held_begin;
    for (GstMiniObject* m : st.held) {
      if (!GST_IS_BUFFER(m)) continue;
      in.buffer_starts.push_back(at);
      at += static_cast<int64_t>(gst_buffer_get_size(GST_BUFFER(m)) / sizeof(int16_t));
    }
    in.end = st.position;
    if (!st.texts.empty()) {
      in.front_start = st.texts.front().start;
      in.front_done = st.texts.front().done;
      if (st.texts.size() > 1) in.next_start = st.texts[1].start;
    }
    in.live = *st.live;
    in.text_ended = text_ended;
    in.audio_ended = audio_ended;
    in.ends_in_pause = st.pauses->hasSpeech() && st.pauses->endsInPause(kPauseMs);
    in.has_speech = st.pauses->hasSpeech();
    in.max_hold = st.max_hold_samples;
    const miketalk::TextCut cut = miketalk::decideTextCut(in);
    GstFlowReturn ret = GST_FLOW_OK;
    switch (cut.kind) {
      case miketalk::TextCut::Kind::kHold:
        return GST_FLOW_OK;
      case miketalk::TextCut::Kind::kNeutral:
        if (cut.no_text_warning) {
          GST_ELEMENT_WARNING(
              self, STREAM, FAILED,
              ("%.3f s of speech from %.3f s had no text on the text pad within max-hold-time "
               "(%.3f s); it goes out with the mouth at rest.",
               static_cast<double>(cut.cut - st.held_begin) / st.rate,
               static_cast<double>(st.held_begin) / st.rate,
               static_cast<double>(st.max_hold_samples) / st.rate),
              (nullptr));
        }
        st.transcript.reset();
        ret = sendHead(self, cut.cut, true, true);
        break;
      case miketalk::TextCut::Kind::kAlignPrefix:
      case miketalk::TextCut::Kind::kAlignAll: {
        TimedText& t = st.texts.front();
        const bool all = cut.kind == miketalk::TextCut::Kind::kAlignAll;
        st.transcript = t.text;
        st.words = t.words;
        st.next_word = t.next_word;
        ret = sendHead(self, cut.cut, all, false);
        t.next_word = st.next_word;
        if (all || t.next_word >= t.words.size()) t.done = true;
        break;
      }
      case miketalk::TextCut::Kind::kDropFront: {
        const TimedText& t = st.texts.front();
        if (!t.done && t.next_word < t.words.size())
          GST_ELEMENT_WARNING(
              self, STREAM, FAILED,
              ("text %" G_GUINT64_FORMAT " of the text pad (\"%s\", from %.3f s) got no audio "
               "before the next text's start: its words were not aligned.",
               t.id, t.text.c_str(), static_cast<double>(t.start) / st.rate),
              (nullptr));
        st.texts.pop_front();
        break;
      }
    }
    if (ret != GST_FLOW_OK) return ret;
  }
  return GST_FLOW_OK;
}

// At the audio's end: texts no audio was aligned to are named.
void warnTextsLeft(GstSpeechAlign* self) {
  State& st = *self->state;
  for (const TimedText& t : st.texts) {
    if (t.done || t.next_word >= t.words.size()) continue;
    GST_ELEMENT_WARNING(
        self, STREAM, FAILED,
        ("text %" G_GUINT64_FORMAT " of the text pad (\"%s\", from %.3f s) was not aligned: the "
         "audio ended at %.3f s.",
         t.id, t.text.c_str(), static_cast<double>(t.start) / st.rate,
         static_cast<double>(std::max<int64_t>(st.position, 0)) / st.rate),
        (nullptr));
  }
  st.texts.clear();
}

GstFlowReturn sinkChain(GstPad*, GstObject* parent, GstBuffer* buffer) {
  GstSpeechAlign* self = GST_SPEECH_ALIGN(parent);
  State& st = *self->state;
  if (st.rate <= 0) {
    gst_buffer_unref(buffer);
    GST_ELEMENT_ERROR(self, CORE, NEGOTIATION, ("speechalign got audio before its caps."), (nullptr));
    return GST_FLOW_NOT_NEGOTIATED;
  }
  const int64_t n = static_cast<int64_t>(gst_buffer_get_size(buffer) / sizeof(int16_t));
  const GstClockTime pts = GST_BUFFER_PTS(buffer);
  // A discontinuity ends the utterance held so far; the position follows PTS.
  if (st.position < 0 || GST_BUFFER_FLAG_IS_SET(buffer, GST_BUFFER_FLAG_DISCONT)) {
    GstFlowReturn r = endHeld(self);
    if (r != GST_FLOW_OK) {
      gst_buffer_unref(buffer);
      return r;
    }
    st.position = GST_CLOCK_TIME_IS_VALID(pts) ? miketalk::nsToNearestSample(pts, st.rate)
                                               : std::max<int64_t>(st.position, 0);
  }
  if (st.text_mode) {
    if (!st.held_has_buffer) {
      st.held_begin = st.position;
      st.held_pts = pts;
      st.held_has_buffer = true;
    }
    if (!st.pauses) st.pauses.emplace(st.rate);
    GstMapInfo map;
    if (gst_buffer_map(buffer, &map, GST_MAP_READ)) {
      st.pauses->add(reinterpret_cast<const int16_t*>(map.data),
                     static_cast<int64_t>(map.size / sizeof(int16_t)));
      gst_buffer_unmap(buffer, &map);
    }
    st.held.push_back(GST_MINI_OBJECT(buffer));
    st.position += n;
    st.last_buffer_samples = n;
    return cutByTexts(self, /*audio_ended=*/false);
  }
  if (st.transcript) {
    // Pieces cut at pauses, each aligned when it ends (see kMinPiece).
    if (!st.held_has_buffer) {
      st.held_begin = st.position;
      st.held_pts = pts;
      st.held_has_buffer = true;
    }
    if (!st.pauses) st.pauses.emplace(st.rate);
    GstMapInfo map;
    if (gst_buffer_map(buffer, &map, GST_MAP_READ)) {
      st.pauses->add(reinterpret_cast<const int16_t*>(map.data), static_cast<int64_t>(map.size / sizeof(int16_t)));
      gst_buffer_unmap(buffer, &map);
    }
    st.held.push_back(GST_MINI_OBJECT(buffer));
    st.position += n;
    const int64_t held = st.position - st.held_begin;
    if ((held >= miketalk::scaleFloor(kMinPiece, st.rate, GST_SECOND) && st.pauses->endsInPause(kPauseMs)) ||
        held >= miketalk::scaleFloor(kMaxPiece, st.rate, GST_SECOND))
      return flushHeld(self, /*last=*/false);
    return GST_FLOW_OK;
  }
  if (!st.timeline) {
    // No timing: each buffer is announced as silence (the mouth at rest),
    // nothing is held.
    miketalk::UtteranceTimeline t = miketalk::neutralTimeline(n, st.rate, st.next_id++, kVoice);
    GstClockTime start =
        GST_CLOCK_TIME_IS_VALID(pts) ? pts : miketalk::scaleFloor(st.position, GST_SECOND, st.rate);
    pushEvent(self, miketalk::utteranceEventNew(t, start));
    st.position += n;
    return gst_pad_push(self->srcpad, buffer);
  }
  if (!st.held_has_buffer) {
    st.held_begin = st.position;
    st.held_pts = pts;
    st.held_has_buffer = true;
  }
  st.held.push_back(GST_MINI_OBJECT(buffer));
  st.position += n;
  const bool pause = st.timeline->isPause(st.position) && st.timeline->hasSpeech(st.held_begin, st.position);
  if (pause || st.position - st.held_begin >= st.max_hold_samples) return flushHeld(self);
  return GST_FLOW_OK;
}

void warnPastEnd(GstSpeechAlign* self) {
  State& st = *self->state;
  if (!st.timeline || st.warned_past_end || st.position < 0) return;
  int64_t last = st.timeline->lastLabelEnd();
  if (last <= st.position) return;
  st.warned_past_end = true;
  std::string source = st.labels->source;
  GST_ELEMENT_WARNING(
      self, STREAM, FORMAT,
      ("%s: the labels go on to %.3f s but the audio ends at %.3f s; the labels past the audio's end "
       "were not used. Are they the labels of this recording?",
       source.c_str(), static_cast<double>(last) / st.rate, static_cast<double>(st.position) / st.rate),
      ("last label end sample %" G_GINT64_FORMAT ", audio end sample %" G_GINT64_FORMAT, last, st.position));
}

gboolean sinkEvent(GstPad* pad, GstObject* parent, GstEvent* event) {
  GstSpeechAlign* self = GST_SPEECH_ALIGN(parent);
  State& st = *self->state;
  switch (GST_EVENT_TYPE(event)) {
    case GST_EVENT_CAPS: {
      GstCaps* caps = nullptr;
      gst_event_parse_caps(event, &caps);
      GstAudioInfo info;
      if (!gst_audio_info_from_caps(&info, caps)) {
        gst_event_unref(event);
        return FALSE;
      }
      endHeld(self);
      if (GST_AUDIO_INFO_RATE(&info) != st.rate) {
        st.rate = GST_AUDIO_INFO_RATE(&info);
        guint64 hold;
        {
          miketalk::ObjectLockGuard lock(self);
          hold = self->settings->max_hold;
        }
        st.max_hold_samples =
            std::max<int64_t>(1, miketalk::scaleCeil(static_cast<int64_t>(hold), st.rate, GST_SECOND));
        if (st.labels) st.timeline.emplace(*st.labels, st.rate);
      }
      return gst_pad_event_default(pad, parent, event);
    }
    case GST_EVENT_EOS:
      endHeld(self);
      warnPastEnd(self);
      if (st.text_mode) warnTextsLeft(self);
      return gst_pad_event_default(pad, parent, event);
    case GST_EVENT_FLUSH_START: {
      miketalk::MutexGuard lock(&self->text->lock);
      self->text->flushing = true;  // a chain waiting for texts returns
      g_cond_broadcast(&self->text->cond);
      lock.unlock();
      return gst_pad_event_default(pad, parent, event);
    }
    case GST_EVENT_FLUSH_STOP: {
      st.clearHeld();
      st.position = -1;
      st.texts.clear();
      if (st.pauses) st.pauses->reset();
      miketalk::MutexGuard lock(&self->text->lock);
      self->text->flushing = false;
      lock.unlock();
      return gst_pad_event_default(pad, parent, event);
    }
    case GST_EVENT_SEGMENT:
    case GST_EVENT_STREAM_START:
    case GST_EVENT_GAP:
      if (GST_EVENT_TYPE(event) == GST_EVENT_SEGMENT) {
        const GstSegment* segment = nullptr;
        gst_event_parse_segment(event, &segment);
        if (segment->format == GST_FORMAT_TIME) gst_segment_copy_into(segment, &st.segment);
      }
      if ((st.transcript || st.text_mode) &&
          st.held_has_buffer) {  // a transcript spans the stream: keep the event in its place
        st.held.push_back(GST_MINI_OBJECT(event));
        return TRUE;
      }
      flushHeld(self);
      return gst_pad_event_default(pad, parent, event);
    default:
      if (GST_EVENT_IS_SERIALIZED(event) && st.held_has_buffer) {
        st.held.push_back(GST_MINI_OBJECT(event));  // stays in order with the held buffers
        return TRUE;
      }
      return gst_pad_event_default(pad, parent, event);
  }
}

gboolean srcQuery(GstPad* pad, GstObject* parent, GstQuery* query) {
  GstSpeechAlign* self = GST_SPEECH_ALIGN(parent);
  if (GST_QUERY_TYPE(query) != GST_QUERY_LATENCY) return gst_pad_query_default(pad, parent, query);
  if (!gst_pad_peer_query(self->sinkpad, query)) return FALSE;
  gboolean live;
  GstClockTime min, max;
  gst_query_parse_latency(query, &live, &min, &max);
  // A live stream waits for up to one held utterance: max-hold-time of
  // labels, a transcript's longest piece, or with timed text max-hold-time
  // and its alignment (kAlignTimeShare of it: the aligner's measured speed).
  guint64 hold;
  {
    miketalk::ObjectLockGuard lock(self);
    const Settings& set = *self->settings;
    const bool timed_text = set.labels_location.empty() && self->textpad->pad() != nullptr;
    const bool transcript =
        set.labels_location.empty() && (!set.transcript.empty() || !set.transcript_location.empty());
    hold = timed_text   ? set.max_hold + set.max_hold / kAlignTimeDivisor
           : transcript ? kMaxPiece
                        : set.max_hold;
  }
  min += hold;
  if (GST_CLOCK_TIME_IS_VALID(max)) max += hold;
  gst_query_set_latency(query, live, min, max);
  return TRUE;
}

GstStateChangeReturn changeState(GstElement* element, GstStateChange transition) {
  GstSpeechAlign* self = GST_SPEECH_ALIGN(element);
  if (transition == GST_STATE_CHANGE_READY_TO_PAUSED) {
    State fresh;
    bool text_pad;
    {
      miketalk::ObjectLockGuard lock(self);
      text_pad = self->textpad->pad() != nullptr;
    }
    fresh.labels = loadLabels(self);
    if (text_pad && !fresh.labels) {
      fresh.text_mode = true;  // the texts are the transcript; `transcript` is not read
    } else {
      fresh.transcript = loadTranscript(self);
      if (fresh.transcript) fresh.words = miketalk::SphinxAligner::transcriptWords(*fresh.transcript);
    }
    *self->state = std::move(fresh);
    miketalk::MutexGuard lock(&self->text->lock);
    self->text->pending.clear();
    self->text->horizon = 0;
    self->text->ended = false;
    self->text->flushing = false;
  }
  if (transition == GST_STATE_CHANGE_PAUSED_TO_READY) {
    miketalk::MutexGuard lock(&self->text->lock);
    self->text->flushing = true;  // a chain waiting for texts returns
    g_cond_broadcast(&self->text->cond);
  }
  GstStateChangeReturn ret =
      GST_ELEMENT_CLASS(gst_speech_align_parent_class)->change_state(element, transition);
  if (transition == GST_STATE_CHANGE_PAUSED_TO_READY) *self->state = State();
  return ret;
}

void setProperty(GObject* object, guint id, const GValue* value, GParamSpec* pspec) {
  GstSpeechAlign* self = GST_SPEECH_ALIGN(object);
  miketalk::ObjectLockGuard lock(self);
  Settings& s = *self->settings;
  switch (id) {
    case PROP_LABELS_LOCATION: {
      const gchar* v = g_value_get_string(value);
      s.labels_location = v != nullptr ? v : "";
      break;
    }
    case PROP_LABELS_FORMAT: {
      const gchar* v = g_value_get_string(value);
      std::string f = v != nullptr ? v : "auto";
      if (!miketalk::labelFormatFromName(f)) {
        lock.unlock();
        GST_ELEMENT_WARNING(self, LIBRARY, SETTINGS,
                            ("labels-format '%s' is not one of %s; it stays '%s'.", f.c_str(),
                             miketalk::labelFormatNames().c_str(), s.labels_format.c_str()),
                            (nullptr));
        return;
      }
      s.labels_format = f;
      break;
    }
    case PROP_MAX_HOLD_TIME:
      s.max_hold = g_value_get_uint64(value);
      break;
    case PROP_TRANSCRIPT: {
      const gchar* v = g_value_get_string(value);
      s.transcript = v != nullptr ? v : "";
      break;
    }
    case PROP_TRANSCRIPT_LOCATION: {
      const gchar* v = g_value_get_string(value);
      s.transcript_location = v != nullptr ? v : "";
      break;
    }
    case PROP_MIN_CONFIDENCE:
      s.min_confidence = g_value_get_double(value);
      break;
    case PROP_ALIGNER:
      s.aligner = static_cast<Aligner>(g_value_get_enum(value));
      break;
    case PROP_REFERENCE_VOICE: {
      const gchar* v = g_value_get_string(value);
      s.reference_voice = v != nullptr ? v : "";
      break;
    }
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID(object, id, pspec);
  }
}

void getProperty(GObject* object, guint id, GValue* value, GParamSpec* pspec) {
  GstSpeechAlign* self = GST_SPEECH_ALIGN(object);
  miketalk::ObjectLockGuard lock(self);
  const Settings& s = *self->settings;
  switch (id) {
    case PROP_LABELS_LOCATION:
      g_value_set_string(value, s.labels_location.c_str());
      break;
    case PROP_LABELS_FORMAT:
      g_value_set_string(value, s.labels_format.c_str());
      break;
    case PROP_MAX_HOLD_TIME:
      g_value_set_uint64(value, s.max_hold);
      break;
    case PROP_TRANSCRIPT:
      g_value_set_string(value, s.transcript.c_str());
      break;
    case PROP_TRANSCRIPT_LOCATION:
      g_value_set_string(value, s.transcript_location.c_str());
      break;
    case PROP_MIN_CONFIDENCE:
      g_value_set_double(value, s.min_confidence);
      break;
    case PROP_ALIGNER:
      g_value_set_enum(value, static_cast<gint>(s.aligner));
      break;
    case PROP_REFERENCE_VOICE:
      g_value_set_string(value, s.reference_voice.c_str());
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID(object, id, pspec);
  }
}

// ---------------------------------------------------------------- the text pad

// The texts reach the audio's streaming thread through TextInput; the pad
// itself (mapping, UTF-8, markup, running time) is gst/text-pad's.
void addText(GstSpeechAlign* self, std::string text, GstClockTime rt) {
  TextInput& in = *self->text;
  miketalk::MutexGuard lock(&in.lock);
  const uint64_t id = in.next_id++;
  in.pending.push_back({id, rt, std::move(text)});
  if (GST_CLOCK_TIME_IS_VALID(rt) && rt > in.horizon) in.horizon = rt;
  g_cond_broadcast(&in.cond);
}

// A gap: no text until its end, so the audio before it need not wait.
void textGap(GstSpeechAlign* self, GstClockTime rt) {
  TextInput& in = *self->text;
  miketalk::MutexGuard lock(&in.lock);
  if (rt > in.horizon) in.horizon = rt;
  g_cond_broadcast(&in.cond);
}

// EOS on the text pad (or the pad released): the end of the texts, not of the audio.
void textsEnded(GstSpeechAlign* self) {
  TextInput& in = *self->text;
  miketalk::MutexGuard lock(&in.lock);
  in.ended = true;
  g_cond_broadcast(&in.cond);
}

void textFlushStop(GstSpeechAlign* self) {
  TextInput& in = *self->text;
  miketalk::MutexGuard lock(&in.lock);
  in.pending.clear();
  in.horizon = 0;
  in.ended = false;
}

miketalk::TimedTextPad* newTextPad(GstSpeechAlign* self) {
  miketalk::TimedTextPadConfig config;
  config.element = "speechalign";
  config.invalid_utf8_warning =
      "A text on the text pad is not valid UTF-8; its invalid bytes were replaced (U+FFFD) and the rest is "
      "aligned. Send UTF-8 text.";
  config.markup_error_suffix = "; it was not aligned.";
  miketalk::TimedTextHandlers handlers;
  handlers.text = [self](std::string text, GstClockTime rt) { addText(self, std::move(text), rt); };
  handlers.gap = [self](GstClockTime rt) { textGap(self, rt); };
  handlers.eos = [self] { textsEnded(self); };
  handlers.flush_stop = [self] { textFlushStop(self); };
  return new miketalk::TimedTextPad(GST_ELEMENT(self), std::move(config), std::move(handlers));
}

void releasePad(GstElement* element, GstPad* pad) {
  GstSpeechAlign* self = GST_SPEECH_ALIGN(element);
  textsEnded(self);  // no more texts: nothing waits for them
  self->textpad->release(pad);
}

void finalize(GObject* object) {
  GstSpeechAlign* self = GST_SPEECH_ALIGN(object);
  delete self->textpad;
  delete self->text;
  delete self->state;
  delete self->settings;
  G_OBJECT_CLASS(gst_speech_align_parent_class)->finalize(object);
}

// The entry points from GStreamer and GLib run the functions above under
// callGuarded (gst/callback-guard.h): nothing thrown (std::bad_alloc from a
// held queue, miketalk::Error from lib/align) unwinds into C.
GstFlowReturn guardedSinkChain(GstPad* pad, GstObject* parent, GstBuffer* buffer) {
  return miketalk::callGuarded(GST_ELEMENT(parent), "speechalign", GST_FLOW_ERROR,
                               [&] { return sinkChain(pad, parent, buffer); });
}
gboolean guardedSinkEvent(GstPad* pad, GstObject* parent, GstEvent* event) {
  return miketalk::callGuarded(GST_ELEMENT(parent), "speechalign event", FALSE,
                               [&] { return sinkEvent(pad, parent, event); });
}
gboolean guardedSrcQuery(GstPad* pad, GstObject* parent, GstQuery* query) {
  return miketalk::callGuarded(GST_ELEMENT(parent), "speechalign query", FALSE,
                               [&] { return srcQuery(pad, parent, query); });
}
GstStateChangeReturn guardedChangeState(GstElement* element, GstStateChange transition) {
  return miketalk::callGuarded(element, "speechalign state change", GST_STATE_CHANGE_FAILURE,
                               [&] { return changeState(element, transition); });
}
void guardedSetProperty(GObject* object, guint id, const GValue* value, GParamSpec* pspec) {
  miketalk::callGuardedVoid(GST_ELEMENT(object), "setting a speechalign property",
                            [&] { setProperty(object, id, value, pspec); });
}
void guardedGetProperty(GObject* object, guint id, GValue* value, GParamSpec* pspec) {
  miketalk::callGuardedVoid(GST_ELEMENT(object), "reading a speechalign property",
                            [&] { getProperty(object, id, value, pspec); });
}
GstPad* guardedRequestNewPad(GstElement* element, GstPadTemplate* templ, const gchar* name, const GstCaps*) {
  return miketalk::callGuarded(element, "speechalign request pad", static_cast<GstPad*>(nullptr),
                               [&] { return GST_SPEECH_ALIGN(element)->textpad->request(templ, name); });
}
void guardedReleasePad(GstElement* element, GstPad* pad) {
  miketalk::callGuardedVoid(element, "speechalign release pad", [&] { releasePad(element, pad); });
}
void guardedFinalize(GObject* object) {
  miketalk::callGuardedVoid(GST_ELEMENT(object), "speechalign finalize", [&] { finalize(object); });
}

}  // namespace

static void gst_speech_align_class_init(GstSpeechAlignClass* klass) {
  GObjectClass* gobject_class = G_OBJECT_CLASS(klass);
  GstElementClass* element_class = GST_ELEMENT_CLASS(klass);
  gobject_class->set_property = guardedSetProperty;
  gobject_class->get_property = guardedGetProperty;
  gobject_class->finalize = guardedFinalize;
  element_class->change_state = guardedChangeState;
  element_class->request_new_pad = guardedRequestNewPad;
  element_class->release_pad = guardedReleasePad;
  const std::string formats = "Format of labels-location: " + miketalk::labelFormatNames() +
                              " (auto: detected from the content, then the file name)";
  g_object_class_install_property(
      gobject_class, PROP_LABELS_LOCATION,
      g_param_spec_string(
          "labels-location", "Labels location",
          "Label file with the recording's phone or viseme timing (docs/speechalign.md)", "",
          static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_READY)));
  g_object_class_install_property(
      gobject_class, PROP_LABELS_FORMAT,
      g_param_spec_string(
          "labels-format", "Labels format", g_intern_string(formats.c_str()), "auto",
          static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_READY)));
  g_object_class_install_property(
      gobject_class, PROP_MAX_HOLD_TIME,
      g_param_spec_uint64(
          "max-hold-time", "Maximum hold time",
          "Label mode and timed text (the text pad): longest stretch of audio (ns) held back for one "
          "utterance before it is sent anyway (utterances are cut at pauses before that); with timed text "
          "also the longest audio waits for its text before it goes out with the mouth at rest. Live, the "
          "LATENCY query adds it (timed text: it and a quarter more for the alignment)",
          1, G_MAXUINT64 / 2, kDefaultMaxHold,
          static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_READY)));
  g_object_class_install_property(
      gobject_class, PROP_TRANSCRIPT,
      g_param_spec_string(
          "transcript", "Transcript",
          "The words spoken, aligned to the audio by the chosen aligner (PocketSphinx by default) piece by "
          "piece (cut at pauses, 20-60 s each; used when labels-location is unset and the text pad is not "
          "requested)",
          "",
          static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_READY)));
  g_object_class_install_property(
      gobject_class, PROP_TRANSCRIPT_LOCATION,
      g_param_spec_string(
          "transcript-location", "Transcript location",
          "UTF-8 text file with the words spoken (instead of transcript)", "",
          static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_READY)));
  g_object_class_install_property(
      gobject_class, PROP_MIN_CONFIDENCE,
      g_param_spec_double(
          "min-confidence", "Minimum confidence",
          "Transcript mode: an alignment whose confidence (0..1, the share of its speech frames where a free "
          "phone loop hears the aligned phone) is below this is refused with a warning and sent with the "
          "mouth at rest; 0 accepts every alignment the decoder finds",
          0.0, 1.0, kDefaultMinConfidence,
          static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_READY)));
  g_object_class_install_property(
      gobject_class, PROP_ALIGNER,
      g_param_spec_enum(
          "aligner", "Aligner",
          "Transcript mode's forced aligner: sphinx (PocketSphinx, a grammar of the transcript's phones), "
          "dtw "
          "(dynamic time warping of the audio against Festival's rendering of the transcript, whose phone "
          "times are exact; needs a Festival voice with the radio phone set) or auto (sphinx, then dtw where "
          "sphinx finds no path or scores below min-confidence; both scored by the same phone loop). "
          "Default sphinx: in docs/speechalign.md's side-by-side measurements it was as accurate or more "
          "everywhere but on Festival's own voice",
          alignerType(), static_cast<gint>(kDefaultAligner),
          static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_READY)));
  g_object_class_install_property(
      gobject_class, PROP_REFERENCE_VOICE,
      g_param_spec_string(
          "reference-voice", "Reference voice",
          "aligner=dtw or auto: the Festival voice that renders the transcript to warp against (e.g. "
          "kal_diphone, cmu_us_slt_arctic_hts); empty: Festival's default voice",
          "",
          static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_READY)));
  gst_element_class_add_static_pad_template(element_class, &sink_template);
  gst_element_class_add_static_pad_template(element_class, &src_template);
  gst_element_class_add_static_pad_template(element_class, &text_template);
  gst_element_class_set_static_metadata(element_class, "Speech aligner", "Filter/Audio",
                                        "Passes speech audio through unchanged and sends the "
                                        "miketalk/utterance phone timeline of each utterance "
                                        "(from a label file, a transcript, or timed text on its text "
                                        "pad) before its first sample",
                                        "gst-miketalk");
}

static void gst_speech_align_init(GstSpeechAlign* self) {
  self->settings = new Settings();
  self->state = new State();
  self->text = new TextInput();
  self->textpad = newTextPad(self);
  self->sinkpad = gst_pad_new_from_static_template(&sink_template, "sink");
  gst_pad_set_chain_function(self->sinkpad, guardedSinkChain);
  gst_pad_set_event_function(self->sinkpad, guardedSinkEvent);
  GST_PAD_SET_PROXY_CAPS(self->sinkpad);
  gst_element_add_pad(GST_ELEMENT(self), self->sinkpad);
  self->srcpad = gst_pad_new_from_static_template(&src_template, "src");
  gst_pad_set_query_function(self->srcpad, guardedSrcQuery);
  GST_PAD_SET_PROXY_CAPS(self->srcpad);
  gst_element_add_pad(GST_ELEMENT(self), self->srcpad);
}
