// SPDX-License-Identifier: LGPL-2.1-or-later
#include "vismorph_harness.h"

#include <cmath>

#include "common/data_dir.h"
#include "timeline-event.h"
#include "timeline/coarticulated_plan.h"
#include "timeline/output_clock.h"
#include "vismorph.h"

namespace miketalk::test {

UtteranceTimeline makeTimeline(uint64_t id, const std::vector<std::pair<std::string, int>>& phones_ms,
                               int rate) {
  UtteranceTimeline t;
  t.id = id;
  t.voice = "kal_diphone";
  t.phone_set = "radio";
  t.sample_rate = rate;
  int64_t ms = 0;
  for (const auto& [name, len] : phones_ms) {
    TimedPhone p;
    p.name = name;
    p.start_ns = ms * 1000000;
    ms += len;
    p.end_ns = ms * 1000000;
    t.phones.push_back(p);
  }
  t.samples = ms * rate / 1000;
  return t;
}

UtteranceTimeline helloWorld(uint64_t id) {
  UtteranceTimeline t = makeTimeline(id, {{"pau", 150},
                                          {"hh", 60},
                                          {"ax", 50},
                                          {"l", 70},
                                          {"ow", 150},
                                          {"w", 60},
                                          {"er", 110},
                                          {"l", 80},
                                          {"d", 60},
                                          {"pau", 160}});
  t.words = {{"hello", 150000000, 480000000}, {"world", 480000000, 790000000}};
  return t;
}

std::vector<int16_t> tone(int64_t samples, int rate) {
  std::vector<int16_t> out(static_cast<size_t>(samples));
  for (int64_t i = 0; i < samples; ++i)
    out[static_cast<size_t>(i)] = static_cast<int16_t>(8000 * std::sin(2 * M_PI * 200.0 * i / rate));
  return out;
}

std::shared_ptr<const Coarticulation> expectedCoarticulation(const UtteranceTimeline& timeline) {
  static const PhoneMap map = PhoneMap::load(phoneMapPath("radio"));
  static const DominanceTable table = DominanceTable::load(dominancePath("radio"), map);
  return std::make_shared<const Coarticulation>(timeline, map, table);
}

FramePlan expectedPlan(const UtteranceTimeline& timeline, const FaceModel& model, int fps_n, int fps_d,
                       double max_displacement, double max_stretch, AlphaSchedule schedule,
                       int64_t start_ns, double coarticulation) {
  FramePlanSettings settings;
  settings.schedule = schedule;
  settings.start_ns = start_ns;
  settings.max_stretch = max_stretch;
  settings.fps_n = fps_n;
  settings.fps_d = fps_d;
  settings.max_displacement = max_displacement;
  const PhoneMap& map = model.phoneMap();
  FramePlan plan = planFrames(
      timeline, map,
      [&](int i, int j) {
        return model.maxDisplacement(model.visemeIndex(map.visemes()[i]),
                                     model.visemeIndex(map.visemes()[j]));
      },
      settings);
  if (coarticulation > 0.0) coarticulateFrames(plan, *expectedCoarticulation(timeline), coarticulation);
  return plan;
}

BusMessages::~BusMessages() {
  for (GstStructure* s : plans) gst_structure_free(s);
}

VisMorphHarness::VisMorphHarness(std::shared_ptr<const FaceModel> model, const std::string& video_caps,
                                 bool with_audio,
                                 const std::vector<std::pair<std::string, std::string>>& properties) {
  element_ = gst_element_factory_make("vismorph", nullptr);
  g_assert_nonnull(element_);
  if (model) g_object_set(element_, "model", model->directory().c_str(), nullptr);
  // The mouth's tests see the mouth alone, pixel for pixel: the living face
  // is off unless `properties` turn parts of it on (its own tests do).
  g_object_set(element_, "blinks", FALSE, "brows", FALSE, "gaze", FALSE, "head-motion", 0.0, nullptr);
  for (const auto& [name, value] : properties)
    gst_util_set_object_arg(G_OBJECT(element_), name.c_str(), value.c_str());
  bus_ = gst_bus_new();
  gst_element_set_bus(element_, bus_);
  video_ = gst_harness_new_with_element(element_, "sink", "src");
  gst_harness_set_sink_caps_str(video_, video_caps.c_str());
  if (with_audio) audio_ = gst_harness_new_with_element(element_, nullptr, "audio");
}

VisMorphHarness::~VisMorphHarness() {
  unrefAll(audio_events_);
  unrefAll(video_events_);
  if (audio_ != nullptr) gst_harness_teardown(audio_);
  gst_harness_teardown(video_);
  gst_element_set_bus(element_, nullptr);
  gst_object_unref(bus_);
  gst_object_unref(element_);
}

bool VisMorphHarness::play() {
  return gst_element_set_state(element_, GST_STATE_PLAYING) != GST_STATE_CHANGE_FAILURE;
}

bool VisMorphHarness::pushStreamHeader(int rate, GstClockTime segment_start) {
  bool ok = gst_harness_push_event(video_, gst_event_new_stream_start("test-voice"));
  GstCaps* caps =
      gst_caps_new_simple("audio/x-raw", "format", G_TYPE_STRING, "S16LE", "channels", G_TYPE_INT, 1, "rate",
                          G_TYPE_INT, rate, "layout", G_TYPE_STRING, "interleaved", nullptr);
  ok = gst_harness_push_event(video_, gst_event_new_caps(caps)) && ok;
  gst_caps_unref(caps);
  GstSegment segment;
  gst_segment_init(&segment, GST_FORMAT_TIME);
  segment.start = segment_start;
  segment.time = segment_start;
  segment.position = segment_start;
  ok = gst_harness_push_event(video_, gst_event_new_segment(&segment)) && ok;
  return ok;
}

bool VisMorphHarness::pushUtteranceEvent(const UtteranceTimeline& timeline, GstClockTime start) {
  return gst_harness_push_event(video_, utteranceEventNew(timeline, start));
}

GstFlowReturn VisMorphHarness::pushAudio(const std::vector<int16_t>& samples, GstClockTime start,
                                         int64_t chunk, int rate) {
  int64_t n = static_cast<int64_t>(samples.size());
  for (int64_t at = 0; at < n; at += chunk) {
    int64_t len = std::min(chunk, n - at);
    GstBuffer* buffer = gst_buffer_new_memdup(samples.data() + at, static_cast<gsize>(len) * sizeof(int16_t));
    GST_BUFFER_PTS(buffer) = start + samplesToNs(at, rate);
    GST_BUFFER_DURATION(buffer) = samplesToNs(at + len, rate) - samplesToNs(at, rate);
    GstFlowReturn ret = gst_harness_push(video_, buffer);
    if (ret != GST_FLOW_OK) return ret;
  }
  return GST_FLOW_OK;
}

bool VisMorphHarness::pushEos() { return gst_harness_push_event(video_, gst_event_new_eos()); }

bool VisMorphHarness::speak(const UtteranceTimeline& timeline, GstClockTime& at, bool silent) {
  const std::vector<int16_t> samples =
      silent ? std::vector<int16_t>(static_cast<size_t>(timeline.samples), 0) : tone(timeline.samples);
  const bool ok = pushUtteranceEvent(timeline, at) && pushAudio(samples, at) == GST_FLOW_OK;
  at += static_cast<GstClockTime>(timeline.duration_ns());
  return ok;
}

std::vector<GstBuffer*> VisMorphHarness::takeVideoNow() {
  std::vector<GstBuffer*> out;
  while (GstBuffer* b = gst_harness_try_pull(video_)) out.push_back(b);
  return out;
}

std::vector<GstBuffer*> VisMorphHarness::takeVideo() { return takeUntilEos(video_, video_events_); }
std::vector<GstBuffer*> VisMorphHarness::takeAudioUntilEos() { return takeUntilEos(audio_, audio_events_); }

std::vector<GstBuffer*> VisMorphHarness::takeUntilEos(GstHarness* h, std::vector<GstEvent*>& events) {
  std::vector<GstBuffer*> out;
  // The task pushes buffers and then EOS, in order: once EOS is here, every
  // buffer is too. gst_harness_pull_event waits (with the harness's own
  // timeout), so a missing EOS fails the test instead of hanging it.
  for (;;) {
    GstEvent* e = gst_harness_pull_event(h);
    if (e == nullptr) break;
    bool eos = GST_EVENT_TYPE(e) == GST_EVENT_EOS;
    events.push_back(e);
    if (eos) break;
  }
  while (GstBuffer* b = gst_harness_try_pull(h)) out.push_back(b);
  return out;
}

std::vector<GstEvent*> VisMorphHarness::takeEvents(GstHarness* h) {
  std::vector<GstEvent*> out;
  if (h == audio_) out.swap(audio_events_);
  if (h == video_) out.swap(video_events_);
  while (GstEvent* e = gst_harness_try_pull_event(h)) out.push_back(e);
  return out;
}

BusMessages VisMorphHarness::messages() { return popMessages(bus_); }

BareVisMorph::BareVisMorph(std::shared_ptr<const FaceModel> model,
                           const std::vector<std::pair<std::string, std::string>>& properties) {
  element = gst_element_factory_make("vismorph", nullptr);
  g_assert_nonnull(element);
  gst_object_ref_sink(element);
  if (model) g_object_set(element, "model", model->directory().c_str(), nullptr);
  for (const auto& [name, value] : properties)
    gst_util_set_object_arg(G_OBJECT(element), name.c_str(), value.c_str());
  bus = gst_bus_new();
  gst_element_set_bus(element, bus);
}

BareVisMorph::~BareVisMorph() {
  gst_element_set_state(element, GST_STATE_NULL);
  gst_element_set_bus(element, nullptr);
  gst_object_unref(bus);
  gst_object_unref(element);
}

BusMessages popMessages(GstBus* bus) {
  BusMessages m;
  while (GstMessage* msg = gst_bus_pop(bus)) {
    GError* err = nullptr;
    gchar* debug = nullptr;
    switch (GST_MESSAGE_TYPE(msg)) {
      case GST_MESSAGE_ERROR:
        gst_message_parse_error(msg, &err, &debug);
        m.errors.push_back(err->message);
        m.error_debug.push_back(debug != nullptr ? debug : "");
        break;
      case GST_MESSAGE_WARNING:
        gst_message_parse_warning(msg, &err, &debug);
        m.warnings.push_back(err->message);
        break;
      case GST_MESSAGE_LATENCY:
        ++m.latency;
        break;
      case GST_MESSAGE_QOS: {
        GstClockTime running = GST_CLOCK_TIME_NONE;
        guint64 processed = 0, dropped = 0;
        GstFormat format = GST_FORMAT_UNDEFINED;
        gst_message_parse_qos(msg, nullptr, &running, nullptr, nullptr, nullptr);
        gst_message_parse_qos_stats(msg, &format, &processed, &dropped);
        m.qos.emplace_back(running, format == GST_FORMAT_BUFFERS ? dropped : 0);
        break;
      }
      case GST_MESSAGE_ELEMENT:
        if (gst_message_has_name(msg, kVisMorphPlanMessage))
          m.plans.push_back(gst_structure_copy(gst_message_get_structure(msg)));
        break;
      default:
        break;
    }
    if (err != nullptr) g_error_free(err);
    g_free(debug);
    gst_message_unref(msg);
  }
  return m;
}

void unrefAll(std::vector<GstBuffer*>& buffers) {
  for (GstBuffer* b : buffers) gst_buffer_unref(b);
  buffers.clear();
}

void unrefAll(std::vector<GstEvent*>& events) {
  for (GstEvent* e : events) gst_event_unref(e);
  events.clear();
}

}  // namespace miketalk::test
