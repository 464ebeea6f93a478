// SPDX-License-Identifier: LGPL-2.1-or-later
// Displacement fields and layer outlines of the synthetic subject (design units).
#include "synth/face_geometry.h"

#include <cmath>

#include "synth/procedural.h"
#include "synth/synthetic_face.h"

namespace miketalk::synth::geo {

Coeffs coeffsOf(const Articulation& raw) {
  Articulation a = clamped(raw);
  Coeffs c;
  c.jaw = a.jaw_open;
  c.spread = a.lip_spread;
  c.round = a.rounding;
  c.prot = a.protrusion;
  c.ulr = a.upper_lip_raise;
  c.llr = a.lower_lip_raise;
  c.tuck = a.lower_lip_tuck;
  c.teeth = a.teeth;
  c.tongue = a.tongue;
  c.blink = a.blink;
  c.brow = a.brow;
  c.gaze = a.gaze;
  return c;
}

namespace {

// Opening profile along the cut: 1 at the centre, 0 (with zero slope) at the
// corners and beyond, so every term that opens the lips leaves the skin whole
// outside the cut.
double openProfile(double x) {
  // The mean of a lens, (1 - t^2)^1.5, and a fuller oval, (1 - t^4)^1.5.
  double t = x / kMouthHalf;
  double t2 = t * t;
  double s = 1 - t2;
  if (s <= 0) return 0;
  double s4 = 1 - t2 * t2;
  return 0.5 * (s * std::sqrt(s) + s4 * std::sqrt(s4));
}

// A flatter-topped profile over the middle 80% of the cut: rounded lips open as
// an 'o' rather than a lens.
double roundProfile(double x) {
  double t = x / (0.8 * kMouthHalf);
  double t2 = t * t;
  double s = 1 - t2 * t2;
  if (s <= 0) return 0;
  return s * std::sqrt(s);
}

// Region of the mouth that spreads and rounds horizontally (shared by both sides).
// An ellipse around the lips (72 units to the sides, 40 up and down), flat over
// the lips and zero well inside the face outline, which stays put.
double mouthRegion(double x, double d) {
  double qx = x / 72, qd = d / 40;
  return plateau(std::sqrt(qx * qx + qd * qd), 0.6, 1.0);
}

}  // namespace

// Eyes at (+-50, 222), 23 units to each corner: the same curves as the
// texture's eye (face_texture.cc) in eye coordinates t = (|x| - 50) / 23 and
// ye = y - 222.
constexpr double kEyeX = 50, kEyeY = 222, kEyeHalf = 23;
constexpr double kBlinkClose = 0.97;  // of the lid gap at blink 1: the opening keeps 3% (fold-free)
constexpr double kLidReach = 12;      // skin above the lid line stretched by a blink
constexpr double kGazeShift = 4.5;    // iris travel at gaze +-1
constexpr double kBrowRaise = 7;      // brow travel at brow 1

Vec expressionDisplacement(const Coeffs& c, double x, double y) {
  Vec v;
  if (!c.expressive()) return v;
  const double ax = x < 0 ? -x : x;
  if (ax > 100 || y < 120 || y > 240) return v;
  const double xe = ax - kEyeX, ye = y - kEyeY;
  const double t = xe / kEyeHalf;
  if (c.blink != 0 && t > -1.45 && t < 1.45) {
    // The upper lid comes down to the lower lid: the opening [yu, yl] closes
    // toward yl, and the skin up to kLidReach above the lid line stretches
    // after it. Only y moves, by at most the gap, so the map stays monotone
    // in y (its y-derivative is at least 1 - kBlinkClose).
    const double k = 1 - t * t, kk = k > 0 ? k : 0;
    const double yu = -10.5 * kk * (1 + 0.12 * t) - 0.5, yl = 6.2 * kk;
    const double gap = yl - yu;
    double g = 0;
    if (ye >= yl)
      g = 0;
    else if (ye >= yu)
      g = yl - ye;
    else
      g = gap * smoothstep(yu - kLidReach, yu, ye);
    const double at = t < 0 ? -t : t;
    v.y += c.blink * kBlinkClose * smoothstep(1.45, 1.0, at) * g;
  }
  if (c.gaze != 0) {
    // The iris and the middle of the eye slide sideways; the sclera toward
    // the corners is compressed or stretched (a 2D stand-in for a turning eyeball).
    const double axe = xe < 0 ? -xe : xe;
    const double wx = smoothstep(kEyeHalf, 10.5, axe);
    const double wy = smoothstep(-24, -12, ye) * smoothstep(14, 7, ye);
    v.x += c.gaze * kGazeShift * wx * wy;
  }
  if (c.brow != 0) {
    const double bx = smoothstep(8, 22, ax) * smoothstep(98, 84, ax);
    const double by = smoothstep(125, 172, y) * smoothstep(212, 196, y);
    v.y -= c.brow * kBrowRaise * bx * by;
  }
  return v;
}

Vec skinDisplacement(Side side, const Coeffs& c, double x, double y) {
  const double d = lipD(x, y);
  Vec v;
  if (c.expressive()) v = expressionDisplacement(c, x, y);
  // Shared part: continuous across the lip line, so it never opens the lips.
  const double g = mouthRegion(x, d);
  if (g > 0) {
    // Spreading widens the mouth, rounding, protrusion and a wide jaw narrow it.
    v.x += x * g * (0.2 * c.spread - 0.3 * c.round - 0.06 * c.prot - 0.08 * c.jaw);
  }
  // Spread lips thin: both vermilion borders move toward the line (over a wider,
  // gentler region, so the vertical squeeze stays mild).
  const double qx = x / 72, qd = d / 48;
  const double thin = plateau(std::sqrt(qx * qx + qd * qd), 0.3, 1.0);
  v.y += 0.1 * c.spread * (-d) * thin;
  const double ax = x < 0 ? -x : x;
  const double corner = bump2(ax - kMouthHalf, d, 30, 30);
  v.y += -2.5 * c.spread * corner;  // spread corners rise (a smile), narrowed ones drop

  const double p = openProfile(x);
  const double pr = roundProfile(x);
  if (side == Side::kUpper) {
    // Terms that move the upper lip up; all vanish with the profile outside the cut.
    const double bu = smoothstep(-60, -8, d);   // upper lip and the skin above it
    const double bu2 = smoothstep(-44, -4, d);  // the lip's margin (retraction)
    const double hu = d >= 0 ? 0 : smoothstep(0, -12, d) * (1 - smoothstep(-16, -52, d));
    v.y -= p * (c.ulr * 6.5 * bu + c.jaw * 2 * bu + c.teeth * 4 * bu2 + c.prot * 4 * hu);
    v.y -= c.round * 4 * pr * bu;
  } else {
    // Jaw: the lower lip drops with the opening profile; further down the whole
    // chin and jaw drop, less toward the ears.
    double w = p;
    if (d > 0) {
      const double r = smoothstep(0, 55, d);
      const double q = 1 - 0.65 * smoothstep(40, 130, ax);
      w = p * (1 - r) + r * q;
    }
    v.y += c.jaw * kJawDrop * w;
    const double bl = 1 - smoothstep(8, 60, d);   // lower lip and skin below it
    const double bl2 = 1 - smoothstep(4, 36, d);  // the lip's margin
    const double bt = 1 - smoothstep(6, 30, d);   // tucked lip
    const double hl = d <= 0 ? 0 : smoothstep(0, 13, d) * (1 - smoothstep(17, 55, d));
    v.y += p * (-c.llr * 6 * bl + c.teeth * 4 * bl2 - c.tuck * 11 * bt + c.prot * 5 * hl);
    v.y += c.round * 6 * pr * bl;
    // The falloffs are long enough that all compressing terms at their extremes
    // together keep the Jacobian determinant above 0.2 (tested): no fold.
  }
  return v;
}

// Rounded, protruded lips hide the lower teeth and tongue: seen from the front
// they sink behind the lower lip.
Vec lowerTeethOffset(const Coeffs& c) { return {0, c.jaw * kJawDrop * 0.85 + c.round * 14}; }
Vec tongueOffset(const Coeffs& c) { return {0, c.jaw * kJawDrop * 0.75 + c.round * 14 - c.tongue * 9}; }
Vec cavityOffset(const Coeffs& c) { return {0, c.jaw * kJawDrop * 0.5}; }

bool upperFieldMayMove(const Coeffs& c, double x, double y) {
  // The upper field is zero for |x| > 72 and for d < -60; points move < 22 units.
  double ax = x < 0 ? -x : x;
  if (ax < 127 && lipD(x, y) > -82) return true;
  // The expressions' field is zero outside |x| < 100, 120 < y < 240; points move < 18 units.
  return c.expressive() && ax < 120 && y > 100 && y < 260;
}

bool upperSideReachable(double x, double y) {
  // Drawn upper-side points have d < 0.25 and move down by < 6 units.
  return lipD(x, y) < 12;
}

bool lowerSideReachable(double x, double y) {
  // Drawn lower-side points have d >= -3 and move up by < 23 units; they lie in
  // the head (|x| < 123, y < 390) and move down by < 62 units.
  double ax = x < 0 ? -x : x;
  return lipD(x, y) > -26 && ax < 126 && y < 455;
}

namespace {

// Signed distance (approximately Euclidean near the edge) of an axis-aligned ellipse.
double ellipseSdf(double x, double y, double a, double b) {
  double qx = x / a, qy = y / b;
  double q = std::sqrt(qx * qx + qy * qy);
  if (q < 1e-9) return -(a < b ? a : b);
  double gx = x / (a * a), gy = y / (b * b);
  double g = std::sqrt(gx * gx + gy * gy) / q;
  return (q - 1) / g;
}

constexpr double kHeadCy = 228, kHeadA = 122, kHeadTop = 168, kHeadBottom = 160;

double headA(double dy) { return dy > 0 ? kHeadA * (1 - 0.12 * smoothstep(0, kHeadBottom, dy)) : kHeadA; }

double headImplicit(double x, double y) {
  double dy = y - kHeadCy;
  double qx = x / headA(dy), qy = dy / (dy < 0 ? kHeadTop : kHeadBottom);
  return std::sqrt(qx * qx + qy * qy) - 1;
}

}  // namespace

double headHalfWidth(double y) {
  double dy = y - kHeadCy;
  double b = dy < 0 ? kHeadTop : kHeadBottom;
  double t = dy / b;
  if (t * t >= 1) return 0;
  return headA(dy) * std::sqrt(1 - t * t);
}

double lowerSkinOutline(double x, double y) {
  // The egg's taper makes the gradient vary; a central difference keeps the
  // distance close to Euclidean so the anti-aliased edge is about a pixel wide.
  const double h = 0.5;
  double f = headImplicit(x, y);
  double gx = (headImplicit(x + h, y) - headImplicit(x - h, y)) / (2 * h);
  double gy = (headImplicit(x, y + h) - headImplicit(x, y - h)) / (2 * h);
  double g = std::sqrt(gx * gx + gy * gy);
  return g > 1e-12 ? f / g : f * kHeadA;
}

double upperSkinOutline(double x, double y) {
  double head = lowerSkinOutline(x, y);
  // The hair's outline is a little uneven (static, far from the mouth).
  double hair = ellipseSdf(x, y - 202, 134, 148) + 1.2 * valueNoise(x / 7, y / 7, 57) +
                0.5 * valueNoise(x / 2.5, y / 2.5, 58);
  double hair_cut = y - 258;  // hair falls to the ears, not over the jaw
  if (hair_cut > hair) hair = hair_cut;
  double ax = x < 0 ? -x : x;
  double ear = ellipseSdf(ax - 123, y - 262, 11, 27);
  double s = head;
  if (hair < s) s = hair;
  if (ear < s) s = ear;
  return s;
}

double upperTeethShape(double x, double y, double px_per_unit) {
  double ax = x < 0 ? -x : x;
  double t = ax / 42;
  double edge = lipLineY(x) - 2.0 / px_per_unit - 3 * t * t;  // the dental arch curves up laterally
  double top = lipLineY(x) - 18;
  double s = ax - 42;
  if (y - edge > s) s = y - edge;
  if (top - y > s) s = top - y;
  return s;
}

double lowerTeethShape(double x, double y, double px_per_unit) {
  double ax = x < 0 ? -x : x;
  double t = ax / 36;
  double edge = lipLineY(x) - 3.0 / px_per_unit + 2.5 * t * t;
  double bottom = lipLineY(x) + 17;
  double s = ax - 36;
  if (edge - y > s) s = edge - y;
  if (y - bottom > s) s = y - bottom;
  return s;
}

double tongueShape(double x, double y) { return ellipseSdf(x, y - (kLineY + 9), 32, 14); }

// Large enough to back any opening of the lips, small enough to stay inside the
// head (the jaw drops twice as far as the cavity moves).
// Narrowing toward the bottom, where only the middle of the lips opens.
double cavityShape(double x, double y) {
  double a = ellipseSdf(x, y - (kLineY + 10), 62, 40);
  double b = ellipseSdf(x, y - (kLineY - 20), 62, 70);
  return a > b ? a : b;
}

double cover(double sdf_px) { return smoothstep(0.75, -0.75, sdf_px); }

double upperSideAlpha(double d, double px_per_unit) { return cover(d * px_per_unit + 0.5); }

double lowerSideAlpha(double d, double px_per_unit) { return cover(-(d * px_per_unit + 2.25)); }

}  // namespace miketalk::synth::geo
