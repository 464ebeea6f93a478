// SPDX-License-Identifier: LGPL-2.1-or-later
// festivalsrc: GstBaseSrc glue over miketalk::FestivalEngine. No synthesis
// or timeline arithmetic lives here (lib/tts does both); this file turns
// utterances into sample-exact buffers, events, messages, seeks and queries.
#include "festivalsrc.h"

#include <gst/audio/audio.h>

#include <algorithm>
#include <atomic>
#include <cstring>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "common/error.h"
#include "timeline-event.h"
#include "timeline/lead_in.h"
#include "tts/festival_engine.h"
#include "tts/festival_uri.h"
#include "tts/live_queue.h"
#include "tts/markup_text.h"
#include "tts/utterance_log.h"
#include "tts/voice_directory.h"

GST_DEBUG_CATEGORY_STATIC(festivalsrc_debug);
#define GST_CAT_DEFAULT festivalsrc_debug

namespace {

constexpr double kDefaultRate = 1.0;
constexpr gboolean kDefaultIsLive = FALSE;
// Live mode: the synthesis budget (ms) and the length of every buffer (ms).
constexpr guint kDefaultLatencyMs = 100;
constexpr int kLiveBlockMs = 20;
// Live mode: what is left of Festival's leading pause (docs/live.md, "Leading pause").
constexpr int kLiveLeadInMs = 20;
// The voice property's default names the rule, resolved when the stream
// starts (class_init must not start Festival: docs/festivalsrc.md).
constexpr const char* kAutoVoice = "auto";

enum {
  PROP_0,
  PROP_TEXT,
  PROP_VOICE,
  PROP_VOICES,
  PROP_RATE,
  PROP_IS_LIVE,
  PROP_LATENCY,
  PROP_QUEUED,
  PROP_SILENCE_TIMELINE,
};

enum {
  SIGNAL_SPEAK,
  SIGNAL_CANCEL,
  SIGNAL_SPEAK_AT,
  N_SIGNALS,
};
guint g_signals[N_SIGNALS];

// Properties: written by any thread under the object lock; start() takes a
// copy, so a change applies from the next READY->PAUSED (except latency_ms,
// which a running live stream reads from here, under the object lock).
struct Settings {
  std::string text;
  std::string voice;
  double rate = kDefaultRate;
  bool is_live = kDefaultIsLive;
  guint latency_ms = kDefaultLatencyMs;
  bool silence_timeline = true;
};

// Live mode: one text of the LiveQueue on its way out, with its Festival job.
struct LiveItem {
  miketalk::LiveSpeech speech;
  std::shared_ptr<miketalk::SynthesisJob> job;
  bool started = false;  // its first sample went out (speak-start posted)
};

// Live streaming state: create() only (stream lock); reset by start()/stop().
struct LiveStream {
  bool have_origin = false;
  GstClockTime origin = 0;           // running time of stream sample 0
  std::optional<LiveItem> active;    // being spoken (or waiting for its time)
  std::optional<LiveItem> prepared;  // the next text, synthesising while `active` speaks
  uint64_t next_event_id = 0;        // id of the next miketalk/utterance event (silence and speech)
  std::string phone_set;             // of the voice, for the silence timeline
};

// Streaming state: reset by start() and stop() (under the object lock, no
// streaming thread running); otherwise touched only with the pad's stream
// lock held (create(), do_seek() and the buffer probe all run under it),
// except where a field says otherwise.
struct Streaming {
  Settings settings;    // the copy start() took; is_live is also read under the object lock (is_seekable)
  int sample_rate = 0;  // 0 until the first utterance says it
  miketalk::UtteranceLog known;  // every utterance seen so far, in stream order

  bool restart_pending = true;  // do_seek() asked to (re)start at restart_ns
  GstClockTime restart_ns = 0;
  int64_t drop_before = 0;        // stream sample offset of the seek point: earlier samples are not output
  bool drop_before_known = true;  // false while a seek point waits for the sample rate

  int64_t next_start = 0;  // stream offset the job's next utterance starts at
  int64_t job_base = 0;    // stream offset of the job's first utterance
  std::optional<miketalk::SynthesizedUtterance> current;
  int64_t current_start = 0;  // stream offset of current's first sample
  int64_t current_pos = 0;    // next sample of current to output
  bool event_due = false;     // current's event goes out before its next buffer

  // Set by create(), taken by the buffer probe just before the buffer it
  // belongs to (after the segment GstBaseSrc pushes): the event and message.
  GstEvent* pending_event = nullptr;
  GstStructure* pending_message = nullptr;
  std::vector<GstStructure*> pending_live_messages;  // speak-start / speak-end, posted with the buffer

  bool duration_known = false;
  GstClockTime duration = GST_CLOCK_TIME_NONE;  // also read by query(): guarded by the object lock
};

// The element's C++ state, made in instance_init and destroyed in finalize
// as one object; the instance's pointers below name its parts (and say which
// lock guards each).
struct FestivalSrcParts {
  Settings settings;
  Streaming streaming;
  std::mutex job_mutex;
  std::shared_ptr<miketalk::SynthesisJob> job;
  miketalk::LiveQueue live_queue;
  LiveStream live;
  std::atomic<unsigned> in_flight{0};
  std::atomic<bool> cancel_requested{false};
  GstSegment text_segment;
};

}  // namespace

struct _GstFestivalSrc {
  GstBaseSrc parent;
  FestivalSrcParts* parts;  // owns everything the pointers below point at

  Settings* settings;    // object lock
  Streaming* streaming;  // stream lock (see Streaming)
  // The job, shared with unlock()/unlock_stop(), which run on other threads
  // without the stream lock: guarded by job_mutex, as is `flushing`.
  std::mutex* job_mutex;
  std::shared_ptr<miketalk::SynthesisJob>* job;
  bool flushing;
  GstClockID clock_id;  // live create()'s clock wait, unscheduled by unlock(): job_mutex

  // Live mode. The queue is thread-safe itself (speak, speak-at, text).
  miketalk::LiveQueue* live_queue;
  LiveStream* live;                     // stream lock, like Streaming
  std::atomic<unsigned>* in_flight;     // texts taken from the queue and not finished (0..2)
  std::atomic<bool>* cancel_requested;  // set by `cancel`, taken by create()

  // The optional request sink pad `text` (timed text): the pad itself under
  // the object lock; its segment and caps under that pad's stream lock.
  GstPad* text_pad;
  GstSegment* text_segment;
  bool text_is_markup;
};

static void festivalUriHandlerInit(gpointer iface, gpointer data);

G_DEFINE_TYPE_WITH_CODE(GstFestivalSrc, gst_festival_src, GST_TYPE_BASE_SRC,
                        G_IMPLEMENT_INTERFACE(GST_TYPE_URI_HANDLER, festivalUriHandlerInit))
GST_ELEMENT_REGISTER_DEFINE(festivalsrc, "festivalsrc", GST_RANK_NONE, GST_TYPE_FESTIVAL_SRC)

static GstStaticPadTemplate src_template =
    GST_STATIC_PAD_TEMPLATE("src", GST_PAD_SRC, GST_PAD_ALWAYS,
                            GST_STATIC_CAPS("audio/x-raw, format = (string) " GST_AUDIO_NE(
                                S16) ", "
                                     "layout = (string) interleaved, rate = (int) [ 1, MAX ], "
                                     "channels = (int) 1"));

// Timed text (subtitles, a translation): each buffer's PTS, in running time,
// is when to start speaking it.
static GstStaticPadTemplate text_template =
    GST_STATIC_PAD_TEMPLATE("text", GST_PAD_SINK, GST_PAD_REQUEST,
                            GST_STATIC_CAPS("text/x-raw, format = (string) { utf8, pango-markup }"));

namespace {

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ",") + n;
  return out;
}

// From Festival's voice directories: reading the property starts no Festival.
std::string installedVoices() { return joined(miketalk::installedVoices()); }

GstClockTime samplesToTime(int64_t samples, int rate) {
  return gst_util_uint64_scale_int(static_cast<guint64>(samples), GST_SECOND, rate);
}

GstCaps* capsForRate(int rate) {
  return gst_caps_new_simple("audio/x-raw", "format", G_TYPE_STRING, GST_AUDIO_NE(S16), "layout",
                             G_TYPE_STRING, "interleaved", "rate", G_TYPE_INT, rate, "channels", G_TYPE_INT,
                             1, nullptr);
}

void setJob(GstFestivalSrc* self, std::shared_ptr<miketalk::SynthesisJob> job) {
  std::shared_ptr<miketalk::SynthesisJob> old;
  {
    std::lock_guard<std::mutex> lock(*self->job_mutex);
    old = std::move(*self->job);
    *self->job = job;
    if (job && self->flushing) job->interrupt();
  }
  // Nobody wants the old job's text any more: the engine drops it at once.
  if (old) old->cancel();
}

std::shared_ptr<miketalk::SynthesisJob> currentJob(GstFestivalSrc* self) {
  std::lock_guard<std::mutex> lock(*self->job_mutex);
  return *self->job;
}

void clearPending(Streaming* st) {
  if (st->pending_event) gst_event_unref(st->pending_event);
  if (st->pending_message) gst_structure_free(st->pending_message);
  for (GstStructure* m : st->pending_live_messages) gst_structure_free(m);
  st->pending_live_messages.clear();
  st->pending_event = nullptr;
  st->pending_message = nullptr;
}

// Sends the utterance event (and posts its message) right before the buffer
// create() made for the utterance's first output sample. GstBaseSrc pushes
// the segment between create() and this point, so the order downstream is
// stream-start, caps, segment, miketalk/utterance, buffer.
GstPadProbeReturn beforeBuffer(GstPad* pad, GstPadProbeInfo*, gpointer user_data) {
  GstFestivalSrc* self = GST_FESTIVAL_SRC(user_data);
  Streaming* st = self->streaming;
  // speak-end of the text before, then speak-start, then the utterance.
  std::vector<GstStructure*> live_messages = std::move(st->pending_live_messages);
  st->pending_live_messages.clear();
  for (GstStructure* m : live_messages)
    gst_element_post_message(GST_ELEMENT(self), gst_message_new_element(GST_OBJECT(self), m));
  if (st->pending_event == nullptr) return GST_PAD_PROBE_OK;
  GstEvent* event = st->pending_event;
  GstStructure* message = st->pending_message;
  st->pending_event = nullptr;
  st->pending_message = nullptr;
  gst_pad_push_event(pad, event);
  if (message)
    gst_element_post_message(GST_ELEMENT(self), gst_message_new_element(GST_OBJECT(self), message));
  return GST_PAD_PROBE_OK;
}

// Stream offset of the seek point once the sample rate is known: the first
// sample whose time is not before it.
int64_t seekSample(GstClockTime ns, int rate) {
  return static_cast<int64_t>(gst_util_uint64_scale_int_ceil(ns, rate, GST_SECOND));
}

// Starts a job at the utterance holding st->drop_before (or after the last
// known one when the seek point lies beyond what is known).
void restart(GstFestivalSrc* self) {
  Streaming* st = self->streaming;
  st->restart_pending = false;
  st->current.reset();
  st->event_due = false;
  clearPending(st);
  st->drop_before_known = st->sample_rate > 0 || st->restart_ns == 0;
  st->drop_before = st->sample_rate > 0 ? seekSample(st->restart_ns, st->sample_rate) : 0;

  const miketalk::RestartPoint point =
      st->known.restartAt(st->drop_before_known ? std::optional<int64_t>(st->drop_before) : std::nullopt);
  const uint64_t skip = point.skip;
  const int64_t start = point.start;
  st->next_start = start;
  st->job_base = start;

  miketalk::SynthesisRequest request;
  request.text = st->settings.text;
  request.voice = st->settings.voice;
  request.rate = st->settings.rate;
  request.skip_utterances = skip;
  GST_DEBUG_OBJECT(self,
                   "starting at %" GST_TIME_FORMAT ": utterance %" G_GUINT64_FORMAT
                   " (stream sample %" G_GINT64_FORMAT ")",
                   GST_TIME_ARGS(st->restart_ns), skip, start);
  setJob(self, miketalk::FestivalEngine::instance().submit(request));
}

void postWarnings(GstFestivalSrc* self, miketalk::SynthesisJob& job) {
  for (const std::string& w : job.takeWarnings())
    GST_ELEMENT_WARNING(self, STREAM, FORMAT, ("%s", w.c_str()),
                        ("text property of %s", GST_OBJECT_NAME(self)));
}

void updateDuration(GstFestivalSrc* self, miketalk::SynthesisJob& job) {
  Streaming* st = self->streaming;
  if (st->duration_known || st->sample_rate <= 0) return;
  std::optional<int64_t> total = job.totalSamples();
  if (!total) return;
  GstClockTime duration = samplesToTime(st->job_base + *total, st->sample_rate);
  GST_OBJECT_LOCK(self);
  st->duration = duration;
  st->duration_known = true;
  GST_OBJECT_UNLOCK(self);
  GST_DEBUG_OBJECT(self, "duration %" GST_TIME_FORMAT, GST_TIME_ARGS(duration));
  gst_element_post_message(GST_ELEMENT(self), gst_message_new_duration_changed(GST_OBJECT(self)));
}

// Takes utterances from the job until one has samples to output. Returns
// GST_FLOW_OK with st->current set, or the flow return to give GstBaseSrc.
GstFlowReturn fetchUtterance(GstFestivalSrc* self) {
  Streaming* st = self->streaming;
  for (;;) {
    std::shared_ptr<miketalk::SynthesisJob> job = currentJob(self);
    if (!job) return GST_FLOW_FLUSHING;
    miketalk::SynthesizedUtterance u;
    miketalk::SynthesisJob::Next next = job->next(&u);
    postWarnings(self, *job);
    switch (next) {
      case miketalk::SynthesisJob::Next::kInterrupted:
      case miketalk::SynthesisJob::Next::kPending:  // next() never returns it
        return GST_FLOW_FLUSHING;
      case miketalk::SynthesisJob::Next::kError:
        GST_ELEMENT_ERROR(
            self, LIBRARY, FAILED, ("%s", job->error().c_str()),
            ("Festival synthesis for %s, voice %s", GST_OBJECT_NAME(self), st->settings.voice.c_str()));
        return GST_FLOW_ERROR;
      case miketalk::SynthesisJob::Next::kEnd:
        if (job->cancelled()) return GST_FLOW_FLUSHING;
        updateDuration(self, *job);
        return GST_FLOW_EOS;
      case miketalk::SynthesisJob::Next::kUtterance:
        break;
    }
    const int rate = u.timeline.sample_rate;
    if (st->sample_rate == 0) {
      st->sample_rate = rate;
      GstCaps* caps = capsForRate(rate);
      bool ok = gst_base_src_set_caps(GST_BASE_SRC(self), caps);
      gst_caps_unref(caps);
      if (!ok) return GST_FLOW_NOT_NEGOTIATED;
      if (!st->drop_before_known) {
        st->drop_before = seekSample(st->restart_ns, rate);
        st->drop_before_known = true;
      }
    } else if (rate != st->sample_rate) {
      GST_ELEMENT_ERROR(
          self, STREAM, FORMAT,
          ("Festival changed the sample rate within one stream (%d Hz to %d Hz).", st->sample_rate, rate),
          ("voice %s", st->settings.voice.c_str()));
      return GST_FLOW_ERROR;
    }
    const int64_t start = st->next_start;
    const int64_t samples = static_cast<int64_t>(u.samples.size());
    st->next_start += samples;
    st->known.record(u.timeline.id, start, samples);
    updateDuration(self, *job);
    if (start + samples <= st->drop_before) continue;  // wholly before the seek point

    st->current_start = start;
    st->current_pos = std::max<int64_t>(0, st->drop_before - start);
    st->current = std::move(u);
    st->event_due = true;
    return GST_FLOW_OK;
  }
}

// ---------------------------------------------------------------- live mode
//
// The live model (docs/live.md): stream sample 0 is the running time of the
// first create() in PLAYING; every sample after it is one sample period
// later, so PTS = origin + offset / rate and the output never drifts from the
// sample count. Each buffer covers kLiveBlockMs and is decided and pushed
// when the clock reaches its PTS plus the synthesis budget (`latency`): text
// queued at running time T starts at T when Festival makes it within the
// budget, else as soon as it is made. Meanwhile silence goes out, each
// silence buffer with a one-`pau` timeline.

// The one setting a running stream follows (docs/live.md): read from the
// Settings each time, never copied into the streaming state.
GstClockTime liveLatencyNs(GstFestivalSrc* self) {
  GST_OBJECT_LOCK(self);
  guint ms = self->settings->latency_ms;
  GST_OBJECT_UNLOCK(self);
  return static_cast<GstClockTime>(ms) * GST_MSECOND;
}

GstStructure* speakMessage(const char* name, uint64_t id, GstClockTime running_time, bool cancelled) {
  GstStructure* s = gst_structure_new(name, "id", G_TYPE_UINT64, static_cast<guint64>(id), "running-time",
                                      G_TYPE_UINT64, static_cast<guint64>(running_time), nullptr);
  if (std::strcmp(name, "miketalk/speak-end") == 0)
    gst_structure_set(s, "cancelled", G_TYPE_BOOLEAN, cancelled, nullptr);
  return s;
}

std::optional<LiveItem> takeLiveItem(GstFestivalSrc* self, int64_t horizon_ns) {
  std::optional<miketalk::LiveSpeech> speech = self->live_queue->takeDue(horizon_ns);
  if (!speech) return std::nullopt;
  Streaming* st = self->streaming;
  miketalk::SynthesisRequest request;
  request.text = speech->text;
  request.voice = st->settings.voice;
  request.rate = st->settings.rate;
  LiveItem item;
  item.speech = std::move(*speech);
  try {
    item.job = miketalk::FestivalEngine::instance().submit(request);
  } catch (const miketalk::Error& e) {
    // This text is lost, not the stream: say so, and end it.
    GST_ELEMENT_WARNING(self, LIBRARY, FAILED, ("%s", e.what()),
                        ("text %" G_GUINT64_FORMAT " was not spoken", item.speech.id));
    st->pending_live_messages.push_back(
        speakMessage("miketalk/speak-end", item.speech.id,
                     self->live->origin + samplesToTime(st->next_start, st->sample_rate), false));
    return std::nullopt;
  }
  self->in_flight->fetch_add(1);
  GST_DEBUG_OBJECT(self, "text %" G_GUINT64_FORMAT " taken (%zu bytes)", item.speech.id,
                   item.speech.text.size());
  return item;
}

void endLiveItem(GstFestivalSrc* self, LiveItem& item, GstClockTime at, bool cancelled) {
  postWarnings(self, *item.job);
  if (!item.job->error().empty())
    GST_ELEMENT_WARNING(self, LIBRARY, FAILED, ("%s", item.job->error().c_str()),
                        ("text %" G_GUINT64_FORMAT " was not spoken", item.speech.id));
  item.job->cancel();
  // Every text taken gets its speak-end, one that made no speech (".",
  // blank after normalisation) included: it has no speak-start.
  self->streaming->pending_live_messages.push_back(
      speakMessage("miketalk/speak-end", item.speech.id, at, cancelled));
  self->in_flight->fetch_sub(1);
}

// Waits until the running time `rt` on the pipeline clock; FLUSHING when
// unlock() cut the wait short. No clock (a bare harness): no wait.
GstFlowReturn waitUntil(GstFestivalSrc* self, GstClockTime rt) {
  GstClock* clock = gst_element_get_clock(GST_ELEMENT(self));
  if (clock == nullptr) return GST_FLOW_OK;
  GstClockID id = gst_clock_new_single_shot_id(clock, gst_element_get_base_time(GST_ELEMENT(self)) + rt);
  gst_object_unref(clock);
  {
    std::lock_guard<std::mutex> lock(*self->job_mutex);
    if (self->flushing) {
      gst_clock_id_unref(id);
      return GST_FLOW_FLUSHING;
    }
    self->clock_id = id;
  }
  GstClockReturn r = gst_clock_id_wait(id, nullptr);
  {
    std::lock_guard<std::mutex> lock(*self->job_mutex);
    self->clock_id = nullptr;
  }
  gst_clock_id_unref(id);
  return r == GST_CLOCK_UNSCHEDULED ? GST_FLOW_FLUSHING : GST_FLOW_OK;
}

GstBuffer* liveBuffer(GstFestivalSrc* self, const int16_t* samples, int64_t n) {
  Streaming* st = self->streaming;
  LiveStream* lv = self->live;
  const int rate = st->sample_rate;
  const int64_t offset = st->next_start;
  GstBuffer* buffer = gst_buffer_new_allocate(nullptr, static_cast<gsize>(n) * sizeof(int16_t), nullptr);
  if (samples)
    gst_buffer_fill(buffer, 0, samples, static_cast<gsize>(n) * sizeof(int16_t));
  else
    gst_buffer_memset(buffer, 0, 0, static_cast<gsize>(n) * sizeof(int16_t));
  const GstClockTime pts = lv->origin + samplesToTime(offset, rate);
  GST_BUFFER_PTS(buffer) = pts;
  GST_BUFFER_DURATION(buffer) = lv->origin + samplesToTime(offset + n, rate) - pts;
  GST_BUFFER_OFFSET(buffer) = static_cast<guint64>(offset);
  GST_BUFFER_OFFSET_END(buffer) = static_cast<guint64>(offset + n);
  st->next_start += n;
  return buffer;
}

// A silence buffer of n samples, announced by its own one-phone timeline.
GstBuffer* liveSilence(GstFestivalSrc* self, int64_t n) {
  Streaming* st = self->streaming;
  LiveStream* lv = self->live;
  miketalk::UtteranceTimeline t;
  t.id = lv->next_event_id++;
  t.voice = st->settings.voice;
  t.phone_set = lv->phone_set;
  t.sample_rate = st->sample_rate;
  t.samples = n;
  t.phones.push_back({"pau", 0, t.duration_ns()});
  const GstClockTime start = lv->origin + samplesToTime(st->next_start, st->sample_rate);
  if (st->settings.silence_timeline) {
    if (st->pending_event) gst_event_unref(st->pending_event);
    st->pending_event = miketalk::utteranceEventNew(t, start);
  }
  return liveBuffer(self, nullptr, n);
}

GstFlowReturn liveCreate(GstFestivalSrc* self, GstBuffer** out) {
  Streaming* st = self->streaming;
  LiveStream* lv = self->live;
  const int rate = st->sample_rate;
  const int64_t block = std::max(1, rate * kLiveBlockMs / 1000);
  const GstClockTime latency = liveLatencyNs(self);

  if (!lv->have_origin) {
    GstClock* clock = gst_element_get_clock(GST_ELEMENT(self));
    if (clock) {
      GstClockTime now = gst_clock_get_time(clock);
      GstClockTime base = gst_element_get_base_time(GST_ELEMENT(self));
      lv->origin = now > base ? now - base : 0;
      gst_object_unref(clock);
    }
    lv->have_origin = true;
    GST_DEBUG_OBJECT(self, "live stream starts at running time %" GST_TIME_FORMAT, GST_TIME_ARGS(lv->origin));
  }
  const GstClockTime p = lv->origin + samplesToTime(st->next_start, rate);
  // Silence is decided as late as allowed (more time for Festival). Speech
  // already made goes out at once, ahead of the clock: downstream (vismorph
  // above all) then has the whole utterance when its first sample is due.
  const bool speaking = st->current && st->current_pos < static_cast<int64_t>(st->current->samples.size());
  if (!speaking) {
    GstFlowReturn ret = waitUntil(self, p + latency);
    if (ret != GST_FLOW_OK) return ret;
  }

  if (self->cancel_requested->exchange(false)) {
    // What is queued goes; the sentence being spoken ends where it is due to.
    if (lv->prepared) {
      endLiveItem(self, *lv->prepared, p, true);
      lv->prepared.reset();
    }
    if (lv->active) lv->active->job->cancel();
  }

  for (int round = 0; round < 3; ++round) {
    if (st->current && st->current_pos < static_cast<int64_t>(st->current->samples.size())) {
      const int64_t n =
          std::min<int64_t>(block, static_cast<int64_t>(st->current->samples.size()) - st->current_pos);
      if (st->event_due) {
        st->current->timeline.id = lv->next_event_id++;
        if (st->pending_event) gst_event_unref(st->pending_event);
        if (st->pending_message) gst_structure_free(st->pending_message);
        st->pending_event = miketalk::utteranceEventNew(st->current->timeline, p);
        st->pending_message = miketalk::utteranceStructureNew(st->current->timeline, p);
        gst_structure_set(st->pending_message, "speak-id", G_TYPE_UINT64,
                          static_cast<guint64>(lv->active ? lv->active->speech.id : 0), nullptr);
        st->event_due = false;
      }
      *out = liveBuffer(self, st->current->samples.data() + st->current_pos, n);
      st->current_pos += n;
      return GST_FLOW_OK;
    }
    st->current.reset();

    // Text due within the budget starts synthesising now.
    const int64_t horizon = static_cast<int64_t>(p + latency + samplesToTime(block, rate));
    if (!lv->active && lv->prepared) {
      lv->active = std::move(lv->prepared);
      lv->prepared.reset();
    }
    if (!lv->active) lv->active = takeLiveItem(self, horizon);
    if (lv->active && lv->active->started && !lv->prepared) lv->prepared = takeLiveItem(self, horizon);
    if (!lv->active) break;

    LiveItem& item = *lv->active;
    if (item.speech.at_ns && static_cast<GstClockTime>(*item.speech.at_ns) > p && !item.started) {
      // Timed text: silence up to its start time, to the sample.
      int64_t until =
          static_cast<int64_t>(gst_util_uint64_scale_int_ceil(*item.speech.at_ns - p, rate, GST_SECOND));
      *out = liveSilence(self, std::max<int64_t>(1, std::min(block, until)));
      return GST_FLOW_OK;
    }
    miketalk::SynthesizedUtterance u;
    miketalk::SynthesisJob::Next next = item.job->poll(&u);
    postWarnings(self, *item.job);
    if (next == miketalk::SynthesisJob::Next::kPending) break;
    if (next != miketalk::SynthesisJob::Next::kUtterance) {
      endLiveItem(self, item, p, item.job->cancelled());
      lv->active.reset();
      continue;
    }
    if (u.timeline.sample_rate != rate) {
      GST_ELEMENT_ERROR(self, STREAM, FORMAT,
                        ("Festival changed the sample rate within one stream (%d Hz to %d Hz).", rate,
                         u.timeline.sample_rate),
                        ("voice %s", st->settings.voice.c_str()));
      return GST_FLOW_ERROR;
    }
    if (!item.started) {
      item.started = true;
      // The stream is silent already: Festival's leading pause would only
      // delay the voice.
      miketalk::shortenLeadingPause(u.timeline, u.samples, "pau",
                                    static_cast<int64_t>(rate) * kLiveLeadInMs / 1000);
      st->pending_live_messages.push_back(speakMessage("miketalk/speak-start", item.speech.id, p, false));
      if (item.speech.at_ns && p > static_cast<GstClockTime>(*item.speech.at_ns) + samplesToTime(block, rate))
        GST_ELEMENT_WARNING(
            self, STREAM, FORMAT,
            ("Timed text %" G_GUINT64_FORMAT " was due at %" GST_TIME_FORMAT
             " but starts at %" GST_TIME_FORMAT
             ": it came after its time, or Festival needed longer than the latency budget. It is "
             "spoken at once; send timed text earlier or raise `latency`.",
             item.speech.id, GST_TIME_ARGS(*item.speech.at_ns), GST_TIME_ARGS(p)),
            ("timed text (speak-at or the text pad) of %s", GST_OBJECT_NAME(self)));
    }
    st->current = std::move(u);
    st->current_pos = 0;
    st->current_start = st->next_start;
    st->event_due = true;
  }
  *out = liveSilence(self, block);
  return GST_FLOW_OK;
}

// ---------------------------------------------------------------- GstBaseSrc

gboolean festivalStartImpl(GstBaseSrc* base) {
  GstFestivalSrc* self = GST_FESTIVAL_SRC(base);
  Streaming* st = self->streaming;
  clearPending(st);
  GST_OBJECT_LOCK(self);
  *st = Streaming();
  st->settings = *self->settings;
  GST_OBJECT_UNLOCK(self);
  try {
    miketalk::FestivalEngine::checkRate(st->settings.rate);
    if (st->settings.voice == kAutoVoice)
      st->settings.voice = miketalk::FestivalEngine::instance().defaultVoice();
    miketalk::FestivalEngine::instance().checkVoice(st->settings.voice);
  } catch (const miketalk::Error& e) {
    GST_ELEMENT_ERROR(self, RESOURCE, SETTINGS, ("%s", e.what()),
                      ("at fault: %s (element %s)", e.where().c_str(), GST_OBJECT_NAME(self)));
    return FALSE;
  }
  gst_base_src_set_live(base, st->settings.is_live);
  *self->live = LiveStream();
  if (st->settings.is_live) {
    // Caps before anything is said: the voice's rate (Festival has to make
    // one word to tell it, once per voice and process).
    try {
      st->sample_rate = miketalk::FestivalEngine::instance().voiceSampleRate(st->settings.voice);
      miketalk::FestivalEngine::instance().phoneSetPhones(st->settings.voice, &self->live->phone_set);
    } catch (const miketalk::Error& e) {
      GST_ELEMENT_ERROR(self, RESOURCE, SETTINGS, ("%s", e.what()),
                        ("at fault: %s (element %s)", e.where().c_str(), GST_OBJECT_NAME(self)));
      return FALSE;
    }
    st->restart_pending = false;
  }
  {
    std::lock_guard<std::mutex> lock(*self->job_mutex);
    self->flushing = false;
  }
  return TRUE;
}

void dropLiveItems(GstFestivalSrc* self) {
  LiveStream* lv = self->live;
  for (std::optional<LiveItem>* item : {&lv->active, &lv->prepared}) {
    if (*item) {
      (*item)->job->cancel();
      self->in_flight->fetch_sub(1);
    }
    item->reset();
  }
}

gboolean festivalStop(GstBaseSrc* base) {
  GstFestivalSrc* self = GST_FESTIVAL_SRC(base);
  setJob(self, nullptr);
  dropLiveItems(self);
  self->live_queue->cancel();  // nobody will hear it: a new stream starts empty
  *self->live = LiveStream();
  clearPending(self->streaming);
  GST_OBJECT_LOCK(self);
  *self->streaming = Streaming();
  GST_OBJECT_UNLOCK(self);
  return TRUE;
}

gboolean festivalUnlock(GstBaseSrc* base) {
  GstFestivalSrc* self = GST_FESTIVAL_SRC(base);
  std::lock_guard<std::mutex> lock(*self->job_mutex);
  self->flushing = true;
  if (*self->job) (*self->job)->interrupt();
  if (self->clock_id) gst_clock_id_unschedule(self->clock_id);
  return TRUE;
}

gboolean festivalUnlockStop(GstBaseSrc* base) {
  GstFestivalSrc* self = GST_FESTIVAL_SRC(base);
  std::lock_guard<std::mutex> lock(*self->job_mutex);
  self->flushing = false;
  if (*self->job) (*self->job)->resume();
  return TRUE;
}

gboolean festivalIsSeekable(GstBaseSrc* base) {
  // Called from query handlers on any thread: start()/stop() write the
  // streaming copy of the settings under the object lock, so read it so.
  GstFestivalSrc* self = GST_FESTIVAL_SRC(base);
  GST_OBJECT_LOCK(self);
  bool live = self->streaming->settings.is_live;
  GST_OBJECT_UNLOCK(self);
  return !live;
}

// A reverse seek is refused before GstBaseSrc flushes (it flushes before
// do_seek, so do_seek refusing left the stream flushed with no segment).
gboolean festivalEvent(GstBaseSrc* base, GstEvent* event) {
  if (GST_EVENT_TYPE(event) == GST_EVENT_SEEK) {
    gdouble rate = 1.0;
    gst_event_parse_seek(event, &rate, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr);
    if (rate < 0.0) {
      GST_WARNING_OBJECT(base, "refused a seek with rate %g: festivalsrc only plays forwards", rate);
      return FALSE;
    }
  }
  return GST_BASE_SRC_CLASS(gst_festival_src_parent_class)->event(base, event);
}

gboolean festivalDoSeek(GstBaseSrc* base, GstSegment* segment) {
  GstFestivalSrc* self = GST_FESTIVAL_SRC(base);
  if (segment->format != GST_FORMAT_TIME || segment->rate < 0) {
    GST_WARNING_OBJECT(self, "only forward seeks in TIME are supported");
    return FALSE;
  }
  Streaming* st = self->streaming;
  st->restart_pending = true;
  st->restart_ns = segment->start;
  segment->time = segment->start;
  segment->position = segment->start;
  return TRUE;
}

gboolean festivalNegotiate(GstBaseSrc* base) {
  // The rate is the voice's, known with the first utterance: create() sets
  // the caps then. Renegotiation later keeps them.
  GstFestivalSrc* self = GST_FESTIVAL_SRC(base);
  int rate = self->streaming->sample_rate;
  if (rate <= 0) return TRUE;
  GstCaps* caps = capsForRate(rate);
  gboolean ok = gst_base_src_set_caps(base, caps);
  gst_caps_unref(caps);
  return ok;
}

gboolean festivalQuery(GstBaseSrc* base, GstQuery* query) {
  GstFestivalSrc* self = GST_FESTIVAL_SRC(base);
  if (GST_QUERY_TYPE(query) == GST_QUERY_LATENCY) {
    GST_OBJECT_LOCK(self);
    bool live = self->streaming->settings.is_live;
    guint ms = self->settings->latency_ms;
    GST_OBJECT_UNLOCK(self);
    if (!live) return GST_BASE_SRC_CLASS(gst_festival_src_parent_class)->query(base, query);
    // A buffer leaves when the clock passes its PTS plus the budget; one
    // block more is the margin for the elements after us.
    GstClockTime min = static_cast<GstClockTime>(ms) * GST_MSECOND + kLiveBlockMs * GST_MSECOND;
    gst_query_set_latency(query, TRUE, min, GST_CLOCK_TIME_NONE);
    return TRUE;
  }
  if (GST_QUERY_TYPE(query) == GST_QUERY_DURATION) {
    GstFormat format;
    gst_query_parse_duration(query, &format, nullptr);
    if (format != GST_FORMAT_TIME) return FALSE;
    GST_OBJECT_LOCK(self);
    bool known = self->streaming->duration_known;
    GstClockTime duration = self->streaming->duration;
    GST_OBJECT_UNLOCK(self);
    if (!known) return FALSE;  // not known before the whole text is synthesised
    gst_query_set_duration(query, GST_FORMAT_TIME, static_cast<gint64>(duration));
    return TRUE;
  }
  return GST_BASE_SRC_CLASS(gst_festival_src_parent_class)->query(base, query);
}

GstFlowReturn festivalCreateImpl(GstBaseSrc* base, GstBuffer** out) {
  GstFestivalSrc* self = GST_FESTIVAL_SRC(base);
  Streaming* st = self->streaming;
  if (st->settings.is_live) return liveCreate(self, out);
  if (st->restart_pending) {
    try {
      restart(self);
    } catch (const miketalk::Error& e) {
      GST_ELEMENT_ERROR(self, RESOURCE, SETTINGS, ("%s", e.what()),
                        ("at fault: %s (element %s)", e.where().c_str(), GST_OBJECT_NAME(self)));
      return GST_FLOW_ERROR;
    }
  }
  if (!st->current || st->current_pos >= static_cast<int64_t>(st->current->samples.size())) {
    st->current.reset();
    GstFlowReturn ret = fetchUtterance(self);
    if (ret != GST_FLOW_OK) return ret;
  }

  const int rate = st->sample_rate;
  const int64_t offset = st->current_start + st->current_pos;
  const GstClockTime pts = samplesToTime(offset, rate);
  if (GST_CLOCK_TIME_IS_VALID(base->segment.stop) && pts >= base->segment.stop) return GST_FLOW_EOS;

  const int64_t block = std::max<int64_t>(1, gst_base_src_get_blocksize(base) / sizeof(int16_t));
  const int64_t left = static_cast<int64_t>(st->current->samples.size()) - st->current_pos;
  const int64_t n = std::min(block, left);
  GstBuffer* buffer = gst_buffer_new_allocate(nullptr, static_cast<gsize>(n) * sizeof(int16_t), nullptr);
  gst_buffer_fill(buffer, 0, st->current->samples.data() + st->current_pos,
                  static_cast<gsize>(n) * sizeof(int16_t));
  // Both ends from the sample count: contiguous, no accumulated rounding.
  GST_BUFFER_PTS(buffer) = pts;
  GST_BUFFER_DURATION(buffer) = samplesToTime(offset + n, rate) - pts;
  GST_BUFFER_OFFSET(buffer) = static_cast<guint64>(offset);
  GST_BUFFER_OFFSET_END(buffer) = static_cast<guint64>(offset + n);
  if (st->event_due) {
    const GstClockTime utterance_start = samplesToTime(st->current_start, rate);
    clearPending(st);
    st->pending_event = miketalk::utteranceEventNew(st->current->timeline, utterance_start);
    st->pending_message = miketalk::utteranceStructureNew(st->current->timeline, utterance_start);
    st->event_due = false;
  }
  st->current_pos += n;
  *out = buffer;
  return GST_FLOW_OK;
}

// No C++ exception crosses into GStreamer: what the library throws
// (miketalk::Error, std::bad_alloc, std::system_error from a thread) becomes
// an element error.
void postException(GstFestivalSrc* self, const std::exception& e) {
  if (const auto* m = dynamic_cast<const miketalk::Error*>(&e))
    GST_ELEMENT_ERROR(self, LIBRARY, FAILED, ("%s", m->what()),
                      ("at fault: %s (element %s)", m->where().c_str(), GST_OBJECT_NAME(self)));
  else
    GST_ELEMENT_ERROR(self, LIBRARY, FAILED, ("festivalsrc failed: %s", e.what()),
                      ("element %s", GST_OBJECT_NAME(self)));
}

gboolean festivalStart(GstBaseSrc* base) {
  try {
    return festivalStartImpl(base);
  } catch (const std::exception& e) {
    postException(GST_FESTIVAL_SRC(base), e);
    return FALSE;
  }
}

GstFlowReturn festivalCreate(GstBaseSrc* base, guint64, guint, GstBuffer** out) {
  try {
    return festivalCreateImpl(base, out);
  } catch (const std::exception& e) {
    postException(GST_FESTIVAL_SRC(base), e);
    return GST_FLOW_ERROR;
  }
}

// Festival starts when the element first leaves NULL (its helper process
// comes up meanwhile), never at plugin load or class_init.
GstStateChangeReturn festivalChangeState(GstElement* element, GstStateChange transition) {
  if (transition == GST_STATE_CHANGE_NULL_TO_READY) {
    try {
      miketalk::FestivalEngine::instance();
    } catch (const std::exception& e) {
      postException(GST_FESTIVAL_SRC(element), e);
      return GST_STATE_CHANGE_FAILURE;
    }
  }
  return GST_ELEMENT_CLASS(gst_festival_src_parent_class)->change_state(element, transition);
}

// ---------------------------------------------------------------- GObject

void festivalSetProperty(GObject* object, guint id, const GValue* value, GParamSpec* pspec) {
  GstFestivalSrc* self = GST_FESTIVAL_SRC(object);
  GST_OBJECT_LOCK(self);
  switch (id) {
    case PROP_TEXT: {
      const char* text = g_value_get_string(value);
      self->settings->text = text ? text : "";
      break;
    }
    case PROP_VOICE: {
      const char* voice = g_value_get_string(value);
      self->settings->voice = voice ? voice : "";
      break;
    }
    case PROP_RATE:
      self->settings->rate = g_value_get_double(value);
      break;
    case PROP_IS_LIVE:
      self->settings->is_live = g_value_get_boolean(value);
      break;
    case PROP_SILENCE_TIMELINE:
      self->settings->silence_timeline = g_value_get_boolean(value);
      break;
    case PROP_LATENCY:
      // A running stream reads it from the settings for its next buffer.
      self->settings->latency_ms = g_value_get_uint(value);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID(object, id, pspec);
      break;
  }
  bool live_text = id == PROP_TEXT && self->settings->is_live;
  std::string text = live_text ? self->settings->text : std::string();
  GST_OBJECT_UNLOCK(self);
  // Live: every text set is queued, like `speak`.
  if (live_text) {
    try {
      self->live_queue->push(text);
    } catch (const std::exception& e) {
      postException(self, e);
    }
  }
  // GstBaseSrc decides NO_PREROLL before start(): tell it now.
  if (id == PROP_IS_LIVE) gst_base_src_set_live(GST_BASE_SRC(self), g_value_get_boolean(value));
  if (id == PROP_LATENCY)
    gst_element_post_message(GST_ELEMENT(self), gst_message_new_latency(GST_OBJECT(self)));
}

void festivalGetProperty(GObject* object, guint id, GValue* value, GParamSpec* pspec) {
  GstFestivalSrc* self = GST_FESTIVAL_SRC(object);
  if (id == PROP_VOICES) {
    g_value_set_string(value, installedVoices().c_str());
    return;
  }
  if (id == PROP_QUEUED) {
    g_value_set_uint(value, static_cast<guint>(self->live_queue->size() + self->in_flight->load()));
    return;
  }
  GST_OBJECT_LOCK(self);
  switch (id) {
    case PROP_TEXT:
      g_value_set_string(value, self->settings->text.c_str());
      break;
    case PROP_VOICE:
      g_value_set_string(value, self->settings->voice.c_str());
      break;
    case PROP_RATE:
      g_value_set_double(value, self->settings->rate);
      break;
    case PROP_IS_LIVE:
      g_value_set_boolean(value, self->settings->is_live);
      break;
    case PROP_LATENCY:
      g_value_set_uint(value, self->settings->latency_ms);
      break;
    case PROP_SILENCE_TIMELINE:
      g_value_set_boolean(value, self->settings->silence_timeline);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID(object, id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK(self);
}

void festivalFinalize(GObject* object) {
  GstFestivalSrc* self = GST_FESTIVAL_SRC(object);
  setJob(self, nullptr);
  clearPending(self->streaming);
  delete self->parts;
  G_OBJECT_CLASS(gst_festival_src_parent_class)->finalize(object);
}

// ---------------------------------------------------------------- live text in

bool isLiveSetting(GstFestivalSrc* self) {
  GST_OBJECT_LOCK(self);
  bool live = self->settings->is_live;
  GST_OBJECT_UNLOCK(self);
  return live;
}

guint64 speakActionImpl(GstFestivalSrc* self, const gchar* text) {
  if (!isLiveSetting(self)) {
    GST_WARNING_OBJECT(self, "speak works in live mode (is-live=true); set the text property instead");
    return 0;
  }
  uint64_t id = self->live_queue->push(text ? text : "");
  if (id == 0) GST_INFO_OBJECT(self, "speak: nothing to say (empty or blank text), not queued");
  return id;
}

guint cancelAction(GstFestivalSrc* self) {
  size_t dropped = self->live_queue->cancel();
  self->cancel_requested->store(true);
  return static_cast<guint>(dropped);
}

guint64 speakAtActionImpl(GstFestivalSrc* self, const gchar* text, guint64 running_time) {
  if (!isLiveSetting(self)) {
    GST_WARNING_OBJECT(self, "speak-at works in live mode (is-live=true)");
    return 0;
  }
  // Timed text (subtitles, a translation): start at this running time; if
  // it is already past, at once, with a warning when it starts.
  return self->live_queue->push(text ? text : "", static_cast<int64_t>(running_time));
}

// The action signals' entry points: nothing thrown gets into GLib.
guint64 speakAction(GstFestivalSrc* self, const gchar* text) {
  try {
    return speakActionImpl(self, text);
  } catch (const std::exception& e) {
    postException(self, e);
    return 0;
  }
}

guint64 speakAtAction(GstFestivalSrc* self, const gchar* text, guint64 running_time) {
  try {
    return speakAtActionImpl(self, text, running_time);
  } catch (const std::exception& e) {
    postException(self, e);
    return 0;
  }
}

// ---------------------------------------------------------------- the text pad

GstFlowReturn textChainImpl(GstObject* parent, GstBuffer* buffer) {
  GstFestivalSrc* self = GST_FESTIVAL_SRC(parent);
  std::string text;
  GstMapInfo map;
  if (gst_buffer_map(buffer, &map, GST_MAP_READ)) {
    text.assign(reinterpret_cast<const char*>(map.data), map.size);
    gst_buffer_unmap(buffer, &map);
  }
  const GstClockTime pts = GST_BUFFER_PTS(buffer);
  gst_buffer_unref(buffer);
  if (!isLiveSetting(self)) {
    GST_ELEMENT_WARNING(
        self, STREAM, WRONG_TYPE,
        ("Timed text on the text pad is spoken in live mode only; set is-live=true. This text "
         "was not spoken."),
        ("text pad of %s", GST_OBJECT_NAME(self)));
    return GST_FLOW_OK;
  }
  if (self->text_is_markup) {
    try {
      text = miketalk::markupText(text);
    } catch (const miketalk::Error& e) {
      GST_ELEMENT_WARNING(self, STREAM, FORMAT, ("%s", e.what()), ("text pad of %s", GST_OBJECT_NAME(self)));
      return GST_FLOW_OK;
    }
  }
  // No PTS, or one outside the segment: at once, like `speak`. Otherwise the
  // speak-at path: a running time already past is spoken at once with a
  // warning when it starts; a future one waits for its time.
  std::optional<int64_t> at;
  if (GST_CLOCK_TIME_IS_VALID(pts)) {
    GstClockTime rt = gst_segment_to_running_time(self->text_segment, GST_FORMAT_TIME, pts);
    if (GST_CLOCK_TIME_IS_VALID(rt)) at = static_cast<int64_t>(rt);
  }
  uint64_t id = self->live_queue->push(text, at);
  GST_DEBUG_OBJECT(self, "timed text %" G_GUINT64_FORMAT " queued (%zu bytes, at %" GST_TIME_FORMAT ")", id,
                   text.size(), GST_TIME_ARGS(at ? static_cast<GstClockTime>(*at) : GST_CLOCK_TIME_NONE));
  return GST_FLOW_OK;
}

GstFlowReturn textChain(GstPad*, GstObject* parent, GstBuffer* buffer) {
  try {
    return textChainImpl(parent, buffer);
  } catch (const std::exception& e) {
    postException(GST_FESTIVAL_SRC(parent), e);
    return GST_FLOW_ERROR;
  }
}

gboolean textEvent(GstPad*, GstObject* parent, GstEvent* event) {
  GstFestivalSrc* self = GST_FESTIVAL_SRC(parent);
  gboolean ok = TRUE;
  switch (GST_EVENT_TYPE(event)) {
    case GST_EVENT_CAPS: {
      GstCaps* caps;
      gst_event_parse_caps(event, &caps);
      const gchar* format = gst_structure_get_string(gst_caps_get_structure(caps, 0), "format");
      self->text_is_markup = format && std::strcmp(format, "pango-markup") == 0;
      break;
    }
    case GST_EVENT_SEGMENT: {
      const GstSegment* segment;
      gst_event_parse_segment(event, &segment);
      if (segment->format == GST_FORMAT_TIME) {
        gst_segment_copy_into(segment, self->text_segment);
      } else {
        GST_ELEMENT_WARNING(
            self, STREAM, FORMAT,
            ("The text pad needs a TIME segment (it got %s); its buffers' PTS cannot be read as "
             "running time.",
             gst_format_get_name(segment->format)),
            ("text pad of %s", GST_OBJECT_NAME(self)));
        ok = FALSE;
      }
      break;
    }
    case GST_EVENT_FLUSH_STOP:
      gst_segment_init(self->text_segment, GST_FORMAT_TIME);
      break;
    case GST_EVENT_EOS:
      // The end of the timed text, not of the audio: a live source keeps
      // sending (silence, and text from speak/speak-at/text).
      GST_DEBUG_OBJECT(self, "EOS on the text pad: no more timed text, the audio goes on");
      break;
    default:
      // The text stream's other events (stream-start, tags, gaps) stay here:
      // they are not the audio's.
      break;
  }
  gst_event_unref(event);
  return ok;
}

gboolean textQuery(GstPad* pad, GstObject* parent, GstQuery* query) {
  // Caps from the template; nothing else is answered for the text stream.
  if (GST_QUERY_TYPE(query) == GST_QUERY_CAPS || GST_QUERY_TYPE(query) == GST_QUERY_ACCEPT_CAPS)
    return gst_pad_query_default(pad, parent, query);
  return FALSE;
}

GstPad* festivalRequestNewPad(GstElement* element, GstPadTemplate* templ, const gchar* name, const GstCaps*) {
  GstFestivalSrc* self = GST_FESTIVAL_SRC(element);
  if (name && std::strcmp(name, "text") != 0) {
    GST_WARNING_OBJECT(self, "the timed-text pad is called \"text\", not \"%s\"", name);
    return nullptr;
  }
  GstPad* pad = gst_pad_new_from_template(templ, "text");
  gst_pad_set_chain_function(pad, textChain);
  gst_pad_set_event_function(pad, textEvent);
  gst_pad_set_query_function(pad, textQuery);
  GST_PAD_SET_ACCEPT_TEMPLATE(pad);
  GST_OBJECT_LOCK(self);
  if (self->text_pad) {
    GST_OBJECT_UNLOCK(self);
    GST_WARNING_OBJECT(self, "festivalsrc has one text pad, and it is already requested");
    gst_object_unref(pad);
    return nullptr;
  }
  self->text_pad = pad;
  GST_OBJECT_UNLOCK(self);
  gst_segment_init(self->text_segment, GST_FORMAT_TIME);
  self->text_is_markup = false;
  // Added while PAUSED or PLAYING, the element activates it.
  gst_element_add_pad(element, pad);
  return pad;
}

void festivalReleasePad(GstElement* element, GstPad* pad) {
  GstFestivalSrc* self = GST_FESTIVAL_SRC(element);
  GST_OBJECT_LOCK(self);
  if (self->text_pad == pad) self->text_pad = nullptr;
  GST_OBJECT_UNLOCK(self);
  gst_pad_set_active(pad, FALSE);
  gst_element_remove_pad(element, pad);
}

// ---------------------------------------------------------------- GstURIHandler

GstURIType uriType(GType) { return GST_URI_SRC; }

const gchar* const* uriProtocols(GType) {
  static const gchar* protocols[] = {"festival", nullptr};
  return protocols;
}

gchar* uriGet(GstURIHandler* handler) {
  GstFestivalSrc* self = GST_FESTIVAL_SRC(handler);
  GST_OBJECT_LOCK(self);
  std::string uri = miketalk::festivalUri(self->settings->text, self->settings->voice, self->settings->rate);
  GST_OBJECT_UNLOCK(self);
  return g_strdup(uri.c_str());
}

gboolean uriSet(GstURIHandler* handler, const gchar* uri, GError** error) {
  GstFestivalSrc* self = GST_FESTIVAL_SRC(handler);
  miketalk::FestivalUri parsed;
  try {
    parsed = miketalk::parseFestivalUri(uri ? uri : "");
  } catch (const miketalk::Error& e) {
    g_set_error(error, GST_URI_ERROR, GST_URI_ERROR_BAD_URI, "%s", e.describe().c_str());
    return FALSE;
  } catch (const std::exception& e) {
    g_set_error(error, GST_URI_ERROR, GST_URI_ERROR_BAD_URI, "%s", e.what());
    return FALSE;
  }
  GST_OBJECT_LOCK(self);
  self->settings->text = parsed.text;
  if (parsed.voice) self->settings->voice = *parsed.voice;
  if (parsed.rate) self->settings->rate = *parsed.rate;
  GST_OBJECT_UNLOCK(self);
  return TRUE;
}

}  // namespace

static void festivalUriHandlerInit(gpointer iface, gpointer) {
  GstURIHandlerInterface* i = static_cast<GstURIHandlerInterface*>(iface);
  i->get_type = uriType;
  i->get_protocols = uriProtocols;
  i->get_uri = uriGet;
  i->set_uri = uriSet;
}

static void gst_festival_src_class_init(GstFestivalSrcClass* klass) {
  GST_DEBUG_CATEGORY_INIT(festivalsrc_debug, "festivalsrc", 0, "Festival text-to-speech source");
  GObjectClass* gobject_class = G_OBJECT_CLASS(klass);
  GstElementClass* element_class = GST_ELEMENT_CLASS(klass);
  GstBaseSrcClass* base_class = GST_BASE_SRC_CLASS(klass);

  gobject_class->set_property = festivalSetProperty;
  gobject_class->get_property = festivalGetProperty;
  gobject_class->finalize = festivalFinalize;

  g_object_class_install_property(
      gobject_class, PROP_TEXT,
      g_param_spec_string(
          "text", "Text",
          "UTF-8 text to speak. Festival cuts it into utterances (sentences) and each is sent as "
          "soon as it is synthesised. Quotes, parentheses and backslashes are plain text; invalid "
          "UTF-8 bytes and control characters are spoken as spaces (with a warning for invalid "
          "UTF-8).",
          "", static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS)));
  g_object_class_install_property(
      gobject_class, PROP_VOICE,
      g_param_spec_string(
          "voice", "Voice",
          "Festival voice (one of the 'voices' property), or auto (the default): the best "
          "installed US English voice, chosen when the stream starts: cmu_us_slt_arctic_hts "
          "(32 kHz), else kal_diphone (16 kHz). An unknown voice makes the READY->PAUSED change "
          "fail with the list of installed voices.",
          kAutoVoice, static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS)));
  g_object_class_install_property(
      gobject_class, PROP_VOICES,
      g_param_spec_string(
          "voices", "Voices",
          "The installed Festival voices, comma-separated (read-only; read from Festival's voice "
          "directories, without starting it)",
          "", static_cast<GParamFlags>(G_PARAM_READABLE | G_PARAM_STATIC_STRINGS)));
  g_object_class_install_property(
      gobject_class, PROP_RATE,
      g_param_spec_double(
          "rate", "Speaking rate",
          "Speaking-rate factor: 2 speaks twice as fast, 0.5 half as fast (1 is the voice's own "
          "pace)",
          miketalk::kMinSpeakingRate, miketalk::kMaxSpeakingRate, kDefaultRate,
          static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS)));
  g_object_class_install_property(
      gobject_class, PROP_IS_LIVE,
      g_param_spec_boolean(
          "is-live", "Is live",
          "Act as a live source (docs/live.md): no preroll, not seekable, timestamps on the "
          "pipeline's running time, silence (with a one-pau timeline) whenever there is nothing "
          "to say. Text comes while playing through the speak action, the text property and the "
          "speak-at action (timed text: the running time to start speaking it).",
          kDefaultIsLive, static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS)));
  g_object_class_install_property(
      gobject_class, PROP_LATENCY,
      g_param_spec_uint(
          "latency", "Latency (ms)",
          "Live mode: the synthesis budget. Each silence buffer is decided and sent when the clock "
          "passes its PTS plus this, so text queued at running time T starts at T when Festival "
          "makes it in time; speech, once made, is sent at once, ahead of the clock (the LATENCY "
          "query answers this plus 20 ms)",
          0, 10000, kDefaultLatencyMs, static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS)));
  g_object_class_install_property(
      gobject_class, PROP_SILENCE_TIMELINE,
      g_param_spec_boolean(
          "silence-timeline", "Silence timeline",
          "Live mode: announce every silence buffer with its own miketalk/utterance event (one "
          "pau phone, no words; vismorph shows them as one '#' run at its framerate). Off: "
          "silence goes out with no timeline (docs/live.md)",
          TRUE, static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS)));
  g_object_class_install_property(
      gobject_class, PROP_QUEUED,
      g_param_spec_uint("queued", "Queued texts",
                        "Live mode: texts queued (speak, speak-at, text) and not finished yet, the one being "
                        "spoken included: poll it for back-pressure",
                        0, G_MAXUINT, 0,
                        static_cast<GParamFlags>(G_PARAM_READABLE | G_PARAM_STATIC_STRINGS)));

  // guint64 speak(text): queues text (live mode) and returns its id (from
  // 1; 0 when there is nothing to say).
  g_signals[SIGNAL_SPEAK] = g_signal_new_class_handler(
      "speak", G_TYPE_FROM_CLASS(klass), static_cast<GSignalFlags>(G_SIGNAL_RUN_LAST | G_SIGNAL_ACTION),
      G_CALLBACK(speakAction), nullptr, nullptr, nullptr, G_TYPE_UINT64, 1, G_TYPE_STRING);
  // guint cancel(): drops the queued texts (returns how many had not
  // started); the sentence being spoken ends as it would.
  g_signals[SIGNAL_CANCEL] = g_signal_new_class_handler(
      "cancel", G_TYPE_FROM_CLASS(klass), static_cast<GSignalFlags>(G_SIGNAL_RUN_LAST | G_SIGNAL_ACTION),
      G_CALLBACK(cancelAction), nullptr, nullptr, nullptr, G_TYPE_UINT, 0);
  // guint64 speak-at(text, running_time): timed text, spoken from that
  // running time (queued in order behind what is already queued).
  g_signals[SIGNAL_SPEAK_AT] = g_signal_new_class_handler(
      "speak-at", G_TYPE_FROM_CLASS(klass), static_cast<GSignalFlags>(G_SIGNAL_RUN_LAST | G_SIGNAL_ACTION),
      G_CALLBACK(speakAtAction), nullptr, nullptr, nullptr, G_TYPE_UINT64, 2, G_TYPE_STRING, G_TYPE_UINT64);

  gst_element_class_add_static_pad_template(element_class, &src_template);
  gst_element_class_add_static_pad_template(element_class, &text_template);
  element_class->request_new_pad = festivalRequestNewPad;
  element_class->change_state = festivalChangeState;
  element_class->release_pad = festivalReleasePad;
  gst_element_class_set_static_metadata(
      element_class, "Festival text-to-speech source", "Source/Audio",
      "Speaks text with the embedded Festival speech synthesiser: S16LE mono audio at the voice's rate, and "
      "before "
      "each utterance a sticky miketalk/utterance event (also posted as an element message) with its phones "
      "and "
      "words, sample-exact (docs/timeline-event.md). Example: gst-launch-1.0 festivalsrc text=\"Hello "
      "world\" ! "
      "audioconvert ! wavenc ! filesink location=hello.wav; or by URI: gst-play-1.0 "
      "\"festival:Hello%20world\". "
      "Live mode (is-live=true) has an optional request sink pad 'text' for timed text (text/x-raw, utf8 or "
      "pango-markup, the markup stripped): each buffer is spoken from its PTS in running time, at once when "
      "it "
      "has no PTS or its time is past (with a warning), and EOS on it leaves the audio running "
      "(docs/live.md)",
      "gst-miketalk developers");

  base_class->start = festivalStart;
  base_class->stop = festivalStop;
  base_class->unlock = festivalUnlock;
  base_class->unlock_stop = festivalUnlockStop;
  base_class->is_seekable = festivalIsSeekable;
  base_class->do_seek = festivalDoSeek;
  base_class->event = festivalEvent;
  base_class->negotiate = festivalNegotiate;
  base_class->query = festivalQuery;
  base_class->create = festivalCreate;
}

static void gst_festival_src_init(GstFestivalSrc* self) {
  self->parts = new FestivalSrcParts();
  self->settings = &self->parts->settings;
  self->settings->voice = kAutoVoice;
  self->streaming = &self->parts->streaming;
  self->job_mutex = &self->parts->job_mutex;
  self->job = &self->parts->job;
  self->flushing = false;
  self->clock_id = nullptr;
  self->live_queue = &self->parts->live_queue;
  self->live = &self->parts->live;
  self->in_flight = &self->parts->in_flight;
  self->cancel_requested = &self->parts->cancel_requested;
  self->text_pad = nullptr;
  self->text_segment = &self->parts->text_segment;
  gst_segment_init(self->text_segment, GST_FORMAT_TIME);
  self->text_is_markup = false;
  gst_base_src_set_format(GST_BASE_SRC(self), GST_FORMAT_TIME);
  gst_pad_add_probe(GST_BASE_SRC_PAD(self), GST_PAD_PROBE_TYPE_BUFFER, beforeBuffer, self, nullptr);
}
