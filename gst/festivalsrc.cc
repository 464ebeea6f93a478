// festivalsrc: GstBaseSrc glue over miketalk::FestivalEngine. No synthesis
// or timeline arithmetic lives here (lib/tts does both); this file turns
// utterances into sample-exact buffers, events, messages, seeks and queries.
#include "festivalsrc.h"

#include <gst/audio/audio.h>

#include <algorithm>
#include <cstring>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "common/error.h"
#include "timeline-event.h"
#include "tts/festival_engine.h"
#include "tts/festival_uri.h"
#include "tts/utterance_log.h"

GST_DEBUG_CATEGORY_STATIC(festivalsrc_debug);
#define GST_CAT_DEFAULT festivalsrc_debug

namespace {

constexpr double kDefaultRate = 1.0;
constexpr gboolean kDefaultIsLive = FALSE;
// Used only when Festival cannot say which voices are installed at class
// initialisation (the element then fails at start with Festival's error).
constexpr const char* kFallbackVoice = "kal_diphone";

enum {
  PROP_0,
  PROP_TEXT,
  PROP_VOICE,
  PROP_VOICES,
  PROP_RATE,
  PROP_IS_LIVE,
};

// Properties: written by any thread under the object lock; start() takes a
// copy, so a change applies from the next READY->PAUSED.
struct Settings {
  std::string text;
  std::string voice;
  double rate = kDefaultRate;
  bool is_live = kDefaultIsLive;
};

// Streaming state: reset by start() and stop() (under the object lock, no
// streaming thread running); otherwise touched only with the pad's stream
// lock held (create(), do_seek() and the buffer probe all run under it),
// except where a field says otherwise.
struct Streaming {
  Settings settings;  // the copy start() took; is_live is also read under the object lock (is_seekable)
  int sample_rate = 0;  // 0 until the first utterance says it
  miketalk::UtteranceLog known;  // every utterance seen so far, in stream order

  bool restart_pending = true;  // do_seek() asked to (re)start at restart_ns
  GstClockTime restart_ns = 0;
  int64_t drop_before = 0;  // stream sample offset of the seek point: earlier samples are not output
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

  bool duration_known = false;
  GstClockTime duration = GST_CLOCK_TIME_NONE;  // also read by query(): guarded by the object lock
};

}  // namespace

struct _GstFestivalSrc {
  GstBaseSrc parent;

  Settings* settings;    // object lock
  Streaming* streaming;  // stream lock (see Streaming)
  // The job, shared with unlock()/unlock_stop(), which run on other threads
  // without the stream lock: guarded by job_mutex, as is `flushing`.
  std::mutex* job_mutex;
  std::shared_ptr<miketalk::SynthesisJob>* job;
  bool flushing;
};

static void festivalUriHandlerInit(gpointer iface, gpointer data);

G_DEFINE_TYPE_WITH_CODE(GstFestivalSrc, gst_festival_src, GST_TYPE_BASE_SRC,
                        G_IMPLEMENT_INTERFACE(GST_TYPE_URI_HANDLER, festivalUriHandlerInit))
GST_ELEMENT_REGISTER_DEFINE(festivalsrc, "festivalsrc", GST_RANK_NONE, GST_TYPE_FESTIVAL_SRC)

static GstStaticPadTemplate src_template =
    GST_STATIC_PAD_TEMPLATE("src", GST_PAD_SRC, GST_PAD_ALWAYS,
                            GST_STATIC_CAPS("audio/x-raw, format = (string) " GST_AUDIO_NE(S16) ", "
                                            "layout = (string) interleaved, rate = (int) [ 1, MAX ], "
                                            "channels = (int) 1"));

namespace {

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ",") + n;
  return out;
}

std::string installedVoicesOrEmpty() {
  try {
    return joined(miketalk::FestivalEngine::instance().voices());
  } catch (const miketalk::Error&) {
    return "";
  }
}

GstClockTime samplesToTime(int64_t samples, int rate) {
  return gst_util_uint64_scale_int(static_cast<guint64>(samples), GST_SECOND, rate);
}

GstCaps* capsForRate(int rate) {
  return gst_caps_new_simple("audio/x-raw", "format", G_TYPE_STRING, GST_AUDIO_NE(S16), "layout", G_TYPE_STRING,
                             "interleaved", "rate", G_TYPE_INT, rate, "channels", G_TYPE_INT, 1, nullptr);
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
  if (st->pending_event == nullptr) return GST_PAD_PROBE_OK;
  GstEvent* event = st->pending_event;
  GstStructure* message = st->pending_message;
  st->pending_event = nullptr;
  st->pending_message = nullptr;
  gst_pad_push_event(pad, event);
  if (message) gst_element_post_message(GST_ELEMENT(self), gst_message_new_element(GST_OBJECT(self), message));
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
  GST_DEBUG_OBJECT(self, "starting at %" GST_TIME_FORMAT ": utterance %" G_GUINT64_FORMAT " (stream sample %" G_GINT64_FORMAT ")",
                   GST_TIME_ARGS(st->restart_ns), skip, start);
  setJob(self, miketalk::FestivalEngine::instance().submit(request));
}

void postWarnings(GstFestivalSrc* self, miketalk::SynthesisJob& job) {
  for (const std::string& w : job.takeWarnings())
    GST_ELEMENT_WARNING(self, STREAM, FORMAT, ("%s", w.c_str()), ("text property of %s", GST_OBJECT_NAME(self)));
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
        return GST_FLOW_FLUSHING;
      case miketalk::SynthesisJob::Next::kError:
        GST_ELEMENT_ERROR(self, LIBRARY, FAILED, ("%s", job->error().c_str()),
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
      GST_ELEMENT_ERROR(self, STREAM, FORMAT, ("Festival changed the sample rate within one stream (%d Hz to %d Hz).",
                                               st->sample_rate, rate),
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

// ---------------------------------------------------------------- GstBaseSrc

gboolean festivalStart(GstBaseSrc* base) {
  GstFestivalSrc* self = GST_FESTIVAL_SRC(base);
  Streaming* st = self->streaming;
  clearPending(st);
  GST_OBJECT_LOCK(self);
  *st = Streaming();
  st->settings = *self->settings;
  GST_OBJECT_UNLOCK(self);
  try {
    miketalk::FestivalEngine::checkRate(st->settings.rate);
    miketalk::FestivalEngine::instance().checkVoice(st->settings.voice);
  } catch (const miketalk::Error& e) {
    GST_ELEMENT_ERROR(self, RESOURCE, SETTINGS, ("%s", e.what()),
                      ("at fault: %s (element %s)", e.where().c_str(), GST_OBJECT_NAME(self)));
    return FALSE;
  }
  gst_base_src_set_live(base, st->settings.is_live);
  {
    std::lock_guard<std::mutex> lock(*self->job_mutex);
    self->flushing = false;
  }
  return TRUE;
}

gboolean festivalStop(GstBaseSrc* base) {
  GstFestivalSrc* self = GST_FESTIVAL_SRC(base);
  setJob(self, nullptr);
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

GstFlowReturn festivalCreate(GstBaseSrc* base, guint64, guint, GstBuffer** out) {
  GstFestivalSrc* self = GST_FESTIVAL_SRC(base);
  Streaming* st = self->streaming;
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
  gst_buffer_fill(buffer, 0, st->current->samples.data() + st->current_pos, static_cast<gsize>(n) * sizeof(int16_t));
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
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID(object, id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK(self);
}

void festivalGetProperty(GObject* object, guint id, GValue* value, GParamSpec* pspec) {
  GstFestivalSrc* self = GST_FESTIVAL_SRC(object);
  if (id == PROP_VOICES) {
    g_value_set_string(value, installedVoicesOrEmpty().c_str());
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
  delete self->settings;
  delete self->streaming;
  delete self->job;
  delete self->job_mutex;
  G_OBJECT_CLASS(gst_festival_src_parent_class)->finalize(object);
}

std::string g_default_voice;  // set once in class_init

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

  // Asking Festival starts the process's engine (about 0.3 s, once).
  std::string voices;
  try {
    g_default_voice = miketalk::FestivalEngine::instance().defaultVoice();
    voices = joined(miketalk::FestivalEngine::instance().voices());
  } catch (const miketalk::Error& e) {
    GST_WARNING("Festival: %s", e.what());
    g_default_voice = kFallbackVoice;
  }

  g_object_class_install_property(
      gobject_class, PROP_TEXT,
      g_param_spec_string("text", "Text",
                          "UTF-8 text to speak. Festival cuts it into utterances (sentences) and each is sent as "
                          "soon as it is synthesised. Quotes, parentheses and backslashes are plain text; invalid "
                          "UTF-8 bytes and control characters are spoken as spaces (with a warning for invalid "
                          "UTF-8).",
                          "", static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS)));
  g_object_class_install_property(
      gobject_class, PROP_VOICE,
      g_param_spec_string("voice", "Voice",
                          "Festival voice (one of the 'voices' property). The default is the best installed US "
                          "English voice: cmu_us_slt_arctic_hts (32 kHz), else kal_diphone (16 kHz). An unknown "
                          "voice makes the READY->PAUSED change fail with the list of installed voices.",
                          g_default_voice.c_str(),
                          static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS)));
  g_object_class_install_property(
      gobject_class, PROP_VOICES,
      g_param_spec_string("voices", "Voices", "The installed Festival voices, comma-separated (read-only)",
                          voices.c_str(), static_cast<GParamFlags>(G_PARAM_READABLE | G_PARAM_STATIC_STRINGS)));
  g_object_class_install_property(
      gobject_class, PROP_RATE,
      g_param_spec_double("rate", "Speaking rate",
                          "Speaking-rate factor: 2 speaks twice as fast, 0.5 half as fast (1 is the voice's own "
                          "pace)",
                          miketalk::kMinSpeakingRate, miketalk::kMaxSpeakingRate, kDefaultRate,
                          static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS)));
  g_object_class_install_property(
      gobject_class, PROP_IS_LIVE,
      g_param_spec_boolean("is-live", "Is live",
                           "Act as a live source. For now this only makes the source live (no preroll, not "
                           "seekable); timestamps still start at 0 and follow the text (live text input is later "
                           "work).",
                           kDefaultIsLive, static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS)));

  gst_element_class_add_static_pad_template(element_class, &src_template);
  gst_element_class_set_static_metadata(
      element_class, "Festival text-to-speech source", "Source/Audio",
      "Speaks text with the embedded Festival speech synthesiser: S16LE mono audio at the voice's rate, and before "
      "each utterance a sticky miketalk/utterance event (also posted as an element message) with its phones and "
      "words, sample-exact (docs/timeline-event.md). Example: gst-launch-1.0 festivalsrc text=\"Hello world\" ! "
      "audioconvert ! wavenc ! filesink location=hello.wav; or by URI: gst-play-1.0 \"festival:Hello%20world\"",
      "gst-miketalk developers");

  base_class->start = festivalStart;
  base_class->stop = festivalStop;
  base_class->unlock = festivalUnlock;
  base_class->unlock_stop = festivalUnlockStop;
  base_class->is_seekable = festivalIsSeekable;
  base_class->do_seek = festivalDoSeek;
  base_class->negotiate = festivalNegotiate;
  base_class->query = festivalQuery;
  base_class->create = festivalCreate;
}

static void gst_festival_src_init(GstFestivalSrc* self) {
  self->settings = new Settings();
  self->settings->voice = g_default_voice;
  self->streaming = new Streaming();
  self->job_mutex = new std::mutex();
  self->job = new std::shared_ptr<miketalk::SynthesisJob>();
  self->flushing = false;
  gst_base_src_set_format(GST_BASE_SRC(self), GST_FORMAT_TIME);
  gst_pad_add_probe(GST_BASE_SRC_PAD(self), GST_PAD_PROBE_TYPE_BUFFER, beforeBuffer, self, nullptr);
}
