// SPDX-License-Identifier: LGPL-2.1-or-later
// The morph of two images along their two flows (paper 5.3-5.4), below the
// face model: forward warp of I0 along alpha*C0 and of I1 along
// (1-alpha)*C1 (Figure 6), the three-case blend, scanline hole filling and a
// 3x3 median. Morpher (morpher.h) runs it on a model's visemes; the bench and
// the tests run it on any two images and flows.
//
// Speed: only part of a face moves. MorphPair::prepare() finds, once per
// pair, the rectangle outside which the morph is exactly I0 for every alpha
// (no pixel moves or lands there and I0 == I1 there), and render() works
// inside it only. referenceMorph() in reference_morph.h is the plain
// full-frame version that the tests hold this one to, byte for byte.
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace miketalk::morph {

// Which source pixel a destination keeps when several land on it.
enum class CollisionRule {
  kLastWriteWins,  // Figure 6 as written: the later one in scan order
  kLargestMotion,  // the one that moves farther (a z-buffer: moving lips pass over still teeth)
};

// Where the 3x3 median of 5.4 applies.
enum class MedianScope {
  kNone,
  kFullFrame,  // every pixel, as the paper does
  kNoise,      // filled holes and pixels where the two warps disagree (docs/morph.md)
};

struct MorphOptions {
  CollisionRule collisions = CollisionRule::kLargestMotion;
  MedianScope median = MedianScope::kNoise;
  // kNoise: a pixel both warps cover is a median candidate when
  // min(alpha, 1-alpha) * max-channel |W0 - W1| exceeds this (grey levels).
  int disagreement = 24;
  // false: the region is the whole frame (the full-frame morph, for the bench).
  bool restrictToRegion = true;
};

// The alpha-independent data of one ordered pair: the region, the flows in
// fixed point and the source pixels packed with their collision priority.
// prepare() reuses its buffers, so a cache of MorphPairs allocates only when
// a region outgrows the largest one seen.
class MorphPair {
 public:
  // i0, i1: CV_8UC3 of one size; c0 = C_01 and c1 = C_10: CV_32FC2 of that
  // size, in pixels. Throws miketalk::Error on mismatched sizes or types or a
  // non-finite flow value. parallel: scan the flows in row stripes over
  // cv::parallel_for_ (same result).
  void prepare(const cv::Mat& i0, const cv::Mat& i1, const cv::Mat& c0, const cv::Mat& c1,
               const MorphOptions& options, bool parallel = false);

  bool empty() const { return size_.area() == 0; }
  cv::Size size() const { return size_; }
  // Outside it the morph is I0 for every alpha; may be empty.
  cv::Rect region() const { return region_; }
  const MorphOptions& options() const { return options_; }
  const cv::Mat& image0() const { return i0_; }
  const cv::Mat& image1() const { return i1_; }

 private:
  friend class MorphRenderer;
  struct Warp {
    std::vector<int16_t> flow;  // (dx, dy) per region pixel, 1/64 px
    std::vector<uint32_t> src;  // B | G<<8 | R<<16 | priority<<24 per region pixel
    int dyMin = 0, dyMax = 0;   // row offsets of landings at full strength
  };
  void pack(const cv::Mat& img, const cv::Mat& flow, Warp& w) const;

  cv::Size size_;
  cv::Rect region_;
  MorphOptions options_;
  cv::Mat i0_, i1_;  // shallow views of the caller's images
  Warp w0_, w1_;
};

// The intermediate images of one render, full frame, for Figure 7.
struct MorphStages {
  cv::Mat warp0, warp1;  // CV_8UC3 forward warps of I0 and I1
  cv::Mat hole0, hole1;  // CV_8U 255 where that warp left a hole
  cv::Mat blended;       // CV_8UC3 three-case blend, holes still unfilled (value 0)
  cv::Mat holes;         // CV_8U 255 where neither warp covers the pixel
  cv::Mat filled;        // CV_8UC3 after scanline filling, before the median
  cv::Mat medianed;      // CV_8U 255 where the median was applied
};

// Per-frame workspaces; grows to the largest region seen, then never
// allocates again. One per rendering thread.
class MorphRenderer {
 public:
  // Renders the morph at alpha into out (CV_8UC3 of the pair's size; created
  // only when its size or type differ, so a view of the caller's frame is
  // written in place). parallel: split rows over cv::parallel_for_.
  void render(const MorphPair& pair, double alpha, cv::Mat& out, bool parallel = false);

  // After render(): the stages of that frame.
  void stages(const MorphPair& pair, MorphStages& st) const;

 private:
  void warpBand(const MorphPair::Warp& w, int a, std::vector<uint32_t>& dst, int y0, int y1) const;
  void blendBand(int y0, int y1);
  void fillHoleRow(int y);
  void finishRows(const MorphPair& pair, cv::Mat& out, int y0, int y1) const;

  const MorphPair* pair_ = nullptr;
  int a_ = 0;
  std::vector<uint32_t> warp0_, warp1_;
  std::vector<uint8_t> pre_;    // BGR after blend and fill, region-sized
  std::vector<uint8_t> state_;  // per pixel: kHas0 | kHas1 | kMedian
  std::vector<uint8_t> med_;    // pre_ after the 3x3 median
  std::vector<uint8_t> rowWithoutPixels_, rowHasMarks_;
  bool anyMedian_ = false;
};

}  // namespace miketalk::morph
