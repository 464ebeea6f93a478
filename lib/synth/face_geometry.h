// SPDX-License-Identifier: LGPL-2.1-or-later
// Geometry of the synthetic subject in design units: a frame 480 units high, x
// measured from the vertical centre line (positive to the image's right), y down.
// SyntheticFace scales design units to pixels (H / 480 pixels per unit).
//
// Every layer is a canonical surface plus a displacement that is linear in the
// articulation coefficients. The skin is one surface cut along the lip line
// between the mouth corners: canonical points above the line (the upper side:
// forehead, eyes, nose, cheeks, upper lip) move with the upper field, points
// below it (lower lip, chin, jaw) with the lower field. Both share a common part
// and differ only by terms that vanish outside the cut, so the skin stays
// continuous everywhere except across the parted lips.
#pragma once

#include "synth/procedural.h"  // first: its pragma keeps a*b+c unfused below

namespace miketalk::synth {

struct Articulation;

namespace geo {

struct Vec {
  double x = 0, y = 0;
};

// Lip line (where the lips meet when closed) and mouth corners.
constexpr double kLineY = 327;     // lip line at the centre
constexpr double kMouthHalf = 48;  // corners of the cut at x = +-kMouthHalf
// Jaw drop of the lower lip centre and chin at jaw_open = 1.
constexpr double kJawDrop = 44;

inline double lipLineY(double x) {
  double t = x / kMouthHalf;
  return kLineY - 1.2 * t * t;  // corners slightly up: a relaxed, pleasant mouth
}
// Signed vertical distance below the lip line.
inline double lipD(double x, double y) { return y - lipLineY(x); }

// Articulation as the linear coefficients of the fields (clamped to range).
struct Coeffs {
  double jaw = 0, spread = 0, round = 0, prot = 0, ulr = 0, llr = 0, tuck = 0, teeth = 0, tongue = 0;
  double blink = 0, brow = 0, gaze = 0;  // expressions (eyes and brows, upper side only)
  bool expressive() const { return blink != 0 || brow != 0 || gaze != 0; }
};
Coeffs coeffsOf(const Articulation& a);

enum class Side { kUpper, kLower };

// Displacement of the canonical skin point (x, y) seen as a point of `side`.
// Defined and smooth on the whole plane (Newton inversion evaluates it anywhere),
// though only points of that side (see skinAlpha*) are drawn with it.
Vec skinDisplacement(Side side, const Coeffs& c, double x, double y);

// Rigid offsets of the interior layers (the upper teeth do not move).
Vec lowerTeethOffset(const Coeffs& c);
Vec tongueOffset(const Coeffs& c);
Vec cavityOffset(const Coeffs& c);

// Where the upper-side field can be non-zero, widened by the largest distance a
// point can move: outside it, an image point shows the canonical point itself.
// The eyes and brows count only when c has an expression, so a pose without
// one evaluates exactly as before expressions existed (same bytes).
bool upperFieldMayMove(const Coeffs& c, double x, double y);
// The expressions' field (eyelids, irises, brows) alone: zero unless
// c.expressive(), and zero outside |x| < 100, 120 < y < 240.
Vec expressionDisplacement(const Coeffs& c, double x, double y);
// Upper-side points can only be seen at image points for which this holds.
bool upperSideReachable(double x, double y);
// Lower-side points can only be seen at image points for which this holds.
bool lowerSideReachable(double x, double y);

// Signed distances in design units (negative inside) of the layers' outlines, in
// canonical coordinates.
double upperSkinOutline(double x, double y);  // head, hair and ears
double lowerSkinOutline(double x, double y);  // the head (jaw and chin)
// The teeth edges keep 2 pixels clear of the lips' cut whatever the scale, so a
// closed mouth shows no tooth through the cut's anti-aliasing.
double upperTeethShape(double x, double y, double px_per_unit);
double lowerTeethShape(double x, double y, double px_per_unit);
double tongueShape(double x, double y);
double cavityShape(double x, double y);

// Half width of the head at height y (for texture placement); 0 outside.
double headHalfWidth(double y);

// Coverage of a soft edge: 1 inside (sdf <= -halfwidth), 0 outside.
double cover(double sdf_px);

// The cut's anti-aliasing in design units of lipD: upper side covers d <= -1.25
// fully and nothing from d >= 0.25; the lower side covers d >= -1.5 fully, so the
// two overlap completely when the mouth is closed.
double upperSideAlpha(double d, double px_per_unit);
double lowerSideAlpha(double d, double px_per_unit);

}  // namespace geo
}  // namespace miketalk::synth
