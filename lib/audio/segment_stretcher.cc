// SPDX-License-Identifier: LGPL-2.1-or-later
// Segment time-stretching: SoundTouch (WSOLA, speech settings) does the
// stretching; this file makes each stretched segment exactly as long as
// planned and joins it to the original audio around it without a click.
//
// Per stretched segment [a, b) of n samples -> m samples:
//  1. SoundTouch stretches the segment at tempo n / m with up to kContextMs
//     of the original on either side, so its start-up and its flush fall
//     outside the segment. (SoundTouch 2.x's flush() returns the expected
//     count; which output sample belongs to which input sample is only
//     known to within its seek window, hence the rest.)
//  2. In that output, the segment starts where its first kFadeMs best match
//     x[a...] and ends where its last kFadeMs best match x[...b)
//     (normalised cross-correlation within kSearchMs of the nominal places).
//  3. The m output samples are SoundTouch's from the start, switching (one
//     kFadeMs crossfade, at the place where it costs least) to SoundTouch's
//     from end - m, so that they begin in phase with x[a] and end in phase
//     with x[b]; the switch moves the content by at most kSearchMs.
//  4. The first kFadeMs crossfade (raised cosine) from the original into
//     them, the last kFadeMs back into the original: output sample 0 is
//     x[a] and output sample m-1 is x[b-1].
// So every join between segments is one of the original signal's own
// sample-to-sample steps, and a pass-through neighbour stays byte-identical.
#include "audio/segment_stretcher.h"

#include <soundtouch/SoundTouch.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "audio/splice.h"
#include "common/error.h"

namespace miketalk {
namespace {

// soundstretch's -speech settings (SoundTouch's own recommendation for speech).
constexpr int kSequenceMs = 40;
constexpr int kSeekWindowMs = 15;
constexpr int kOverlapMs = 8;

constexpr int kContextMs = 50;
constexpr int kFadeMs = 8;
constexpr int kSearchMs = 15;  // how far SoundTouch may have moved a sample

int64_t ms(int rate, int milliseconds) { return static_cast<int64_t>(rate) * milliseconds / 1000; }

int16_t toSample(float v) {
  const float scaled = std::round(v * 32768.0f);
  return static_cast<int16_t>(std::clamp(scaled, -32768.0f, 32767.0f));
}

}  // namespace

struct SegmentStretcher::Impl {
  int rate = 0;
  soundtouch::SoundTouch touch;
  std::vector<int16_t> input;            // the whole input, for pass-through segments
  std::vector<float> x;                  // the whole input as float
  std::vector<float> stretched;          // SoundTouch's output of one window
  std::vector<float> y;                  // one segment's output
  std::vector<StretchRequest> segments;  // of the input begin() took
  size_t next_segment = 0;
  int64_t next_input = 0;  // where next_segment starts in x

  void runSoundTouch(int64_t w0, int64_t w1, double tempo) {
    touch.clear();
    touch.setTempo(tempo);
    touch.putSamples(x.data() + w0, static_cast<unsigned>(w1 - w0));
    touch.flush();
    stretched.resize(touch.numSamples());
    const unsigned got = touch.receiveSamples(stretched.data(), static_cast<unsigned>(stretched.size()));
    stretched.resize(got);
  }

  // Tiny segments (under two fades) get no SoundTouch: a crossfade from the
  // original continuing at the start to the original leading to the end.
  void crossfadeOnly(int64_t a, int64_t b, int64_t m) {
    const int64_t last = static_cast<int64_t>(x.size()) - 1;
    y.resize(static_cast<size_t>(m));
    for (int64_t j = 0; j < m; ++j) {
      const float w = crossfadeWeight(j, m);
      const float head = x[static_cast<size_t>(std::min(a + j, last))];
      const float tail = x[static_cast<size_t>(std::max<int64_t>(0, b - m + j))];
      y[static_cast<size_t>(j)] = (1.0f - w) * head + w * tail;
    }
  }

  void stretchOne(int64_t a, int64_t n, int64_t m) {
    const int64_t b = a + n;
    const int64_t total = static_cast<int64_t>(x.size());
    const int64_t fade = std::min({ms(rate, kFadeMs), n / 2, m / 4});
    if (fade < 2) {
      crossfadeOnly(a, b, m);
      return;
    }
    const int64_t search = ms(rate, kSearchMs);
    const int64_t w0 = std::max<int64_t>(0, a - ms(rate, kContextMs));
    const int64_t w1 = std::min(total, b + ms(rate, kContextMs));

    const double tempo = static_cast<double>(n) / static_cast<double>(m);
    runSoundTouch(w0, w1, tempo);
    const int64_t have = static_cast<int64_t>(stretched.size());

    // Where the segment starts and ends in SoundTouch's output.
    const int64_t start_nominal = std::llround(static_cast<double>(a - w0) / tempo);
    const int64_t start =
        bestAlignment(x, a, stretched, start_nominal - search, start_nominal + search, start_nominal, fade);
    const int64_t end_nominal = start + m - fade;
    const int64_t end =
        bestAlignment(x, b - fade, stretched, end_nominal - search, end_nominal + search, end_nominal, fade) +
        fade;
    const int64_t shift = end - (start + m);

    // The body: SoundTouch's samples from `start` up to a splice point, and
    // from `start + shift` after it, so that it begins in phase with x[a]
    // and ends in phase with x[b]. WSOLA lengthens voiced speech by whole
    // pitch periods, so in general the two differ by a fraction of a period
    // that has to slip somewhere: the splice goes where it costs least, where
    // the two agree best or the signal is quiet.
    auto sample = [&](int64_t at) {
      return at >= 0 && at < have ? stretched[static_cast<size_t>(at)] : 0.0f;
    };
    int64_t splice = m;  // no splice when shift == 0
    if (shift != 0) {
      double best = 1e300;
      for (int64_t p = fade; p + 2 * fade <= m; ++p) {
        double c = 0.0, e0 = 0.0, e1 = 0.0;
        for (int64_t i = 0; i < fade; ++i) {
          const double u = sample(start + p + i), v = sample(start + shift + p + i);
          c += u * v;
          e0 += u * u;
          e1 += v * v;
        }
        const double ncc = e0 > 1e-12 && e1 > 1e-12 ? c / std::sqrt(e0 * e1) : 1.0;
        const double cost = (1.0 - ncc) * std::sqrt((e0 + e1) / static_cast<double>(2 * fade));
        if (cost < best) {
          best = cost;
          splice = p;
        }
      }
      if (splice == m) splice = std::max<int64_t>(fade, m - 2 * fade);  // (segment too short to choose)
    }
    y.resize(static_cast<size_t>(m));
    for (int64_t j = 0; j < m; ++j) {
      const float before = sample(start + j);
      if (j < splice) {
        y[static_cast<size_t>(j)] = before;
      } else {
        const float after = sample(start + shift + j);
        const float w = j < splice + fade ? crossfadeWeight(j - splice, fade) : 1.0f;
        y[static_cast<size_t>(j)] = (1.0f - w) * before + w * after;
      }
    }
    // In from the original at the start, out into it at the end.
    for (int64_t j = 0; j < fade; ++j) {
      const float w = crossfadeWeight(j, fade);
      float& head = y[static_cast<size_t>(j)];
      head = (1.0f - w) * x[static_cast<size_t>(a + j)] + w * head;
      float& tail = y[static_cast<size_t>(m - fade + j)];
      tail = (1.0f - w) * tail + w * x[static_cast<size_t>(b - fade + j)];
    }
  }
};

SegmentStretcher::SegmentStretcher(int sample_rate) : impl_(std::make_unique<Impl>()) {
  if (sample_rate <= 0) {
    throw Error("sample rate " + std::to_string(sample_rate) + " Hz is not positive", "segment stretcher");
  }
  impl_->rate = sample_rate;
  impl_->touch.setSampleRate(static_cast<unsigned>(sample_rate));
  impl_->touch.setChannels(1);
  impl_->touch.setPitch(1.0);
  impl_->touch.setRate(1.0);
  impl_->touch.setSetting(SETTING_USE_QUICKSEEK, 0);
  impl_->touch.setSetting(SETTING_SEQUENCE_MS, kSequenceMs);
  impl_->touch.setSetting(SETTING_SEEKWINDOW_MS, kSeekWindowMs);
  impl_->touch.setSetting(SETTING_OVERLAP_MS, kOverlapMs);
}

SegmentStretcher::~SegmentStretcher() = default;

void SegmentStretcher::begin(const std::vector<int16_t>& in, const std::vector<StretchRequest>& segments) {
  int64_t covered = 0;
  for (size_t i = 0; i < segments.size(); ++i) {
    const StretchRequest& s = segments[i];
    if (s.in_samples < 0 || s.out_samples < 0) {
      throw Error("segment " + std::to_string(i) + " asks for " + std::to_string(s.in_samples) + " -> " +
                      std::to_string(s.out_samples) + " samples; counts must not be negative",
                  "segment stretcher");
    }
    if (s.in_samples == 0 && s.out_samples > 0) {
      throw Error("segment " + std::to_string(i) + " asks for " + std::to_string(s.out_samples) +
                      " samples from no input; a segment to stretch needs input samples",
                  "segment stretcher");
    }
    covered += s.in_samples;
  }
  if (covered != static_cast<int64_t>(in.size())) {
    throw Error("the segments cover " + std::to_string(covered) + " input samples but the input has " +
                    std::to_string(in.size()),
                "segment stretcher");
  }
  Impl& d = *impl_;
  d.input = in;
  d.x.resize(in.size());
  for (size_t i = 0; i < in.size(); ++i) d.x[i] = static_cast<float>(in[i]) / 32768.0f;
  d.segments = segments;
  d.next_segment = 0;
  d.next_input = 0;
}

bool SegmentStretcher::next(std::vector<int16_t>& out) {
  Impl& d = *impl_;
  if (d.next_segment >= d.segments.size()) return false;
  const StretchRequest& s = d.segments[d.next_segment++];
  const int64_t a = d.next_input;
  d.next_input += s.in_samples;
  if (s.out_samples == s.in_samples) {
    out.insert(out.end(), d.input.begin() + a, d.input.begin() + a + s.in_samples);
  } else if (s.out_samples > 0) {
    d.stretchOne(a, s.in_samples, s.out_samples);
    for (float v : d.y) out.push_back(toSample(v));
  }
  return true;
}

void SegmentStretcher::stretch(const std::vector<int16_t>& in, const std::vector<StretchRequest>& segments,
                               std::vector<int16_t>& out) {
  begin(in, segments);
  int64_t wanted = 0;
  for (const StretchRequest& s : segments) wanted += s.out_samples;
  out.reserve(out.size() + static_cast<size_t>(wanted));
  while (next(out)) {
  }
}

}  // namespace miketalk
