// SPDX-License-Identifier: LGPL-2.1-or-later
#include "tts/utterance_log.h"

namespace miketalk {

void UtteranceLog::record(uint64_t id, int64_t start, int64_t samples) {
  if (known_.empty() || id > known_.back().id) known_.push_back({id, start, samples});
}

RestartPoint UtteranceLog::restartAt(std::optional<int64_t> target) {
  RestartPoint p;
  if (known_.empty()) return p;
  const KnownUtterance& last = known_.back();
  p.skip = last.id + 1;
  p.start = last.start + last.samples;
  if (target) {
    for (size_t i = 0; i < known_.size(); ++i) {
      if (*target < known_[i].start + known_[i].samples) {
        p.skip = known_[i].id;
        p.start = known_[i].start;
        known_.resize(i);
        break;
      }
    }
  }
  return p;
}

}  // namespace miketalk
