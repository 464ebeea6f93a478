// SPDX-License-Identifier: LGPL-2.1-or-later
// The DTW core on constructed feature sequences whose warp is known: a base
// sequence of distinct vectors, each repeated a known number of times on
// either side, must come back exactly (every block boundary maps onto its
// block boundary), the band must bound the path, and an open end must stop
// where the query's prefix of the reference ends.
#include "align/dtw_core.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "common/error.h"

namespace {

using miketalk::DtwOptions;
using miketalk::FeatureFrames;

// `base` frames of `dims` values (fixed seed, so the test is the same each run).
std::vector<std::vector<float>> baseFrames(int count, int dims) {
  std::mt19937 rng(12);
  std::uniform_real_distribution<float> u(-1, 1);
  std::vector<std::vector<float>> out(count, std::vector<float>(dims));
  for (auto& f : out)
    for (auto& v : f) v = u(rng);
  return out;
}

// The base frames, frame k repeated repeats[k] times.
FeatureFrames warped(const std::vector<std::vector<float>>& base, const std::vector<int>& repeats) {
  FeatureFrames f;
  f.dims = static_cast<int>(base[0].size());
  for (size_t k = 0; k < repeats.size(); ++k)
    for (int r = 0; r < repeats[k]; ++r) f.values.insert(f.values.end(), base[k].begin(), base[k].end());
  return f;
}

// Start frame of each block.
std::vector<int64_t> blockStarts(const std::vector<int>& repeats) {
  std::vector<int64_t> out;
  int64_t at = 0;
  for (int r : repeats) {
    out.push_back(at);
    at += r;
  }
  return out;
}

TEST(DtwCore, AKnownWarpIsRecoveredExactly) {
  const auto base = baseFrames(40, 6);
  std::vector<int> ref_repeats, query_repeats;
  for (int k = 0; k < 40; ++k) {
    ref_repeats.push_back(1 + (k * 7) % 5);    // 1..5 frames per block
    query_repeats.push_back(1 + (k * 3) % 6);  // 1..6: stretched and squeezed
  }
  const FeatureFrames ref = warped(base, ref_repeats), query = warped(base, query_repeats);
  DtwOptions o;
  o.min_band = 40;
  const miketalk::DtwPath path = miketalk::dtwAlign(query, ref, o);
  EXPECT_EQ(path.cost, 0.0);
  EXPECT_EQ(path.ref_end, ref.frames());
  const auto rs = blockStarts(ref_repeats), qs = blockStarts(query_repeats);
  for (size_t k = 1; k < rs.size(); ++k) {
    // The boundary half-way between the block's first frame and the one
    // before lands half-way between the query block's.
    EXPECT_DOUBLE_EQ(miketalk::mapRefPosition(path, static_cast<double>(rs[k]) - 0.5),
                     static_cast<double>(qs[k]) - 0.5)
        << "block " << k;
  }
  // Every reference frame pairs only with query frames of its own block.
  for (size_t k = 0; k < rs.size(); ++k)
    for (int64_t j = rs[k]; j < rs[k] + ref_repeats[k]; ++j) {
      EXPECT_GE(path.first_query[j], qs[k]);
      EXPECT_LT(path.last_query[j], qs[k] + query_repeats[k]);
    }
  EXPECT_EQ(miketalk::mapRefPosition(path, -3.0), 0.0);
  EXPECT_EQ(miketalk::mapRefPosition(path, 1e9), static_cast<double>(query.frames() - 1));
}

TEST(DtwCore, TheBandBoundsThePath) {
  // The query holds the reference's first block for 60 frames: the true
  // warp leaves a band of 10 frames around the diagonal, so the path cannot
  // take it (its cost is then above 0) and stays in the band.
  const auto base = baseFrames(20, 4);
  std::vector<int> ref_repeats(20, 5), query_repeats(20, 5);
  query_repeats[0] = 60;
  const FeatureFrames ref = warped(base, ref_repeats), query = warped(base, query_repeats);
  DtwOptions o;
  o.min_band = 10;
  o.band_fraction = 0;
  const miketalk::DtwPath path = miketalk::dtwAlign(query, ref, o);
  EXPECT_GT(path.cost, 0.0);
  const double slope = static_cast<double>(ref.frames() - 1) / static_cast<double>(query.frames() - 1);
  for (int64_t j = 0; j < path.ref_end; ++j) {
    EXPECT_LE(std::abs(static_cast<double>(path.first_query[j]) * slope - static_cast<double>(j)), 11.0);
    EXPECT_LE(std::abs(static_cast<double>(path.last_query[j]) * slope - static_cast<double>(j)), 11.0);
  }
  // With a band wide enough the same warp is found exactly.
  o.min_band = 60;
  EXPECT_EQ(miketalk::dtwAlign(query, ref, o).cost, 0.0);
}

TEST(DtwCore, AnOpenEndStopsWhereThePrefixEnds) {
  const auto base = baseFrames(30, 5);
  std::vector<int> ref_repeats(30), query_repeats(18);
  for (int k = 0; k < 30; ++k) ref_repeats[k] = 2 + k % 3;
  for (int k = 0; k < 18; ++k) query_repeats[k] = 1 + (k * 5) % 4;
  const FeatureFrames ref = warped(base, ref_repeats), query = warped(base, query_repeats);
  DtwOptions o;
  o.min_band = 50;
  o.open_end = true;
  const miketalk::DtwPath path = miketalk::dtwAlign(query, ref, o);
  EXPECT_EQ(path.cost, 0.0);
  // The warp ends somewhere in block 17 of the reference (any frame of it
  // costs nothing); the boundary before it is exact.
  const auto rs = blockStarts(ref_repeats), qs = blockStarts(query_repeats);
  EXPECT_GT(path.ref_end, rs[17]);
  EXPECT_LE(path.ref_end, rs[17] + ref_repeats[17]);
  EXPECT_DOUBLE_EQ(miketalk::mapRefPosition(path, static_cast<double>(rs[17]) - 0.5),
                   static_cast<double>(qs[17]) - 0.5);
  // Closed, the same query must stretch over the whole reference: not free.
  o.open_end = false;
  EXPECT_GT(miketalk::dtwAlign(query, ref, o).cost, 0.0);
}

TEST(DtwCore, EmptyOrMismatchedInputIsRefused) {
  FeatureFrames a, b;
  a.dims = b.dims = 2;
  b.values = {1, 2, 3, 4};
  try {
    miketalk::dtwAlign(a, b, {});
    FAIL();
  } catch (const miketalk::Error& e) {
    EXPECT_EQ(std::string(e.what()), "time warping needs two non-empty signals");
  }
  a.dims = 4;
  a.values = {1, 2, 3, 4};
  try {
    miketalk::dtwAlign(a, b, {});
    FAIL();
  } catch (const miketalk::Error& e) {
    EXPECT_EQ(std::string(e.what()), "time warping needs features of the same size on both sides");
  }
}

}  // namespace
