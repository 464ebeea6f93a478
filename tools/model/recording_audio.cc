// SPDX-License-Identifier: LGPL-2.1-or-later
#include "recording_audio.h"

#include <gst/app/gstappsink.h>
#include <gst/gst.h>

#include <cstring>
#include <mutex>

#include "common/error.h"

namespace miketalk {
namespace {

struct Decode {
  GstElement* pipeline = nullptr;
  GstElement* convert = nullptr;  // head of the audio branch
  std::mutex lock;                // guards samples and audio_linked
  std::vector<int16_t> samples;
  bool audio_linked = false;
};

void onPad(GstElement*, GstPad* pad, gpointer data) {
  auto* d = static_cast<Decode*>(data);
  GstCaps* caps = gst_pad_get_current_caps(pad);
  if (caps == nullptr) caps = gst_pad_query_caps(pad, nullptr);
  const bool audio = g_str_has_prefix(gst_structure_get_name(gst_caps_get_structure(caps, 0)), "audio/");
  gst_caps_unref(caps);
  std::lock_guard<std::mutex> g(d->lock);
  if (audio && !d->audio_linked) {
    GstPad* sink = gst_element_get_static_pad(d->convert, "sink");
    if (gst_pad_link(pad, sink) == GST_PAD_LINK_OK) d->audio_linked = true;
    gst_object_unref(sink);
    return;
  }
  // Video and further audio streams: decoded into nothing (a fakesink per pad).
  GstElement* sink = gst_element_factory_make("fakesink", nullptr);
  g_object_set(sink, "sync", FALSE, nullptr);
  gst_bin_add(GST_BIN(d->pipeline), sink);
  gst_element_sync_state_with_parent(sink);
  GstPad* sp = gst_element_get_static_pad(sink, "sink");
  gst_pad_link(pad, sp);
  gst_object_unref(sp);
}

// Every stream has its pad: without a sound stream the audio branch would
// never preroll nor see EOS, so the bus loop is told to stop.
void onNoMorePads(GstElement* src, gpointer data) {
  auto* d = static_cast<Decode*>(data);
  bool linked;
  {
    std::lock_guard<std::mutex> g(d->lock);
    linked = d->audio_linked;
  }
  if (!linked)
    gst_element_post_message(
        src, gst_message_new_application(GST_OBJECT(src), gst_structure_new_empty("no-sound")));
}

GstFlowReturn onSample(GstAppSink* sink, gpointer data) {
  auto* d = static_cast<Decode*>(data);
  GstSample* s = gst_app_sink_pull_sample(sink);
  if (s == nullptr) return GST_FLOW_EOS;
  GstMapInfo map;
  GstBuffer* b = gst_sample_get_buffer(s);
  if (gst_buffer_map(b, &map, GST_MAP_READ)) {
    std::lock_guard<std::mutex> g(d->lock);
    const size_t n = map.size / 2, old = d->samples.size();
    d->samples.resize(old + n);
    std::memcpy(d->samples.data() + old, map.data, n * 2);
    gst_buffer_unmap(b, &map);
  }
  gst_sample_unref(s);
  return GST_FLOW_OK;
}

}  // namespace

std::vector<int16_t> decodeRecordingAudio(const std::string& path) {
  if (!gst_is_initialized()) gst_init(nullptr, nullptr);
  GError* error = nullptr;
  gchar* uri = gst_filename_to_uri(path.c_str(), &error);
  if (uri == nullptr) {
    std::string m = error ? error->message : "bad path";
    g_clear_error(&error);
    throw Error("cannot name the recording as a URI (" + m + ")", path);
  }
  Decode d;
  d.pipeline = gst_pipeline_new("recording-audio");
  GstElement* src = gst_element_factory_make("uridecodebin", nullptr);
  d.convert = gst_element_factory_make("audioconvert", nullptr);
  GstElement* resample = gst_element_factory_make("audioresample", nullptr);
  GstElement* sink = gst_element_factory_make("appsink", nullptr);
  if (!src || !d.convert || !resample || !sink) {
    g_free(uri);
    throw Error(
        "GStreamer lacks uridecodebin, audioconvert, audioresample or appsink; install "
        "gstreamer1.0-plugins-base");
  }
  g_object_set(src, "uri", uri, nullptr);
  g_free(uri);
  GstCaps* caps =
      gst_caps_new_simple("audio/x-raw", "format", G_TYPE_STRING, "S16LE", "channels", G_TYPE_INT, 1, "rate",
                          G_TYPE_INT, kRecordingAudioRate, "layout", G_TYPE_STRING, "interleaved", nullptr);
  g_object_set(sink, "caps", caps, "sync", FALSE, nullptr);
  gst_caps_unref(caps);
  GstAppSinkCallbacks cb{};
  cb.new_sample = onSample;
  gst_app_sink_set_callbacks(GST_APP_SINK(sink), &cb, &d, nullptr);
  gst_bin_add_many(GST_BIN(d.pipeline), src, d.convert, resample, sink, nullptr);
  gst_element_link_many(d.convert, resample, sink, nullptr);
  g_signal_connect(src, "pad-added", G_CALLBACK(onPad), &d);
  g_signal_connect(src, "no-more-pads", G_CALLBACK(onNoMorePads), &d);

  GstBus* bus = gst_element_get_bus(d.pipeline);
  gst_element_set_state(d.pipeline, GST_STATE_PLAYING);
  std::string failure;
  bool no_sound = false;
  for (;;) {
    GstMessage* m = gst_bus_timed_pop_filtered(
        bus, GST_CLOCK_TIME_NONE,
        GstMessageType(GST_MESSAGE_EOS | GST_MESSAGE_ERROR | GST_MESSAGE_APPLICATION));
    const GstMessageType type = GST_MESSAGE_TYPE(m);
    if (type == GST_MESSAGE_ERROR) {
      GError* e = nullptr;
      gst_message_parse_error(m, &e, nullptr);
      failure = e->message;
      g_clear_error(&e);
    }
    gst_message_unref(m);
    if (type == GST_MESSAGE_EOS || type == GST_MESSAGE_ERROR || type == GST_MESSAGE_APPLICATION) break;
  }
  {
    std::lock_guard<std::mutex> g(d.lock);
    no_sound = !d.audio_linked;
  }
  gst_element_set_state(d.pipeline, GST_STATE_NULL);
  gst_object_unref(bus);
  gst_object_unref(d.pipeline);
  if (no_sound)
    throw Error(
        "the recording has no sound; record the speech with the video (the aligner needs it to find "
        "the phones)",
        path);
  if (!failure.empty())
    throw Error("GStreamer could not decode the recording's sound (" + failure +
                    "); check the file plays, or convert it (for example to MP4 with H.264 and AAC)",
                path);
  if (d.samples.empty())
    throw Error(
        "the recording has no sound; record the speech with the video (the aligner needs it to find "
        "the phones)",
        path);
  return std::move(d.samples);
}

}  // namespace miketalk
