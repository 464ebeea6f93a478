// SPDX-License-Identifier: LGPL-2.1-or-later
// Signals and measurements for the segment stretcher tests.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace audio_test {

// A vowel-like voiced signal: harmonics of f0 shaped by three formant
// resonances (an /a/-like 700, 1200, 2600 Hz), with a slow amplitude swell.
std::vector<int16_t> harmonicVowel(int rate, double f0, double seconds, double peak = 12000.0);

// Largest |x[i+1] - x[i]| over [begin, end - 1).
int largestStep(const std::vector<int16_t>& x, size_t begin, size_t end);

// Fundamental frequency of x[begin, end) in Hz by normalised autocorrelation
// over lags for 60..400 Hz: the first lag whose correlation comes within 5%
// of the best (against octave errors), refined by a parabola through its
// neighbours. Returns 0 when nothing correlates (r < 0.5).
double estimatePitch(const std::vector<int16_t>& x, size_t begin, size_t end, int rate);

// Reads a 16-bit mono PCM RIFF WAVE file; empty on any problem.
std::vector<int16_t> readWav16(const std::string& path, int* rate);

}  // namespace audio_test
