// SPDX-License-Identifier: LGPL-2.1-or-later
// festivalsrc: GstBaseSrc glue over miketalk::FestivalEngine. No synthesis,
// scheduling or timeline arithmetic lives here (lib/tts does them: the
// engine, the live schedule, the utterance log); this file turns utterances
// into sample-exact buffers, events, messages, seeks and queries.
//
// State (DESIGN.md, "Threads and state"): Settings (the properties, under
// the object lock), Shared (what other threads read or interrupt, under
// FestivalSrcImpl::shared_lock), and the per-stream State (the src pad's
// stream lock), reset by assigning a fresh value in resetState() only. Every
// entry point from GStreamer and GLib runs its body through callGuarded
// (gst/callback-guard.h): no C++ exception crosses into C.
#include "festivalsrc.h"

#include <gst/audio/audio.h>

#include <algorithm>
#include <exception>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "callback-guard.h"
#include "common/error.h"
#include "locks.h"
#include "text-pad.h"
#include "timeline-event.h"
#include "timeline/integer_time.h"
#include "tts/festival_engine.h"
#include "tts/festival_uri.h"
#include "tts/live_queue.h"
#include "tts/live_schedule.h"
#include "tts/utterance_log.h"
#include "tts/voice_directory.h"

GST_DEBUG_CATEGORY_STATIC(festivalsrc_debug);
#define GST_CAT_DEFAULT festivalsrc_debug

namespace {

using miketalk::MutexGuard;
using miketalk::ObjectLockGuard;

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
  std::string voice = kAutoVoice;
  double rate = kDefaultRate;
  bool is_live = kDefaultIsLive;
  guint latency_ms = kDefaultLatencyMs;
  bool silence_timeline = true;
};

// Owners of what create() makes for the buffer probe, so that dropping the
// State frees them.
struct EventUnref {
  void operator()(GstEvent* e) const { gst_event_unref(e); }
};
struct StructureFree {
  void operator()(GstStructure* s) const { gst_structure_free(s); }
};
using EventPtr = std::unique_ptr<GstEvent, EventUnref>;
using StructurePtr = std::unique_ptr<GstStructure, StructureFree>;

// Shared with the threads that do not hold the stream lock: unlock() and
// unlock_stop() (they interrupt the job and the clock wait), queries and
// is_seekable. FestivalSrcImpl::shared_lock guards every field.
struct Shared {
  std::shared_ptr<miketalk::SynthesisJob> job;  // the non-live stream's
  bool flushing = false;                        // between unlock() and unlock_stop()
  GstClockID clock_id = nullptr;                // live create()'s clock wait, unscheduled by unlock()
  bool stream_is_live = false;                  // the running stream's mode (is_seekable, LATENCY)
  bool duration_known = false;
  GstClockTime duration = GST_CLOCK_TIME_NONE;
};

// Per-stream state: the src pad's stream lock (create(), do_seek() and the
// buffer probe all run under it). start() and stop() (no streaming thread
// then) replace it whole, in resetState().
struct State {
  Settings settings;             // the copy start() took, the voice resolved
  int sample_rate = 0;           // non-live: 0 until the first utterance says it
  miketalk::UtteranceLog known;  // non-live: every utterance seen so far, in stream order

  // Non-live.
  bool restart_pending = true;  // do_seek() asked to (re)start at restart_ns
  GstClockTime restart_ns = 0;
  int64_t drop_before = 0;        // stream sample offset of the seek point: earlier samples are not output
  bool drop_before_known = true;  // false while a seek point waits for the sample rate
  int64_t next_start = 0;         // stream offset the job's next utterance starts at
  int64_t job_base = 0;           // stream offset of the job's first utterance
  std::optional<miketalk::SynthesizedUtterance> current;
  int64_t current_start = 0;  // stream offset of current's first sample
  int64_t current_pos = 0;    // next sample of current to output
  bool event_due = false;     // current's event goes out before its next buffer

  // Live mode: the schedule (it holds the texts in hand).
  std::unique_ptr<miketalk::LiveSchedule> live;

  // Set by create(), taken by the buffer probe just before the buffer they
  // belong to (after the segment GstBaseSrc pushes): the event, its message
  // and the live speak-start / speak-end messages.
  EventPtr pending_event;
  StructurePtr pending_message;
  std::vector<StructurePtr> pending_live_messages;
};

// The element's C++ part, made in instance_init and deleted in finalize.
// Members are destroyed in reverse order: the State's live schedule tells
// the queue about the texts it drops, so the queue comes before it.
struct FestivalSrcImpl {
  FestivalSrcImpl() {
    g_mutex_init(&shared_lock);
    g_mutex_init(&ready_lock);
    g_cond_init(&ready_cond);
  }
  ~FestivalSrcImpl() {
    g_cond_clear(&ready_cond);
    g_mutex_clear(&ready_lock);
    g_mutex_clear(&shared_lock);
  }
  FestivalSrcImpl(const FestivalSrcImpl&) = delete;
  FestivalSrcImpl& operator=(const FestivalSrcImpl&) = delete;

  Settings settings;  // object lock
  GMutex shared_lock;
  Shared shared;                   // shared_lock
  miketalk::LiveQueue live_queue;  // thread-safe itself (speak, speak-at, text, cancel, queued)
  State state;                     // the src pad's stream lock
  // The optional request sink pad `text` (timed text, gst/text-pad.h); made
  // in instance_init.
  std::unique_ptr<miketalk::TimedTextPad> text;
  // The miketalk/festival-ready announcements (each NULL->READY starts one
  // in GStreamer's thread pool), under ready_lock. An announcement first
  // asks Festival, then posts. State changes (start(), READY->NULL) wait
  // only while one asks: the post runs the application's bus sync handlers,
  // which may change the state themselves and so wait for the state lock a
  // waiting state change holds (a deadlock). The stream's first buffer
  // waits for the post (festival-ready stays the element's first message),
  // or for unlock(): GstBaseSrc unlocks before it takes the stream lock.
  GMutex ready_lock;
  GCond ready_cond;
  int ready_asking = 0;         // announcements still asking Festival
  int ready_pending = 0;        // announcements not done (asking or posting)
  bool ready_unlocked = false;  // between unlock() and unlock_stop()
};

}  // namespace

struct _GstFestivalSrc {
  GstBaseSrc parent;
  FestivalSrcImpl* impl;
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
  return static_cast<GstClockTime>(miketalk::samplesToNs(samples, rate));
}

GstCaps* capsForRate(int rate) {
  return gst_caps_new_simple("audio/x-raw", "format", G_TYPE_STRING, GST_AUDIO_NE(S16), "layout",
                             G_TYPE_STRING, "interleaved", "rate", G_TYPE_INT, rate, "channels", G_TYPE_INT,
                             1, nullptr);
}

// The one place the per-stream state is reset (start() and stop(), no
// streaming thread running): by a fresh value. What other threads read of
// the stream goes with it.
void resetState(GstFestivalSrc* self, State fresh) {
  FestivalSrcImpl* p = self->impl;
  {
    MutexGuard lock(&p->shared_lock);
    p->shared.stream_is_live = fresh.settings.is_live;
    p->shared.duration_known = false;
    p->shared.duration = GST_CLOCK_TIME_NONE;
  }
  p->state = std::move(fresh);
}

void setJob(GstFestivalSrc* self, std::shared_ptr<miketalk::SynthesisJob> job) {
  std::shared_ptr<miketalk::SynthesisJob> old;
  {
    MutexGuard lock(&self->impl->shared_lock);
    old = std::move(self->impl->shared.job);
    self->impl->shared.job = job;
    if (job && self->impl->shared.flushing) job->interrupt();
  }
  // Nobody wants the old job's text any more: the engine drops it at once.
  if (old) old->cancel();
}

std::shared_ptr<miketalk::SynthesisJob> currentJob(GstFestivalSrc* self) {
  MutexGuard lock(&self->impl->shared_lock);
  return self->impl->shared.job;
}

void clearPending(State& st) {
  st.pending_event.reset();
  st.pending_message.reset();
  st.pending_live_messages.clear();
}

void postElementMessage(GstFestivalSrc* self, StructurePtr s) {
  gst_element_post_message(GST_ELEMENT(self), gst_message_new_element(GST_OBJECT(self), s.release()));
}

// Sends the utterance event (and posts its message) right before the buffer
// create() made for the utterance's first output sample. GstBaseSrc pushes
// the segment between create() and this point, so the order downstream is
// stream-start, caps, segment, miketalk/utterance, buffer.
GstPadProbeReturn beforeBufferImpl(GstPad* pad, GstFestivalSrc* self) {
  State& st = self->impl->state;
  // speak-end of the text before, then speak-start, then the utterance.
  std::vector<StructurePtr> live_messages = std::move(st.pending_live_messages);
  st.pending_live_messages.clear();
  for (StructurePtr& m : live_messages) postElementMessage(self, std::move(m));
  if (!st.pending_event) return GST_PAD_PROBE_OK;
  EventPtr event = std::move(st.pending_event);
  StructurePtr message = std::move(st.pending_message);
  gst_pad_push_event(pad, event.release());
  if (message) postElementMessage(self, std::move(message));
  return GST_PAD_PROBE_OK;
}

GstPadProbeReturn beforeBuffer(GstPad* pad, GstPadProbeInfo*, gpointer user_data) {
  GstFestivalSrc* self = GST_FESTIVAL_SRC(user_data);
  return miketalk::callGuarded(GST_ELEMENT(self), "festivalsrc's buffer probe", GST_PAD_PROBE_OK,
                               [&] { return beforeBufferImpl(pad, self); });
}

// Stream offset of the seek point once the sample rate is known: the first
// sample whose time is not before it.
int64_t seekSample(GstClockTime ns, int rate) {
  return miketalk::scaleCeil(static_cast<int64_t>(ns), rate, miketalk::kNsPerSecond);
}

// Starts a job at the utterance holding st.drop_before (or after the last
// known one when the seek point lies beyond what is known).
void restart(GstFestivalSrc* self) {
  State& st = self->impl->state;
  st.restart_pending = false;
  st.current.reset();
  st.event_due = false;
  clearPending(st);
  st.drop_before_known = st.sample_rate > 0 || st.restart_ns == 0;
  st.drop_before = st.sample_rate > 0 ? seekSample(st.restart_ns, st.sample_rate) : 0;

  const miketalk::RestartPoint point =
      st.known.restartAt(st.drop_before_known ? std::optional<int64_t>(st.drop_before) : std::nullopt);
  const uint64_t skip = point.skip;
  const int64_t start = point.start;
  st.next_start = start;
  st.job_base = start;

  miketalk::SynthesisRequest request;
  request.text = st.settings.text;
  request.voice = st.settings.voice;
  request.rate = st.settings.rate;
  request.skip_utterances = skip;
  GST_DEBUG_OBJECT(self,
                   "starting at %" GST_TIME_FORMAT ": utterance %" G_GUINT64_FORMAT
                   " (stream sample %" G_GINT64_FORMAT ")",
                   GST_TIME_ARGS(st.restart_ns), skip, start);
  setJob(self, miketalk::FestivalEngine::instance().submit(request));
}

void postWarnings(GstFestivalSrc* self, miketalk::SynthesisJob& job) {
  for (const std::string& w : job.takeWarnings())
    GST_ELEMENT_WARNING(self, STREAM, FORMAT, ("%s", w.c_str()),
                        ("text property of %s", GST_OBJECT_NAME(self)));
}

void updateDuration(GstFestivalSrc* self, miketalk::SynthesisJob& job) {
  State& st = self->impl->state;
  {
    MutexGuard lock(&self->impl->shared_lock);
    if (self->impl->shared.duration_known || st.sample_rate <= 0) return;
  }
  std::optional<int64_t> total = job.totalSamples();
  if (!total) return;
  GstClockTime duration = samplesToTime(st.job_base + *total, st.sample_rate);
  {
    MutexGuard lock(&self->impl->shared_lock);
    self->impl->shared.duration = duration;
    self->impl->shared.duration_known = true;
  }
  GST_DEBUG_OBJECT(self, "duration %" GST_TIME_FORMAT, GST_TIME_ARGS(duration));
  gst_element_post_message(GST_ELEMENT(self), gst_message_new_duration_changed(GST_OBJECT(self)));
}

// Takes utterances from the job until one has samples to output. Returns
// GST_FLOW_OK with st.current set, or the flow return to give GstBaseSrc.
GstFlowReturn fetchUtterance(GstFestivalSrc* self) {
  State& st = self->impl->state;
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
            ("Festival synthesis for %s, voice %s", GST_OBJECT_NAME(self), st.settings.voice.c_str()));
        return GST_FLOW_ERROR;
      case miketalk::SynthesisJob::Next::kEnd:
        if (job->cancelled()) return GST_FLOW_FLUSHING;
        updateDuration(self, *job);
        return GST_FLOW_EOS;
      case miketalk::SynthesisJob::Next::kUtterance:
        break;
    }
    const int rate = u.timeline.sample_rate;
    if (st.sample_rate == 0) {
      st.sample_rate = rate;
      GstCaps* caps = capsForRate(rate);
      bool ok = gst_base_src_set_caps(GST_BASE_SRC(self), caps);
      gst_caps_unref(caps);
      if (!ok) return GST_FLOW_NOT_NEGOTIATED;
      if (!st.drop_before_known) {
        st.drop_before = seekSample(st.restart_ns, rate);
        st.drop_before_known = true;
      }
    } else if (rate != st.sample_rate) {
      GST_ELEMENT_ERROR(
          self, STREAM, FORMAT,
          ("Festival changed the sample rate within one stream (%d Hz to %d Hz).", st.sample_rate, rate),
          ("voice %s", st.settings.voice.c_str()));
      return GST_FLOW_ERROR;
    }
    const int64_t start = st.next_start;
    const int64_t samples = static_cast<int64_t>(u.samples.size());
    st.next_start += samples;
    st.known.record(u.timeline.id, start, samples);
    updateDuration(self, *job);
    if (start + samples <= st.drop_before) continue;  // wholly before the seek point

    st.current_start = start;
    st.current_pos = std::max<int64_t>(0, st.drop_before - start);
    st.current = std::move(u);
    st.event_due = true;
    return GST_FLOW_OK;
  }
}

// ---------------------------------------------------------------- live mode
//
// The live model (docs/live.md) is lib/tts/live_schedule's: this part reads
// the pipeline clock for it, waits on it, and turns its buffers, timelines,
// notices and warnings into GStreamer's.

// The one setting a running stream follows (docs/live.md): read from the
// Settings each time, never copied into the streaming state.
GstClockTime liveLatencyNs(GstFestivalSrc* self) {
  ObjectLockGuard lock(self);
  return static_cast<GstClockTime>(self->impl->settings.latency_ms) * GST_MSECOND;
}

StructurePtr speakMessage(const miketalk::LiveNotice& notice) {
  const bool end = notice.kind == miketalk::LiveNotice::Kind::kSpeakEnd;
  StructurePtr s(gst_structure_new(end ? "miketalk/speak-end" : "miketalk/speak-start", "id", G_TYPE_UINT64,
                                   static_cast<guint64>(notice.id), "running-time", G_TYPE_UINT64,
                                   static_cast<guint64>(notice.running_time_ns), nullptr));
  if (end) gst_structure_set(s.get(), "cancelled", G_TYPE_BOOLEAN, notice.cancelled, nullptr);
  return s;
}

void postLiveWarnings(GstFestivalSrc* self, const std::vector<miketalk::LiveWarning>& warnings) {
  for (const miketalk::LiveWarning& w : warnings) {
    switch (w.kind) {
      case miketalk::LiveWarning::Kind::kNotSpoken:
        GST_ELEMENT_WARNING(self, LIBRARY, FAILED, ("%s", w.message.c_str()),
                            ("text %" G_GUINT64_FORMAT " was not spoken", w.id));
        break;
      case miketalk::LiveWarning::Kind::kSynthesis:
        GST_ELEMENT_WARNING(self, STREAM, FORMAT, ("%s", w.message.c_str()),
                            ("text %" G_GUINT64_FORMAT " of %s", w.id, GST_OBJECT_NAME(self)));
        break;
      case miketalk::LiveWarning::Kind::kLate:
        GST_ELEMENT_WARNING(
            self, STREAM, FORMAT,
            ("Timed text %" G_GUINT64_FORMAT " was due at %" GST_TIME_FORMAT
             " but starts at %" GST_TIME_FORMAT
             ": it came after its time, or Festival needed longer than the latency budget. It is "
             "spoken at once; send timed text earlier or raise `latency`.",
             w.id, GST_TIME_ARGS(static_cast<GstClockTime>(w.due_ns)),
             GST_TIME_ARGS(static_cast<GstClockTime>(w.start_ns))),
            ("timed text (speak-at or the text pad) of %s", GST_OBJECT_NAME(self)));
        break;
    }
  }
}

// Waits until the running time `rt` on the pipeline clock; FLUSHING when
// unlock() cut the wait short. No clock (a bare harness): no wait.
GstFlowReturn waitUntil(GstFestivalSrc* self, GstClockTime rt) {
  GstClock* clock = gst_element_get_clock(GST_ELEMENT(self));
  if (clock == nullptr) return GST_FLOW_OK;
  GstClockID id = gst_clock_new_single_shot_id(clock, gst_element_get_base_time(GST_ELEMENT(self)) + rt);
  gst_object_unref(clock);
  {
    MutexGuard lock(&self->impl->shared_lock);
    if (self->impl->shared.flushing) {
      lock.unlock();
      gst_clock_id_unref(id);
      return GST_FLOW_FLUSHING;
    }
    self->impl->shared.clock_id = id;
  }
  GstClockReturn r = gst_clock_id_wait(id, nullptr);
  {
    MutexGuard lock(&self->impl->shared_lock);
    self->impl->shared.clock_id = nullptr;
  }
  gst_clock_id_unref(id);
  return r == GST_CLOCK_UNSCHEDULED ? GST_FLOW_FLUSHING : GST_FLOW_OK;
}

GstBuffer* liveBufferNew(const miketalk::LiveBuffer& b) {
  const gsize bytes = static_cast<gsize>(b.samples) * sizeof(int16_t);
  GstBuffer* buffer = gst_buffer_new_allocate(nullptr, bytes, nullptr);
  if (b.data)
    gst_buffer_fill(buffer, 0, b.data, bytes);
  else
    gst_buffer_memset(buffer, 0, 0, bytes);
  GST_BUFFER_PTS(buffer) = static_cast<GstClockTime>(b.pts_ns);
  GST_BUFFER_DURATION(buffer) = static_cast<GstClockTime>(b.duration_ns);
  GST_BUFFER_OFFSET(buffer) = static_cast<guint64>(b.offset);
  GST_BUFFER_OFFSET_END(buffer) = static_cast<guint64>(b.offset + b.samples);
  return buffer;
}

// The running time now on the pipeline clock; 0 without one.
GstClockTime runningTimeNow(GstFestivalSrc* self) {
  GstClock* clock = gst_element_get_clock(GST_ELEMENT(self));
  if (clock == nullptr) return 0;
  GstClockTime now = gst_clock_get_time(clock);
  GstClockTime base = gst_element_get_base_time(GST_ELEMENT(self));
  gst_object_unref(clock);
  return now > base ? now - base : 0;
}

GstFlowReturn liveCreate(GstFestivalSrc* self, GstBuffer** out) {
  State& st = self->impl->state;
  miketalk::LiveSchedule& schedule = *st.live;
  if (!schedule.hasOrigin()) {
    // Stream sample 0 is the running time of the first create() in PLAYING.
    schedule.setOrigin(static_cast<int64_t>(runningTimeNow(self)));
    GST_DEBUG_OBJECT(self, "live stream starts at running time %" GST_TIME_FORMAT,
                     GST_TIME_ARGS(static_cast<GstClockTime>(schedule.origin())));
  }
  const GstClockTime latency = liveLatencyNs(self);
  // Silence is decided as late as allowed (more time for Festival). Speech
  // already made goes out at once, ahead of the clock: downstream (vismorph
  // above all) then has the whole utterance when its first sample is due.
  if (!schedule.speaking()) {
    GstFlowReturn ret = waitUntil(self, static_cast<GstClockTime>(schedule.nextPts()) + latency);
    if (ret != GST_FLOW_OK) return ret;
  }
  miketalk::LiveStep step = schedule.next(static_cast<int64_t>(latency));
  postLiveWarnings(self, step.warnings);
  for (const miketalk::LiveNotice& n : step.notices) st.pending_live_messages.push_back(speakMessage(n));
  if (!step.error.empty()) {
    GST_ELEMENT_ERROR(self, STREAM, FORMAT, ("%s", step.error.c_str()),
                      ("voice %s", st.settings.voice.c_str()));
    return GST_FLOW_ERROR;
  }
  const miketalk::LiveBuffer& b = *step.buffer;
  if (b.timeline && b.data) {
    // Speech: the event, and the message with the text it is of.
    const GstClockTime start = static_cast<GstClockTime>(b.pts_ns);
    st.pending_event.reset(miketalk::utteranceEventNew(*b.timeline, start));
    st.pending_message.reset(miketalk::utteranceStructureNew(*b.timeline, start));
    gst_structure_set(st.pending_message.get(), "speak-id", G_TYPE_UINT64, static_cast<guint64>(b.speak_id),
                      nullptr);
  } else if (b.timeline && st.settings.silence_timeline) {
    // Silence timelines are events only.
    st.pending_event.reset(miketalk::utteranceEventNew(*b.timeline, static_cast<GstClockTime>(b.pts_ns)));
  }
  *out = liveBufferNew(b);
  return GST_FLOW_OK;
}

// ---------------------------------------------------------------- GstBaseSrc

// No C++ exception crosses into GStreamer: what the library throws as
// miketalk::Error becomes an element error with its at-fault part (anything
// else is callGuarded's).
void postLibraryError(GstFestivalSrc* self, const miketalk::Error& e) {
  GST_ELEMENT_ERROR(self, RESOURCE, SETTINGS, ("%s", e.what()),
                    ("at fault: %s (element %s)", e.where().c_str(), GST_OBJECT_NAME(self)));
}

// Posts miketalk/festival-ready (docs/festivalsrc.md, "Messages") once
// Festival's helper is up, or the element error that says why it could not
// start: what an application (or a test) waits on instead of watching the
// process. Runs in GStreamer's thread pool (gst_element_call_async, which
// holds a reference to the element), so that NULL->READY does not wait for
// Festival's initialisation. Asks first, then posts (FestivalSrcImpl's
// ready_lock comment says who waits for which).
void announceFestivalReady(GstElement* element, gpointer) {
  GstFestivalSrc* self = GST_FESTIVAL_SRC(element);
  StructurePtr ready;
  std::exception_ptr failed;
  try {
    const std::string voices = joined(miketalk::FestivalEngine::instance().voices());
    ready.reset(
        gst_structure_new("miketalk/festival-ready", "voices", G_TYPE_STRING, voices.c_str(), nullptr));
  } catch (...) {
    failed = std::current_exception();
  }
  {
    MutexGuard lock(&self->impl->ready_lock);
    --self->impl->ready_asking;
    g_cond_broadcast(&self->impl->ready_cond);
  }
  miketalk::callGuardedVoid(element, "festivalsrc's readiness message", [&] {
    if (!failed) return postElementMessage(self, std::move(ready));
    try {
      std::rethrow_exception(failed);
    } catch (const miketalk::Error& e) {
      postLibraryError(self, e);
    }  // anything else: callGuardedVoid's error
  });
  MutexGuard lock(&self->impl->ready_lock);
  --self->impl->ready_pending;
  g_cond_broadcast(&self->impl->ready_cond);
}

// State changes: waits until no announcement is asking Festival (bounded:
// voices() returns once the helper is up or has failed). Never for a post.
void waitFestivalAsked(GstFestivalSrc* self) {
  MutexGuard lock(&self->impl->ready_lock);
  while (self->impl->ready_asking > 0) g_cond_wait(&self->impl->ready_cond, &self->impl->ready_lock);
}

// The streaming thread, before each buffer (the first is the one that can
// wait): waits until every announcement is posted. False when one is not
// and unlock() cuts the wait short.
bool waitFestivalPosted(GstFestivalSrc* self) {
  MutexGuard lock(&self->impl->ready_lock);
  while (self->impl->ready_pending > 0) {
    if (self->impl->ready_unlocked) return false;
    g_cond_wait(&self->impl->ready_cond, &self->impl->ready_lock);
  }
  return true;
}

void setReadyUnlocked(GstFestivalSrc* self, bool unlocked) {
  MutexGuard lock(&self->impl->ready_lock);
  self->impl->ready_unlocked = unlocked;
  g_cond_broadcast(&self->impl->ready_cond);
}

gboolean festivalStartImpl(GstBaseSrc* base) {
  GstFestivalSrc* self = GST_FESTIVAL_SRC(base);
  // Festival has been asked before the stream starts (it waits for what
  // this start waits for anyway: the helper); create() waits for the post.
  waitFestivalAsked(self);
  State fresh;
  {
    ObjectLockGuard lock(self);
    fresh.settings = self->impl->settings;
  }
  try {
    miketalk::FestivalEngine::checkRate(fresh.settings.rate);
    miketalk::FestivalEngine& engine = miketalk::FestivalEngine::instance();
    if (fresh.settings.voice == kAutoVoice) fresh.settings.voice = engine.defaultVoice();
    engine.checkVoice(fresh.settings.voice);
    if (fresh.settings.is_live) {
      // Caps before anything is said: the voice's rate (Festival has to make
      // one word to tell it, once per voice and process).
      miketalk::LiveScheduleConfig config;
      config.sample_rate = engine.voiceSampleRate(fresh.settings.voice);
      config.block_ms = kLiveBlockMs;
      config.lead_in_ms = kLiveLeadInMs;
      config.voice = fresh.settings.voice;
      engine.phoneSetPhones(fresh.settings.voice, &config.phone_set);
      fresh.sample_rate = config.sample_rate;
      fresh.restart_pending = false;
      fresh.live = std::make_unique<miketalk::LiveSchedule>(
          config, &self->impl->live_queue,
          miketalk::engineLiveSubmit(fresh.settings.voice, fresh.settings.rate));
    }
  } catch (const miketalk::Error& e) {
    postLibraryError(self, e);
    return FALSE;
  }
  gst_base_src_set_live(base, fresh.settings.is_live);
  resetState(self, std::move(fresh));
  MutexGuard lock(&self->impl->shared_lock);
  self->impl->shared.flushing = false;
  return TRUE;
}

gboolean festivalStopImpl(GstBaseSrc* base) {
  GstFestivalSrc* self = GST_FESTIVAL_SRC(base);
  setJob(self, nullptr);
  self->impl->live_queue.clear();  // nobody will hear it: a new stream starts empty
  resetState(self, State());       // the live schedule drops the texts in hand
  return TRUE;
}

gboolean festivalUnlockImpl(GstBaseSrc* base) {
  GstFestivalSrc* self = GST_FESTIVAL_SRC(base);
  setReadyUnlocked(self, true);
  MutexGuard lock(&self->impl->shared_lock);
  Shared& sh = self->impl->shared;
  sh.flushing = true;
  if (sh.job) sh.job->interrupt();
  if (sh.clock_id) gst_clock_id_unschedule(sh.clock_id);
  return TRUE;
}

gboolean festivalUnlockStopImpl(GstBaseSrc* base) {
  GstFestivalSrc* self = GST_FESTIVAL_SRC(base);
  setReadyUnlocked(self, false);
  MutexGuard lock(&self->impl->shared_lock);
  Shared& sh = self->impl->shared;
  sh.flushing = false;
  if (sh.job) sh.job->resume();
  return TRUE;
}

gboolean festivalIsSeekableImpl(GstBaseSrc* base) {
  // Called from query handlers on any thread.
  GstFestivalSrc* self = GST_FESTIVAL_SRC(base);
  MutexGuard lock(&self->impl->shared_lock);
  return !self->impl->shared.stream_is_live;
}

// A reverse seek is refused before GstBaseSrc flushes (it flushes before
// do_seek, so do_seek refusing left the stream flushed with no segment).
gboolean festivalEventImpl(GstBaseSrc* base, GstEvent* event) {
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

gboolean festivalDoSeekImpl(GstBaseSrc* base, GstSegment* segment) {
  GstFestivalSrc* self = GST_FESTIVAL_SRC(base);
  if (segment->format != GST_FORMAT_TIME || segment->rate < 0) {
    GST_WARNING_OBJECT(self, "only forward seeks in TIME are supported");
    return FALSE;
  }
  State& st = self->impl->state;
  st.restart_pending = true;
  st.restart_ns = segment->start;
  segment->time = segment->start;
  segment->position = segment->start;
  return TRUE;
}

gboolean festivalNegotiateImpl(GstBaseSrc* base) {
  // The rate is the voice's, known with the first utterance (non-live) or
  // at start (live): create() sets the caps then. Renegotiation keeps them.
  GstFestivalSrc* self = GST_FESTIVAL_SRC(base);
  int rate = self->impl->state.sample_rate;
  if (rate <= 0) return TRUE;
  GstCaps* caps = capsForRate(rate);
  gboolean ok = gst_base_src_set_caps(base, caps);
  gst_caps_unref(caps);
  return ok;
}

gboolean festivalQueryImpl(GstBaseSrc* base, GstQuery* query) {
  GstFestivalSrc* self = GST_FESTIVAL_SRC(base);
  if (GST_QUERY_TYPE(query) == GST_QUERY_LATENCY) {
    bool live;
    {
      MutexGuard lock(&self->impl->shared_lock);
      live = self->impl->shared.stream_is_live;
    }
    if (!live) return GST_BASE_SRC_CLASS(gst_festival_src_parent_class)->query(base, query);
    // A buffer leaves when the clock passes its PTS plus the budget; one
    // block more is the margin for the elements after us.
    GstClockTime min = liveLatencyNs(self) + kLiveBlockMs * GST_MSECOND;
    gst_query_set_latency(query, TRUE, min, GST_CLOCK_TIME_NONE);
    return TRUE;
  }
  if (GST_QUERY_TYPE(query) == GST_QUERY_DURATION) {
    GstFormat format;
    gst_query_parse_duration(query, &format, nullptr);
    if (format != GST_FORMAT_TIME) return FALSE;
    bool known;
    GstClockTime duration;
    {
      MutexGuard lock(&self->impl->shared_lock);
      known = self->impl->shared.duration_known;
      duration = self->impl->shared.duration;
    }
    if (!known) return FALSE;  // not known before the whole text is synthesised
    gst_query_set_duration(query, GST_FORMAT_TIME, static_cast<gint64>(duration));
    return TRUE;
  }
  return GST_BASE_SRC_CLASS(gst_festival_src_parent_class)->query(base, query);
}

GstFlowReturn festivalCreateImpl(GstBaseSrc* base, GstBuffer** out) {
  GstFestivalSrc* self = GST_FESTIVAL_SRC(base);
  State& st = self->impl->state;
  if (!waitFestivalPosted(self)) return GST_FLOW_FLUSHING;
  if (st.live) return liveCreate(self, out);
  if (st.restart_pending) {
    try {
      restart(self);
    } catch (const miketalk::Error& e) {
      postLibraryError(self, e);
      return GST_FLOW_ERROR;
    }
  }
  if (!st.current || st.current_pos >= static_cast<int64_t>(st.current->samples.size())) {
    st.current.reset();
    GstFlowReturn ret = fetchUtterance(self);
    if (ret != GST_FLOW_OK) return ret;
  }

  const int rate = st.sample_rate;
  const int64_t offset = st.current_start + st.current_pos;
  const GstClockTime pts = samplesToTime(offset, rate);
  if (GST_CLOCK_TIME_IS_VALID(base->segment.stop) && pts >= base->segment.stop) return GST_FLOW_EOS;

  const int64_t block = std::max<int64_t>(1, gst_base_src_get_blocksize(base) / sizeof(int16_t));
  const int64_t left = static_cast<int64_t>(st.current->samples.size()) - st.current_pos;
  const int64_t n = std::min(block, left);
  GstBuffer* buffer = gst_buffer_new_allocate(nullptr, static_cast<gsize>(n) * sizeof(int16_t), nullptr);
  gst_buffer_fill(buffer, 0, st.current->samples.data() + st.current_pos,
                  static_cast<gsize>(n) * sizeof(int16_t));
  // Both ends from the sample count: contiguous, no accumulated rounding.
  const miketalk::TimeSpan span = miketalk::sampleSpan(0, offset, n, rate);
  GST_BUFFER_PTS(buffer) = static_cast<GstClockTime>(span.pts);
  GST_BUFFER_DURATION(buffer) = static_cast<GstClockTime>(span.duration);
  GST_BUFFER_OFFSET(buffer) = static_cast<guint64>(offset);
  GST_BUFFER_OFFSET_END(buffer) = static_cast<guint64>(offset + n);
  if (st.event_due) {
    const GstClockTime utterance_start = samplesToTime(st.current_start, rate);
    clearPending(st);
    st.pending_event.reset(miketalk::utteranceEventNew(st.current->timeline, utterance_start));
    st.pending_message.reset(miketalk::utteranceStructureNew(st.current->timeline, utterance_start));
    st.event_due = false;
  }
  st.current_pos += n;
  *out = buffer;
  return GST_FLOW_OK;
}

// Festival starts when the element first leaves NULL (its helper process
// comes up meanwhile), never at plugin load or class_init.
GstStateChangeReturn festivalChangeStateImpl(GstElement* element, GstStateChange transition) {
  GstFestivalSrc* self = GST_FESTIVAL_SRC(element);
  if (transition == GST_STATE_CHANGE_NULL_TO_READY) {
    try {
      miketalk::FestivalEngine::instance();
    } catch (const miketalk::Error& e) {
      GST_ELEMENT_ERROR(element, LIBRARY, FAILED, ("%s", e.what()),
                        ("at fault: %s (element %s)", e.where().c_str(), GST_OBJECT_NAME(element)));
      return GST_STATE_CHANGE_FAILURE;
    }
    {
      MutexGuard lock(&self->impl->ready_lock);
      ++self->impl->ready_asking;
      ++self->impl->ready_pending;
    }
    gst_element_call_async(element, announceFestivalReady, nullptr, nullptr);
  }
  const GstStateChangeReturn ret =
      GST_ELEMENT_CLASS(gst_festival_src_parent_class)->change_state(element, transition);
  // Back at NULL, no announcement still asks Festival; one may still be
  // posting (its sync handlers run there), holding its own reference.
  if (transition == GST_STATE_CHANGE_READY_TO_NULL) waitFestivalAsked(self);
  return ret;
}

// The entry points from GstBaseSrc and GstElement: each runs its body under
// callGuarded.
gboolean festivalStart(GstBaseSrc* base) {
  return miketalk::callGuarded(GST_ELEMENT(base), "festivalsrc start", FALSE,
                               [&] { return festivalStartImpl(base); });
}
gboolean festivalStop(GstBaseSrc* base) {
  return miketalk::callGuarded(GST_ELEMENT(base), "festivalsrc stop", FALSE,
                               [&] { return festivalStopImpl(base); });
}
gboolean festivalUnlock(GstBaseSrc* base) {
  return miketalk::callGuarded(GST_ELEMENT(base), "festivalsrc unlock", FALSE,
                               [&] { return festivalUnlockImpl(base); });
}
gboolean festivalUnlockStop(GstBaseSrc* base) {
  return miketalk::callGuarded(GST_ELEMENT(base), "festivalsrc unlock_stop", FALSE,
                               [&] { return festivalUnlockStopImpl(base); });
}
gboolean festivalIsSeekable(GstBaseSrc* base) {
  return miketalk::callGuarded(GST_ELEMENT(base), "festivalsrc is_seekable", FALSE,
                               [&] { return festivalIsSeekableImpl(base); });
}
gboolean festivalDoSeek(GstBaseSrc* base, GstSegment* segment) {
  return miketalk::callGuarded(GST_ELEMENT(base), "festivalsrc seek", FALSE,
                               [&] { return festivalDoSeekImpl(base, segment); });
}

gboolean festivalEvent(GstBaseSrc* base, GstEvent* event) {
  return miketalk::callGuarded(GST_ELEMENT(base), "festivalsrc event", FALSE,
                               [&] { return festivalEventImpl(base, event); });
}
gboolean festivalNegotiate(GstBaseSrc* base) {
  return miketalk::callGuarded(GST_ELEMENT(base), "festivalsrc negotiation", FALSE,
                               [&] { return festivalNegotiateImpl(base); });
}
gboolean festivalQuery(GstBaseSrc* base, GstQuery* query) {
  return miketalk::callGuarded(GST_ELEMENT(base), "festivalsrc query", FALSE,
                               [&] { return festivalQueryImpl(base, query); });
}
GstFlowReturn festivalCreate(GstBaseSrc* base, guint64, guint, GstBuffer** out) {
  return miketalk::callGuarded(GST_ELEMENT(base), "festivalsrc", GST_FLOW_ERROR,
                               [&] { return festivalCreateImpl(base, out); });
}
GstStateChangeReturn festivalChangeState(GstElement* element, GstStateChange transition) {
  return miketalk::callGuarded(element, "festivalsrc state change", GST_STATE_CHANGE_FAILURE,
                               [&] { return festivalChangeStateImpl(element, transition); });
}

// ---------------------------------------------------------------- GObject

void festivalSetPropertyImpl(GObject* object, guint id, const GValue* value, GParamSpec* pspec) {
  GstFestivalSrc* self = GST_FESTIVAL_SRC(object);
  std::optional<std::string> live_text;
  {
    ObjectLockGuard lock(self);
    Settings& s = self->impl->settings;
    switch (id) {
      case PROP_TEXT: {
        const char* text = g_value_get_string(value);
        s.text = text ? text : "";
        // Live: every text set is queued, like `speak`.
        if (s.is_live) live_text = s.text;
        break;
      }
      case PROP_VOICE: {
        const char* voice = g_value_get_string(value);
        s.voice = voice ? voice : "";
        break;
      }
      case PROP_RATE:
        s.rate = g_value_get_double(value);
        break;
      case PROP_IS_LIVE:
        s.is_live = g_value_get_boolean(value);
        break;
      case PROP_SILENCE_TIMELINE:
        s.silence_timeline = g_value_get_boolean(value);
        break;
      case PROP_LATENCY:
        // A running stream reads it from the settings for its next buffer.
        s.latency_ms = g_value_get_uint(value);
        break;
      default:
        G_OBJECT_WARN_INVALID_PROPERTY_ID(object, id, pspec);
        break;
    }
  }
  if (live_text) self->impl->live_queue.push(std::move(*live_text));
  // GstBaseSrc decides NO_PREROLL before start(): tell it now.
  if (id == PROP_IS_LIVE) gst_base_src_set_live(GST_BASE_SRC(self), g_value_get_boolean(value));
  if (id == PROP_LATENCY)
    gst_element_post_message(GST_ELEMENT(self), gst_message_new_latency(GST_OBJECT(self)));
}

void festivalGetPropertyImpl(GObject* object, guint id, GValue* value, GParamSpec* pspec) {
  GstFestivalSrc* self = GST_FESTIVAL_SRC(object);
  if (id == PROP_VOICES) {
    g_value_set_string(value, installedVoices().c_str());
    return;
  }
  if (id == PROP_QUEUED) {
    g_value_set_uint(value, static_cast<guint>(self->impl->live_queue.pending()));
    return;
  }
  ObjectLockGuard lock(self);
  const Settings& s = self->impl->settings;
  switch (id) {
    case PROP_TEXT:
      g_value_set_string(value, s.text.c_str());
      break;
    case PROP_VOICE:
      g_value_set_string(value, s.voice.c_str());
      break;
    case PROP_RATE:
      g_value_set_double(value, s.rate);
      break;
    case PROP_IS_LIVE:
      g_value_set_boolean(value, s.is_live);
      break;
    case PROP_LATENCY:
      g_value_set_uint(value, s.latency_ms);
      break;
    case PROP_SILENCE_TIMELINE:
      g_value_set_boolean(value, s.silence_timeline);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID(object, id, pspec);
      break;
  }
}

void festivalSetProperty(GObject* object, guint id, const GValue* value, GParamSpec* pspec) {
  miketalk::callGuardedVoid(GST_ELEMENT(object), "setting a festivalsrc property",
                            [&] { festivalSetPropertyImpl(object, id, value, pspec); });
}

void festivalGetProperty(GObject* object, guint id, GValue* value, GParamSpec* pspec) {
  miketalk::callGuardedVoid(GST_ELEMENT(object), "reading a festivalsrc property",
                            [&] { festivalGetPropertyImpl(object, id, value, pspec); });
}

void festivalFinalize(GObject* object) {
  GstFestivalSrc* self = GST_FESTIVAL_SRC(object);
  miketalk::callGuardedVoid(GST_ELEMENT(object), "festivalsrc finalize", [&] {
    setJob(self, nullptr);
    delete self->impl;
  });
  self->impl = nullptr;
  G_OBJECT_CLASS(gst_festival_src_parent_class)->finalize(object);
}

// ---------------------------------------------------------------- live text in

bool isLiveSetting(GstFestivalSrc* self) {
  ObjectLockGuard lock(self);
  return self->impl->settings.is_live;
}

guint64 speakActionImpl(GstFestivalSrc* self, const gchar* text) {
  if (!isLiveSetting(self)) {
    GST_WARNING_OBJECT(self, "speak works in live mode (is-live=true); set the text property instead");
    return 0;
  }
  uint64_t id = self->impl->live_queue.push(text ? text : "");
  if (id == 0) GST_INFO_OBJECT(self, "speak: nothing to say (empty or blank text), not queued");
  return id;
}

guint64 speakAtActionImpl(GstFestivalSrc* self, const gchar* text, guint64 running_time) {
  if (!isLiveSetting(self)) {
    GST_WARNING_OBJECT(self, "speak-at works in live mode (is-live=true)");
    return 0;
  }
  // Timed text (subtitles, a translation): start at this running time; if
  // it is already past, at once, with a warning when it starts. A time past
  // what int64 holds (GST_CLOCK_TIME_NONE among them) is the far future.
  const int64_t at = static_cast<int64_t>(std::min<guint64>(running_time, G_MAXINT64));
  return self->impl->live_queue.push(text ? text : "", at);
}

// The action signals' entry points: nothing thrown gets into GLib.
guint64 speakAction(GstFestivalSrc* self, const gchar* text) {
  return miketalk::callGuarded(GST_ELEMENT(self), "festivalsrc speak", static_cast<guint64>(0),
                               [&] { return speakActionImpl(self, text); });
}

guint64 speakAtAction(GstFestivalSrc* self, const gchar* text, guint64 running_time) {
  return miketalk::callGuarded(GST_ELEMENT(self), "festivalsrc speak-at", static_cast<guint64>(0),
                               [&] { return speakAtActionImpl(self, text, running_time); });
}

// Drops the queued texts (returns how many had not started); the schedule
// ends the ones in hand at its next buffer.
guint cancelAction(GstFestivalSrc* self) {
  return miketalk::callGuarded(GST_ELEMENT(self), "festivalsrc cancel", 0u,
                               [&] { return static_cast<guint>(self->impl->live_queue.cancel()); });
}

// ---------------------------------------------------------------- the text pad

// Live mode only: a text on the pad of a non-live source is dropped, with a
// warning.
bool textPadAccepts(GstFestivalSrc* self) {
  if (isLiveSetting(self)) return true;
  GST_ELEMENT_WARNING(self, STREAM, WRONG_TYPE,
                      ("Timed text on the text pad is spoken in live mode only; set is-live=true. This text "
                       "was not spoken."),
                      ("text pad of %s", GST_OBJECT_NAME(self)));
  return false;
}

// No PTS, or one outside the segment: at once, like `speak`. Otherwise the
// speak-at path: a running time already past is spoken at once with a
// warning when it starts; a future one waits for its time.
void queueTimedText(GstFestivalSrc* self, std::string text, GstClockTime running_time) {
  std::optional<int64_t> at;
  if (GST_CLOCK_TIME_IS_VALID(running_time)) at = static_cast<int64_t>(running_time);
  const size_t bytes = text.size();
  uint64_t id = self->impl->live_queue.push(std::move(text), at);
  GST_DEBUG_OBJECT(self, "timed text %" G_GUINT64_FORMAT " queued (%zu bytes, at %" GST_TIME_FORMAT ")", id,
                   bytes, GST_TIME_ARGS(running_time));
}

std::unique_ptr<miketalk::TimedTextPad> newTextPad(GstFestivalSrc* self) {
  miketalk::TimedTextPadConfig config;
  config.element = "festivalsrc";
  // invalid_utf8_warning stays empty: the live queue repairs the text and
  // warns as it does for the text property and `speak`.
  miketalk::TimedTextHandlers handlers;
  handlers.accepts = [self] { return textPadAccepts(self); };
  handlers.text = [self](std::string text, GstClockTime rt) { queueTimedText(self, std::move(text), rt); };
  // EOS on the text pad is the end of the timed text, not of the audio: a
  // live source keeps sending (silence, and text from speak/speak-at/text).
  return std::make_unique<miketalk::TimedTextPad>(GST_ELEMENT(self), std::move(config), std::move(handlers));
}

GstPad* festivalRequestNewPad(GstElement* element, GstPadTemplate* templ, const gchar* name, const GstCaps*) {
  return miketalk::callGuarded(element, "festivalsrc request pad", static_cast<GstPad*>(nullptr),
                               [&] { return GST_FESTIVAL_SRC(element)->impl->text->request(templ, name); });
}

void festivalReleasePad(GstElement* element, GstPad* pad) {
  miketalk::callGuardedVoid(element, "festivalsrc release pad",
                            [&] { GST_FESTIVAL_SRC(element)->impl->text->release(pad); });
}

// ---------------------------------------------------------------- GstURIHandler

GstURIType uriType(GType) { return GST_URI_SRC; }

const gchar* const* uriProtocols(GType) {
  static const gchar* protocols[] = {"festival", nullptr};
  return protocols;
}

gchar* uriGet(GstURIHandler* handler) {
  GstFestivalSrc* self = GST_FESTIVAL_SRC(handler);
  return miketalk::callGuarded(GST_ELEMENT(self), "festivalsrc get_uri", static_cast<gchar*>(nullptr), [&] {
    Settings s;
    {
      ObjectLockGuard lock(self);
      s = self->impl->settings;
    }
    return g_strdup(miketalk::festivalUri(s.text, s.voice, s.rate).c_str());
  });
}

gboolean uriSetImpl(GstFestivalSrc* self, const gchar* uri, GError** error) {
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
  ObjectLockGuard lock(self);
  Settings& s = self->impl->settings;
  s.text = parsed.text;
  if (parsed.voice) s.voice = *parsed.voice;
  if (parsed.rate) s.rate = *parsed.rate;
  return TRUE;
}

gboolean uriSet(GstURIHandler* handler, const gchar* uri, GError** error) {
  GstFestivalSrc* self = GST_FESTIVAL_SRC(handler);
  return miketalk::callGuarded(GST_ELEMENT(self), "festivalsrc set_uri", FALSE,
                               [&] { return uriSetImpl(self, uri, error); });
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
      "(docs/live.md). Each time it leaves NULL it starts Festival's helper process without waiting for "
      "it, and posts the element message miketalk/festival-ready (field voices: the installed voices, "
      "comma-separated) once the helper is up, or an error saying why Festival could not start",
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
  self->impl = new FestivalSrcImpl();
  self->impl->text = newTextPad(self);
  gst_base_src_set_format(GST_BASE_SRC(self), GST_FORMAT_TIME);
  gst_pad_add_probe(GST_BASE_SRC_PAD(self), GST_PAD_PROBE_TYPE_BUFFER, beforeBuffer, self, nullptr);
}
