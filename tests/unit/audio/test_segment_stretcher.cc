// SPDX-License-Identifier: LGPL-2.1-or-later
// SegmentStretcher: exact lengths, byte-identical pass-through, joins without
// clicks, and its errors.
#include <gtest/gtest.h>

#include <random>

#include "audio/segment_stretcher.h"
#include "audio_test_util.h"
#include "common/error.h"

using miketalk::SegmentStretcher;
using miketalk::StretchRequest;

namespace {

constexpr int kRate = 16000;

// A harmonic vowel with some noise mixed in, so it has both structure and grit.
std::vector<int16_t> testSignal(size_t samples, unsigned seed) {
  std::vector<int16_t> x =
      audio_test::harmonicVowel(kRate, 130.0, static_cast<double>(samples) / kRate + 0.01);
  x.resize(samples);
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 300.0);
  for (auto& v : x) v = static_cast<int16_t>(std::clamp(v + noise(rng), -32768.0, 32767.0));
  return x;
}

std::vector<StretchRequest> randomSegments(std::mt19937& rng, int64_t* total_in) {
  static const double factors[] = {1.0, 1.0, 1.01, 1.1, 1.3, 1.5, 2.0, 3.5, 0.7, 0.0};
  std::vector<StretchRequest> segments;
  *total_in = 0;
  const int count = 1 + static_cast<int>(rng() % 12);
  for (int i = 0; i < count; ++i) {
    const int64_t n = rng() % 6 == 0 ? 1 + rng() % 60 : 200 + rng() % 4000;
    const double f = factors[rng() % 10];
    const int64_t m =
        f == 0.0 ? 0 : std::max<int64_t>(1, static_cast<int64_t>(n * f) + static_cast<int64_t>(rng() % 3));
    segments.push_back({n, m});
    *total_in += n;
  }
  return segments;
}

std::string errorOf(const std::vector<int16_t>& in, const std::vector<StretchRequest>& segments) {
  try {
    SegmentStretcher s(kRate);
    std::vector<int16_t> out;
    s.stretch(in, segments, out);
  } catch (const miketalk::Error& e) {
    return e.describe();
  }
  return "(no error)";
}

}  // namespace

TEST(SegmentStretcher, ExactLengthsForManySegmentCombinations) {
  std::mt19937 rng(4);
  SegmentStretcher stretcher(kRate);
  for (int iteration = 0; iteration < 150; ++iteration) {
    int64_t total_in = 0;
    const auto segments = randomSegments(rng, &total_in);
    const auto in = testSignal(static_cast<size_t>(total_in), iteration);
    int64_t wanted = 0;
    for (const auto& s : segments) wanted += s.out_samples;
    std::vector<int16_t> out = {1, 2, 3};  // appended to, not replaced
    stretcher.stretch(in, segments, out);
    ASSERT_EQ(static_cast<int64_t>(out.size()), 3 + wanted) << "iteration " << iteration;
    EXPECT_EQ(out[0], 1);
    EXPECT_EQ(out[2], 3);
  }
}

TEST(SegmentStretcher, OneSegmentAtATimeGivesTheSameSamplesAsTheWhole) {
  const auto in = testSignal(16000, 2);
  const std::vector<StretchRequest> segments = {{3000, 3000}, {2000, 3100}, {4000, 4000}, {1500, 2400},
                                                {500, 500},   {3000, 2200}, {2000, 2000}};
  SegmentStretcher whole(kRate), stepwise(kRate);
  std::vector<int16_t> expected, got;
  whole.stretch(in, segments, expected);
  stepwise.begin(in, segments);
  size_t steps = 0;
  int64_t wanted = 0;
  while (stepwise.next(got)) {
    wanted += segments[steps].out_samples;
    ++steps;
    ASSERT_EQ(static_cast<int64_t>(got.size()), wanted) << "after segment " << steps - 1;
  }
  EXPECT_EQ(steps, segments.size());
  EXPECT_FALSE(stepwise.next(got));
  EXPECT_EQ(got, expected);
}

TEST(SegmentStretcher, PassThroughSegmentsAreByteIdentical) {
  const auto in = testSignal(16000, 1);
  const std::vector<StretchRequest> segments = {{3000, 3000}, {2000, 3100}, {4000, 4000}, {1500, 2400},
                                                {500, 500},   {3000, 2200}, {2000, 2000}};
  SegmentStretcher stretcher(kRate);
  std::vector<int16_t> out;
  stretcher.stretch(in, segments, out);
  int64_t a = 0, o = 0;
  for (const auto& s : segments) {
    if (s.in_samples == s.out_samples) {
      for (int64_t j = 0; j < s.in_samples; ++j)
        ASSERT_EQ(out[o + j], in[a + j]) << "at input sample " << a + j;
    }
    a += s.in_samples;
    o += s.out_samples;
  }
  // Nothing to stretch: the whole output is the input.
  std::vector<int16_t> same;
  stretcher.stretch(in, {{16000, 16000}}, same);
  EXPECT_EQ(same, in);
}

TEST(SegmentStretcher, JoinsStepNoMoreThanTheSignalItself) {
  std::mt19937 rng(9);
  SegmentStretcher stretcher(kRate);
  int joins = 0;
  for (int iteration = 0; iteration < 60; ++iteration) {
    int64_t total_in = 0;
    const auto segments = randomSegments(rng, &total_in);
    const auto in = testSignal(static_cast<size_t>(total_in), 100 + iteration);
    std::vector<int16_t> out;
    stretcher.stretch(in, segments, out);
    const int own = audio_test::largestStep(in, 0, in.size());
    int64_t o = 0;
    for (size_t i = 0; i < segments.size(); ++i) {
      // (Dropping a segment, or squeezing it to one sample, joins samples
      // that were not neighbours: no guarantee there.)
      const bool whole = i > 0 && segments[i - 1].out_samples >= 2 && segments[i].out_samples >= 2;
      if (whole) {
        const int step = std::abs(out[o] - out[o - 1]);
        ASSERT_LE(step, own) << "join before segment " << i << ", iteration " << iteration;
        ++joins;
      }
      o += segments[i].out_samples;
    }
  }
  EXPECT_GT(joins, 200);
}

TEST(SegmentStretcher, StretchedSegmentsAreSmoothInside) {
  // Not only the joins: across a stretched segment (fades and SoundTouch's
  // own overlaps) no step exceeds the input's largest by more than 10%.
  const auto in = audio_test::harmonicVowel(kRate, 120.0, 1.0);
  const int own = audio_test::largestStep(in, 0, in.size());
  SegmentStretcher stretcher(kRate);
  for (double factor : {1.05, 1.5, 2.0, 3.0}) {
    const int64_t m = static_cast<int64_t>(4000 * factor);
    std::vector<int16_t> out;
    stretcher.stretch(in, {{6000, 6000}, {4000, m}, {6000, 6000}}, out);
    EXPECT_LE(audio_test::largestStep(out, 0, out.size()), own * 1.1) << factor;
  }
}

TEST(SegmentStretcher, Errors) {
  const auto in = testSignal(1000, 2);
  EXPECT_EQ(errorOf(in, {{600, 600}, {300, 300}}),
            "segment stretcher: the segments cover 900 input samples but the input has 1000");
  EXPECT_EQ(
      errorOf(in, {{1000, 1000}, {0, 10}}),
      "segment stretcher: segment 1 asks for 10 samples from no input; a segment to stretch needs input "
      "samples");
  EXPECT_EQ(errorOf(in, {{1000, -1}}),
            "segment stretcher: segment 0 asks for 1000 -> -1 samples; counts must not be negative");
  try {
    SegmentStretcher bad(0);
    FAIL() << "no error";
  } catch (const miketalk::Error& e) {
    EXPECT_EQ(e.describe(), "segment stretcher: sample rate 0 Hz is not positive");
  }
  // A zero-length segment that asks for nothing is fine.
  EXPECT_EQ(errorOf(in, {{1000, 1000}, {0, 0}}), "(no error)");
}

TEST(SegmentStretcher, ContentPlaysInOrder) {
  // A voiced glide (f0 100 -> 190 Hz) with noise, so that each 10 ms of it
  // is recognisable. For every 10 ms window of a stretched segment's output,
  // find the input position it matches best. WSOLA lengthens by going back:
  // each 40 ms sequence restarts up to 40 ms * (1 - 1/3) = 27 ms behind at
  // 3x. Anything further back (a splice that replays a syllable) fails.
  constexpr int kMaxReplayMs = 30;
  std::vector<int16_t> in(kRate);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 2000.0);
  double phase = 0.0;
  for (size_t i = 0; i < in.size(); ++i) {
    const double f0 = 100.0 + 90.0 * static_cast<double>(i) / in.size();
    phase += 2 * M_PI * f0 / kRate;
    double v = 0.0;
    for (int h = 1; h <= 12; ++h) v += std::sin(h * phase + 0.2 * h * h) / h;
    in[i] = static_cast<int16_t>(std::clamp(4000.0 * v + noise(rng), -32768.0, 32767.0));
  }
  SegmentStretcher stretcher(kRate);
  const int64_t window = kRate / 100;
  for (double factor : {1.1, 1.3, 2.0, 3.0}) {
    const int64_t a = 4000, n = 3200, m = static_cast<int64_t>(n * factor);
    std::vector<int16_t> out;
    stretcher.stretch(in, {{a, a}, {n, m}, {kRate - a - n, kRate - a - n}}, out);
    int64_t furthest = a;
    int matched = 0;
    for (int64_t j = 0; j + window <= m; j += window / 2) {
      double best = -2.0;
      int64_t where = 0;
      for (int64_t q = a - kRate / 20; q + window <= a + n + kRate / 20; ++q) {
        double c = 0, e0 = 0, e1 = 0;
        for (int64_t i = 0; i < window; ++i) {
          const double u = out[a + j + i], v = in[q + i];
          c += u * v;
          e0 += u * u;
          e1 += v * v;
        }
        const double ncc = c / std::sqrt(e0 * e1);
        if (ncc > best) {
          best = ncc;
          where = q;
        }
      }
      // Windows across a crossfade mix two places and match neither well.
      if (best < 0.95) continue;
      ++matched;
      EXPECT_GE(where, furthest - kRate * kMaxReplayMs / 1000)
          << "x" << factor << ": output " << j << " replays input " << where << " after " << furthest;
      furthest = std::max(furthest, where);
    }
    EXPECT_GE(furthest, a + n - 2 * window) << "x" << factor << ": the segment's end never played";
    EXPECT_GT(matched, static_cast<int>(m / window)) << "x" << factor;  // most windows are recognised
  }
}
