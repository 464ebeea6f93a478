// SPDX-License-Identifier: LGPL-2.1-or-later
// The head warp by parts (head_warp.h). The map is cv::warpAffine's own
// (OpenCV 4.x imgwarp.cpp, WarpAffineInvoker, bilinear): the inverse of the
// matrix in double, then per destination pixel X = (round((M1 y + M2) 1024)
// + 16 + round(M0 x 1024)) >> 5 and the same for Y, the integer part X >> 5
// and the fraction X & 31; the unit tests hold the result to cv::warpAffine,
// byte for byte, over runs of frames.
#include "morph/head_warp.h"

#include <algorithm>

#include <opencv2/core/hal/intrin.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "morph/head_composite.h"

namespace miketalk::morph {

namespace {

constexpr int kAbBits = 10, kAbScale = 1 << kAbBits;  // cv::warpAffine's coordinate precision
constexpr int kInterBits = 5, kInterTab = 1 << kInterBits;
static_assert(kInterBits == cv::INTER_BITS && kInterTab == cv::INTER_TAB_SIZE, "OpenCV's remap table");
constexpr int kRoundDelta = kAbScale / kInterTab / 2;
constexpr int kBlock = 16;  // rows and columns of a classed block

enum class Part { kClear, kSolid, kMixed };

struct Inverse {
  double m[6];
};

// As cv::warpAffine inverts a matrix given without WARP_INVERSE_MAP.
Inverse inverseOf(const cv::Mat& fwd) {
  Inverse r;
  double* M = r.m;
  for (int i = 0; i < 6; ++i) M[i] = fwd.at<double>(i / 3, i % 3);
  double D = M[0] * M[4] - M[1] * M[3];
  D = D != 0 ? 1. / D : 0;
  const double A11 = M[4] * D, A22 = M[0] * D;
  M[0] = A11;
  M[1] *= -D;
  M[3] *= -D;
  M[4] = A22;
  const double b1 = -M[0] * M[2] - M[1] * M[5];
  const double b2 = -M[3] * M[2] - M[4] * M[5];
  M[2] = b1;
  M[5] = b2;
  return r;
}

int count(const cv::Mat& prefix, int x0, int x1, int y0, int y1) {
  int n = 0;
  for (int y = y0; y < y1; ++y) {
    const int32_t* p = prefix.ptr<int32_t>(y);
    n += p[x1] - p[x0];
  }
  return n;
}

// Row y's X0 and Y0 of cv::warpAffine's map.
struct RowStart {
  int x, y;
};
inline RowStart rowStart(const Inverse& inv, int y) {
  const double* M = inv.m;
  return {cv::saturate_cast<int>((M[1] * y + M[2]) * kAbScale) + kRoundDelta,
          cv::saturate_cast<int>((M[4] * y + M[5]) * kAbScale) + kRoundDelta};
}

// What the block's source footprint (the 2 x 2 neighbourhoods of its map
// entries; the map is monotone in x and in y, so its corners bound it) holds.
Part classify(const HeadSource& s, const Inverse& inv, const HeadWarpWorkspace& ws, int x0, int x1, int y0,
              int y1) {
  int sx0 = 1 << 30, sx1 = -(1 << 30), sy0 = 1 << 30, sy1 = -(1 << 30);
  for (int y : {y0, y1 - 1}) {
    const RowStart r = rowStart(inv, y);
    for (int x : {x0, x1 - 1}) {
      const int X = ((r.x + ws.adelta[size_t(x)]) >> (kAbBits - kInterBits)) >> kInterBits;
      const int Y = ((r.y + ws.bdelta[size_t(x)]) >> (kAbBits - kInterBits)) >> kInterBits;
      sx0 = std::min(sx0, X);
      sx1 = std::max(sx1, X + 2);  // exclusive, with the right neighbour
      sy0 = std::min(sy0, Y);
      sy1 = std::max(sy1, Y + 2);
    }
  }
  const int cols = s.head.cols, rows = s.head.rows;
  const bool inside = sx0 >= 0 && sy0 >= 0 && sx1 <= cols && sy1 <= rows;
  const int cx0 = std::max(0, sx0), cx1 = std::min(cols, sx1), cy0 = std::max(0, sy0),
            cy1 = std::min(rows, sy1);
  // Outside the source the border is 0 for the head, its matte and what is
  // behind it alike: they cancel as the background does.
  if (cx0 >= cx1 || cy0 >= cy1 || count(s.not_clear, cx0, cx1, cy0, cy1) == 0) return Part::kClear;
  if (inside && count(s.not_solid, cx0, cx1, cy0, cy1) == 0) return Part::kSolid;
  return Part::kMixed;
}

// The map of `run` (destination box pixels) into its place in xy and frac.
void mapRun(const Inverse& inv, const HeadWarpWorkspace& ws, const cv::Rect& run, cv::Mat& xy,
            cv::Mat& frac) {
  constexpr int kShift = kAbBits - kInterBits;
  for (int y = run.y; y < run.br().y; ++y) {
    const RowStart r = rowStart(inv, y);
    short* e = xy.ptr<short>(y);
    uint16_t* f = frac.ptr<uint16_t>(y);
    const int* ad = ws.adelta.data();
    const int* bd = ws.bdelta.data();
    int x = run.x;
#if CV_SIMD
    // The same integer operations, a vector at a time (v_pack saturates as saturate_cast<short>).
    constexpr int lanes = cv::v_int16::nlanes;
    const cv::v_int32 rx = cv::vx_setall_s32(r.x), ry = cv::vx_setall_s32(r.y),
                      low = cv::vx_setall_s32(kInterTab - 1);
    for (; x + lanes <= run.br().x; x += lanes) {
      constexpr int half = cv::v_int32::nlanes;
      const cv::v_int32 X0 = (cv::vx_load(ad + x) + rx) >> kShift,
                        X1 = (cv::vx_load(ad + x + half) + rx) >> kShift;
      const cv::v_int32 Y0 = (cv::vx_load(bd + x) + ry) >> kShift,
                        Y1 = (cv::vx_load(bd + x + half) + ry) >> kShift;
      cv::v_store_interleave(e + 2 * x, cv::v_pack(X0 >> kInterBits, X1 >> kInterBits),
                             cv::v_pack(Y0 >> kInterBits, Y1 >> kInterBits));
      const cv::v_int32 F0 = ((Y0 & low) << kInterBits) + (X0 & low),
                        F1 = ((Y1 & low) << kInterBits) + (X1 & low);
      cv::v_store(f + x, cv::v_reinterpret_as_u16(cv::v_pack(F0, F1)));
    }
#endif
    for (; x < run.br().x; ++x) {
      const int X = (r.x + ad[x]) >> kShift;
      const int Y = (r.y + bd[x]) >> kShift;
      e[2 * x] = cv::saturate_cast<short>(X >> kInterBits);
      e[2 * x + 1] = cv::saturate_cast<short>(Y >> kInterBits);
      f[x] = uint16_t((Y & (kInterTab - 1)) * kInterTab + (X & (kInterTab - 1)));
    }
  }
}

}  // namespace

void headClassRowPlain(const uint8_t* head, const uint8_t* background, int n, int32_t* not_clear,
                       int32_t* not_solid) {
  for (int x = 0; x < n; ++x) {
    const uint8_t* h = head + 4 * x;
    const uint8_t* b = background + 3 * x;
    const bool clear = h[3] == 0 && h[0] == b[0] && h[1] == b[1] && h[2] == b[2];
    not_clear[x + 1] = not_clear[x] + !clear;
    not_solid[x + 1] = not_solid[x] + (h[3] != 255);
  }
}

void headClassRow(const uint8_t* head, const uint8_t* background, int n, int32_t* not_clear,
                  int32_t* not_solid) {
  int x = 0;
#if CV_SIMD
  // The classes a vector at a time (lanes of 0 or 1), then the running sums.
  constexpr int lanes = cv::v_uint8::nlanes;
  uint8_t nc[lanes], ns[lanes];
  const cv::v_uint8 zero = cv::vx_setzero_u8(), one = cv::vx_setall_u8(1), full = cv::vx_setall_u8(255);
  for (; x + lanes <= n; x += lanes) {
    cv::v_uint8 h0, h1, h2, h3, b0, b1, b2;
    cv::v_load_deinterleave(head + 4 * x, h0, h1, h2, h3);
    cv::v_load_deinterleave(background + 3 * x, b0, b1, b2);
    const cv::v_uint8 clear = (h3 == zero) & (h0 == b0) & (h1 == b1) & (h2 == b2);
    cv::v_store(nc, ~clear & one);
    cv::v_store(ns, ~(h3 == full) & one);
    int32_t c = not_clear[x], s = not_solid[x];
    for (int i = 0; i < lanes; ++i) {
      not_clear[x + i + 1] = c += nc[i];
      not_solid[x + i + 1] = s += ns[i];
    }
  }
#endif
  headClassRowPlain(head + 4 * x, background + 3 * x, n - x, not_clear + x, not_solid + x);
}

void warpHeadOver(const HeadSource& s, const cv::Mat& m, cv::Mat& out, HeadWarpWorkspace& ws, bool parallel) {
  if (out.empty()) return;
  const Inverse inv = inverseOf(m);
  const int w = out.cols, h = out.rows;
  ws.adelta.resize(size_t(w));
  ws.bdelta.resize(size_t(w));
  for (int x = 0; x < w; ++x) {
    ws.adelta[size_t(x)] = cv::saturate_cast<int>(inv.m[0] * x * kAbScale);
    ws.bdelta[size_t(x)] = cv::saturate_cast<int>(inv.m[3] * x * kAbScale);
  }
  ws.map_xy.create(h, w, CV_16SC2);
  ws.map_frac.create(h, w, CV_16UC1);
  ws.warped.create(h, w, CV_8UC4);
  ws.warped_behind.create(h, w, CV_8UC3);
  const int bands = (h + kBlock - 1) / kBlock;
  auto band = [&](const cv::Range& r) {
    for (int b = r.start; b < r.end; ++b) {
      const int y0 = b * kBlock, y1 = std::min(h, y0 + kBlock);
      // Runs of blocks of one part, each done at once; the map only where it is used.
      Part part = classify(s, inv, ws, 0, std::min(w, kBlock), y0, y1);
      for (int x0 = 0; x0 < w;) {
        int x1 = std::min(w, x0 + kBlock);
        Part next = part;
        while (x1 < w && (next = classify(s, inv, ws, x1, std::min(w, x1 + kBlock), y0, y1)) == part)
          x1 = std::min(w, x1 + kBlock);
        const cv::Rect run(x0, y0, x1 - x0, y1 - y0);
        if (part != Part::kClear) mapRun(inv, ws, run, ws.map_xy, ws.map_frac);
        cv::Mat dst = out(run);
        if (part == Part::kSolid) {
          cv::remap(s.colour, dst, ws.map_xy(run), ws.map_frac(run), cv::INTER_LINEAR, cv::BORDER_CONSTANT,
                    cv::Scalar::all(0));
        } else if (part == Part::kMixed) {
          cv::Mat wh = ws.warped(run), wb = ws.warped_behind(run);
          cv::remap(s.head, wh, ws.map_xy(run), ws.map_frac(run), cv::INTER_LINEAR, cv::BORDER_CONSTANT,
                    cv::Scalar::all(0));
          cv::remap(s.behind, wb, ws.map_xy(run), ws.map_frac(run), cv::INTER_LINEAR, cv::BORDER_CONSTANT,
                    cv::Scalar::all(0));
          compositeHeadOver(wh, wb, dst, false);
        }
        x0 = x1;
        part = next;
      }
    }
  };
  if (parallel && bands > 1)
    cv::parallel_for_(cv::Range(0, bands), band);
  else
    band(cv::Range(0, bands));
}

}  // namespace miketalk::morph
