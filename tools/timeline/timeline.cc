// SPDX-License-Identifier: LGPL-2.1-or-later
// miketalk-timeline: the timeline of a label file, of a text (spoken by
// festivalsrc) or of a recording and its transcript (aligned by speechalign),
// as the project's JSON, WebVTT or SRT word cues, or Rhubarb Lip Sync
// TSV/JSON mouth cues (docs/speechalign.md). Text and recordings go through
// the plugin's own elements, so the timings are exactly what vismorph would
// be given.
//
// Usage: miketalk-timeline (--labels FILE [--labels-format F] | --text TEXT [--voice V] |
//        --audio FILE (--transcript FILE | --transcript-text TEXT))
//        --to json|webvtt|srt|rhubarb-tsv|rhubarb-json [--duration SECONDS] [--out FILE]
#include <gst/gst.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>

#include "align/decimal_time.h"
#include "align/label_formats.h"
#include "align/timeline_writers.h"
#include "common/error.h"
#include "timeline-event.h"

namespace {

int usage(const char* argv0) {
  std::fprintf(stderr,
               "usage: %s (--labels FILE [--labels-format F] | --text TEXT [--voice V] | --audio FILE "
               "(--transcript FILE | --transcript-text TEXT))\n"
               "       --to json|webvtt|srt|rhubarb-tsv|rhubarb-json [--duration SECONDS] [--out FILE]\n",
               argv0);
  return 2;
}

// Runs `launch` (its element `src` or `align` given `properties` first) to
// EOS and gathers every miketalk/utterance message on its bus, at its place
// in the stream. Warnings go to stderr (the element says which utterance
// and why); an error throws.
miketalk::WrittenTimeline runPipeline(const std::string& launch,
                                      const std::vector<std::pair<std::string, std::string>>& properties,
                                      const char* element) {
  GError* error = nullptr;
  GstElement* pipeline = gst_parse_launch(launch.c_str(), &error);
  if (pipeline == nullptr) {
    std::string m = error != nullptr ? error->message : "unknown";
    g_clear_error(&error);
    throw miketalk::Error("cannot build the pipeline (" + m + "); is the miketalk plugin installed?");
  }
  g_clear_error(&error);  // a missing optional element is reported when it matters
  GstElement* e = gst_bin_get_by_name(GST_BIN(pipeline), element);
  for (const auto& p : properties) g_object_set(e, p.first.c_str(), p.second.c_str(), nullptr);
  gst_object_unref(e);
  miketalk::WrittenTimeline t;
  t.track.source = launch;
  GstBus* bus = gst_element_get_bus(pipeline);
  std::string failure;
  if (gst_element_set_state(pipeline, GST_STATE_PLAYING) == GST_STATE_CHANGE_FAILURE)
    failure = "the pipeline would not start";
  while (failure.empty()) {
    GstMessage* m = gst_bus_timed_pop(bus, GST_CLOCK_TIME_NONE);
    if (GST_MESSAGE_TYPE(m) == GST_MESSAGE_ELEMENT &&
        gst_structure_has_name(gst_message_get_structure(m), "miketalk/utterance")) {
      miketalk::UtteranceTimeline u;
      GstClockTime start = 0;
      std::string why;
      if (!miketalk::parseUtteranceStructure(gst_message_get_structure(m), &u, &start, &why))
        failure = "an utterance message could not be read: " + why;
      const auto at = static_cast<int64_t>(start);
      for (const auto& p : u.phones) {
        if (!t.track.phones.empty() && t.track.phones.back().phone == "pau" && p.name == "pau" &&
            t.track.phones.back().end_ns == at + p.start_ns)
          t.track.phones.back().end_ns = at + p.end_ns;  // one pause across the utterances' edges
        else
          t.track.phones.push_back({p.name, at + p.start_ns, at + p.end_ns, 0});
      }
      for (const auto& w : u.words) t.track.words.push_back({w.text, at + w.start_ns, at + w.end_ns});
      t.duration_ns = std::max(t.duration_ns, at + u.duration_ns());
    } else if (GST_MESSAGE_TYPE(m) == GST_MESSAGE_WARNING) {
      GError* w = nullptr;
      gst_message_parse_warning(m, &w, nullptr);
      std::fprintf(stderr, "miketalk-timeline: warning: %s\n", w->message);
      g_error_free(w);
    } else if (GST_MESSAGE_TYPE(m) == GST_MESSAGE_ERROR) {
      GError* err = nullptr;
      gst_message_parse_error(m, &err, nullptr);
      failure = err->message;
      g_error_free(err);
    } else if (GST_MESSAGE_TYPE(m) == GST_MESSAGE_EOS) {
      gst_message_unref(m);
      break;
    }
    gst_message_unref(m);
  }
  gst_element_set_state(pipeline, GST_STATE_NULL);
  gst_object_unref(bus);
  gst_object_unref(pipeline);
  if (!failure.empty()) throw miketalk::Error(failure);
  return t;
}

}  // namespace

int main(int argc, char** argv) {
  gst_init(&argc, &argv);
  std::string labels, format = "auto", to, duration, out, text, voice, audio, transcript, transcript_text;
  for (int i = 1; i < argc; ++i) {
    auto value = [&](std::string* v) {
      if (i + 1 >= argc) return false;
      *v = argv[++i];
      return true;
    };
    bool ok = false;
    if (!std::strcmp(argv[i], "--labels"))
      ok = value(&labels);
    else if (!std::strcmp(argv[i], "--labels-format"))
      ok = value(&format);
    else if (!std::strcmp(argv[i], "--to"))
      ok = value(&to);
    else if (!std::strcmp(argv[i], "--duration"))
      ok = value(&duration);
    else if (!std::strcmp(argv[i], "--out"))
      ok = value(&out);
    else if (!std::strcmp(argv[i], "--text"))
      ok = value(&text);
    else if (!std::strcmp(argv[i], "--voice"))
      ok = value(&voice);
    else if (!std::strcmp(argv[i], "--audio"))
      ok = value(&audio);
    else if (!std::strcmp(argv[i], "--transcript"))
      ok = value(&transcript);
    else if (!std::strcmp(argv[i], "--transcript-text"))
      ok = value(&transcript_text);
    if (!ok) return usage(argv[0]);
  }
  const int inputs = !labels.empty() + !text.empty() + !audio.empty();
  if (inputs != 1 || to.empty()) return usage(argv[0]);
  if (!audio.empty() && transcript.empty() == transcript_text.empty()) return usage(argv[0]);
  try {
    miketalk::WrittenTimeline t;
    if (!labels.empty()) {
      auto f = miketalk::labelFormatFromName(format);
      if (!f)
        throw miketalk::Error("--labels-format '" + format + "' is not one of " + miketalk::labelFormatNames());
      t.track = miketalk::readLabelFile(labels, *f);
      for (const auto& p : t.track.phones)
        t.duration_ns = std::max(t.duration_ns, p.end_ns == miketalk::kOpenEnd ? p.start_ns : p.end_ns);
    } else if (!text.empty()) {
      std::vector<std::pair<std::string, std::string>> props = {{"text", text}};
      if (!voice.empty()) props.push_back({"voice", voice});
      t = runPipeline("festivalsrc name=src ! fakesink sync=false", props, "src");
    } else {
      // The element's own file checks (size, UTF-8) apply to --transcript.
      std::vector<std::pair<std::string, std::string>> props = {
          {transcript.empty() ? "transcript" : "transcript-location",
           transcript.empty() ? transcript_text : transcript}};
      if (!g_file_test(audio.c_str(), G_FILE_TEST_IS_REGULAR))
        throw miketalk::Error("the audio file cannot be opened", audio);
      gchar* uri = gst_filename_to_uri(audio.c_str(), nullptr);
      std::string launch = std::string("uridecodebin uri=\"") + uri +
                           "\" ! audioconvert ! audioresample ! speechalign name=align ! fakesink sync=false";
      g_free(uri);
      t = runPipeline(launch, props, "align");
    }
    if (!duration.empty()) {
      auto d = miketalk::parseDecimalSeconds(duration);
      if (!d) throw miketalk::Error("--duration '" + duration + "' is not a number of seconds");
      t.duration_ns = *d;
    }
    std::string text;
    if (to == "json")
      text = miketalk::writeTimelineJson(t);
    else if (to == "webvtt")
      text = miketalk::writeWebVtt(t);
    else if (to == "srt")
      text = miketalk::writeSrt(t);
    else if (to == "rhubarb-tsv")
      text = miketalk::writeRhubarbTsv(t);
    else if (to == "rhubarb-json")
      text = miketalk::writeRhubarbJson(t);
    else
      throw miketalk::Error("--to '" + to + "' is not one of json, webvtt, srt, rhubarb-tsv, rhubarb-json");
    if (out.empty()) {
      std::fwrite(text.data(), 1, text.size(), stdout);
    } else {
      std::ofstream o(out, std::ios::binary);
      o << text;
      if (!o) throw miketalk::Error("cannot write the output file", out);
    }
  } catch (const miketalk::Error& e) {
    std::fprintf(stderr, "miketalk-timeline: %s\n", e.describe().c_str());
    return 1;
  }
  return 0;
}
