// SPDX-License-Identifier: LGPL-2.1-or-later
#include "timeline/lead_in.h"

#include <algorithm>

#include "timeline/output_clock.h"

namespace miketalk {

int64_t shortenLeadingPause(UtteranceTimeline& timeline, std::vector<int16_t>& samples,
                            const std::string& pause_phone, int64_t keep_samples) {
  if (timeline.phones.size() < 2 || timeline.phones[0].name != pause_phone || timeline.sample_rate <= 0)
    return 0;
  if (static_cast<int64_t>(samples.size()) != timeline.samples) return 0;
  // The pause's last whole sample: its end rounded down to samples.
  const int64_t pause_samples = static_cast<int64_t>(static_cast<__int128>(timeline.phones[0].end_ns) *
                                                     timeline.sample_rate / 1000000000);
  const int64_t cut = pause_samples - std::max<int64_t>(0, keep_samples);
  if (cut <= 0) return 0;

  // Every boundary moves by the change in duration_ns(), so the last phone
  // still ends exactly at the (rounded-down) duration.
  const int64_t before_ns = timeline.duration_ns();
  samples.erase(samples.begin(), samples.begin() + cut);
  timeline.samples -= cut;
  const int64_t shift = before_ns - timeline.duration_ns();
  for (size_t i = 0; i < timeline.phones.size(); ++i) {
    TimedPhone& p = timeline.phones[i];
    if (i > 0) p.start_ns -= shift;
    p.end_ns -= shift;
  }
  for (TimedWord& w : timeline.words) {
    w.start_ns = std::max<int64_t>(0, w.start_ns - shift);
    w.end_ns = std::max<int64_t>(0, w.end_ns - shift);
  }
  for (TimedAccent& a : timeline.accents) {
    a.start_ns = std::max<int64_t>(0, a.start_ns - shift);
    a.end_ns = std::max<int64_t>(0, a.end_ns - shift);
  }
  return cut;
}

}  // namespace miketalk
