// SPDX-License-Identifier: LGPL-2.1-or-later
// Procedural canonical textures of the synthetic subject. Shapes are simple
// polynomial curves in design units (face_geometry.h); the noise gives every
// region gradients at several scales so optical flow has something to track.
#include "synth/face_texture.h"

#include <cmath>

#include "synth/face_geometry.h"
#include "synth/procedural.h"

namespace miketalk::synth::tex {

namespace {

Bgr operator*(Bgr c, double k) { return {c.b * k, c.g * k, c.r * k}; }
Bgr operator+(Bgr a, Bgr b) { return {a.b + b.b, a.g + b.g, a.r + b.r}; }
Bgr lerpc(Bgr a, Bgr b, double t) { return a * (1 - t) + b * t; }
Bgr grey(double v) { return {v, v, v}; }

// Distance from (x, y) to the segment (x0, y0)-(x1, y1).
double segmentDistance(double x, double y, double x0, double y0, double x1, double y1) {
  double vx = x1 - x0, vy = y1 - y0;
  double t = clamp01(((x - x0) * vx + (y - y0) * vy) / (vx * vx + vy * vy));
  double dx = x - (x0 + t * vx), dy = y - (y0 + t * vy);
  return std::sqrt(dx * dx + dy * dy);
}

// Relief of the face (arbitrary units); shading comes from its gradient.
double relief(double x, double y) {
  const double ax = x < 0 ? -x : x;
  double h = 0;
  double q = 1 - (x / 128) * (x / 128) - ((y - 235) / 178) * ((y - 235) / 178);
  if (q > 0) h += 80 * std::sqrt(q);
  h += 5 * bump2(ax - 48, y - 196, 40, 13);  // brow ridge
  h -= 9 * bump2(ax - 50, y - 222, 32, 22);  // eye sockets
  h += 4 * bump2(ax - 50, y - 223, 22, 12);  // eyeballs
  h += 5 * bump2(ax - 62, y - 262, 50, 38);  // cheekbones
  double nose_w = 8 + 8 * smoothstep(225, 285, y);
  double nose_h = 12 * smoothstep(205, 280, y) * (1 - smoothstep(286, 297, y));
  h += nose_h * bump2(x, 0, nose_w, 1);
  h += 9 * bump2(x, y - 281, 14, 11);      // nose tip
  h += 6 * bump2(ax - 15, y - 287, 9, 8);  // nose wings
  const double d = geo::lipD(x, y);
  h += 3 * bump2(x, d + 5, 50, 7);             // upper lip
  h += 4.5 * bump2(x, d - 6, 48, 8);           // lower lip
  h += 0.9 * bump2(ax - 5, y - 309, 4.5, 12);  // philtrum ridges
  h -= 2.0 * bump2(x, d - 23, 30, 9);          // groove above the chin
  h += 7 * bump2(x, y - 372, 32, 20);          // chin
  // Nasolabial folds: a broad, shallow groove fading toward its lower end.
  double fold = segmentDistance(ax, y, 20, 292, 56, 336);
  if (fold < 9)
    h -= 1.6 * (1 - (fold / 9) * (fold / 9)) * (1 - (fold / 9) * (fold / 9)) * smoothstep(345, 300, y);
  return h;
}

double shading(double x, double y) {
  const double e = 0.6;
  double hx = (relief(x + e, y) - relief(x - e, y)) / (2 * e);
  double hy = (relief(x, y + e) - relief(x, y - e)) / (2 * e);
  double n = std::sqrt(hx * hx + hy * hy + 1);
  // Light from the upper left, in front.
  const double lx = -0.35, ly = -0.5, lz = 0.79;
  double diff = (-hx * lx - hy * ly + lz) / n;
  if (diff < 0) diff = 0;
  return 0.40 + 0.72 * diff;
}

// Lip borders (vermilion) around the lip line.
struct LipShape {
  double upper = 0, lower = 0;  // y of the outer borders
  bool present = false;
};
LipShape lipShape(double x) {
  LipShape s;
  double env = 1 - (x / 51) * (x / 51);
  if (env <= 0) return s;
  const double ax = x < 0 ? -x : x;
  double se = std::sqrt(env);
  double tu = se * (7.5 + 3 * bump2(ax - 12, 0, 11, 1) - 2 * bump2(x, 0, 6, 1));  // cupid's bow
  double tl = 12.5 * se * std::sqrt(se);
  s.upper = geo::lipLineY(x) - tu;
  s.lower = geo::lipLineY(x) + tl;
  s.present = true;
  return s;
}

// The eye at design centre (+-50, 222); returns coverage of the eye opening and its colour.
double eye(double x, double y, Bgr* colour, double* lash, double* crease) {
  const double sgn = x < 0 ? -1 : 1;
  const double xe = x * sgn - 50;  // toward the outer corner is positive
  const double hx = x - sgn * 50;  // image-oriented, for the highlight
  const double ye = y - 222;
  *lash = 0;
  *crease = 0;
  const double w = 23;
  double t = xe / w;
  if (t < -1.3 || t > 1.35 || ye < -22 || ye > 14) return 0;
  double k = 1 - t * t;
  double yu = -10.5 * k * (1 + 0.12 * t) - 0.5;
  double yl = 6.2 * k;
  double open = 0;
  if (k > 0) open = smoothstep(yu - 0.6, yu + 0.6, ye) * smoothstep(yl + 0.6, yl - 0.6, ye);
  // Upper lid line and lashes, tapering past the outer corner.
  double kk = k > 0 ? k : 0;
  double lash_th = 1.2 + 1.0 * kk;
  double yu_l = t < 1 ? yu : -0.5 - (t - 1) * 6;  // the lash line flicks up at the outer corner
  double lash_len = t > 1 ? clamp01(1 - (t - 1) / 0.3) : (t <= -1 ? 0 : 1);
  *lash = lash_len * smoothstep(yu_l - lash_th - 0.8, yu_l - lash_th + 0.4, ye) *
          smoothstep(yu_l + 1.0, yu_l + 0.1, ye);
  double yc = yu - 6.5 * kk - 2.5;
  if (k > 0) *crease = bump2(0, ye - yc, 1, 1.8) * kk;

  // Eyeball.
  Bgr sclera{214, 222, 230};
  sclera = sclera * (1 - 0.28 * smoothstep(yu + 4.5, yu, ye)) * (1 - 0.18 * t * t);
  double ry = ye - 0.5;
  double r = std::sqrt(xe * xe + ry * ry);
  double streak =
      valueNoise(7 * xe / (r + 0.6), 7 * ry / (r + 0.6), 31) * 0.18 + valueNoise(x / 1.3, y / 1.3, 32) * 0.08;
  Bgr iris = Bgr{58, 86, 112} * (1 + streak) * (1 - 0.35 * smoothstep(6.5, 9.5, r)) *
             (1 - 0.3 * smoothstep(yu + 5, yu, ye));
  Bgr c = lerpc(sclera, iris, smoothstep(9.9, 9.1, r));
  c = lerpc(c, Bgr{18, 17, 20}, smoothstep(4.0, 3.3, r));
  c = lerpc(c, grey(245), clamp01(1.4 * bump2(hx + 3, ry + 3, 2.2, 2.2)));
  *colour = c;
  return open;
}

}  // namespace

Bgr skin(double x, double y) {
  const double ax = x < 0 ? -x : x;
  const double d = geo::lipD(x, y);
  // Skin albedo with blotches, pores and fine grain at several scales.
  Bgr c{146, 176, 224};
  double lum = fbm(x, y, 45, 3, 11) * 7 + fbm(x, y, 10, 2, 12) * 4 + fbm(x, y, 2.8, 2, 13) * 4.5;
  c = c + grey(lum);
  double cheek = bump2(ax - 60, y - 283, 52, 40);
  c = c + Bgr{-1, -4, 8} * cheek;
  c = c * (1 - 0.06 * bump2(ax - 49, y - 237, 22, 7));  // faint shade under the eyes
  c = c + Bgr{-2, -4, 8} * bump2(x, y - 282, 14, 10);
  c = c + grey(5 * smoothstep(200, 120, y));
  // Nostrils.
  double nostril = bump2(ax - 8.5, y - 291.5, 5.5, 2.8);
  c = c * (1 - 0.7 * clamp01(nostril * 1.6));

  // Lips (their borders lie within y = 313..341).
  LipShape ls;
  if (y > 305 && y < 345) ls = lipShape(x);
  if (ls.present) {
    double m = smoothstep(ls.upper - 0.7, ls.upper + 0.7, y) * smoothstep(ls.lower + 0.8, ls.lower - 0.8, y);
    double roll =
        smoothstep(ls.upper - 2.2, ls.upper - 0.6, y) * smoothstep(ls.upper + 0.2, ls.upper - 0.6, y);
    c = c + grey(3 * roll);  // the pale rim above the upper lip
    if (m > 0) {
      Bgr lip{98, 94, 182};
      if (d < 0) lip = lip * 0.9;
      lip = lip * (1 + 0.09 * valueNoise(x / 1.6, y / 7, 21) + 0.05 * valueNoise(x / 4, y / 3, 22));
      double ad = d < 0 ? -d : d;
      if (ad < 2.5) lip = lip * (1 - 0.5 * (1 - ad / 2.5) * (1 - ad / 2.5));
      c = lerpc(c, lip, m);
    }
  }
  c = c * (1 - 0.35 * bump2(ax - 49, d, 6, 4));  // mouth corners

  // Brows.
  if (ax > 18 && ax < 88 && y > 178 && y < 199) {
    double tb = (ax - 53) / 33;
    double yb = 190.5 - 6 * (1 - tb * tb) + 2 * tb;
    // Thickest a third of the way out, thin at both ends; a soft lower edge.
    double th = 7.0 * (1 - 0.55 * smoothstep(42, 86, ax)) * (0.75 + 0.25 * smoothstep(20, 34, ax));
    double up = y < yb;
    double ady = up ? yb - y : y - yb;
    double soft = up ? 0.8 : 1.6;
    double mb =
        smoothstep(th / 2 + soft, th / 2 - soft, ady) * smoothstep(20, 28, ax) * smoothstep(87, 79, ax);
    double strands = 0.72 + 0.22 * valueNoise(ax / 4.0, (y - yb + 0.3 * (ax - 53)) / 0.9, 41) +
                     0.12 * valueNoise(ax / 1.5, (y - yb + 0.25 * (ax - 53)) / 0.7, 42);
    c = lerpc(c, Bgr{42, 54, 74}, mb * strands);
  }

  double sh = shading(x, y);
  c = c * sh;
  // Specular sheen on the nose tip and the lower lip.
  c = c + grey(18 * bump2(x + 2, y - 278, 5, 4) + 26 * bump2(x + 4, d - 5.5, 16, 3) * (ls.present ? 1 : 0));

  // Eyes (less affected by the relief's shading: they sit in the sockets' shade already).
  Bgr ec;
  double lash, crease;
  double open = eye(x, y, &ec, &lash, &crease);
  if (crease > 0) c = c * (1 - 0.14 * crease);
  if (open > 0) c = lerpc(c, ec * (0.55 + 0.45 * sh), open);
  if (lash > 0) c = lerpc(c, Bgr{30, 28, 36}, lash);
  double lower_lid = 0;
  {
    double sgn = x < 0 ? -1 : 1;
    double t = (x * sgn - 50) / 23;
    if (t > -1 && t < 1) {
      double yl = 222 + 6.2 * (1 - t * t);
      lower_lid = bump2(0, y - yl - 1.2, 1, 1.2);
    }
  }
  c = c * (1 - 0.12 * lower_lid);

  // Hair: above the hairline and at the sides down to the ears.
  // A slightly irregular hairline with fine wisps, rather than a clean arc.
  double hairline =
      118 + 0.0036 * x * x + 2.5 * valueNoise(x / 9, 0.5, 55) + 0.9 * valueNoise(x / 2.2, y / 9, 56);
  double hair = smoothstep(hairline + 3, hairline - 2, y);
  double half = geo::headHalfWidth(y);
  double side = smoothstep(half - 9, half - 5, ax) * smoothstep(252, 242, y);
  if (side > hair) hair = side;
  const double head = geo::lowerSkinOutline(x, y);
  if (head > 0 && y < 250) hair = 1;
  // Ears lie outside the head below the hair.
  if (head > 0 && y >= 235) {
    double inner = bump2(ax - 124, y - 262, 6, 18);
    Bgr ear = Bgr{140, 165, 222} * (0.8 - 0.25 * inner) + grey(fbm(x, y, 3, 2, 61) * 4);
    double hm = smoothstep(250, 240, y);
    c = lerpc(ear, c, hm);
    hair = hm;
  }
  if (hair > 0) {
    // Strands run away from a side parting (at x = -28 on the crown): noise
    // stretched along the direction from the parting, without trigonometry.
    double px = x + 28, py = y - 52;
    double dist = std::sqrt(px * px + py * py) + 1e-9;
    double across = px / dist, along = dist;
    double strands = valueNoise(across * 95, along / 14, 51) * 0.2 +
                     valueNoise(across * 36, along / 30, 52) * 0.18 + valueNoise(x / 1.4, y / 1.4, 53) * 0.06;
    double parting = bump2(x + 28, y - 62, 2.2, 26);  // a thin line of scalp
    double sheen = 34 * bump2(x + 20, y - 95, 60, 20) * (0.6 + 0.4 * valueNoise(across * 60, along / 9, 54));
    double edge_shadow = 1 - 0.35 * smoothstep(-14, 0, geo::upperSkinOutline(x, y));
    Bgr h = Bgr{30, 40, 58} * (1 + strands) * (0.65 + 0.5 * sh) * edge_shadow + grey(sheen);
    h = lerpc(h, Bgr{120, 140, 190} * sh, 0.7 * parting * smoothstep(40, 58, y));
    c = lerpc(c, h, hair);
  }
  return c;
}

namespace {

// Shared look of one tooth: local coordinate s in [0, 1] across it.
double toothShade(double s, double edge_dist) {
  double e = 2 * s - 1;
  double gap = smoothstep(0.0, 0.6, edge_dist);  // narrow slits between teeth
  return (1 - 0.2 * e * e) * (0.72 + 0.28 * gap);
}

// Index-free lookup of the tooth containing |x| among cumulative edges.
void toothAt(double ax, const double* edges, int n, double* s, double* edge_dist, int* idx) {
  for (int i = 0; i + 1 < n; ++i) {
    if (ax < edges[i + 1] || i + 2 == n) {
      double w = edges[i + 1] - edges[i];
      *s = clamp01((ax - edges[i]) / w);
      double a = ax - edges[i], b = edges[i + 1] - ax;
      *edge_dist = a < b ? a : b;
      if (i == 0) *edge_dist = b + (ax < 0.45 ? ax : 0.45);  // the midline slit is thinner
      *idx = i;
      return;
    }
  }
}

}  // namespace

Bgr upperTeeth(double x, double y) {
  static const double edges[] = {0, 9, 16.5, 23.5, 30, 36, 43};
  const double ax = x < 0 ? -x : x;
  double s, ed;
  int idx;
  toothAt(ax, edges, 7, &s, &ed, &idx);
  double line = geo::lipLineY(x);
  double gum_y = line - 12 - 2.5 * (1 - (2 * s - 1) * (2 * s - 1)) + 0.5 * idx;
  Bgr tooth = Bgr{200, 216, 226} * toothShade(s, ed) * (1 - 0.5 * (ax / 43) * (ax / 43));
  tooth = tooth * (1 - 0.12 * smoothstep(line - 6, line - 1, y));  // translucent tips
  tooth = tooth + grey(valueNoise(x / 2.2, y / 2.2, 71) * 4);
  Bgr gum =
      Bgr{112, 112, 196} * (1 + 0.08 * valueNoise(x / 2.5, y / 2.5, 72)) * (1 - 0.4 * (ax / 43) * (ax / 43));
  return lerpc(tooth, gum, smoothstep(gum_y + 0.7, gum_y - 0.7, y));
}

Bgr lowerTeeth(double x, double y) {
  static const double edges[] = {0, 5, 10, 15.5, 21, 27, 37};
  const double ax = x < 0 ? -x : x;
  double s, ed;
  int idx;
  toothAt(ax, edges, 7, &s, &ed, &idx);
  double line = geo::lipLineY(x);
  double gum_y = line + 9 + 2 * (1 - (2 * s - 1) * (2 * s - 1)) - 0.4 * idx;
  Bgr tooth = Bgr{190, 206, 216} * toothShade(s, ed) * (1 - 0.5 * (ax / 37) * (ax / 37));
  tooth = tooth + grey(valueNoise(x / 2.2, y / 2.2, 73) * 4);
  Bgr gum =
      Bgr{104, 104, 186} * (1 + 0.08 * valueNoise(x / 2.5, y / 2.5, 74)) * (1 - 0.4 * (ax / 37) * (ax / 37));
  return lerpc(tooth, gum, smoothstep(gum_y - 0.7, gum_y + 0.7, y)) * 0.85;
}

Bgr tongue(double x, double y) {
  double dx = x / 32, dy = (y - (geo::kLineY + 9)) / 14;
  double r2 = dx * dx + dy * dy;
  Bgr c = Bgr{112, 112, 200} * (1 - 0.45 * clamp01(r2)) * (1 - 0.2 * bump2(x, 0, 3, 1));
  c = c * (1 + 0.1 * fbm(x, y, 2.4, 2, 81)) * (0.7 + 0.3 * smoothstep(geo::kLineY + 20, geo::kLineY - 2, y));
  return c;
}

Bgr cavity(double x, double y) {
  double dx = x / 62, dy = (y - (geo::kLineY + 10)) / 40;
  double r2 = dx * dx + dy * dy;
  Bgr c = Bgr{30, 30, 66} * (0.45 + 0.55 * clamp01(r2));
  c = c * (1 + 0.22 * fbm(x, y, 4, 2, 91));
  return c;
}

Bgr backdrop(double x, double y) {
  // Background: a soft vertical gradient with mottling.
  Bgr c = lerpc(Bgr{196, 186, 172}, Bgr{150, 140, 128}, clamp01(y / 480));
  c = c + grey(fbm(x, y, 30, 3, 101) * 7 + fbm(x, y, 3, 2, 102) * 2.5);
  const double ax = x < 0 ? -x : x;
  // Neck, widening into the shoulders.
  double neck_half = 60 + 150 * smoothstep(415, 490, y);
  double neck = smoothstep(neck_half + 0.75, neck_half - 0.75, ax) * smoothstep(250, 253, y);
  if (neck > 0) {
    // Darker at the top, in the shadow of the jaw (the chin covers more of it as it drops).
    Bgr skin_c = Bgr{128, 156, 206} * (0.55 + 0.32 * smoothstep(380, 440, y)) *
                 (1 - 0.25 * (ax / neck_half) * (ax / neck_half));
    skin_c = skin_c + grey(fbm(x, y, 9, 2, 103) * 4 + fbm(x, y, 2.8, 2, 104) * 3);
    c = lerpc(c, skin_c, neck);
  }
  // Shirt with a round collar.
  double collar = 446 + 0.0013 * x * x - 14 * bump2(x, 0, 40, 1);
  double shirt = smoothstep(collar - 1, collar + 1, y);
  if (shirt > 0) {
    Bgr cloth = Bgr{112, 78, 56} * (1 + 0.1 * valueNoise(x / 2, y / 2, 105) + 0.1 * fbm(x, y, 20, 2, 106));
    c = lerpc(c, cloth, shirt);
  }
  return c;
}

}  // namespace miketalk::synth::tex
