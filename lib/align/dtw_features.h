// SPDX-License-Identifier: LGPL-2.1-or-later
// The features DTW compares: mel cepstra from PocketSphinx's own front end
// (sphinxbase's fe_*, the MFCCs its acoustic models are trained on), at a
// fixed frame rate in time whatever the sample rate, so that a 16 kHz
// recording and a 32 kHz rendering give frames of the same length and the
// same mel range. Each cepstrum is mean-normalised over the signal (CMN:
// the channel and the speaker's average spectrum drop out) and c0 (energy)
// scaled down, and first differences are appended (the shape of the
// spectrum's change, which carries the phone boundaries).
#pragma once

#include <cstdint>

#include "align/dtw_core.h"

namespace miketalk {

struct DtwFeatureGeometry {
  int frame_rate = 100;              // frames per second (PocketSphinx's -frate)
  double window_seconds = 0.025625;  // PocketSphinx's -wlen
  // The centre of frame k lies at (k * rate / frame_rate + window/2) samples.
  double frameCentreSeconds(double k) const { return k / frame_rate + window_seconds / 2; }
  double framePosition(double seconds) const { return (seconds - window_seconds / 2) * frame_rate; }
};

// Features of `count` S16 samples at `sample_rate`. `upper_hz` is the top of
// the mel filters: the same on both sides of a comparison (the lower
// Nyquist of the two decides it: dtwUpperHz). Throws miketalk::Error when
// the front end refuses its settings.
FeatureFrames dtwFeatures(const int16_t* samples, int64_t count, int sample_rate, double upper_hz,
                          const DtwFeatureGeometry& geometry = {});

// The mel filters' top for two signals: PocketSphinx's 6855.5 Hz, below
// both Nyquist frequencies.
double dtwUpperHz(int rate_a, int rate_b);

}  // namespace miketalk
