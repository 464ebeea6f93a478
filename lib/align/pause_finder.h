// SPDX-License-Identifier: LGPL-2.1-or-later
// Where a long recording may be cut for piece-by-piece forced alignment: a
// stretch of quiet audio. No library here does speech/pause detection on
// raw samples without pulling in a recogniser's VAD state (PocketSphinx's VAD
// is what the aligner turns off), so this is a plain energy test: 10 ms
// frames, quiet when a frame's RMS is under a tenth (-20 dB) of the loud
// frames' level (the 95th percentile of the audio seen so far), and never
// counting a frame under an absolute floor (-60 dBFS) as speech.
#pragma once

#include <cstdint>
#include <vector>

namespace miketalk {

class PauseFinder {
 public:
  explicit PauseFinder(int sample_rate);

  // Takes the next samples of the stream.
  void add(const int16_t* samples, int64_t count);

  // True when the last `pause_ms` of what was added are all quiet frames.
  bool endsInPause(int pause_ms) const;

  // True when some frame added is not quiet (there was speech).
  bool hasSpeech() const;

  // Forgets the level history (a new piece starts).
  void reset();

 private:
  double quietLevel() const;  // under this a frame is quiet
  int frame_samples_;
  std::vector<double> frame_rms_;  // every whole frame added since reset()
  double partial_sum_ = 0;         // the frame being filled
  int partial_count_ = 0;
};

}  // namespace miketalk
