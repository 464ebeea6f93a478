// SPDX-License-Identifier: LGPL-2.1-or-later
// The brows: a small raise on each pitch-accented word, rising over kRiseNs
// to start at the word (brow raises come with pitch accents and lead them
// slightly: Flecha-Garcia, "Eyebrow raises in dialogue and their relation to
// discourse structure, utterance function and pitch accents in English",
// Speech Communication 52, 2010), held through the word and falling over
// kFallNs after it. The raise's height is kMinPeak..kMaxPeak of the model's
// raised brows, from a hash of the seed and the word's time. Raises that
// overlap merge (the brows stay up between close accents).
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>

#include "face/pulse.h"

namespace miketalk::face {

class BrowPlanner {
 public:
  static constexpr int64_t kRiseNs = 150000000;
  static constexpr int64_t kFallNs = 300000000;
  static constexpr double kMinPeak = 0.6;
  static constexpr double kMaxPeak = 0.9;

  explicit BrowPlanner(uint64_t seed) : seed_(seed) {}

  // A raise for the accented word [word_start, word_end); never starts
  // before `now_ns` (the frames before it are out already).
  void addAccentedWord(int64_t word_start_ns, int64_t word_end_ns, int64_t now_ns);

  // Raise 0..1 at t_ns: the highest of the raises there.
  double browAt(int64_t t_ns) const;
  const std::deque<Pulse>& raises() const { return raises_; }
  static constexpr size_t kHistory = 32;

 private:
  uint64_t seed_;
  std::deque<Pulse> raises_;  // in order of start
};

}  // namespace miketalk::face
