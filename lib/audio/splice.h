// SPDX-License-Identifier: LGPL-2.1-or-later
// Joining a time-stretched stretch of audio to the original around it: where
// two signals line up best (normalised cross-correlation) and a raised-cosine
// crossfade between them. SoundTouch stretches; it cannot say where in its
// output a given input sample ended up, nor make its first and last output
// samples continue the neighbouring original audio, so these few lines do.
#pragma once

#include <cstdint>
#include <vector>

namespace miketalk {

// The offset in [lo, hi] of `moving` at which moving[offset + i] best matches
// fixed[fixed_at + i] for i in [0, length), by normalised cross-correlation
// with a small pull towards `preferred` (ties and silence go there). Offsets
// whose window leaves either signal are skipped; returns preferred when none fits.
int64_t bestAlignment(const std::vector<float>& fixed, int64_t fixed_at, const std::vector<float>& moving,
                      int64_t lo, int64_t hi, int64_t preferred, int64_t length);

// Weight of the second signal at step i of a crossfade of `length` steps:
// 0 at i = 0 and 1 at i = length - 1, strictly between in between, rising
// as a raised cosine (equal-gain for correlated signals, which these are).
float crossfadeWeight(int64_t i, int64_t length);

}  // namespace miketalk
