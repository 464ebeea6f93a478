// SPDX-License-Identifier: LGPL-2.1-or-later
// Dynamic time warping of two feature sequences under a band constraint,
// and the map it gives from one sequence's frame boundaries to the other's.
// Hand-written: Debian 12 packages no C or C++ DTW library (OpenCV has none;
// the Python ones, dtw-python and fastdtw, are no use from a GStreamer
// element), and the DTW here is the textbook recurrence in a few lines: a
// Sakoe-Chiba band around the diagonal (so memory and time grow with the
// length times the band, not the length squared) and an open end for the
// piece of a long recording that holds only a prefix of the reference.
#pragma once

#include <cstdint>
#include <vector>

namespace miketalk {

// Frames of equal-length feature vectors, row-major (frames x dims).
struct FeatureFrames {
  int dims = 0;
  std::vector<float> values;
  int64_t frames() const { return dims > 0 ? static_cast<int64_t>(values.size()) / dims : 0; }
  const float* frame(int64_t i) const { return values.data() + i * dims; }
};

struct DtwOptions {
  // Half-width of the band, in frames: max(min_band, band_fraction * the
  // longer sequence's frames). Cells outside it are never visited.
  int64_t min_band = 100;
  double band_fraction = 0.25;
  // The reference may end anywhere (the query still runs to its end): the
  // best end is the one of lowest length-normalised cost. The band then
  // follows the query's own time (slope 1) instead of the diagonal.
  bool open_end = false;
};

struct DtwPath {
  // For each reference frame j up to `ref_end`, the first and last query
  // frame the path pairs with it (the path visits every reference frame).
  std::vector<int64_t> first_query, last_query;
  int64_t ref_end = 0;   // reference frames used (all of them unless open_end)
  double cost = 0;       // summed Euclidean distances along the path (diagonal steps count twice)
  double mean_cost = 0;  // cost / (query frames + ref_end): the distance of an average step
};

// Warps `query` (the recording) onto `reference` (the rendering whose
// times are known), symmetric step pattern (diagonal steps weigh twice a
// horizontal or vertical one, so no direction is favoured). Throws
// miketalk::Error when either is empty, their dims differ, or the band
// leaves no path.
DtwPath dtwAlign(const FeatureFrames& query, const FeatureFrames& reference, const DtwOptions& options);

// Where the boundary at `ref_position` (in reference frames, a frame's
// centre being an integer) falls on the query, in query frames: between the
// last query frame paired with the reference frame before it and the first
// paired with the one after, in the same proportion. Positions before the
// first or after the last frame are clamped to them.
double mapRefPosition(const DtwPath& path, double ref_position);

}  // namespace miketalk
