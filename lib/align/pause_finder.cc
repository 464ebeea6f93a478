// SPDX-License-Identifier: LGPL-2.1-or-later
#include "align/pause_finder.h"

#include <algorithm>
#include <cmath>

namespace miketalk {

namespace {
constexpr double kFloorRms = 32.8;      // -60 dBFS of a 16-bit full scale
constexpr double kQuietFraction = 0.1;  // -20 dB under the loud frames
constexpr double kLoudPercentile = 0.95;
}  // namespace

PauseFinder::PauseFinder(int sample_rate) : frame_samples_(std::max(1, sample_rate / 100)) {}

void PauseFinder::add(const int16_t* samples, int64_t count) {
  for (int64_t i = 0; i < count; ++i) {
    partial_sum_ += static_cast<double>(samples[i]) * samples[i];
    if (++partial_count_ == frame_samples_) {
      frame_rms_.push_back(std::sqrt(partial_sum_ / frame_samples_));
      partial_sum_ = 0;
      partial_count_ = 0;
    }
  }
}

double PauseFinder::quietLevel() const {
  std::vector<double> sorted = frame_rms_;
  auto loud = sorted.begin() + static_cast<std::ptrdiff_t>(kLoudPercentile * (sorted.size() - 1));
  std::nth_element(sorted.begin(), loud, sorted.end());
  return std::max(kFloorRms, kQuietFraction * *loud);
}

bool PauseFinder::hasSpeech() const {
  if (frame_rms_.empty()) return false;
  const double quiet = quietLevel();
  return std::any_of(frame_rms_.begin(), frame_rms_.end(), [&](double r) { return r >= quiet; });
}

bool PauseFinder::endsInPause(int pause_ms) const {
  const size_t frames = static_cast<size_t>(std::max(1, pause_ms / 10));
  if (frame_rms_.size() < frames) return false;
  const double quiet = quietLevel();
  return std::all_of(frame_rms_.end() - static_cast<std::ptrdiff_t>(frames), frame_rms_.end(),
                     [&](double r) { return r < quiet; });
}

void PauseFinder::reset() {
  frame_rms_.clear();
  partial_sum_ = 0;
  partial_count_ = 0;
}

}  // namespace miketalk
