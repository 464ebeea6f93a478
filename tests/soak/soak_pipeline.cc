// SPDX-License-Identifier: LGPL-2.1-or-later
#include "soak_pipeline.h"

#include <glib/gstdio.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <fstream>

namespace soak {
namespace {

void mix(uint64_t* hash, const uint8_t* data, size_t size) {
  for (size_t k = 0; k < size; ++k) {
    *hash ^= data[k];
    *hash *= 1099511628211ull;
  }
}

}  // namespace

SoakPipeline::SoakPipeline(const std::string& launch) {
  GError* error = nullptr;
  pipeline_ = gst_parse_launch(launch.c_str(), &error);
  if (error != nullptr) {
    ADD_FAILURE() << "cannot build '" << launch << "': " << error->message;
    g_clear_error(&error);
  }
  if (pipeline_ == nullptr) return;
  gst_object_ref_sink(pipeline_);
  for (const char* name : {"video", "audio"}) {
    GstElement* sink = byName(name);
    if (sink == nullptr) {
      ADD_FAILURE() << "the launch line has no element named " << name;
      continue;
    }
    GstPad* pad = gst_element_get_static_pad(sink, "sink");
    gst_pad_add_probe(pad,
                      GstPadProbeType(GST_PAD_PROBE_TYPE_BUFFER | GST_PAD_PROBE_TYPE_EVENT_BOTH |
                                      GST_PAD_PROBE_TYPE_EVENT_FLUSH),
                      &SoakPipeline::probe, this, nullptr);
    g_object_set_data(G_OBJECT(pad), "soak-video", GINT_TO_POINTER(std::strcmp(name, "video") == 0));
    gst_object_unref(pad);
    gst_object_unref(sink);
  }
}

SoakPipeline::~SoakPipeline() {
  if (pipeline_ == nullptr) return;
  gst_element_set_state(pipeline_, GST_STATE_NULL);
  gst_object_unref(pipeline_);
}

GstElement* SoakPipeline::byName(const char* name) const {
  return gst_bin_get_by_name(GST_BIN(pipeline_), name);
}

GstStateChangeReturn SoakPipeline::setState(GstState state) {
  GstStateChangeReturn ret = gst_element_set_state(pipeline_, state);
  if (ret == GST_STATE_CHANGE_ASYNC)
    ret = gst_element_get_state(pipeline_, nullptr, nullptr, GST_CLOCK_TIME_NONE);
  return ret;
}

GstMessage* SoakPipeline::waitEosOrError(std::vector<std::string>* warnings) {
  GstBus* bus = gst_element_get_bus(pipeline_);
  GstMessage* message = nullptr;
  for (;;) {
    message = gst_bus_timed_pop_filtered(
        bus, GST_CLOCK_TIME_NONE, GstMessageType(GST_MESSAGE_EOS | GST_MESSAGE_ERROR | GST_MESSAGE_WARNING));
    if (GST_MESSAGE_TYPE(message) != GST_MESSAGE_WARNING) break;
    if (warnings != nullptr) {
      GError* error = nullptr;
      gst_message_parse_warning(message, &error, nullptr);
      warnings->push_back(std::string(GST_OBJECT_NAME(GST_MESSAGE_SRC(message))) + ": " + error->message);
      g_clear_error(&error);
    }
    gst_message_unref(message);
  }
  gst_object_unref(bus);
  return message;
}

void SoakPipeline::waitBuffers(bool is_video, uint64_t buffers) {
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [&] { return (is_video ? video_ : audio_).buffers_total >= buffers; });
}

void SoakPipeline::waitAudioBytes(uint64_t bytes) {
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [&] { return audio_.bytes >= bytes; });
}

void SoakPipeline::waitVideoBuffers(uint64_t buffers) { waitBuffers(true, buffers); }
void SoakPipeline::waitAudioBuffers(uint64_t buffers) { waitBuffers(false, buffers); }

void SoakPipeline::onVideoBuffer(std::function<void(GstClockTime)> callback) {
  std::lock_guard<std::mutex> lock(mutex_);
  video_callback_ = std::move(callback);
}

SinkRecord SoakPipeline::video() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return video_;
}

SinkRecord SoakPipeline::audio() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return audio_;
}

void SoakPipeline::resetRecords() {
  std::lock_guard<std::mutex> lock(mutex_);
  video_ = SinkRecord();
  audio_ = SinkRecord();
}

GstPadProbeReturn SoakPipeline::probe(GstPad* pad, GstPadProbeInfo* info, gpointer user_data) {
  auto* self = static_cast<SoakPipeline*>(user_data);
  const bool is_video = GPOINTER_TO_INT(g_object_get_data(G_OBJECT(pad), "soak-video")) != 0;
  if (is_video && (info->type & GST_PAD_PROBE_TYPE_BUFFER) != 0) {
    std::function<void(GstClockTime)> callback;
    {
      std::lock_guard<std::mutex> lock(self->mutex_);
      callback = self->video_callback_;
    }
    if (callback) callback(GST_BUFFER_PTS(GST_PAD_PROBE_INFO_BUFFER(info)));
  }
  self->record(is_video, info);
  return GST_PAD_PROBE_OK;
}

void SoakPipeline::record(bool is_video, GstPadProbeInfo* info) {
  std::lock_guard<std::mutex> lock(mutex_);
  SinkRecord& r = is_video ? video_ : audio_;
  if ((info->type & GST_PAD_PROBE_TYPE_BUFFER) != 0) {
    GstBuffer* buffer = GST_PAD_PROBE_INFO_BUFFER(info);
    const GstClockTime pts = GST_BUFFER_PTS(buffer);
    r.pts.push_back(pts);
    r.end = GST_BUFFER_PTS_IS_VALID(buffer) && GST_BUFFER_DURATION_IS_VALID(buffer)
                ? pts + GST_BUFFER_DURATION(buffer)
                : GST_CLOCK_TIME_NONE;
    mix(&r.hash, reinterpret_cast<const uint8_t*>(&pts), sizeof pts);
    GstMapInfo map;
    if (gst_buffer_map(buffer, &map, GST_MAP_READ)) {
      r.bytes += map.size;
      mix(&r.hash, map.data, map.size);
      gst_buffer_unmap(buffer, &map);
    }
    ++r.buffers_total;
    changed_.notify_all();
    return;
  }
  GstEvent* event = GST_PAD_PROBE_INFO_EVENT(info);
  switch (GST_EVENT_TYPE(event)) {
    case GST_EVENT_FLUSH_STOP:
      r.pts.clear();
      r.end = GST_CLOCK_TIME_NONE;
      r.bytes = 0;
      r.hash = SinkRecord().hash;
      r.eos = false;
      ++r.flush_stops;
      break;
    case GST_EVENT_CAPS: {
      GstCaps* caps = nullptr;
      gst_event_parse_caps(event, &caps);
      gst_structure_get_int(gst_caps_get_structure(caps, 0), "rate", &r.rate);
      break;
    }
    case GST_EVENT_SEGMENT:
      gst_event_copy_segment(event, &r.segment);
      break;
    case GST_EVENT_EOS:
      r.eos = true;
      break;
    default:
      break;
  }
  changed_.notify_all();
}

long residentKiB() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  }
  return -1;
}

void copyDirectory(const std::string& from, const std::string& to) {
  ASSERT_EQ(g_mkdir_with_parents(to.c_str(), 0755), 0) << to;
  GDir* dir = g_dir_open(from.c_str(), 0, nullptr);
  ASSERT_NE(dir, nullptr) << "cannot list " << from;
  while (const gchar* name = g_dir_read_name(dir)) {
    const std::string source = from + "/" + name;
    if (!g_file_test(source.c_str(), G_FILE_TEST_IS_REGULAR)) continue;
    gchar* contents = nullptr;
    gsize length = 0;
    ASSERT_TRUE(g_file_get_contents(source.c_str(), &contents, &length, nullptr)) << source;
    const std::string target = to + "/" + name;
    EXPECT_TRUE(g_file_set_contents(target.c_str(), contents, gssize(length), nullptr)) << target;
    g_free(contents);
  }
  g_dir_close(dir);
}

std::string defaultModelDir() {
  const char* data = g_getenv("MIKETALK_DATA_DIR");
  EXPECT_NE(data, nullptr) << "MIKETALK_DATA_DIR is not set (meson test sets it)";
  const std::string dir = std::string(data != nullptr ? data : "") + "/models/default";
  EXPECT_TRUE(g_file_test((dir + "/manifest.ini").c_str(), G_FILE_TEST_IS_REGULAR))
      << "no default model in " << dir;
  return dir;
}

}  // namespace soak

namespace soak {
namespace {

std::vector<GstStructure*>& keptReports() {
  static std::vector<GstStructure*>* reports = new std::vector<GstStructure*>();
  return *reports;
}

}  // namespace

long liveObjects(std::string* report) {
  GList* tracers = gst_tracing_get_active_tracers();
  long count = -1;
  for (GList* l = tracers; l != nullptr; l = l->next) {
    if (std::strcmp(G_OBJECT_TYPE_NAME(l->data), "GstLeaksTracer") != 0) continue;
    GstStructure* live = nullptr;
    g_signal_emit_by_name(l->data, "get-live-objects", &live);
    const GValue* list = live != nullptr ? gst_structure_get_value(live, "live-objects-list") : nullptr;
    count = list != nullptr ? long(gst_value_list_get_size(list)) : 0;
    if (report != nullptr && list != nullptr) {
      for (guint k = 0; k < gst_value_list_get_size(list); ++k) {
        gchar* text = gst_structure_to_string(gst_value_get_structure(gst_value_list_get_value(list, k)));
        *report += std::string(text) + "\n";
        g_free(text);
      }
    }
    // Not freed: GStreamer 1.22's leaks tracer puts the objects into the
    // structure without taking a reference, so freeing it would unref (and
    // destroy) live objects. Kept reachable so that LeakSanitizer does not
    // count it either.
    if (live != nullptr) keptReports().push_back(live);
  }
  g_list_free_full(tracers, gst_object_unref);
  return count;
}

}  // namespace soak
