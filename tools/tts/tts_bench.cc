// SPDX-License-Identifier: LGPL-2.1-or-later
// miketalk-tts-bench: how fast festivalsrc speaks. For each installed voice:
// the synthesis real-time factor (synthesis time / audio duration, pipeline
// festivalsrc ! fakesink sync=false, so the source runs as fast as Festival
// does) and the time from the PLAYING request to the first buffer, for one
// sentence and for 1 MB of text. Run inside `meson devenv -C <build>`.
#include <gst/gst.h>

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <sstream>
#include <string>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

const char* kSentence = "The quick brown fox jumps over the lazy dog.";
// About 30 s of speech in eight utterances: long enough that voice loading
// and pipeline start-up do not count.
const char* kParagraph =
    "MikeTalk is a text to audiovisual speech synthesizer. It converts input text into an audiovisual speech "
    "stream incorporating the head and mouth movements of a human speaker. The system uses a set of viseme "
    "images, one for each phoneme, and morphs between them with optical flow. Festival produces the audio "
    "and the "
    "phoneme timing. The video frames follow the timing of the audio. Each transition lasts as long as its "
    "diphone. A frame rate is chosen and every frame gets a morph parameter. The result looks like a person "
    "speaking the text.";

struct Measure {
  bool ok = false;
  double first_buffer_s = 0;  // PLAYING request to the first buffer at the sink
  double total_s = 0;         // PLAYING request to EOS (when run to the end)
  GstClockTime audio = 0;     // summed buffer durations
  int rate = 0;
  std::string error;
};

struct Probe {
  std::mutex mutex;
  std::condition_variable changed;
  bool first = false;
  Clock::time_point first_at;
  GstClockTime audio = 0;
};

GstPadProbeReturn onBuffer(GstPad*, GstPadProbeInfo* info, gpointer data) {
  Probe* p = static_cast<Probe*>(data);
  GstBuffer* b = GST_PAD_PROBE_INFO_BUFFER(info);
  std::lock_guard<std::mutex> lock(p->mutex);
  if (!p->first) {
    p->first = true;
    p->first_at = Clock::now();
    p->changed.notify_all();
  }
  if (GST_BUFFER_DURATION_IS_VALID(b)) p->audio += GST_BUFFER_DURATION(b);
  return GST_PAD_PROBE_OK;
}

Measure run(const std::string& text, const std::string& voice, bool to_end) {
  Measure m;
  GstElement* pipeline = gst_pipeline_new(nullptr);
  GstElement* src = gst_element_factory_make("festivalsrc", nullptr);
  GstElement* sink = gst_element_factory_make("fakesink", nullptr);
  if (!src || !sink) {
    m.error = "festivalsrc not found: run inside `meson devenv -C <build>`";
    return m;
  }
  g_object_set(src, "text", text.c_str(), "voice", voice.c_str(), nullptr);
  g_object_set(sink, "sync", FALSE, nullptr);
  gst_bin_add_many(GST_BIN(pipeline), src, sink, nullptr);
  gst_element_link(src, sink);
  Probe probe;
  GstPad* pad = gst_element_get_static_pad(sink, "sink");
  gst_pad_add_probe(pad, GST_PAD_PROBE_TYPE_BUFFER, onBuffer, &probe, nullptr);

  const Clock::time_point start = Clock::now();
  gst_element_set_state(pipeline, GST_STATE_PLAYING);
  GstBus* bus = gst_element_get_bus(pipeline);
  if (to_end) {
    GstMessage* msg = gst_bus_timed_pop_filtered(
        bus, GST_CLOCK_TIME_NONE, static_cast<GstMessageType>(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
    m.total_s = std::chrono::duration<double>(Clock::now() - start).count();
    if (GST_MESSAGE_TYPE(msg) == GST_MESSAGE_ERROR) {
      GError* e = nullptr;
      gst_message_parse_error(msg, &e, nullptr);
      m.error = e->message;
      g_error_free(e);
    }
    gst_message_unref(msg);
  } else {
    std::unique_lock<std::mutex> lock(probe.mutex);
    probe.changed.wait_for(lock, std::chrono::seconds(120), [&] { return probe.first; });
  }
  {
    std::lock_guard<std::mutex> lock(probe.mutex);
    m.ok = probe.first && m.error.empty();
    m.first_buffer_s = std::chrono::duration<double>(probe.first_at - start).count();
    m.audio = probe.audio;
  }
  GstCaps* caps = gst_pad_get_current_caps(pad);
  if (caps) {
    gst_structure_get_int(gst_caps_get_structure(caps, 0), "rate", &m.rate);
    gst_caps_unref(caps);
  }
  gst_element_set_state(pipeline, GST_STATE_NULL);
  gst_object_unref(pad);
  gst_object_unref(bus);
  gst_object_unref(pipeline);
  return m;
}

std::vector<std::string> installedVoices() {
  std::vector<std::string> voices;
  GstElement* src = gst_element_factory_make("festivalsrc", nullptr);
  if (!src) return voices;
  gchar* list = nullptr;
  g_object_get(src, "voices", &list, nullptr);
  std::stringstream s(list ? list : "");
  for (std::string v; std::getline(s, v, ',');) voices.push_back(v);
  g_free(list);
  gst_object_unref(src);
  return voices;
}

}  // namespace

int main(int argc, char** argv) {
  gst_init(&argc, &argv);
  std::string megabyte;
  while (megabyte.size() < (1u << 20)) megabyte += std::string(kSentence) + " ";

  // The first festivalsrc in a process starts Festival (class init) and each
  // voice loads on its first use: measured once, cold, then warm.
  const Clock::time_point cold = Clock::now();
  std::vector<std::string> voices = installedVoices();
  const double init_s = std::chrono::duration<double>(Clock::now() - cold).count();
  if (voices.empty()) {
    std::fprintf(stderr,
                 "miketalk-tts-bench: no festivalsrc or no voice (run inside `meson devenv -C <build>`)\n");
    return 1;
  }
  std::printf("Festival start-up (first festivalsrc in the process): %.3f s\n\n", init_s);
  std::printf("%-24s %6s %10s %9s %9s %11s %14s %14s %14s\n", "voice", "rate", "load_s", "audio_s", "synth_s",
              "RTF", "x_real_time", "first_1sent_ms", "first_1MB_ms");
  int status = 0;
  for (const std::string& voice : voices) {
    Measure load = run(kSentence, voice, true);  // cold: loads the voice
    Measure paragraph = run(kParagraph, voice, true);
    Measure sentence = run(kSentence, voice, false);
    Measure big = run(megabyte, voice, false);
    if (!load.ok || !paragraph.ok || !sentence.ok || !big.ok) {
      std::fprintf(stderr, "%s: %s\n", voice.c_str(),
                   (load.error + paragraph.error + sentence.error + big.error).c_str());
      status = 1;
      continue;
    }
    const double audio_s = static_cast<double>(paragraph.audio) / GST_SECOND;
    std::printf("%-24s %6d %10.3f %9.2f %9.3f %11.4f %14.1f %14.1f %14.1f\n", voice.c_str(), paragraph.rate,
                load.total_s, audio_s, paragraph.total_s, paragraph.total_s / audio_s,
                audio_s / paragraph.total_s, sentence.first_buffer_s * 1e3, big.first_buffer_s * 1e3);
  }
  std::printf(
      "\nRTF = synthesis time / audio duration (below 1 is faster than real time); load_s: the first\n"
      "sentence with the voice, loading included; first_*: PLAYING request to the first buffer, voice "
      "loaded.\n");
  return status;
}
