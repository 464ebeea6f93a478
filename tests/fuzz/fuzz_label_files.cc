// SPDX-License-Identifier: LGPL-2.1-or-later
// libFuzzer harness of speechalign's label-file readers (lib/align/
// label_formats.h) and of the timeline they become (label_timeline.h): any
// input is refused with a miketalk::Error, or gives a sorted, non-overlapping
// track whose every slice is a timeline the planner's one rule accepts.
#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "align/label_formats.h"
#include "align/label_timeline.h"
#include "common/error.h"
#include "timeline/timeline_rules.h"

namespace {

void checkTrack(const miketalk::LabelTrack& track) {
  int64_t previous_end = 0;
  for (const miketalk::LabelPhone& p : track.phones) {
    if (p.start_ns < previous_end || p.end_ns <= p.start_ns) std::abort();
    previous_end = p.end_ns;
  }
  // Every slice of the audio the labels cover is a well-formed timeline.
  const miketalk::LabelTimeline timeline(track, 16000);
  const int64_t end = std::min<int64_t>(timeline.lastLabelEnd(), int64_t{16000} * 3600);
  const int64_t total = std::max<int64_t>(end, 1);
  for (int64_t begin : {int64_t{0}, total / 3}) {
    const miketalk::UtteranceTimeline u = timeline.slice(begin, total, 1, "fuzz");
    if (!miketalk::timelineShapeProblem(u).empty()) std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    miketalk::LabelFormat format = miketalk::detectLabelFormat(text, "<fuzz>");
    checkTrack(miketalk::parseLabels(text, "<fuzz>", format));
  } catch (const miketalk::Error&) {
  }
  return 0;
}
