// SPDX-License-Identifier: LGPL-2.1-or-later
// Where each utterance of a stream lies, as a source has seen them, and
// where a seek restarts: a source re-synthesises from the utterance holding
// the seek point, skipping (chunking without synthesis) the ones before it.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

namespace miketalk {

struct KnownUtterance {
  uint64_t id = 0;    // the utterance's index in the text (SynthesizedUtterance timeline id)
  int64_t start = 0;  // stream sample offset of its first sample
  int64_t samples = 0;
};

struct RestartPoint {
  uint64_t skip = 0;  // utterances to skip (SynthesisRequest::skip_utterances)
  int64_t start = 0;  // stream sample offset of the first utterance the new request returns
};

class UtteranceLog {
 public:
  // Records an utterance when its id is beyond the last recorded one (an
  // utterance seen again after a seek is already known).
  void record(uint64_t id, int64_t start, int64_t samples);

  // Where to restart for a seek to stream sample `target`: at the known
  // utterance holding it, or after the last known one when it lies beyond
  // them (the caller then drops samples up to the target) or is not known
  // yet (nullopt: the sample rate is still unknown, so is the sample). The
  // utterances from the restart point on are forgotten: they are seen again.
  RestartPoint restartAt(std::optional<int64_t> target);

  const std::vector<KnownUtterance>& utterances() const { return known_; }

 private:
  std::vector<KnownUtterance> known_;  // in stream order
};

}  // namespace miketalk
