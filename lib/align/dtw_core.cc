// SPDX-License-Identifier: LGPL-2.1-or-later
#include "align/dtw_core.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/error.h"

namespace miketalk {

namespace {

float distance(const float* a, const float* b, int dims) {
  float s = 0;
  for (int k = 0; k < dims; ++k) {
    const float d = a[k] - b[k];
    s += d * d;
  }
  return std::sqrt(s);
}

enum Step : uint8_t { kNone = 0, kDiagonal, kQueryOnly, kRefOnly };

}  // namespace

DtwPath dtwAlign(const FeatureFrames& query, const FeatureFrames& reference, const DtwOptions& options) {
  const int64_t n = query.frames(), m = reference.frames();
  if (n == 0 || m == 0) throw Error("time warping needs two non-empty signals");
  if (query.dims != reference.dims) throw Error("time warping needs features of the same size on both sides");
  const auto w = std::max<int64_t>(
      options.min_band, static_cast<int64_t>(options.band_fraction * static_cast<double>(std::max(n, m))));
  // Row i (query frame) visits reference frames lo[i]..hi[i], around the
  // diagonal from (0, 0) to (n-1, m-1), or around j = i for an open end.
  std::vector<int64_t> lo(static_cast<size_t>(n)), hi(static_cast<size_t>(n)), at(static_cast<size_t>(n) + 1);
  at[0] = 0;
  for (int64_t i = 0; i < n; ++i) {
    const double c =
        options.open_end
            ? static_cast<double>(i)
            : (n > 1 ? static_cast<double>(i) * static_cast<double>(m - 1) / static_cast<double>(n - 1)
                     : static_cast<double>(m - 1));
    lo[i] = std::max<int64_t>(0, static_cast<int64_t>(std::floor(c)) - w);
    hi[i] = std::min<int64_t>(m - 1, static_cast<int64_t>(std::ceil(c)) + w);
    if (i == 0) lo[i] = 0;
    if (i + 1 == n && !options.open_end) hi[i] = m - 1;
    at[i + 1] = at[i] + (hi[i] - lo[i] + 1);
  }
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::vector<uint8_t> steps(static_cast<size_t>(at[n]), kNone);
  // Two rows of accumulated cost, indexed by reference frame.
  std::vector<double> prev(static_cast<size_t>(m), kInf), cur(static_cast<size_t>(m), kInf);
  for (int64_t i = 0; i < n; ++i) {
    const float* q = query.frame(i);
    for (int64_t j = lo[i]; j <= hi[i]; ++j) {
      const double d = distance(q, reference.frame(j), query.dims);
      double best = kInf;
      uint8_t step = kNone;
      if (i == 0 && j == 0) {
        best = d;
        step = kDiagonal;  // the start
      } else {
        if (i > 0 && j > 0 && j - 1 >= lo[i - 1] && j - 1 <= hi[i - 1] && prev[j - 1] + 2 * d < best) {
          best = prev[j - 1] + 2 * d;
          step = kDiagonal;
        }
        if (i > 0 && j >= lo[i - 1] && j <= hi[i - 1] && prev[j] + d < best) {
          best = prev[j] + d;
          step = kQueryOnly;
        }
        if (j > lo[i] && cur[j - 1] + d < best) {
          best = cur[j - 1] + d;
          step = kRefOnly;
        }
      }
      cur[j] = best;
      steps[static_cast<size_t>(at[i] + j - lo[i])] = step;
    }
    if (i > 0)
      for (int64_t j = lo[i - 1]; j <= hi[i - 1]; ++j) prev[j] = kInf;
    std::swap(prev, cur);
  }
  // prev holds the last row.
  int64_t end = m - 1;
  if (options.open_end) {
    double best = kInf;
    for (int64_t j = lo[n - 1]; j <= hi[n - 1]; ++j) {
      const double c = prev[j] / static_cast<double>(n + j + 1);
      if (c < best) {
        best = c;
        end = j;
      }
    }
  }
  if (end < lo[n - 1] || end > hi[n - 1] || !std::isfinite(prev[end]))
    throw Error("time warping found no path inside its band (the signals' lengths are too far apart)");
  DtwPath path;
  path.ref_end = end + 1;
  path.cost = prev[end];
  path.mean_cost = path.cost / static_cast<double>(n + end + 1);
  path.first_query.assign(static_cast<size_t>(end + 1), n);
  path.last_query.assign(static_cast<size_t>(end + 1), -1);
  int64_t i = n - 1, j = end;
  while (true) {
    path.first_query[j] = std::min(path.first_query[j], i);
    path.last_query[j] = std::max(path.last_query[j], i);
    if (i == 0 && j == 0) break;
    const uint8_t s = steps[static_cast<size_t>(at[i] + j - lo[i])];
    if (s == kDiagonal) {
      --i;
      --j;
    } else if (s == kQueryOnly) {
      --i;
    } else if (s == kRefOnly) {
      --j;
    } else {
      throw Error("time warping lost its path (a cell with no step)");
    }
  }
  return path;
}

double mapRefPosition(const DtwPath& path, double ref_position) {
  const auto last = path.ref_end - 1;
  if (ref_position <= 0) return static_cast<double>(path.first_query[0]);
  if (ref_position >= static_cast<double>(last)) return static_cast<double>(path.last_query[last]);
  const auto j = static_cast<int64_t>(std::floor(ref_position));
  const double a = ref_position - static_cast<double>(j);
  const auto from = static_cast<double>(path.last_query[j]);
  const auto to = static_cast<double>(path.first_query[j + 1]);
  return from + a * (to - from);
}

}  // namespace miketalk
