// SPDX-License-Identifier: LGPL-2.1-or-later
// The expression compositor's head warp done by parts (expression_compositor.cc,
// moveHead): the same bytes as warping the premultiplied head and what is
// behind it with cv::warpAffine (bilinear, constant 0 border) and compositing
// them over the background (head_composite.h), for less work.
//
// cv::warpAffine computes a fixed-point map per destination pixel (10-bit
// coordinates, rounded to 1/32 px) and remaps through it; this computes that
// map once, by the same integer formula, and remaps parts of it with
// cv::remap (whose result per pixel depends only on the pixel's map entry, so
// a part gives the bytes the whole would). Each 16 x 16 block of the
// destination is classed by what its source footprint holds:
//  - clear: only background (matte 0, frame = background) or the border: the
//    warped head and what is behind it cancel exactly, the background stays;
//    nothing to do;
//  - solid: only matte 255 (nothing behind): the result is the warped colour,
//    one 3-channel remap straight into the frame;
//  - mixed (the outline): both remaps and the composite.
// Most of a head's box is solid or clear, and the outline is a thin band.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

namespace miketalk::morph {

// The head, premultiplied (head_composite.h), over one source box.
struct HeadSource {
  cv::Mat head;    // CV_8UC4: colour and matte
  cv::Mat behind;  // CV_8UC3
  cv::Mat colour;  // CV_8UC3: head's colour channels (the frame)
  // CV_32S, one row per source row, cols + 1 entries: prefix counts along
  // the row (any constant offset) of the pixels that are not clear (matte
  // > 0 or frame != background) and not solid (matte < 255).
  cv::Mat not_clear, not_solid;
};

// Per-frame workspaces (the map, the warped parts); one per thread.
struct HeadWarpWorkspace {
  cv::Mat map_xy, map_frac, warped, warped_behind;
  std::vector<int> adelta, bdelta;
};

// out (CV_8UC3, the background's crop of the destination box) = the head
// warped by `m` (2x3 CV_64F, source box -> destination box pixels, as
// cv::warpAffine takes it without WARP_INVERSE_MAP) over it.
void warpHeadOver(const HeadSource& src, const cv::Mat& m, cv::Mat& out, HeadWarpWorkspace& ws,
                  bool parallel);

// The per-row prefix counts for HeadSource from premultiplyHead()'s output
// and the background: n pixels of a row of `head`/`background` into entries
// 1..n of the counts, continuing from entry 0 as it is (0 for a whole row;
// the count so far when only the rest of a row changed). Vectorised; the
// same counts as headClassRowPlain (the unit tests compare them).
void headClassRow(const uint8_t* head, const uint8_t* background, int n, int32_t* not_clear,
                  int32_t* not_solid);
void headClassRowPlain(const uint8_t* head, const uint8_t* background, int n, int32_t* not_clear,
                       int32_t* not_solid);

}  // namespace miketalk::morph
