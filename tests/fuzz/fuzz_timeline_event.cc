// SPDX-License-Identifier: LGPL-2.1-or-later
// libFuzzer harness of the miketalk/utterance wire format (gst/timeline-event.h):
// the input is a serialized GstStructure string, as gst_structure_to_string()
// writes it. Whatever GStreamer parses from it, parseUtteranceStructure()
// rejects with a message or accepts a timeline that survives an exact round
// trip through utteranceStructureNew().
#include <gst/gst.h>

#include <cstdint>
#include <cstdlib>
#include <string>

#include "timeline-event.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  gst_init(nullptr, nullptr);
  return 0;
}

namespace {

bool sameTimeline(const miketalk::UtteranceTimeline& a, const miketalk::UtteranceTimeline& b) {
  if (a.id != b.id || a.voice != b.voice || a.phone_set != b.phone_set || a.sample_rate != b.sample_rate ||
      a.samples != b.samples || a.phones.size() != b.phones.size() || a.words.size() != b.words.size() ||
      a.accents.size() != b.accents.size()) {
    return false;
  }
  for (size_t k = 0; k < a.phones.size(); ++k) {
    if (a.phones[k].name != b.phones[k].name || a.phones[k].start_ns != b.phones[k].start_ns ||
        a.phones[k].end_ns != b.phones[k].end_ns) {
      return false;
    }
  }
  for (size_t k = 0; k < a.words.size(); ++k) {
    if (a.words[k].text != b.words[k].text || a.words[k].start_ns != b.words[k].start_ns ||
        a.words[k].end_ns != b.words[k].end_ns) {
      return false;
    }
  }
  for (size_t k = 0; k < a.accents.size(); ++k) {
    if (a.accents[k].label != b.accents[k].label || a.accents[k].word != b.accents[k].word ||
        a.accents[k].start_ns != b.accents[k].start_ns || a.accents[k].end_ns != b.accents[k].end_ns) {
      return false;
    }
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);  // NUL-terminated copy
  GstStructure* s = gst_structure_from_string(text.c_str(), nullptr);
  if (s == nullptr) return 0;
  miketalk::UtteranceTimeline timeline;
  GstClockTime start = 0;
  std::string error;
  const bool ok = miketalk::parseUtteranceStructure(s, &timeline, &start, &error);
  gst_structure_free(s);
  if (!ok) {
    if (error.empty()) std::abort();  // a rejection must say why
    return 0;
  }
  GstStructure* again = miketalk::utteranceStructureNew(timeline, start);
  miketalk::UtteranceTimeline round;
  GstClockTime round_start = 0;
  std::string round_error;
  if (!miketalk::parseUtteranceStructure(again, &round, &round_start, &round_error)) std::abort();
  gst_structure_free(again);
  if (round_start != start || !sameTimeline(timeline, round)) std::abort();
  return 0;
}
