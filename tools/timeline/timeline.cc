// SPDX-License-Identifier: LGPL-2.1-or-later
// miketalk-timeline: a label file's timeline as the project's JSON, WebVTT or
// SRT word cues, or Rhubarb Lip Sync TSV/JSON mouth cues (docs/speechalign.md).
//
// Usage: miketalk-timeline --labels FILE [--labels-format F] --to json|webvtt|srt|rhubarb-tsv|rhubarb-json
//        [--duration SECONDS] [--out FILE]
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>

#include "align/decimal_time.h"
#include "align/label_formats.h"
#include "align/timeline_writers.h"
#include "common/error.h"

namespace {

int usage(const char* argv0) {
  std::fprintf(stderr,
               "usage: %s --labels FILE [--labels-format F] --to json|webvtt|srt|rhubarb-tsv|rhubarb-json "
               "[--duration SECONDS] [--out FILE]\n",
               argv0);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string labels, format = "auto", to, duration, out;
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
    if (!ok) return usage(argv[0]);
  }
  if (labels.empty() || to.empty()) return usage(argv[0]);
  try {
    auto f = miketalk::labelFormatFromName(format);
    if (!f)
      throw miketalk::Error("--labels-format '" + format + "' is not one of " + miketalk::labelFormatNames());
    miketalk::WrittenTimeline t;
    t.track = miketalk::readLabelFile(labels, *f);
    for (const auto& p : t.track.phones)
      t.duration_ns = std::max(t.duration_ns, p.end_ns == miketalk::kOpenEnd ? p.start_ns : p.end_ns);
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
