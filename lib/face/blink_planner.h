// SPDX-License-Identifier: LGPL-2.1-or-later
// When the eyes blink: a renewal process of intervals drawn from a seeded
// generator, never shorter than kMinIntervalNs, with a mean of 3.5 s at rest
// and 2.3 s while speaking: the spontaneous blink rates Bentivoglio et al.
// measured in 150 healthy adults (Movement Disorders 12(6), 1997: 17 blinks a
// minute at rest, 26 in conversation). Blinks cluster at the pauses of speech
// (Cummins, "Gaze and blinking in dyadic conversation", Speech Communication
// 54, 2012; Nakano et al., Proc. R. Soc. B 276, 2009): a pause or a sentence
// end that comes when a blink is allowed takes the next blink with
// probability kPauseTakes / kSentenceEndTakes (and a blink drawn to come up
// to kCueReachNs before a cue waits for it, on the same coin), decided by a coin that is a
// hash of the seed and the cue's time, so the result does not depend on
// when the cue became known. Each blink closes in 100 ms, holds closed 40 ms
// and opens in 150 ms (the lid closes faster than it opens: Caffier et al.,
// Eur. J. Appl. Physiol. 89, 2003).
//
// Time only moves forward: advanceTo() commits the blinks that start by
// then; a cue or a speech span added later changes only what comes after
// the time reached.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <vector>

#include "face/pulse.h"
#include "face/random.h"

namespace miketalk::face {

enum class CueKind { kPause, kSentenceEnd };

class BlinkPlanner {
 public:
  static constexpr int64_t kMinIntervalNs = 1500000000;
  static constexpr double kRestMeanS = 3.5;
  static constexpr double kSpeakingMeanS = 2.3;
  static constexpr int64_t kClosingNs = 100000000;
  static constexpr int64_t kClosedNs = 40000000;
  static constexpr int64_t kOpeningNs = 150000000;
  static constexpr int64_t kDurationNs = kClosingNs + kClosedNs + kOpeningNs;
  static constexpr double kPauseTakes = 0.5;
  static constexpr double kSentenceEndTakes = 0.85;
  // A blink taken by a cue starts this long after it (the eyes close as the
  // voice stops, not before).
  static constexpr int64_t kCueDelayNs = 60000000;
  static constexpr int64_t kCueReachNs = 1000000000;

  // The first blink comes between 0.5 s and one rest mean after `origin_ns`.
  BlinkPlanner(uint64_t seed, int64_t origin_ns);

  // Speech in [start, end): intervals drawn inside it have the speaking mean.
  void addSpeech(int64_t start_ns, int64_t end_ns);
  void addCue(int64_t t_ns, CueKind kind);

  // Commits every blink that starts at or before t_ns (t below the time
  // reached: nothing).
  void advanceTo(int64_t t_ns);
  // Eyelid closure 0..1 at t_ns from the committed blinks.
  double closureAt(int64_t t_ns) const;

  // Start times of the committed blinks, in order; kept for the last
  // kHistory blinks only.
  static constexpr size_t kHistory = 64;
  const std::deque<int64_t>& starts() const { return starts_; }
  // Every committed blink since construction.
  uint64_t count() const { return count_; }

  static Pulse blinkAt(int64_t start_ns) { return {start_ns, kClosingNs, kClosedNs, kOpeningNs, 1.0}; }

 private:
  struct Cue {
    int64_t t_ns;
    CueKind kind;
  };
  bool speaking(int64_t t_ns) const;
  bool takes(const Cue& cue) const;
  void drawNext();

  uint64_t seed_;
  Random random_;
  int64_t now_;
  int64_t last_start_;
  int64_t planned_;
  std::vector<std::pair<int64_t, int64_t>> speech_;  // sorted by start
  std::vector<Cue> cues_;                            // sorted by time
  std::deque<int64_t> starts_;
  uint64_t count_ = 0;
};

}  // namespace miketalk::face
