// SPDX-License-Identifier: LGPL-2.1-or-later
// vismorph: GObject and pad glue. The frame plan (lib/timeline), the morph
// (lib/morph), the audio stretch (lib/audio) and the output clock
// (lib/timeline/output_clock.h) make every decision; this file routes buffers
// and events between them and the pads. docs/vismorph.md is the user's view.
#include "vismorph.h"

#include <gst/audio/audio.h>
#include <gst/base/base.h>
#include <gst/video/video.h>

#include <algorithm>
#include <atomic>
#include <exception>
#include <future>
#include <memory>
#include <string>
#include <vector>

#include "audio/segment_stretcher.h"
#include "callback-guard.h"
#include "common/data_dir.h"
#include "common/error.h"
#include "face/behaviour.h"
#include "face/speech_cues.h"
#include "locks.h"
#include "model/phone_map_binding.h"
#include "morph/blend_renderer.h"
#include "morph/expression_compositor.h"
#include "morph/morpher.h"
#include "timeline-event.h"
#include "timeline/coarticulated_plan.h"
#include "timeline/coarticulation.h"
#include "timeline/frame_plan.h"
#include "timeline/integer_time.h"
#include "timeline/exposure.h"
#include "timeline/frame_grid.h"
#include "timeline/output_clock.h"
#include "timeline/timeline_bounds.h"
#include "timeline/timeline_remainder.h"
#include "vismorph-audio.h"
#include "vismorph-video.h"

GST_DEBUG_CATEGORY(gst_vismorph_debug);
#define GST_CAT_DEFAULT gst_vismorph_debug

namespace {

// Speech at its own pace: no oversampling by default (docs/lip-sync.md,
// "Pace"); the paper's mode is max-displacement=3 schedule=linear shutter=0
// coarticulation=0 with the living face off (docs/vismorph.md).
constexpr double kDefaultMaxDisplacement = 0.0;
constexpr double kDefaultShutter = 0.0;
constexpr miketalk::AlphaSchedule kDefaultSchedule = miketalk::AlphaSchedule::kMonotoneCubic;
// Half the dominance model, half the pairwise plan (docs/lip-sync.md,
// "Coarticulation in vismorph"): at 1 the anticipation makes the decoded
// mouth lead the voice by 3 frames (pipeline-4-grid-mp4); at 0.5 it stays
// within one frame and still takes a sixth off the largest motion per frame.
constexpr double kDefaultCoarticulation = 0.5;
// Live pipelines: time to stretch an utterance's first 100 ms and queue them
// with their frames once its audio is in; measured at 1-3 ms on 2 loaded
// cores (docs/live.md, "vismorph in a live pipeline"), the rest is margin
// for rendering.
constexpr guint kDefaultLatencyMs = 30;
// Output audio buffers: about 64 ms at 16 kHz; any size works downstream.
constexpr int64_t kAudioChunkSamples = 1024;
// The living face (docs/living-face.md): all on, the head at full amplitude
// (at most 2 degrees and 1.5% of the height), seed 0.
constexpr double kDefaultHeadMotion = 1.0;
// Render threads: 0 = two where there are two processor cores or more
// (docs/vismorph.md, "Speed"): the mouth's and the face's.
constexpr guint kDefaultRenderThreads = 0;
constexpr guint kMaxRenderThreads = 2;
// With two render threads, whether each part still splits a frame's rows
// over cv::parallel_for_ (measured in docs/vismorph.md, "Speed"): not for a
// sharp frame (the other core has the face, the conversion and Festival).
constexpr bool kSplitMouthRowsWithTwoThreads = false;
constexpr bool kSplitFaceRowsWithTwoThreads = false;
// A frame with the shutter's sub-frame morphs is several morphs' work on the
// mouth's thread alone: with two render threads its sub-frames are cut in two
// runs rendered side by side (cv::parallel_for_), each by its own renderers
// (LoadedModel::exposure_morpher). The same bytes (the mean of the same
// morphs); measured in docs/vismorph.md, "Speed".
constexpr bool kSplitSubFramesWithTwoThreads = true;

enum {
  PROP_0,
  PROP_MODEL,
  PROP_MAX_DISPLACEMENT,
  PROP_MAX_STRETCH,
  PROP_SCHEDULE,
  PROP_SHUTTER,
  PROP_COARTICULATION,
  PROP_LATENCY,
  PROP_QOS,
  PROP_LOADED_MODEL,
  PROP_MODEL_WIDTH,
  PROP_MODEL_HEIGHT,
  PROP_VISEMES,
  PROP_BLINKS,
  PROP_BROWS,
  PROP_GAZE,
  PROP_HEAD_MOTION,
  PROP_SEED,
  PROP_RENDER_THREADS,
};

GstStaticPadTemplate sink_template = GST_STATIC_PAD_TEMPLATE(
    "sink", GST_PAD_SINK, GST_PAD_ALWAYS,
    GST_STATIC_CAPS("audio/x-raw, format=(string)S16LE, channels=(int)1, rate=(int)[1, MAX], "
                    "layout=(string)interleaved"));

// I420 first: what encoders take; then the other YUV layouts x264enc and
// vp8enc take, then the RGB family for sinks and converters.
GstStaticPadTemplate src_template = GST_STATIC_PAD_TEMPLATE(
    "src", GST_PAD_SRC, GST_PAD_ALWAYS,
    GST_STATIC_CAPS("video/x-raw, format=(string){ I420, YV12, NV12, Y42B, Y444, BGR, RGB, BGRx, RGBx, "
                    "xBGR, xRGB, BGRA, RGBA, ARGB, ABGR }, width=(int)[2, 16384], height=(int)[2, 16384], "
                    "framerate=(fraction)[1/1, 1000/1]"));

GstStaticPadTemplate audio_template = GST_STATIC_PAD_TEMPLATE(
    "audio", GST_PAD_SRC, GST_PAD_ALWAYS,
    GST_STATIC_CAPS("audio/x-raw, format=(string)S16LE, channels=(int)1, rate=(int)[1, MAX], "
                    "layout=(string)interleaved"));

// What one stretch of input is becoming on the output (sink STREAM_LOCK).
struct Utterance {
  miketalk::UtteranceTimeline timeline;
  miketalk::FramePlan plan;
  miketalk::FramePlanSettings plan_settings;  // planned again on the frame grid once out_start is known
  double shutter = 0.0;
  double coarticulation = 0.0;
  // The dominance model over this utterance; null with coarticulation 0.
  std::shared_ptr<const miketalk::Coarticulation> coart;
  std::vector<int16_t> samples;                // input audio received so far
  int64_t in_start = -1;                       // input time of its first sample (segment time)
  // Stream time of the utterance's first sample (the event's stream-start):
  // audio that starts later (a flushing seek into the utterance) is the
  // rest of it, planned on its own (startUtteranceAudio).
  GstClockTime stream_start = GST_CLOCK_TIME_NONE;
  GstClockTime arrived = GST_CLOCK_TIME_NONE;  // clock time its first sample came in
};

struct UntimedRun {
  int64_t in_start = -1;
  int64_t out_start = 0;
  int64_t in_samples = 0;       // taken in so far
  int64_t samples = 0;          // passed through so far
  int64_t to_drop = 0;          // live silence still to drop, to take back what stretching added
  int64_t frames = 0;           // pushed so far
  int64_t next_grid_frame = 0;  // the stream's frame grid: the next frame to queue
};

}  // namespace

// Settings: the properties. GST_OBJECT_LOCK.
struct Settings {
  std::string model;  // empty: the default model
  double max_displacement = kDefaultMaxDisplacement;
  double max_stretch = 0.0;  // 0: no limit (FramePlanSettings::max_stretch)
  miketalk::AlphaSchedule schedule = kDefaultSchedule;
  double shutter = kDefaultShutter;
  double coarticulation = kDefaultCoarticulation;
  guint latency_ms = kDefaultLatencyMs;
  bool qos = true;
  // What the face does besides the mouth (lib/face/behaviour.h).
  bool blinks = true;
  bool brows = true;
  bool gaze = true;
  double head_motion = kDefaultHeadMotion;
  guint seed = 0;
  guint render_threads = kDefaultRenderThreads;
};

// The loaded model: written at NULL->READY and READY->NULL under
// GST_OBJECT_LOCK (no streaming then), read without a lock by the streaming
// thread and the video task, and by the read-only properties under the lock.
struct LoadedModel {
  std::shared_ptr<const miketalk::FaceModel> model;
  std::string dir;
  // The mouth's renderers (caches and workspaces, not thread-safe): the
  // video's mouth render thread only (VisMorphVideoOut::RenderPart::kMouth).
  std::unique_ptr<miketalk::Morpher> morpher;
  std::unique_ptr<miketalk::morph::BlendRenderer> blender;  // coarticulated frames; shares `morpher`
  std::unique_ptr<miketalk::ExposureAverage> exposure_average;
  // The second run of a frame's sub-frame morphs with two render threads
  // (kSplitSubFramesWithTwoThreads; null otherwise): renderers of their own,
  // since a renderer's caches are not thread-safe. Used from the mouth's
  // render thread's cv::parallel_for_ only.
  std::unique_ptr<miketalk::Morpher> exposure_morpher;
  std::unique_ptr<miketalk::morph::BlendRenderer> exposure_blender;
  // Renders the FaceState over the mouth frame: the face's render thread only
  // (kFace). Made on a thread of its own from NULL->READY on (docs/vismorph.md,
  // "Both cores busy all the way", start-up): the face's thread waits for it
  // at its first frame not at rest.
  std::shared_future<std::shared_ptr<miketalk::ExpressionCompositor>> compositor;
  // 1 or 2 (the render-threads property resolved): whether the mouth's
  // renderers split a frame's rows (renderFrame).
  int render_threads = 1;
  // The dominance data for coarticulation; null when there is none for the
  // phone set (dominance_missing says where it was looked for).
  std::shared_ptr<const miketalk::DominanceTable> dominance;
  std::string dominance_missing;
  std::vector<int> map_to_model;  // phone map viseme index -> model viseme index
  int silence_viseme = -1;        // phone map index of '#'
};

// Shared between the streaming thread, the pads' tasks and the application's
// threads (queries, seeks): VisMorphImpl::shared_lock.
struct Shared {
  GstFlowCombiner* combiner = nullptr;
  // The latency vismorph reports is the `latency` setting, or the longest an
  // utterance was held back so far on the clock when that was longer.
  GstClockTime held_back = 0;
  guint32 last_seek_seqnum = GST_SEQNUM_INVALID;  // seeks come from both branches' sinks
  bool last_seek_refused = false;                 // that seek's answer (a reverse seek is refused)
};

// Per-stream state: the sink pad's STREAM_LOCK. Reset by assigning a fresh
// value, in resetState() only.
struct State {
  State() { gst_segment_init(&segment, GST_FORMAT_TIME); }
  int rate = 0;  // kept across a flush (caps are sticky: upstream does not send them again)
  GstSegment segment;
  bool have_segment = false;
  miketalk::OutputClock clock;
  bool in_utterance = false;
  Utterance utterance;
  bool in_untimed = false;
  UntimedRun untimed;
  bool warned_untimed = false;  // once per stream: kept across a flush
  bool warned_no_dominance = false;  // once per stream, likewise
  // The audio now coming was announced as silence by a silence timeline
  // (one silence phone, no words: a live festivalsrc while it has nothing to
  // say): shown as a '#' run without the no-timeline warning.
  bool announced_silence = false;
  // Upstream is live (its LATENCY answer, asked at the first buffer).
  bool live = false;
  bool live_known = false;
  // Plans the face's blinks, brows, gaze and head motion over the output
  // time; made at the stream's first frame (so a flushing seek starts it
  // again, at the seek's position).
  std::unique_ptr<miketalk::face::FaceBehaviour> face;
  int64_t audio_offset = 0;  // output samples pushed on `audio`
  bool audio_discont = true;
  GstFlowReturn sticky_flow = GST_FLOW_OK;
};

struct VisMorphImpl {
  Settings settings;  // GST_OBJECT_LOCK
  LoadedModel loaded;
  GMutex shared_lock;
  Shared shared;  // shared_lock
  State state;    // sink STREAM_LOCK

  // Each pad has a queue (its own lock) and a task; the morpher is used by
  // the video task only.
  std::unique_ptr<miketalk::VisMorphVideoOut> video;
  std::unique_ptr<miketalk::VisMorphAudioOut> audio;

  // Whether the living face's layers failing to build was said on the bus:
  // every frame in flight meets the same failure, the error is posted once
  // (the face's render thread sets it; loadModel clears it).
  std::atomic<bool> layers_error_posted{false};
};

struct _GstVisMorph {
  GstElement parent;
  GstPad* sinkpad;
  GstPad* srcpad;
  GstPad* audiopad;
  VisMorphImpl* impl;
};

G_DEFINE_TYPE(GstVisMorph, gst_vismorph, GST_TYPE_ELEMENT)

GST_ELEMENT_REGISTER_DEFINE(vismorph, "vismorph", GST_RANK_NONE, GST_TYPE_VISMORPH)

namespace {

GType alphaScheduleType() {
  static gsize type_once = 0;
  if (g_once_init_enter(&type_once)) {
    static const GEnumValue values[] = {
        {static_cast<gint>(miketalk::AlphaSchedule::kLinear),
         "Linear in time inside each transition (the paper)", "linear"},
        {static_cast<gint>(miketalk::AlphaSchedule::kMonotoneCubic),
         "Monotone cubic through the mouth's path: continuous speed", "cubic"},
        {0, nullptr, nullptr}};
    g_once_init_leave(&type_once, g_enum_register_static("GstVisMorphSchedule", values));
  }
  return static_cast<GType>(type_once);
}

GstFlowReturn combineFlow(GstVisMorph* self, GstPad* pad, GstFlowReturn ret) {
  miketalk::MutexGuard lock(&self->impl->shared_lock);
  return gst_flow_combiner_update_pad_flow(self->impl->shared.combiner, pad, ret);
}

enum class Reset {
  kFlush,  // a flush: the stream goes on with its caps and its once-only warning
  kStop,   // READY<->PAUSED: a new stream
};

// The one place the per-stream state is reset: State by a fresh value, and
// the per-stream part of Shared (the flow combiner; at a new stream, the
// seek seqnum) under its lock.
void resetState(GstVisMorph* self, Reset how) {
  VisMorphImpl* p = self->impl;
  State fresh;
  if (how == Reset::kFlush) {
    fresh.rate = p->state.rate;
    fresh.warned_untimed = p->state.warned_untimed;
    fresh.warned_no_dominance = p->state.warned_no_dominance;
  }
  p->state = std::move(fresh);
  miketalk::MutexGuard lock(&p->shared_lock);
  gst_flow_combiner_reset(p->shared.combiner);
  if (how == Reset::kStop) {
    // A new stream: no seek of the old one is a duplicate of the next.
    p->shared.last_seek_seqnum = GST_SEQNUM_INVALID;
    p->shared.last_seek_refused = false;
  }
}

// The latency vismorph reports: its setting, or the longest it held an
// utterance back when that was longer (see noteHeldBack).
GstClockTime reportedLatency(GstVisMorph* self) {
  guint latency_ms;
  {
    miketalk::ObjectLockGuard lock(self);
    latency_ms = self->impl->settings.latency_ms;
  }
  miketalk::MutexGuard lock(&self->impl->shared_lock);
  return std::max<GstClockTime>(self->impl->shared.held_back, latency_ms * GST_MSECOND);
}

int64_t sampleTolerance(int rate) { return miketalk::samplesToNs(1, rate) + 1; }

// Queues `count` output samples starting at output sample `first` of a run
// that starts at `run_out_start` on `audio`.
void queueAudio(GstVisMorph* self, const int16_t* data, int64_t count, int64_t run_out_start, int64_t first) {
  VisMorphImpl* p = self->impl;
  for (int64_t done = 0; done < count;) {
    int64_t n = std::min(kAudioChunkSamples, count - done);
    GstBuffer* buffer = gst_buffer_new_memdup(data + done, static_cast<gsize>(n) * sizeof(int16_t));
    const miketalk::TimeSpan span = miketalk::sampleSpan(run_out_start, first + done, n, p->state.rate);
    GST_BUFFER_PTS(buffer) = static_cast<GstClockTime>(span.pts);
    GST_BUFFER_DURATION(buffer) = static_cast<GstClockTime>(span.duration);
    GST_BUFFER_OFFSET(buffer) = static_cast<guint64>(p->state.audio_offset);
    GST_BUFFER_OFFSET_END(buffer) = static_cast<guint64>(p->state.audio_offset + n);
    if (p->state.audio_discont) GST_BUFFER_FLAG_SET(buffer, GST_BUFFER_FLAG_DISCONT);
    p->state.audio_discont = false;
    p->state.audio_offset += n;
    p->audio->queueBuffer(buffer);
    done += n;
  }
}

// A blend of phone map visemes in model indices.
std::vector<miketalk::morph::VisemeWeight> toModel(const std::vector<miketalk::morph::VisemeWeight>& blend,
                                                   const std::vector<int>& to_model) {
  std::vector<miketalk::morph::VisemeWeight> out = blend;
  for (auto& e : out) e.viseme = to_model[static_cast<size_t>(e.viseme)];
  return out;
}

// What the face shows besides the mouth at output time `pts` (the sink
// thread, frames in order of time). Which parts show is read from the
// properties at each call, so they may change while playing.
miketalk::face::FaceState faceAt(GstVisMorph* self, GstClockTime pts) {
  VisMorphImpl* p = self->impl;
  miketalk::face::BehaviourSettings settings;
  {
    miketalk::ObjectLockGuard lock(self);
    settings.blinks = p->settings.blinks;
    settings.brows = p->settings.brows;
    settings.gaze = p->settings.gaze;
    settings.head_motion = p->settings.head_motion;
    settings.seed = p->settings.seed;
  }
  if (!p->state.face) {
    settings.image_height = p->loaded.model->size().height;
    p->state.face = std::make_unique<miketalk::face::FaceBehaviour>(settings, static_cast<int64_t>(pts));
  }
  p->state.face->show(settings);
  return p->state.face->stateAt(static_cast<int64_t>(pts));
}

// Tells the face's planner where an utterance's pauses, end and accents land
// on the output, before its first frame is planned.
void addSpeechCues(GstVisMorph* self, const miketalk::UtteranceTimeline& timeline,
                   const miketalk::FramePlan& plan, int64_t out_start) {
  VisMorphImpl* p = self->impl;
  if (!p->state.face) faceAt(self, static_cast<GstClockTime>(out_start));
  const miketalk::PhoneMap& map = p->loaded.model->phoneMap();
  const int silence = map.silenceViseme();
  p->state.face->addSpeech(miketalk::face::speechCues(
      timeline,
      [&](const std::string& phone) {
        const std::vector<int>* targets = map.targets(phone);
        return targets != nullptr && targets->size() == 1 && (*targets)[0] == silence;
      },
      [&](int64_t in_ns) { return miketalk::face::planOutputNs(plan, out_start, in_ns); }));
}

// The living face's compositor, waited for; null when it could not be made
// (its error posted once, naming the model's folder: the failure is the
// model's, not one frame's).
miketalk::ExpressionCompositor* faceCompositor(GstVisMorph* self) {
  VisMorphImpl* p = self->impl;
  try {
    return p->loaded.compositor.get().get();
  } catch (const std::exception& e) {
    if (!p->layers_error_posted.exchange(true)) {
      GST_ELEMENT_ERROR(
          self, RESOURCE, FAILED,
          ("vismorph could not prepare the living face's layers of the face model in %s: %s",
           p->loaded.dir.c_str(), e.what()),
          ("the expression compositor, made from NULL->READY on, failed; blinks=false brows=false "
           "gaze=false head-motion=0 render without it"));
    }
    return nullptr;
  }
}

// Renders one frame (the video task): the transition from -> to of phone map
// visemes at alpha, through the morpher, or the job's blend (coarticulation)
// through the blend renderer. With a shutter, the mean of the job's sub-frame
// morphs.
// `part`: the mouth (the mouth's render thread) or the face over it (the
// face's render thread).
bool renderFrame(GstVisMorph* self, miketalk::VisMorphVideoOut::RenderPart part, const miketalk::FrameJob& job,
                 double alpha, cv::Mat& out) {
  VisMorphImpl* p = self->impl;
  const std::vector<int>& to_model = p->loaded.map_to_model;
  LoadedModel& r = p->loaded;
  try {
    if (part == miketalk::VisMorphVideoOut::RenderPart::kFace) {
      // The living face over the mouth; at rest nothing is touched, so with
      // it all off the frame is the mouth's, byte for byte.
      if (job.face.atRest()) return true;
      miketalk::ExpressionCompositor* compositor = faceCompositor(self);
      if (compositor == nullptr) return false;
      compositor->compose(out, job.face, out);
      return true;
    }
    // One render thread splits every frame's rows over the cores; with two,
    // the sub-frames of an exposed frame are split instead (below).
    const bool split = r.render_threads == 1 || kSplitMouthRowsWithTwoThreads;
    r.morpher->setParallel(split);
    r.blender->setParallel(split);
    auto rendererOf = [&to_model](
                          miketalk::Morpher* morpher,
                          miketalk::morph::BlendRenderer* blender) -> miketalk::ExposureAverage::RenderFn {
      return [&to_model, morpher, blender](const miketalk::MorphSample& s, cv::Mat& o) {
        if (s.blend.empty())
          morpher->render(to_model[s.from], to_model[s.to], s.to == s.from ? 0.0 : s.alpha, o);
        else
          blender->render(toModel(s.blend, to_model), o);
      };
    };
    if (job.exposure.empty()) {
      if (job.blend.empty())
        r.morpher->render(to_model[job.from], to_model[job.to], alpha, out);
      else
        r.blender->render(toModel(job.blend, to_model), out);
    } else if (r.exposure_morpher) {
      r.exposure_average->render({rendererOf(r.morpher.get(), r.blender.get()),
                                  rendererOf(r.exposure_morpher.get(), r.exposure_blender.get())},
                                 job.exposure, out);
    } else {
      r.exposure_average->render(rendererOf(r.morpher.get(), r.blender.get()), job.exposure, out);
    }
    return true;
  } catch (const std::exception& e) {
    GST_ELEMENT_ERROR(self, STREAM, FAILED, ("vismorph could not render a frame: %s", e.what()),
                      ("transition %d -> %d (phone map visemes), alpha %f, blend of %zu, %zu sub-frame morphs; "
                       "face blink %f brow %f gaze %f head %f deg (%f, %f) px",
                       job.from, job.to, alpha, job.blend.size(), job.exposure.size(), job.face.blink, job.face.brow,
                       job.face.gaze, job.face.head_angle_deg, job.face.head_dx_px, job.face.head_dy_px));
    return false;
  }
}

// Where output time `t` (segment time) lies on the stream's frame grid, whose
// origin is the segment start (docs/lip-sync.md, "One frame grid").
int64_t gridOffset(GstVisMorph* self, int64_t t) {
  const int64_t origin = static_cast<int64_t>(self->impl->state.segment.start);
  return std::max<int64_t>(0, t - origin);
}
GstClockTime gridPts(GstVisMorph* self, int64_t n, int fps_n, int fps_d) {
  return self->impl->state.segment.start + static_cast<GstClockTime>(miketalk::gridFrameNs(n, fps_n, fps_d));
}

void postPlanMessage(GstVisMorph* self, guint64 id, bool timed, int64_t out_start, int64_t out_duration,
                     int64_t in_samples, int64_t out_samples, int64_t frames, int oversampled) {
  VisMorphImpl* p = self->impl;
  GstStructure* s = gst_structure_new(
      miketalk::kVisMorphPlanMessage, "id", G_TYPE_UINT64, id, "timed", G_TYPE_BOOLEAN, timed, "start",
      G_TYPE_UINT64, static_cast<guint64>(out_start), "duration", G_TYPE_UINT64,
      static_cast<guint64>(out_duration), "running-time", G_TYPE_UINT64,
      gst_segment_to_running_time(&p->state.segment, GST_FORMAT_TIME, static_cast<guint64>(out_start)),
      "frames", G_TYPE_INT64, frames, "input-samples", G_TYPE_INT64, in_samples, "output-samples",
      G_TYPE_INT64, out_samples, "oversampled-transitions", G_TYPE_INT, oversampled, "rate", G_TYPE_INT,
      p->state.rate, "framerate", GST_TYPE_FRACTION, p->video->fpsN(), p->video->fpsD(), nullptr);
  gst_element_post_message(GST_ELEMENT(self), gst_message_new_element(GST_OBJECT(self), s));
}

// Audio with no timeline: passed through, shown as the silence viseme.
GstFlowReturn untimedAudio(GstVisMorph* self, const int16_t* data, int64_t count, int64_t in_start) {
  VisMorphImpl* p = self->impl;
  if (!p->state.in_untimed) {
    if (!p->state.warned_untimed && !p->state.announced_silence) {
      p->state.warned_untimed = true;
      GST_ELEMENT_WARNING(
          self, STREAM, FORMAT,
          ("vismorph got audio with no miketalk/utterance timeline; it shows the silence "
           "viseme '#' for that audio (and warns only once). Put festivalsrc, or another "
           "element that sends miketalk/utterance events (docs/timeline-event.md), upstream."),
          ("audio at %" GST_TIME_FORMAT " has no timeline",
           GST_TIME_ARGS(in_start < 0 ? GST_CLOCK_TIME_NONE : in_start)));
    }
    if (!p->video->negotiate(p->loaded.model->size(), true)) return GST_FLOW_NOT_NEGOTIATED;
    p->state.in_untimed = true;
    p->state.untimed = UntimedRun();
    p->state.untimed.in_start = in_start;
    p->state.untimed.out_start = p->state.clock.begin(in_start, sampleTolerance(p->state.rate));
    p->state.untimed.next_grid_frame = miketalk::gridFrameAtOrAfter(
        gridOffset(self, p->state.untimed.out_start), p->video->fpsN(), p->video->fpsD());
    // Live: the time stretching added comes back out of the silence that
    // follows, so the output returns to the clock (docs/live.md, "vismorph in
    // a live pipeline").
    // Only announced silence is dropped; other audio is never lost.
    if (p->state.live && p->state.announced_silence && p->state.clock.lead() > 0)
      p->state.untimed.to_drop = miketalk::nsToSamplesFloor(p->state.clock.lead(), p->state.rate);
  }
  UntimedRun& u = p->state.untimed;
  u.in_samples += count;
  const int64_t drop = std::min(count, u.to_drop);
  u.to_drop -= drop;
  data += drop;
  count -= drop;
  queueAudio(self, data, count, u.out_start, u.samples);
  u.samples += count;
  // Queue the grid frames that the audio so far covers up to the next
  // frame's start; the last waits for the run's end (it may be the next
  // run's).
  int fps_n = p->video->fpsN(), fps_d = p->video->fpsD();
  const int64_t covered = gridOffset(self, u.out_start + miketalk::samplesToNs(u.samples, p->state.rate));
  const int64_t owned = miketalk::gridFrameAtOrAfter(covered, fps_n, fps_d);
  std::vector<miketalk::FrameJob> frames;
  for (; u.next_grid_frame + 1 < owned; ++u.next_grid_frame, ++u.frames) {
    GstClockTime pts = gridPts(self, u.next_grid_frame, fps_n, fps_d);
    GstClockTime next = gridPts(self, u.next_grid_frame + 1, fps_n, fps_d);
    frames.push_back({p->loaded.silence_viseme, p->loaded.silence_viseme, 0.0, pts, next - pts, {}, {}, {}});
    frames.back().face = faceAt(self, pts);
  }
  p->video->queueFrames(std::move(frames));
  return GST_FLOW_OK;
}

GstFlowReturn endUntimed(GstVisMorph* self) {
  VisMorphImpl* p = self->impl;
  if (!p->state.in_untimed) return GST_FLOW_OK;
  p->state.in_untimed = false;
  UntimedRun& u = p->state.untimed;
  int fps_n = p->video->fpsN(), fps_d = p->video->fpsD();
  int64_t duration = miketalk::samplesToNs(u.samples, p->state.rate);
  const int64_t owned = miketalk::gridFrameAtOrAfter(gridOffset(self, u.out_start + duration), fps_n, fps_d);
  std::vector<miketalk::FrameJob> frames;
  for (; u.next_grid_frame < owned; ++u.next_grid_frame, ++u.frames) {
    GstClockTime pts = gridPts(self, u.next_grid_frame, fps_n, fps_d);
    GstClockTime next = gridPts(self, u.next_grid_frame + 1, fps_n, fps_d);
    frames.push_back({p->loaded.silence_viseme, p->loaded.silence_viseme, 0.0, pts, next - pts, {}, {}, {}});
    frames.back().face = faceAt(self, pts);
  }
  if (!frames.empty()) p->video->queueFrames(std::move(frames));
  p->state.clock.end(miketalk::samplesToNs(u.in_samples, p->state.rate), duration);
  postPlanMessage(self, 0, false, u.out_start, duration, u.in_samples, u.samples, u.frames, 0);
  return GST_FLOW_OK;
}

GstClockTime clockNow(GstVisMorph* self) {
  GstClock* clock = gst_element_get_clock(GST_ELEMENT(self));
  if (clock == nullptr) return GST_CLOCK_TIME_NONE;
  GstClockTime now = gst_clock_get_time(clock);
  gst_object_unref(clock);
  return now;
}

// An utterance is planned and stretched once all its audio is in: from its
// first sample's arrival to now it was held back. When that is longer than
// the latency reported so far, the latency grows (and a latency message
// says so): an upstream that sends speech at the pace of the clock makes
// vismorph hold back whole utterances, festivalsrc sends each at once.
void noteHeldBack(GstVisMorph* self, GstClockTime arrived) {
  GstClockTime now = clockNow(self);
  if (!GST_CLOCK_TIME_IS_VALID(arrived) || !GST_CLOCK_TIME_IS_VALID(now) || now < arrived) return;
  GstClockTime held = now - arrived;
  const GstClockTime reported = reportedLatency(self);
  bool grew = held > reported;
  if (grew) {
    miketalk::MutexGuard lock(&self->impl->shared_lock);
    self->impl->shared.held_back = std::max(self->impl->shared.held_back, held);
  }
  GST_LOG_OBJECT(self, "utterance held back %" GST_TIME_FORMAT, GST_TIME_ARGS(held));
  if (grew) {
    GST_INFO_OBJECT(
        self, "an utterance was held back %" GST_TIME_FORMAT ", more than the latency reported; raising it",
        GST_TIME_ARGS(held));
    gst_element_post_message(GST_ELEMENT(self), gst_message_new_latency(GST_OBJECT(self)));
  }
}

// Whether upstream is live: live silence may be dropped to take back stretch.
void learnLiveness(GstVisMorph* self) {
  VisMorphImpl* p = self->impl;
  if (p->state.live_known) return;
  p->state.live_known = true;
  GstQuery* query = gst_query_new_latency();
  if (gst_pad_peer_query(self->sinkpad, query)) {
    gboolean live = FALSE;
    gst_query_parse_latency(query, &live, nullptr, nullptr);
    p->state.live = live;
  }
  gst_query_unref(query);
  GST_DEBUG_OBJECT(self, "upstream is %slive", p->state.live ? "" : "not ");
}

// Output queued at a time while an utterance is stretched: the first piece
// goes out after one segment's work, not the whole utterance's.
constexpr int64_t kQueueAheadNs = 100 * GST_MSECOND;

// The utterance's audio is complete: stretch it diphone by diphone, and queue
// each piece of audio on `audio`, then the frames it covers on `src`. The
// audio goes first, so that a muxer waiting for it never stalls the thread
// that renders the frames.
GstFlowReturn finishUtterance(GstVisMorph* self) {
  VisMorphImpl* p = self->impl;
  p->state.in_utterance = false;
  Utterance u = std::move(p->state.utterance);
  p->state.utterance = Utterance();

  const int64_t out_start = p->state.clock.begin(u.in_start, sampleTolerance(p->state.rate));
  // Planned again where the output lands on the stream's one frame grid (the
  // plan made at the event checked the timeline; this one only moves frames).
  try {
    u.plan_settings.start_ns = gridOffset(self, out_start);
    auto model = p->loaded.model;
    const std::vector<int>& to_model = p->loaded.map_to_model;
    u.plan = miketalk::planFrames(
        u.timeline, model->phoneMap(),
        [&](int i, int j) { return model->maxDisplacement(to_model[i], to_model[j]); }, u.plan_settings);
    if (u.coart) miketalk::coarticulateFrames(u.plan, *u.coart, u.coarticulation);
  } catch (const std::exception& e) {
    GST_ELEMENT_ERROR(
        self, STREAM, FAILED,
        ("vismorph could not place utterance %" G_GUINT64_FORMAT " on the frame grid.", u.timeline.id),
        ("%s", e.what()));
    return GST_FLOW_ERROR;
  }
  const miketalk::FramePlan& plan = u.plan;
  const int64_t out_duration = plan.outputDurationNs();
  int oversampled = 0;
  std::vector<miketalk::StretchRequest> requests;
  requests.reserve(plan.segments.size());
  for (const auto& seg : plan.segments) {
    oversampled += seg.oversampled ? 1 : 0;
    requests.push_back({seg.in_samples, seg.out_samples});
  }
  postPlanMessage(self, u.timeline.id, true, out_start, out_duration, u.timeline.samples, plan.output_samples,
                  static_cast<int64_t>(plan.frames.size()), oversampled);

  addSpeechCues(self, u.timeline, plan, out_start);

  const int fps_n = plan.fps_n, fps_d = plan.fps_d;
  size_t next_frame = 0;
  auto model = p->loaded.model;
  const std::vector<int>& to_model = p->loaded.map_to_model;
  const miketalk::MaxDisplacementFn displacement = [&](int i, int j) {
    return model->maxDisplacement(to_model[i], to_model[j]);
  };
  auto blendOf = [](const std::vector<miketalk::WeightedViseme>& w) {
    std::vector<miketalk::morph::VisemeWeight> out;
    for (const auto& e : w) out.push_back({e.viseme, e.weight});
    return out;
  };
  // Queues the frames that start before `until_ns` (utterance time).
  auto queueFramesBefore = [&](int64_t until_ns) {
    std::vector<miketalk::FrameJob> frames;
    miketalk::ExposureSettings exposure;
    exposure.shutter = u.shutter;
    for (; next_frame < plan.frames.size(); ++next_frame) {
      const int64_t k = static_cast<int64_t>(next_frame);
      if (plan.frameTimeNs(k) >= until_ns) break;
      const int64_t n = plan.first_grid_frame + k;
      GstClockTime pts = gridPts(self, n, fps_n, fps_d);
      GstClockTime next = gridPts(self, n + 1, fps_n, fps_d);
      const miketalk::PlannedFrame& f = plan.frames[next_frame];
      miketalk::FrameJob job{f.from_viseme, f.to_viseme, f.alpha, pts, next - pts, {}, {}, {}};
      job.face = faceAt(self, pts);
      job.blend = blendOf(f.blend);
      if (exposure.shutter > 0.0 && u.coart) {
        const auto samples =
            miketalk::blendedExposureSamples(plan, *u.coart, u.coarticulation, k, exposure, displacement);
        if (samples.size() > 1) {
          for (const auto& s : samples) job.exposure.push_back({f.from_viseme, f.to_viseme, 0.0, blendOf(s)});
        }
      } else if (exposure.shutter > 0.0) {
        const std::vector<miketalk::PlannedFrame> samples = miketalk::exposureSamples(plan, k, exposure);
        if (samples.size() > 1) {
          for (const auto& s : samples) job.exposure.push_back({s.from_viseme, s.to_viseme, s.alpha, {}});
        }
      }
      frames.push_back(std::move(job));
    }
    if (!frames.empty()) p->video->queueFrames(std::move(frames));
  };

  std::vector<int16_t> piece;
  int64_t queued = 0;  // output samples queued so far
  bool first = true;
  try {
    miketalk::SegmentStretcher stretcher(p->state.rate);
    stretcher.begin(u.samples, requests);
    bool more = true;
    while (more) {
      more = stretcher.next(piece);
      const bool full =
          miketalk::samplesToNs(static_cast<int64_t>(piece.size()), p->state.rate) >= kQueueAheadNs;
      if (!full && more) continue;
      if (queued + static_cast<int64_t>(piece.size()) > plan.output_samples) break;  // checked below
      queueAudio(self, piece.data(), static_cast<int64_t>(piece.size()), out_start, queued);
      queued += static_cast<int64_t>(piece.size());
      piece.clear();
      if (first) {
        noteHeldBack(self, u.arrived);
        first = false;
      }
      queueFramesBefore(more ? miketalk::samplesToNs(queued, p->state.rate) : out_duration);
    }
  } catch (const std::exception& e) {
    GST_ELEMENT_ERROR(self, STREAM, FAILED,
                      ("vismorph could not stretch utterance %" G_GUINT64_FORMAT "'s audio.", u.timeline.id),
                      ("%s", e.what()));
    return GST_FLOW_ERROR;
  }
  if (queued != plan.output_samples || next_frame != plan.frames.size()) {
    // The plan and the stretcher are unit-tested to agree; never push a
    // timeline that would drift from the video.
    GST_ELEMENT_ERROR(
        self, STREAM, FAILED, ("vismorph's audio stretch gave the wrong length."),
        ("utterance %" G_GUINT64_FORMAT ": %" G_GINT64_FORMAT " samples, the plan says %" G_GINT64_FORMAT,
         u.timeline.id, queued + static_cast<int64_t>(piece.size()), plan.output_samples));
    return GST_FLOW_ERROR;
  }
  p->state.clock.end(miketalk::samplesToNs(u.timeline.samples, p->state.rate), out_duration);
  return GST_FLOW_OK;
}

// An utterance ends before its audio did (a new event, EOS, a new segment):
// what is missing is silence, so that the video stays on the timeline.
GstFlowReturn endRuns(GstVisMorph* self, const char* why) {
  VisMorphImpl* p = self->impl;
  if (p->state.in_utterance) {
    Utterance& u = p->state.utterance;
    int64_t have = static_cast<int64_t>(u.samples.size());
    GST_ELEMENT_WARNING(
        self, STREAM, FORMAT,
        ("utterance %" G_GUINT64_FORMAT " ended (%s) after %" G_GINT64_FORMAT " of its %" G_GINT64_FORMAT
         " samples; vismorph filled the rest with silence.",
         u.timeline.id, why, have, u.timeline.samples),
        ("the miketalk/utterance event promised %" G_GINT64_FORMAT " samples", u.timeline.samples));
    u.samples.resize(static_cast<size_t>(u.timeline.samples), 0);
    return finishUtterance(self);
  }
  return endUntimed(self);
}

gboolean handleUtteranceEvent(GstVisMorph* self, GstEvent* event) {
  VisMorphImpl* p = self->impl;
  miketalk::UtteranceTimeline timeline;
  GstClockTime stream_start = GST_CLOCK_TIME_NONE;
  std::string error;
  std::vector<std::string> warnings;
  bool ok = miketalk::parseUtteranceEvent(event, &timeline, &stream_start, &error, &warnings);
  for (const std::string& w : warnings)
    GST_ELEMENT_WARNING(self, STREAM, FORMAT,
                        ("vismorph: %s. The utterance is shown without brow raises and nods on its accents.",
                         w.c_str()),
                        ("event %" GST_PTR_FORMAT, event));
  const miketalk::PhoneMap& map = p->loaded.model->phoneMap();
  if (ok && p->state.rate > 0 && timeline.sample_rate != p->state.rate) {
    ok = false;
    error = "its sample-rate " + std::to_string(timeline.sample_rate) + " is not the audio's rate " +
            std::to_string(p->state.rate);
  }
  if (ok) {
    // Before anything is planned or held for it (docs/vismorph.md, "Limits").
    std::string problem = miketalk::timelineDemandProblem(timeline);
    if (!problem.empty()) {
      ok = false;
      error = "utterance " + std::to_string(timeline.id) + ": " + problem;
    }
  }
  if (ok && timeline.phone_set != map.phoneSet()) {
    ok = false;
    error = "its phone set '" + timeline.phone_set + "' is not the face model's phone map's ('" +
            map.phoneSet() + "')";
  }
  // Consecutive silence timelines (a live source sends one per 20 ms buffer)
  // continue one '#' run at the negotiated framerate: planning each on its
  // own would make one short frame per piece (docs/live.md).
  if (ok && timeline.words.empty() && timeline.phones.size() == 1) {
    const std::vector<int>* targets = map.targets(timeline.phones[0].name);
    if (targets != nullptr && targets->size() == 1 && (*targets)[0] == map.silenceViseme()) {
      if (p->state.in_utterance) {
        GstFlowReturn r = endRuns(self, "a silence timeline arrived");
        if (r != GST_FLOW_OK && p->state.sticky_flow == GST_FLOW_OK) p->state.sticky_flow = r;
      }
      p->state.announced_silence = true;
      return TRUE;
    }
  }
  p->state.announced_silence = false;
  GstFlowReturn ret = endRuns(self, "a new timeline event arrived");
  if (ret != GST_FLOW_OK && p->state.sticky_flow == GST_FLOW_OK) p->state.sticky_flow = ret;
  if (!ok) {
    GST_ELEMENT_WARNING(
        self, STREAM, FORMAT,
        ("vismorph ignored a malformed miketalk/utterance event: %s. Its audio is shown as the "
         "silence viseme.",
         error.c_str()),
        ("event %" GST_PTR_FORMAT, event));
    return TRUE;
  }
  if (!p->video->negotiate(p->loaded.model->size(), true)) {
    p->state.sticky_flow = GST_FLOW_NOT_NEGOTIATED;
    return FALSE;
  }
  miketalk::FramePlanSettings settings;
  settings.fps_n = p->video->fpsN();
  settings.fps_d = p->video->fpsD();
  Utterance u;
  {
    miketalk::ObjectLockGuard lock(self);
    settings.max_displacement = p->settings.max_displacement;
    settings.max_stretch = p->settings.max_stretch;
    settings.schedule = p->settings.schedule;
    u.shutter = p->settings.shutter;
    u.coarticulation = p->settings.coarticulation;
  }
  u.plan_settings = settings;
  auto model = p->loaded.model;
  const std::vector<int>& to_model = p->loaded.map_to_model;
  try {
    u.plan = miketalk::planFrames(
        timeline, map, [&](int i, int j) { return model->maxDisplacement(to_model[i], to_model[j]); },
        settings);
  } catch (const std::exception& e) {
    GST_ELEMENT_WARNING(self, STREAM, FORMAT,
                        ("vismorph ignored the miketalk/utterance event of utterance %" G_GUINT64_FORMAT
                         ": %s. Its audio is shown as the silence viseme.",
                         timeline.id, e.what()),
                        ("event %" GST_PTR_FORMAT, event));
    return TRUE;
  }
  std::string problem = miketalk::planDemandProblem(u.plan, timeline);
  if (!problem.empty()) {
    GST_ELEMENT_WARNING(self, STREAM, FORMAT,
                        ("vismorph ignored the miketalk/utterance event of utterance %" G_GUINT64_FORMAT
                         ": %s. Its audio is shown as the silence viseme.",
                         timeline.id, problem.c_str()),
                        ("event %" GST_PTR_FORMAT, event));
    return TRUE;
  }
  if (timeline.samples <= 0) return TRUE;  // nothing to show
  if (u.coarticulation > 0.0 && !p->loaded.dominance) {
    if (!p->state.warned_no_dominance) {
      p->state.warned_no_dominance = true;
      GST_ELEMENT_WARNING(self, STREAM, FORMAT,
                          ("vismorph has no dominance data for the phone set '%s', so it shows the "
                           "pairwise plan (coarticulation=0); put the data at %s or set "
                           "coarticulation=0 (warned once).",
                           map.phoneSet().c_str(), p->loaded.dominance_missing.c_str()),
                          (nullptr));
    }
    u.coarticulation = 0.0;
  }
  if (u.coarticulation > 0.0) {
    try {
      u.coart = std::make_shared<const miketalk::Coarticulation>(timeline, map, *p->loaded.dominance);
    } catch (const std::exception& e) {
      GST_ELEMENT_WARNING(self, STREAM, FORMAT,
                          ("vismorph ignored the miketalk/utterance event of utterance %" G_GUINT64_FORMAT
                           ": %s. Its audio is shown as the silence viseme.",
                           timeline.id, e.what()),
                          ("event %" GST_PTR_FORMAT, event));
      return TRUE;
    }
    // A phone with no dominance entry takes the fallback: said once per utterance.
    for (const std::string& w : u.coart->warnings())
      GST_ELEMENT_WARNING(self, STREAM, FORMAT, ("vismorph, utterance %" G_GUINT64_FORMAT ": %s", timeline.id,
                                                 w.c_str()),
                          (nullptr));
  }
  // The samples are kept as they arrive; nothing is reserved from the
  // event's claim.
  u.timeline = std::move(timeline);
  u.stream_start = stream_start;
  p->state.utterance = std::move(u);
  p->state.in_utterance = true;
  GST_DEBUG_OBJECT(self,
                   "utterance %" G_GUINT64_FORMAT ": %zu phones, %" G_GINT64_FORMAT " samples, %zu frames",
                   p->state.utterance.timeline.id, p->state.utterance.timeline.phones.size(),
                   p->state.utterance.timeline.samples, p->state.utterance.plan.frames.size());
  return TRUE;
}

// The utterance's first audio arrives at input time `at` (-1: unknown). When
// that is later than the utterance's first sample (after a flushing seek into
// it, festivalsrc sends the utterance's event again and its audio from the
// seek point), only the rest of the utterance is coming: it becomes the
// utterance, planned from where its audio starts, so that the speech left is
// shown as it plays (docs/vismorph.md, "Seeking").
void startUtteranceAudio(GstVisMorph* self, int64_t at) {
  VisMorphImpl* p = self->impl;
  Utterance& u = p->state.utterance;
  if (at < 0 || !GST_CLOCK_TIME_IS_VALID(u.stream_start)) return;
  const guint64 at_stream = gst_segment_to_stream_time(&p->state.segment, GST_FORMAT_TIME, guint64(at));
  if (!GST_CLOCK_TIME_IS_VALID(at_stream) || at_stream <= u.stream_start) return;
  const int64_t skip =
      miketalk::nsToNearestSample(int64_t(at_stream - u.stream_start), u.timeline.sample_rate);
  if (skip <= 0) return;
  if (skip >= u.timeline.samples) {
    // None of the utterance's audio is coming: nothing of it to show.
    GST_DEBUG_OBJECT(self,
                     "utterance %" G_GUINT64_FORMAT ": its audio would start %" G_GINT64_FORMAT
                     " samples in, past its end; dropped",
                     u.timeline.id, skip);
    p->state.in_utterance = false;
    p->state.utterance = Utterance();
    return;
  }
  GST_DEBUG_OBJECT(self,
                   "utterance %" G_GUINT64_FORMAT ": audio starts %" G_GINT64_FORMAT " of %" G_GINT64_FORMAT
                   " samples in; planning the rest",
                   u.timeline.id, skip, u.timeline.samples);
  u.timeline = miketalk::remainingTimeline(u.timeline, skip);
  // The dominance blend is made from the phones that are left, as the plan is.
  if (u.coart) {
    try {
      u.coart = std::make_shared<const miketalk::Coarticulation>(u.timeline, p->loaded.model->phoneMap(),
                                                                 *p->loaded.dominance);
    } catch (const std::exception& e) {
      GST_ELEMENT_WARNING(self, STREAM, FORMAT,
                          ("vismorph shows the rest of utterance %" G_GUINT64_FORMAT
                           " without coarticulation: %s",
                           u.timeline.id, e.what()),
                          (nullptr));
      u.coart.reset();
    }
  }
}

// A buffer mapped for reading, unmapped and unreffed on every way out.
class MappedBuffer {
 public:
  explicit MappedBuffer(GstBuffer* buffer) : buffer_(buffer) {
    mapped_ = gst_buffer_map(buffer_, &map_, GST_MAP_READ);
  }
  ~MappedBuffer() {
    if (mapped_) gst_buffer_unmap(buffer_, &map_);
    gst_buffer_unref(buffer_);
  }
  MappedBuffer(const MappedBuffer&) = delete;
  MappedBuffer& operator=(const MappedBuffer&) = delete;
  bool mapped() const { return mapped_; }
  const GstMapInfo& map() const { return map_; }

 private:
  GstBuffer* buffer_;
  GstMapInfo map_{};
  bool mapped_ = false;
};

GstFlowReturn sinkChainBody(GstVisMorph* self, GstBuffer* in) {
  VisMorphImpl* p = self->impl;
  MappedBuffer buffer(in);
  if (p->state.rate <= 0) {
    GST_ELEMENT_ERROR(self, CORE, NEGOTIATION, ("vismorph got audio before its caps."), (nullptr));
    return GST_FLOW_NOT_NEGOTIATED;
  }
  if (p->state.sticky_flow != GST_FLOW_OK) return p->state.sticky_flow;
  if (!buffer.mapped()) {
    GST_ELEMENT_ERROR(self, RESOURCE, READ, ("vismorph could not read an audio buffer."), (nullptr));
    return GST_FLOW_ERROR;
  }
  const GstMapInfo& map = buffer.map();
  learnLiveness(self);
  const auto* data = reinterpret_cast<const int16_t*>(map.data);
  int64_t n = static_cast<int64_t>(map.size / sizeof(int16_t));
  int64_t pts = GST_BUFFER_PTS_IS_VALID(in) ? static_cast<int64_t>(GST_BUFFER_PTS(in)) : -1;
  GstFlowReturn ret = GST_FLOW_OK;
  for (int64_t used = 0; used < n && ret == GST_FLOW_OK;) {
    int64_t at = pts < 0 ? -1 : pts + miketalk::samplesToNs(used, p->state.rate);
    if (p->state.in_utterance && p->state.utterance.samples.empty()) startUtteranceAudio(self, at);
    if (p->state.in_utterance) {
      Utterance& u = p->state.utterance;
      if (u.samples.empty()) {
        u.in_start = at;
        u.arrived = clockNow(self);
      }
      int64_t want = u.timeline.samples - static_cast<int64_t>(u.samples.size());
      int64_t take = std::min(want, n - used);
      u.samples.insert(u.samples.end(), data + used, data + used + take);
      used += take;
      if (static_cast<int64_t>(u.samples.size()) == u.timeline.samples) ret = finishUtterance(self);
    } else {
      ret = untimedAudio(self, data + used, n - used, at);
      used = n;
    }
  }
  if (ret != GST_FLOW_OK) return ret;
  // What the pads' tasks met downstream (combined): upstream stops on errors.
  return p->video->lastFlow();
}

void pushStreamStart(GstVisMorph* self, GstEvent* event) {
  const gchar* upstream_id = nullptr;
  gst_event_parse_stream_start(event, &upstream_id);
  guint group = 0;
  bool has_group = gst_event_parse_group_id(event, &group);
  GstStreamFlags flags = GST_STREAM_FLAG_NONE;
  gst_event_parse_stream_flags(event, &flags);
  for (int i = 0; i < 2; ++i) {
    gchar* id = g_strdup_printf("%s/%s", upstream_id != nullptr ? upstream_id : "vismorph",
                                i == 0 ? "video" : "audio");
    GstEvent* out = gst_event_new_stream_start(id);
    g_free(id);
    if (has_group) gst_event_set_group_id(out, group);
    gst_event_set_stream_flags(out, flags);
    gst_event_set_seqnum(out, gst_event_get_seqnum(event));
    if (i == 0)
      self->impl->video->queueEvent(out);
    else
      self->impl->audio->queueEvent(out);
  }
}

gboolean sinkEventBody(GstPad* pad, GstObject* parent, GstEvent* event) {
  GstVisMorph* self = GST_VISMORPH(parent);
  VisMorphImpl* p = self->impl;
  switch (GST_EVENT_TYPE(event)) {
    case GST_EVENT_STREAM_START:
      pushStreamStart(self, event);
      gst_event_unref(event);
      return TRUE;
    case GST_EVENT_CAPS: {
      GstCaps* caps = nullptr;
      gst_event_parse_caps(event, &caps);
      GstAudioInfo info;
      if (!gst_audio_info_from_caps(&info, caps)) {
        gst_event_unref(event);
        return FALSE;
      }
      if (p->state.rate > 0 && GST_AUDIO_INFO_RATE(&info) != p->state.rate) {
        GstFlowReturn ret = endRuns(self, "the sample rate changed");
        if (ret != GST_FLOW_OK && p->state.sticky_flow == GST_FLOW_OK) p->state.sticky_flow = ret;
      }
      p->state.rate = GST_AUDIO_INFO_RATE(&info);
      // Negotiate video now, so that a caps mismatch fails the audio caps too.
      if (!p->video->negotiate(p->loaded.model->size(), true)) {
        gst_event_unref(event);
        return FALSE;
      }
      p->audio->queueEvent(gst_event_new_caps(caps));
      gst_event_unref(event);
      return TRUE;
    }
    case GST_EVENT_SEGMENT: {
      const GstSegment* segment = nullptr;
      gst_event_parse_segment(event, &segment);
      if (segment->format != GST_FORMAT_TIME) {
        GST_ELEMENT_ERROR(self, STREAM, FORMAT, ("vismorph needs time segments from upstream."),
                          ("got a %s segment", gst_format_get_name(segment->format)));
        gst_event_unref(event);
        return FALSE;
      }
      GstFlowReturn ret = endRuns(self, "a new segment started");
      if (ret != GST_FLOW_OK && p->state.sticky_flow == GST_FLOW_OK) p->state.sticky_flow = ret;
      p->state.segment = *segment;
      p->state.have_segment = true;
      p->state.clock.reset();
      // Output times are the input's, moved later by the stretching before
      // them, so the output segment has no known stop.
      GstSegment out = *segment;
      out.stop = GST_CLOCK_TIME_NONE;
      out.duration = GST_CLOCK_TIME_NONE;
      for (int i = 0; i < 2; ++i) {
        GstEvent* e = gst_event_new_segment(&out);
        gst_event_set_seqnum(e, gst_event_get_seqnum(event));
        if (i == 0)
          p->video->queueEvent(e);
        else
          p->audio->queueEvent(e);
      }
      gst_event_unref(event);
      return TRUE;
    }
    case GST_EVENT_EOS: {
      GstFlowReturn ret = endRuns(self, "end of stream");
      if (ret != GST_FLOW_OK) GST_DEBUG_OBJECT(self, "last output at EOS: %s", gst_flow_get_name(ret));
      p->video->queueEvent(gst_event_ref(event));
      p->audio->queueEvent(event);
      return TRUE;
    }
    case GST_EVENT_FLUSH_START:
      p->video->flushStart(gst_event_ref(event));
      p->audio->flushStart(event);
      return TRUE;
    case GST_EVENT_FLUSH_STOP:
      // Serialized: the chain has returned; both tasks are paused.
      resetState(self, Reset::kFlush);
      p->video->flushStop(gst_event_ref(event));
      p->audio->flushStop(event);
      return TRUE;
    case GST_EVENT_CUSTOM_DOWNSTREAM:
    case GST_EVENT_CUSTOM_DOWNSTREAM_STICKY:
      if (miketalk::isUtteranceEvent(event)) {
        gboolean ok = handleUtteranceEvent(self, event);
        gst_event_unref(event);
        return ok;
      }
      break;
    case GST_EVENT_GAP:
      // A gap on the audio is no timeline: there is nothing to render.
      gst_event_unref(event);
      return TRUE;
    default:
      break;
  }
  if (GST_EVENT_IS_SERIALIZED(event)) {
    p->video->queueEvent(gst_event_ref(event));
    p->audio->queueEvent(event);
    return TRUE;
  }
  return gst_pad_event_default(pad, parent, event);
}

gboolean srcEventBody(GstPad* pad, GstObject* parent, GstEvent* event) {
  GstVisMorph* self = GST_VISMORPH(parent);
  switch (GST_EVENT_TYPE(event)) {
    case GST_EVENT_SEEK: {
      // A reverse seek is refused here, before anything upstream flushes:
      // the frame plan and the audio stretch run forwards only. Seeks reach
      // us from the sinks of both branches; upstream needs one, and both
      // get the same answer.
      gdouble rate = 1.0;
      gst_event_parse_seek(event, &rate, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr);
      guint32 seqnum = gst_event_get_seqnum(event);
      bool dup, refused;
      {
        miketalk::MutexGuard lock(&self->impl->shared_lock);
        dup = self->impl->shared.last_seek_seqnum == seqnum;
        if (!dup) {
          self->impl->shared.last_seek_seqnum = seqnum;
          self->impl->shared.last_seek_refused = rate < 0.0;
        }
        refused = self->impl->shared.last_seek_refused;
      }
      if (refused) {
        if (!dup) {
          GST_ELEMENT_WARNING(self, STREAM, NOT_IMPLEMENTED,
                              ("vismorph cannot play backwards: it refused a seek with rate %g (nothing was "
                               "flushed). Seek with a positive rate.",
                               rate),
                              ("seek %" GST_PTR_FORMAT, event));
        }
        gst_event_unref(event);
        return FALSE;
      }
      if (dup) {
        gst_event_unref(event);
        return TRUE;
      }
      return gst_pad_push_event(self->sinkpad, event);
    }
    case GST_EVENT_QOS:
      // The face's sink is late: the video task drops the late frames. The
      // voice is never dropped, so upstream is not told.
      if (pad == self->srcpad) self->impl->video->handleQos(event);
      gst_event_unref(event);
      return pad == self->srcpad;
    case GST_EVENT_NAVIGATION:
      gst_event_unref(event);
      return FALSE;
    case GST_EVENT_RECONFIGURE:
      // Renegotiated at the next utterance (gst_pad_check_reconfigure).
      return gst_pad_push_event(self->sinkpad, event);
    default:
      return gst_pad_event_default(pad, parent, event);
  }
}

gboolean srcQueryBody(GstPad* pad, GstObject* parent, GstQuery* query) {
  GstVisMorph* self = GST_VISMORPH(parent);
  VisMorphImpl* p = self->impl;
  switch (GST_QUERY_TYPE(query)) {
    case GST_QUERY_CAPS: {
      GstCaps* filter = nullptr;
      gst_query_parse_caps(query, &filter);
      GstCaps* caps;
      if (pad == self->srcpad) {
        cv::Size size;
        {
          miketalk::ObjectLockGuard lock(self);
          size = p->loaded.model ? p->loaded.model->size() : cv::Size();
        }
        caps = miketalk::VisMorphVideoOut::offeredCaps(
            gst_element_class_get_pad_template(GST_ELEMENT_GET_CLASS(self), "src"), size);
      } else {
        caps = gst_pad_get_current_caps(pad);
        if (caps == nullptr) caps = gst_pad_get_pad_template_caps(pad);
      }
      if (filter != nullptr) {
        GstCaps* both = gst_caps_intersect_full(filter, caps, GST_CAPS_INTERSECT_FIRST);
        gst_caps_unref(caps);
        caps = both;
      }
      gst_query_set_caps_result(query, caps);
      gst_caps_unref(caps);
      return TRUE;
    }
    case GST_QUERY_LATENCY: {
      if (!gst_pad_peer_query(self->sinkpad, query)) return FALSE;
      gboolean live = FALSE;
      GstClockTime min = 0, max = GST_CLOCK_TIME_NONE;
      gst_query_parse_latency(query, &live, &min, &max);
      // vismorph plans and stretches whole utterances: its setting, or the
      // longest it held one back when that was longer (see noteHeldBack).
      const GstClockTime held = reportedLatency(self);
      min += held;
      if (GST_CLOCK_TIME_IS_VALID(max)) max += held;
      gst_query_set_latency(query, live, min, max);
      return TRUE;
    }
    default:
      return gst_pad_query_default(pad, parent, query);
  }
}

gboolean srcActivateModeBody(GstPad* pad, GstObject* parent, GstPadMode mode, gboolean active) {
  if (mode != GST_PAD_MODE_PUSH) return FALSE;
  GstVisMorph* self = GST_VISMORPH(parent);
  return pad == self->srcpad ? self->impl->video->activate(active) : self->impl->audio->activate(active);
}

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

bool loadModel(GstVisMorph* self) {
  VisMorphImpl* p = self->impl;
  std::string setting;
  guint threads = 0;
  {
    miketalk::ObjectLockGuard lock(self);
    setting = p->settings.model;
    threads = p->settings.render_threads;
  }
  if (threads == 0) threads = g_get_num_processors() > 1 ? 2 : 1;
  threads = std::min(threads, kMaxRenderThreads);

  const std::string dir = setting.empty() ? miketalk::defaultModelDir() : setting;
  std::shared_ptr<const miketalk::FaceModel> model;
  if (!g_file_test(dir.c_str(), G_FILE_TEST_IS_DIR)) {
    if (setting.empty()) {
      const char* env = g_getenv("MIKETALK_DATA_DIR");
      GST_ELEMENT_ERROR(self, RESOURCE, NOT_FOUND,
                        ("vismorph found no face model: the default model %s does not exist. Set the "
                         "model property to a face model directory (model=/path/to/model), or set "
                         "MIKETALK_DATA_DIR to a data directory holding models/default.",
                         dir.c_str()),
                        ("looked in %s (MIKETALK_DATA_DIR=%s, installed data dir %s)", dir.c_str(),
                         env != nullptr ? env : "(unset)", MIKETALK_DATADIR));
    } else {
      GST_ELEMENT_ERROR(self, RESOURCE, NOT_FOUND,
                        ("vismorph found no face model at %s: no such directory. Set model= to a face "
                         "model directory, or leave it unset for the default model (%s).",
                         dir.c_str(), miketalk::defaultModelDir().c_str()),
                        ("model=%s", setting.c_str()));
    }
    return false;
  }
  try {
    model = miketalk::FaceModel::load(dir);
  } catch (const miketalk::Error& e) {
    GST_ELEMENT_ERROR(self, RESOURCE, OPEN_READ,
                      ("vismorph could not load the face model in %s: %s", dir.c_str(), e.what()),
                      ("%s", e.describe().c_str()));
    return false;
  } catch (const std::exception& e) {
    GST_ELEMENT_ERROR(self, RESOURCE, OPEN_READ,
                      ("vismorph could not load the face model in %s: %s", dir.c_str(), e.what()),
                      ("model=%s", dir.c_str()));
    return false;
  }

  miketalk::PhoneMapBinding binding;
  try {
    binding = miketalk::bindPhoneMap(*model, model->phoneMap(), miketalk::NeedSilence::kYes);
  } catch (const miketalk::Error& e) {
    GST_ELEMENT_ERROR(self, RESOURCE, SETTINGS, ("%s", e.what()),
                      ("model visemes: %s; phone map visemes: %s", joined(model->visemes()).c_str(),
                       joined(model->phoneMap().visemes()).c_str()));
    return false;
  }

  std::unique_ptr<miketalk::Morpher> morpher;
  std::shared_future<std::shared_ptr<miketalk::ExpressionCompositor>> compositor;
  std::unique_ptr<miketalk::morph::BlendRenderer> blender;
  std::unique_ptr<miketalk::Morpher> exposure_morpher;
  std::unique_ptr<miketalk::morph::BlendRenderer> exposure_blender;
  try {
    // One render thread splits each frame's rows over the cores
    // (cv::parallel_for_), as before; with two, the face keeps to its thread
    // unless measured otherwise (docs/vismorph.md, "Speed"), and the mouth's
    // renderers are set per frame (renderFrame, from render_threads).
    const bool split_face = threads == 1 || kSplitFaceRowsWithTwoThreads;
    // The living face's layers (decoding the expression images and flows,
    // preparing their morphs) were 60% of the model's load: they are made
    // meanwhile, so that the state change goes on and Festival starts (the
    // model's files were all checked above).
    // What it throws reaches the face's render thread (faceCompositor).
    compositor = std::async(std::launch::async, [model, split_face]() {
                   auto c = std::make_shared<miketalk::ExpressionCompositor>(model);
                   c->setParallel(split_face);
                   return c;
                 }).share();
    morpher = std::make_unique<miketalk::Morpher>(model);
    if (threads == 2 && kSplitSubFramesWithTwoThreads) {
      // Its caches fill only when a frame has sub-frame morphs (the shutter).
      exposure_morpher = std::make_unique<miketalk::Morpher>(model);
      exposure_blender = std::make_unique<miketalk::morph::BlendRenderer>(model, exposure_morpher.get());
      exposure_morpher->setParallel(false);
      exposure_blender->setParallel(false);
    }
    blender = std::make_unique<miketalk::morph::BlendRenderer>(model, morpher.get());
  } catch (const std::exception& e) {
    GST_ELEMENT_ERROR(self, RESOURCE, SETTINGS,
                      ("vismorph could not prepare the face model in %s: %s", dir.c_str(), e.what()),
                      (nullptr));
    return false;
  }
  // The dominance data: the model's own (<model>/<phone set>.dominance) or the
  // data directory's beside the phone maps. None is no error (coarticulation
  // then falls back to 0 with a warning); a bad file is.
  std::shared_ptr<const miketalk::DominanceTable> dominance;
  const std::string phone_set = model->phoneMap().phoneSet();
  std::string own = dir + "/" + phone_set + ".dominance";
  std::string dominance_path = g_file_test(own.c_str(), G_FILE_TEST_EXISTS)
                                   ? own
                                   : miketalk::dominancePath(phone_set);
  if (g_file_test(dominance_path.c_str(), G_FILE_TEST_EXISTS)) {
    try {
      dominance = std::make_shared<const miketalk::DominanceTable>(
          miketalk::DominanceTable::load(dominance_path, model->phoneMap()));
    } catch (const miketalk::Error& e) {
      GST_ELEMENT_ERROR(self, RESOURCE, SETTINGS,
                        ("vismorph could not read the dominance data %s: %s (in %s). Fix the file, or "
                         "remove it and set coarticulation=0.",
                         dominance_path.c_str(), e.what(), e.where().c_str()),
                        ("%s", e.describe().c_str()));
      return false;
    }
  }
  LoadedModel loaded;
  loaded.model = model;
  loaded.dir = dir;
  loaded.morpher = std::move(morpher);
  loaded.blender = std::move(blender);
  loaded.exposure_average = std::make_unique<miketalk::ExposureAverage>();
  loaded.exposure_morpher = std::move(exposure_morpher);
  loaded.exposure_blender = std::move(exposure_blender);
  loaded.compositor = std::move(compositor);
  loaded.render_threads = static_cast<int>(threads);
  loaded.dominance = std::move(dominance);
  loaded.dominance_missing = dominance_path;
  loaded.silence_viseme = binding.silence;
  loaded.map_to_model = std::move(binding.to_model);
  {
    miketalk::ObjectLockGuard lock(self);
    p->loaded = std::move(loaded);
    p->layers_error_posted = false;
  }
  p->video->setRenderThreads(static_cast<int>(threads));
  GST_INFO_OBJECT(self, "loaded face model %s: %dx%d, %zu visemes; %u render threads", dir.c_str(),
                  model->size().width, model->size().height, model->visemes().size(), threads);
  return true;
}

void releaseModel(GstVisMorph* self) {
  VisMorphImpl* p = self->impl;
  LoadedModel old;
  {
    miketalk::ObjectLockGuard lock(self);
    old = std::move(p->loaded);
    p->loaded = LoadedModel();
  }
  {
    miketalk::MutexGuard lock(&p->shared_lock);
    p->shared.held_back = 0;
  }
  // `old` is freed here, outside the locks: the model may unmap files.
}

GstStateChangeReturn changeStateBody(GstElement* element, GstStateChange transition) {
  GstVisMorph* self = GST_VISMORPH(element);
  switch (transition) {
    case GST_STATE_CHANGE_NULL_TO_READY:
      if (!loadModel(self)) return GST_STATE_CHANGE_FAILURE;
      break;
    case GST_STATE_CHANGE_READY_TO_PAUSED:
      resetState(self, Reset::kStop);
      self->impl->video->reset();
      break;
    default:
      break;
  }
  GstStateChangeReturn ret = GST_ELEMENT_CLASS(gst_vismorph_parent_class)->change_state(element, transition);
  if (ret == GST_STATE_CHANGE_FAILURE) return ret;
  switch (transition) {
    case GST_STATE_CHANGE_PAUSED_TO_READY:
      resetState(self, Reset::kStop);
      self->impl->video->reset();
      break;
    case GST_STATE_CHANGE_READY_TO_NULL:
      releaseModel(self);
      break;
    default:
      break;
  }
  return ret;
}

void setPropertyBody(GObject* object, guint id, const GValue* value, GParamSpec* pspec) {
  GstVisMorph* self = GST_VISMORPH(object);
  miketalk::ObjectLockGuard lock(self);  // released on every way out, a throw included
  switch (id) {
    case PROP_MODEL: {
      const gchar* s = g_value_get_string(value);
      self->impl->settings.model = s != nullptr ? s : "";
      break;
    }
    case PROP_MAX_DISPLACEMENT:
      self->impl->settings.max_displacement = g_value_get_double(value);
      break;
    case PROP_MAX_STRETCH: {
      double v = g_value_get_double(value);
      if (v > 0.0 && v < 1.0) {
        GST_WARNING_OBJECT(self, "max-stretch %f is below 1 (audio is never shortened); using 1", v);
        v = 1.0;
      }
      self->impl->settings.max_stretch = v;
      break;
    }
    case PROP_SCHEDULE:
      self->impl->settings.schedule = static_cast<miketalk::AlphaSchedule>(g_value_get_enum(value));
      break;
    case PROP_SHUTTER:
      self->impl->settings.shutter = g_value_get_double(value);
      break;
    case PROP_COARTICULATION:
      self->impl->settings.coarticulation = g_value_get_double(value);
      break;
    case PROP_LATENCY:
      self->impl->settings.latency_ms = g_value_get_uint(value);
      break;
    case PROP_QOS:
      self->impl->settings.qos = g_value_get_boolean(value);
      self->impl->video->setQosEnabled(self->impl->settings.qos);
      break;
    case PROP_BLINKS:
      self->impl->settings.blinks = g_value_get_boolean(value);
      break;
    case PROP_BROWS:
      self->impl->settings.brows = g_value_get_boolean(value);
      break;
    case PROP_GAZE:
      self->impl->settings.gaze = g_value_get_boolean(value);
      break;
    case PROP_HEAD_MOTION:
      self->impl->settings.head_motion = g_value_get_double(value);
      break;
    case PROP_SEED:
      self->impl->settings.seed = g_value_get_uint(value);
      break;
    case PROP_RENDER_THREADS:
      self->impl->settings.render_threads = g_value_get_uint(value);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID(object, id, pspec);
      break;
  }
  lock.unlock();
  if (id == PROP_LATENCY)
    gst_element_post_message(GST_ELEMENT(self), gst_message_new_latency(GST_OBJECT(self)));
}

void getPropertyBody(GObject* object, guint id, GValue* value, GParamSpec* pspec) {
  GstVisMorph* self = GST_VISMORPH(object);
  VisMorphImpl* p = self->impl;
  miketalk::ObjectLockGuard lock(self);  // released on every way out, a throw included
  switch (id) {
    case PROP_MODEL:
      g_value_set_string(value, p->settings.model.empty() ? nullptr : p->settings.model.c_str());
      break;
    case PROP_MAX_DISPLACEMENT:
      g_value_set_double(value, p->settings.max_displacement);
      break;
    case PROP_MAX_STRETCH:
      g_value_set_double(value, p->settings.max_stretch);
      break;
    case PROP_SCHEDULE:
      g_value_set_enum(value, static_cast<gint>(p->settings.schedule));
      break;
    case PROP_SHUTTER:
      g_value_set_double(value, p->settings.shutter);
      break;
    case PROP_COARTICULATION:
      g_value_set_double(value, p->settings.coarticulation);
      break;
    case PROP_LATENCY:
      g_value_set_uint(value, p->settings.latency_ms);
      break;
    case PROP_QOS:
      g_value_set_boolean(value, p->settings.qos);
      break;
    case PROP_BLINKS:
      g_value_set_boolean(value, p->settings.blinks);
      break;
    case PROP_BROWS:
      g_value_set_boolean(value, p->settings.brows);
      break;
    case PROP_GAZE:
      g_value_set_boolean(value, p->settings.gaze);
      break;
    case PROP_HEAD_MOTION:
      g_value_set_double(value, p->settings.head_motion);
      break;
    case PROP_SEED:
      g_value_set_uint(value, p->settings.seed);
      break;
    case PROP_RENDER_THREADS:
      g_value_set_uint(value, p->settings.render_threads);
      break;
    case PROP_LOADED_MODEL:
      g_value_set_string(value, p->loaded.model ? p->loaded.dir.c_str() : nullptr);
      break;
    case PROP_MODEL_WIDTH:
      g_value_set_int(value, p->loaded.model ? p->loaded.model->size().width : 0);
      break;
    case PROP_MODEL_HEIGHT:
      g_value_set_int(value, p->loaded.model ? p->loaded.model->size().height : 0);
      break;
    case PROP_VISEMES:
      g_value_set_string(value, p->loaded.model ? joined(p->loaded.model->visemes()).c_str() : nullptr);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID(object, id, pspec);
      break;
  }
  lock.unlock();
}

// The entry points from GStreamer and GLib: nothing thrown crosses them.
GstFlowReturn sinkChain(GstPad* /*pad*/, GstObject* parent, GstBuffer* buffer) {
  GstVisMorph* self = GST_VISMORPH(parent);
  return miketalk::callGuarded(GST_ELEMENT(self), "vismorph's audio input", GST_FLOW_ERROR,
                               [&] { return sinkChainBody(self, buffer); });
}

gboolean sinkEvent(GstPad* pad, GstObject* parent, GstEvent* event) {
  return miketalk::callGuarded(GST_ELEMENT(parent), "vismorph's handling of an event", FALSE,
                               [&] { return sinkEventBody(pad, parent, event); });
}

gboolean srcEvent(GstPad* pad, GstObject* parent, GstEvent* event) {
  return miketalk::callGuarded(GST_ELEMENT(parent), "vismorph's handling of an upstream event", FALSE,
                               [&] { return srcEventBody(pad, parent, event); });
}

gboolean srcQuery(GstPad* pad, GstObject* parent, GstQuery* query) {
  return miketalk::callGuarded(GST_ELEMENT(parent), "vismorph's answer to a query", FALSE,
                               [&] { return srcQueryBody(pad, parent, query); });
}

gboolean srcActivateMode(GstPad* pad, GstObject* parent, GstPadMode mode, gboolean active) {
  return miketalk::callGuarded(GST_ELEMENT(parent), "vismorph's pad activation", FALSE,
                               [&] { return srcActivateModeBody(pad, parent, mode, active); });
}

GstStateChangeReturn changeState(GstElement* element, GstStateChange transition) {
  return miketalk::callGuarded(element, "vismorph's state change", GST_STATE_CHANGE_FAILURE,
                               [&] { return changeStateBody(element, transition); });
}

void setProperty(GObject* object, guint id, const GValue* value, GParamSpec* pspec) {
  miketalk::callGuardedVoid(GST_ELEMENT(object), "setting a vismorph property",
                            [&] { setPropertyBody(object, id, value, pspec); });
}

void getProperty(GObject* object, guint id, GValue* value, GParamSpec* pspec) {
  miketalk::callGuardedVoid(GST_ELEMENT(object), "reading a vismorph property",
                            [&] { getPropertyBody(object, id, value, pspec); });
}

void finalize(GObject* object) {
  GstVisMorph* self = GST_VISMORPH(object);
  gst_flow_combiner_free(self->impl->shared.combiner);
  g_mutex_clear(&self->impl->shared_lock);
  delete self->impl;
  G_OBJECT_CLASS(gst_vismorph_parent_class)->finalize(object);
}

}  // namespace

static void gst_vismorph_class_init(GstVisMorphClass* klass) {
  GST_DEBUG_CATEGORY_INIT(gst_vismorph_debug, "vismorph", 0, "MikeTalk viseme morphing");
  GObjectClass* gobject_class = G_OBJECT_CLASS(klass);
  GstElementClass* element_class = GST_ELEMENT_CLASS(klass);
  gobject_class->set_property = setProperty;
  gobject_class->get_property = getProperty;
  gobject_class->finalize = finalize;
  element_class->change_state = changeState;

  g_object_class_install_property(
      gobject_class, PROP_MODEL,
      g_param_spec_string(
          "model", "Face model",
          "Directory of the face model (manifest, viseme images, flow database, phone map). "
          "Unset: the default model, <datadir>/miketalk/models/default, or "
          "$MIKETALK_DATA_DIR/models/default when that is set (meson devenv sets it). "
          "Read when the element starts (NULL to READY)",
          nullptr,
          static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_READY)));
  g_object_class_install_property(
      gobject_class, PROP_MAX_DISPLACEMENT,
      g_param_spec_double(
          "max-displacement", "Maximum displacement per frame",
          "Largest mouth motion in pixels between two frames; a viseme transition that would "
          "move more gets more frames and its audio is lengthened to match (paper section 7). "
          "0 (default) turns this oversampling off, so speech keeps its own pace; the paper used 3 "
          "(about twice as long speech). Applies from the next utterance",
          0.0, 1000.0, kDefaultMaxDisplacement,
          static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_PLAYING)));
  g_object_class_install_property(
      gobject_class, PROP_MAX_STRETCH,
      g_param_spec_double(
          "max-stretch", "Maximum audio stretch",
          "Largest factor by which oversampling may lengthen one diphone's audio (>= 1); where "
          "it caps the stretch, frames move more than max-displacement. 0: no limit. Applies "
          "from the next utterance",
          0.0, 100.0, 0.0,
          static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_PLAYING)));
  g_object_class_install_property(
      gobject_class, PROP_SCHEDULE,
      g_param_spec_enum(
          "schedule", "Alpha schedule",
          "How the mouth moves through the viseme targets: 'cubic' (default) keeps its pixel speed "
          "continuous at every target (a monotone cubic through the mouth's path; each target still "
          "reached at its phone's middle, to the sample); 'linear' is the paper's eq. 10, whose speed "
          "jumps at every target. The paper's mode: max-displacement=3 schedule=linear shutter=0 "
          "coarticulation=0 blinks=false brows=false gaze=false head-motion=0. "
          "Applies from the next utterance",
          alphaScheduleType(), static_cast<gint>(kDefaultSchedule),
          static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_PLAYING)));
  g_object_class_install_property(
      gobject_class, PROP_SHUTTER,
      g_param_spec_double(
          "shutter", "Shutter",
          "Exposure as a fraction of the frame period (0.5: film's 180 degrees): a frame shows the "
          "mean of the morph over that interval around its time, from sub-frame morphs no more than "
          "1 px apart, so fast speech blurs like video of a real face instead of strobing. Still "
          "frames and closed-lip frames stay one sharp morph. 0 (default): sharp frames; 0.5 costs "
          "about twice the rendering time, for offline output. Applies from the next utterance",
          0.0, 1.0, kDefaultShutter,
          static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_PLAYING)));
  g_object_class_install_property(
      gobject_class, PROP_COARTICULATION,
      g_param_spec_double(
          "coarticulation", "Coarticulation",
          "How much the mouth follows the dominance model of coarticulation (Cohen and Massaro 1993; "
          "data/phonemaps/<phone set>.dominance) rather than reaching every viseme in turn: 0 is the "
          "paper's pairwise plan exactly (each phone pulls the mouth all the way to its viseme); 1 "
          "blends up to four visemes per frame by their dominance alone, so short, weakly visible "
          "phones take their neighbours' shape; in between mixes the two (0.5, the default: at 1 the "
          "mouth anticipates the voice by about 3 frames). Every p/b/m closure and f/v lip "
          "tuck is still shown alone on a frame at any value. Applies from the next utterance",
          0.0, 1.0, kDefaultCoarticulation,
          static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_PLAYING)));
  g_object_class_install_property(
      gobject_class, PROP_LATENCY,
      g_param_spec_uint(
          "latency", "Latency (ms)",
          "Live pipelines: the time allowed to stretch the start of an utterance and render its "
          "first frames once all its audio is in, reported in the LATENCY query. When an utterance is held "
          "back "
          "longer (an upstream that sends speech at the pace of the clock rather than each "
          "utterance at once, as festivalsrc does), vismorph reports that instead and posts a "
          "latency message",
          0, 60000, kDefaultLatencyMs,
          static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_PLAYING)));
  g_object_class_install_property(
      gobject_class, PROP_QOS,
      g_param_spec_boolean(
          "qos", "QoS",
          "Drop the frames that the video sink's QoS events say would arrive late, instead of "
          "rendering them (a QoS message for each); the audio is never dropped",
          TRUE,
          static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_PLAYING)));
  g_object_class_install_property(
      gobject_class, PROP_LOADED_MODEL,
      g_param_spec_string("loaded-model", "Loaded model",
                          "Directory of the face model in use (from READY on)", nullptr,
                          static_cast<GParamFlags>(G_PARAM_READABLE | G_PARAM_STATIC_STRINGS)));
  g_object_class_install_property(
      gobject_class, PROP_MODEL_WIDTH,
      g_param_spec_int("model-width", "Model width", "Width of the face model's images: the video width", 0,
                       G_MAXINT, 0, static_cast<GParamFlags>(G_PARAM_READABLE | G_PARAM_STATIC_STRINGS)));
  g_object_class_install_property(
      gobject_class, PROP_MODEL_HEIGHT,
      g_param_spec_int("model-height", "Model height", "Height of the face model's images: the video height",
                       0, G_MAXINT, 0, static_cast<GParamFlags>(G_PARAM_READABLE | G_PARAM_STATIC_STRINGS)));
  g_object_class_install_property(
      gobject_class, PROP_VISEMES,
      g_param_spec_string("visemes", "Visemes", "The face model's visemes, comma-separated, in model order",
                          nullptr, static_cast<GParamFlags>(G_PARAM_READABLE | G_PARAM_STATIC_STRINGS)));
  // The living face (docs/living-face.md). All of them off: the frames are
  // exactly those of a face that only moves its mouth.
  const auto playing = static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_PLAYING);
  g_object_class_install_property(
      gobject_class, PROP_BLINKS,
      g_param_spec_boolean("blinks", "Blinks",
                           "Blink, speaking and silent: every 3.5 s on average at rest, 2.3 s while speaking, "
                           "never closer than 1.5 s, more often at pauses and sentence ends; each closes in "
                           "100 ms, holds 40 ms, opens in 150 ms. Needs a model with a blink layer (others "
                           "ignore it)",
                           TRUE, playing));
  g_object_class_install_property(
      gobject_class, PROP_BROWS,
      g_param_spec_boolean("brows", "Brows",
                           "Raise the brows on pitch-accented words (the optional accent fields of the "
                           "miketalk/utterance event, which festivalsrc sends). Needs a model with a brow layer",
                           TRUE, playing));
  g_object_class_install_property(
      gobject_class, PROP_GAZE,
      g_param_spec_boolean("gaze", "Gaze",
                           "Glance to one side and back now and then (about every 5 s, for 0.5-1.6 s), "
                           "speaking and silent. Needs a model with gaze layers",
                           TRUE, playing));
  g_object_class_install_property(
      gobject_class, PROP_HEAD_MOTION,
      g_param_spec_double("head-motion", "Head motion",
                          "Amplitude of the head's slow sway (0.05-0.25 Hz) and of its nods on accented "
                          "syllables: 1 moves it at most 2 degrees and 1.5% of the image height, 0.5 half "
                          "that; 0 keeps the head still",
                          0.0, 1.0, kDefaultHeadMotion, playing));
  g_object_class_install_property(
      gobject_class, PROP_SEED,
      g_param_spec_uint("seed", "Seed",
                        "Seed of the blinks', glances' and sway's random draws: the same seed and input give "
                        "the same frames, byte for byte (read when a stream starts or after a flushing seek)",
                        0, G_MAXUINT, 0, playing));
  g_object_class_install_property(
      gobject_class, PROP_RENDER_THREADS,
      g_param_spec_uint("render-threads", "Render threads",
                        "Threads that render the video: 2, one renders the next frame's mouth while the "
                        "other puts the face (blinks, brows, gaze, head motion) over this one's, and the "
                        "frames still go out in order (with a shutter, a frame's sub-frame morphs are "
                        "split over both cores); 1, one frame at a time, its rows split over the "
                        "cores. The same bytes either way. 0: 2 on a machine with two processor cores or "
                        "more, else 1. Read when the element goes from NULL to READY",
                        0, kMaxRenderThreads, kDefaultRenderThreads,
                        static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS)));

  // `src` before `audio`: gst-launch links the first compatible free pad, so
  // `vismorph ! fakesink` or `vismorph ! queue` takes the video.
  gst_element_class_add_static_pad_template(element_class, &sink_template);
  gst_element_class_add_static_pad_template(element_class, &src_template);
  gst_element_class_add_static_pad_template(element_class, &audio_template);
  gst_element_class_set_static_metadata(
      element_class, "MikeTalk viseme morpher", "Converter/Video/Audio",
      "Turns speech audio and its miketalk/utterance phone timeline into a lip-synced talking-face video "
      "(Ezzat & Poggio 1998): morphs between the face model's viseme images along their optical flow, one "
      "frame per 1/framerate of the audio, and puts the audio on its `audio` pad (at its own pace; "
      "lengthened only in the paper's mode, max-displacement > 0). Example: gst-launch-1.0 festivalsrc "
      "text=\"Hello world\" ! vismorph "
      "name=v ! x264enc ! mp4mux name=m ! filesink location=out.mp4 v.audio ! audioconvert ! audioresample ! "
      "avenc_aac ! m.",
      "gst-miketalk developers");
}

static void gst_vismorph_init(GstVisMorph* self) {
  self->impl = new VisMorphImpl();
  VisMorphImpl* p = self->impl;
  g_mutex_init(&p->shared_lock);
  p->shared.combiner = gst_flow_combiner_new();

  self->sinkpad = gst_pad_new_from_static_template(&sink_template, "sink");
  gst_pad_set_chain_function(self->sinkpad, sinkChain);
  gst_pad_set_event_function(self->sinkpad, sinkEvent);
  GST_PAD_SET_ACCEPT_TEMPLATE(self->sinkpad);
  gst_element_add_pad(GST_ELEMENT(self), self->sinkpad);

  self->srcpad = gst_pad_new_from_static_template(&src_template, "src");
  gst_pad_set_event_function(self->srcpad, srcEvent);
  gst_pad_set_query_function(self->srcpad, srcQuery);
  gst_pad_set_activatemode_function(self->srcpad, srcActivateMode);
  gst_pad_use_fixed_caps(self->srcpad);
  gst_element_add_pad(GST_ELEMENT(self), self->srcpad);

  self->audiopad = gst_pad_new_from_static_template(&audio_template, "audio");
  gst_pad_set_event_function(self->audiopad, srcEvent);
  gst_pad_set_query_function(self->audiopad, srcQuery);
  gst_pad_set_activatemode_function(self->audiopad, srcActivateMode);
  gst_pad_use_fixed_caps(self->audiopad);
  gst_element_add_pad(GST_ELEMENT(self), self->audiopad);

  gst_flow_combiner_add_pad(p->shared.combiner, self->srcpad);
  gst_flow_combiner_add_pad(p->shared.combiner, self->audiopad);

  GstVisMorph* element = self;
  p->video = std::make_unique<miketalk::VisMorphVideoOut>(
      GST_ELEMENT(self), self->srcpad,
      [element](miketalk::VisMorphVideoOut::RenderPart part, const miketalk::FrameJob& job, double alpha,
                cv::Mat& out) { return renderFrame(element, part, job, alpha, out); },
      [element](GstPad* pad, GstFlowReturn ret) { return combineFlow(element, pad, ret); });
  p->audio = std::make_unique<miketalk::VisMorphAudioOut>(
      GST_ELEMENT(self), self->audiopad,
      [element](GstPad* pad, GstFlowReturn ret) { return combineFlow(element, pad, ret); });
  // The voice's sink must never starve behind a full video queue (prerolling in PAUSED).
  p->video->taskQueue().liftLimitWhileStarved(&p->audio->taskQueue());
}
