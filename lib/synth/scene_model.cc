// SPDX-License-Identifier: LGPL-2.1-or-later
// Layer compositing and displacement inversion of the synthetic subject.
#include "synth/scene_model.h"

#include <cmath>

#include <opencv2/core/utility.hpp>

#include "synth/procedural.h"

namespace miketalk::synth {

using geo::Side;
using geo::Vec;

namespace {

// Layer boxes in design units (with margin beyond the shapes' soft edges).
constexpr double kMouthX = 90;

}  // namespace

template <typename Painter>
SceneModel::Texture SceneModel::paint(double x0, double y0, double x1, double y1, int k,
                                      Painter painter) const {
  Texture t;
  t.k = k;
  t.ox = std::floor(cx_ + x0 * s_);
  t.oy = std::floor(y0 * s_);
  if (t.ox < 0) t.ox = 0;
  if (t.oy < 0) t.oy = 0;
  double ex = std::ceil(cx_ + x1 * s_), ey = std::ceil(y1 * s_);
  if (ex > size_.width - 1) ex = size_.width - 1;
  if (ey > size_.height - 1) ey = size_.height - 1;
  int w = static_cast<int>(k * (ex - t.ox)) + 1, h = static_cast<int>(k * (ey - t.oy)) + 1;
  t.x0 = t.ox;
  t.y0 = t.oy;
  t.x1 = ex;
  t.y1 = ey;
  t.data.create(h, w, CV_32FC3);
  // Each texel depends on its position only, so any split over threads gives the same bytes.
  cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& rows) {
    for (int j = rows.start; j < rows.end; ++j) {
      auto* out = t.data.ptr<cv::Vec3f>(j);
      for (int i = 0; i < w; ++i) {
        Vec u = toUnits(t.ox + static_cast<double>(i) / k, t.oy + static_cast<double>(j) / k);
        tex::Bgr c = painter(u.x, u.y);
        out[i] = cv::Vec3f(static_cast<float>(c.b), static_cast<float>(c.g), static_cast<float>(c.r));
      }
    }
  });
  return t;
}

SceneModel::SceneModel(cv::Size size) : size_(size), s_(size.height / 480.0), cx_(size.width / 2.0) {
  const double half_w = (size.width / 2.0) / s_ + 2;
  skin_ = paint(-half_w, -2, half_w, 482, 1, tex::skin);
  // Canonical skin points seen away from pixel centres: those the upper field
  // moves (|x| < 127, above the lip line by < 82) and lower-side points (|x| < 126
  // plus their motion, below y = 245).
  skin_detail_ = paint(-135, 232, 135, 482, 2, tex::skin);
  // The eyes and brows, seen away from pixel centres when an expression moves them.
  skin_eyes_ = paint(-120, 100, 120, 262, 2, tex::skin);
  // The backdrop never moves: it is only looked up at pixel centres.
  backdrop_ = paint(-half_w, -2, half_w, 482, 1, tex::backdrop);
  upper_teeth_ = paint(-48, geo::kLineY - 26, 48, geo::kLineY + 4, 2, tex::upperTeeth);
  lower_teeth_ = paint(-42, geo::kLineY - 8, 42, geo::kLineY + 22, 2, tex::lowerTeeth);
  tongue_ = paint(-36, geo::kLineY - 8, 36, geo::kLineY + 26, 2, tex::tongue);
  cavity_ = paint(-66, geo::kLineY - 34, 66, geo::kLineY + 54, 2, tex::cavity);
}

const SceneModel::Texture& SceneModel::skinTexture(Vec u) const {
  double px = cx_ + u.x * s_, py = u.y * s_;
  const Texture& d = skin_detail_;
  if (px >= d.x0 && px <= d.x1 && py >= d.y0 && py <= d.y1) return d;
  const Texture& e = skin_eyes_;
  if (px >= e.x0 && px <= e.x1 && py >= e.y0 && py <= e.y1) return e;
  return skin_;
}

const SceneModel::Texture& SceneModel::movedSkinTexture(Vec u) const {
  const Texture& t = skinTexture(u);
  return &t == &skin_ ? skin_fine_ : t;
}

tex::Bgr SceneModel::sample(const Texture& t, Vec u) const {
  // Bilinear lookup, clamped to the box.
  double fx = t.k * (cx_ + u.x * s_ - t.ox), fy = t.k * (u.y * s_ - t.oy);
  const int w = t.data.cols, h = t.data.rows;
  if (fx < 0) fx = 0;
  if (fy < 0) fy = 0;
  if (fx > w - 1) fx = w - 1;
  if (fy > h - 1) fy = h - 1;
  int ix = static_cast<int>(fx), iy = static_cast<int>(fy);
  if (ix > w - 2) ix = w - 2;
  if (iy > h - 2) iy = h - 2;
  double ax = fx - ix, ay = fy - iy;
  const auto* r0 = t.data.ptr<cv::Vec3f>(iy) + ix;
  const auto* r1 = t.data.ptr<cv::Vec3f>(iy + 1) + ix;
  tex::Bgr c;
  double w00 = (1 - ax) * (1 - ay), w10 = ax * (1 - ay), w01 = (1 - ax) * ay, w11 = ax * ay;
  c.b = w00 * r0[0][0] + w10 * r0[1][0] + w01 * r1[0][0] + w11 * r1[1][0];
  c.g = w00 * r0[0][1] + w10 * r0[1][1] + w01 * r1[0][1] + w11 * r1[1][1];
  c.r = w00 * r0[0][2] + w10 * r0[1][2] + w01 * r1[0][2] + w11 * r1[1][2];
  return c;
}

bool SceneModel::solveSkin(Side side, const geo::Coeffs& c, Vec p, Vec& u) const {
  // Newton's method on u + D(u) = p with a forward-difference Jacobian. The fields
  // are fold-free (tested), so from a nearby start it converges in a few steps.
  const double h = 1e-5;
  for (int it = 0; it < 60; ++it) {
    Vec d = geo::skinDisplacement(side, c, u.x, u.y);
    double rx = u.x + d.x - p.x, ry = u.y + d.y - p.y;
    if (rx * rx + ry * ry < 1e-20) return true;
    Vec dx = geo::skinDisplacement(side, c, u.x + h, u.y);
    Vec dy = geo::skinDisplacement(side, c, u.x, u.y + h);
    double j11 = 1 + (dx.x - d.x) / h, j12 = (dy.x - d.x) / h;
    double j21 = (dx.y - d.y) / h, j22 = 1 + (dy.y - d.y) / h;
    double det = j11 * j22 - j12 * j21;
    double sx, sy;
    if (det > 1e-6) {
      sx = (j22 * rx - j12 * ry) / det;
      sy = (-j21 * rx + j11 * ry) / det;
    } else {
      sx = rx;
      sy = ry;
    }
    double n2 = sx * sx + sy * sy;
    if (n2 > 64) {
      double k = 8 / std::sqrt(n2);
      sx *= k;
      sy *= k;
    }
    u.x -= sx;
    u.y -= sy;
  }
  Vec d = geo::skinDisplacement(side, c, u.x, u.y);
  double rx = u.x + d.x - p.x, ry = u.y + d.y - p.y;
  return rx * rx + ry * ry < 1e-12;
}

void SceneModel::evaluate(const geo::Coeffs& c, double px, double py, Warm& warm, tex::Bgr* colour,
                          Sample* sample_out, const Backdrop* moved) const {
  const Vec p = toUnits(px, py);
  const double step = 1.0 / s_;
  double acc_b = 0, acc_g = 0, acc_r = 0, transmit = 1;
  bool have_front = false;
  Sample front;
  // State for the purity rule: the skin's upper side fading over its lower side
  // at the same canonical point (outside the parted lips) is one surface.
  bool merge_pending = false;
  Vec merge_u;
  bool done = false;

  auto add = [&](double alpha, Surface s, Side side, Vec u, const Texture& t) {
    if (done || alpha <= 0) return;
    if (colour) {
      tex::Bgr col = sample(t, u);
      double k = transmit * alpha;
      acc_b += k * col.b;
      acc_g += k * col.g;
      acc_r += k * col.r;
    }
    if (!have_front) {
      have_front = true;
      front.front = s;
      front.coverage = static_cast<float>(alpha);
      front.side = side;
      front.u = u;
      front.pure = alpha >= 1;
      merge_pending = !front.pure && s == Surface::kSkin && side == Side::kUpper;
      merge_u = u;
    } else if (merge_pending) {
      double ex = u.x - merge_u.x, ey = u.y - merge_u.y;
      front.pure = s == Surface::kSkin && alpha >= 1 && ex * ex + ey * ey < 1e-6;
      merge_pending = false;
    }
    transmit *= 1 - alpha;
    if (transmit <= 0) done = true;
  };

  // 1. Skin, upper side.
  if (geo::upperSideReachable(p.x, p.y)) {
    Vec uu = p;
    if (geo::upperFieldMayMove(c, p.x, p.y)) {
      if (warm.has_upper) {
        uu = {warm.upper.x + step, warm.upper.y};
      } else {
        Vec d = geo::skinDisplacement(Side::kUpper, c, p.x, p.y);
        uu = {p.x - d.x, p.y - d.y};
      }
      warm.has_upper = solveSkin(Side::kUpper, c, p, uu);
      warm.upper = uu;
    }
    double a_upper =
        geo::upperSideAlpha(geo::lipD(uu.x, uu.y), s_) * geo::cover(geo::upperSkinOutline(uu.x, uu.y) * s_);
    add(a_upper, Surface::kSkin, Side::kUpper, uu, moved ? movedSkinTexture(uu) : skinTexture(uu));
  } else {
    warm.has_upper = false;
  }

  const bool near_mouth = p.y > geo::kLineY - 60 && p.y < geo::kLineY + 130 && std::abs(p.x) < kMouthX + 10;
  // 2. Upper teeth, fixed to the skull.
  if (!done && near_mouth)
    add(geo::cover(geo::upperTeethShape(p.x, p.y, s_) * s_), Surface::kUpperTeeth, Side::kUpper, p,
        upper_teeth_);
  // 3. Skin, lower side.
  if (!done && geo::lowerSideReachable(p.x, p.y)) {
    Vec ul;
    if (warm.has_lower) {
      ul = {warm.lower.x + step, warm.lower.y};
    } else {
      Vec d = geo::skinDisplacement(Side::kLower, c, p.x, p.y);
      ul = {p.x - d.x, p.y - d.y};
    }
    warm.has_lower = solveSkin(Side::kLower, c, p, ul);
    warm.lower = ul;
    const double a_lower =
        geo::lowerSideAlpha(geo::lipD(ul.x, ul.y), s_) * geo::cover(geo::lowerSkinOutline(ul.x, ul.y) * s_);
    add(a_lower, Surface::kSkin, Side::kLower, ul, moved ? movedSkinTexture(ul) : skinTexture(ul));
  }
  if (!done && near_mouth) {
    // 4-6. Lower teeth, tongue and cavity, rigidly moved.
    Vec o = geo::lowerTeethOffset(c);
    Vec u{p.x - o.x, p.y - o.y};
    add(geo::cover(geo::lowerTeethShape(u.x, u.y, s_) * s_), Surface::kLowerTeeth, Side::kLower, u,
        lower_teeth_);
    o = geo::tongueOffset(c);
    u = {p.x - o.x, p.y - o.y};
    add(geo::cover(geo::tongueShape(u.x, u.y) * s_), Surface::kTongue, Side::kLower, u, tongue_);
    o = geo::cavityOffset(c);
    u = {p.x - o.x, p.y - o.y};
    add(geo::cover(geo::cavityShape(u.x, u.y) * s_), Surface::kCavity, Side::kLower, u, cavity_);
  }
  // 7. Backdrop (static, opaque).
  front.head = static_cast<float>(done ? 1.0 : 1.0 - transmit);
  add(1.0, Surface::kBackdrop, Side::kUpper, moved ? toUnits(moved->px, moved->py) : p, backdrop_);

  if (merge_pending) front.pure = false;
  if (colour) *colour = {acc_b, acc_g, acc_r};
  if (front.front == Surface::kBackdrop) front.head = 0;
  if (sample_out) *sample_out = front;
}

void SceneModel::evaluateImage(const geo::Coeffs& c, cv::Mat* bgr, std::vector<Sample>* samples) const {
  const int w = size_.width, h = size_.height;
  if (bgr) bgr->create(h, w, CV_8UC3);
  if (samples) samples->resize(static_cast<size_t>(w) * h);
  cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      Warm warm;
      auto* out = bgr ? bgr->ptr<cv::Vec3b>(y) : nullptr;
      for (int x = 0; x < w; ++x) {
        tex::Bgr col;
        Sample* smp = samples ? &(*samples)[static_cast<size_t>(y) * w + x] : nullptr;
        evaluate(c, x, y, warm, out ? &col : nullptr, smp);
        if (out) {
          auto q = [](double v) {
            v += 0.5;
            return static_cast<unsigned char>(v <= 0 ? 0 : (v >= 255 ? 255 : static_cast<int>(v)));
          };
          out[x] = cv::Vec3b(q(col.b), q(col.g), q(col.r));
        }
      }
    }
  });
}

namespace {

unsigned char quantise(double v) {
  v += 0.5;
  return static_cast<unsigned char>(v <= 0 ? 0 : (v >= 255 ? 255 : static_cast<int>(v)));
}

}  // namespace

void SceneModel::evaluateRegion(const geo::Coeffs& c, cv::Rect region, cv::Mat& bgr) const {
  region &= cv::Rect(cv::Point(), size_);
  bgr.create(region.size(), CV_8UC3);
  cv::parallel_for_(cv::Range(0, region.height), [&](const cv::Range& rows) {
    for (int j = rows.start; j < rows.end; ++j) {
      Warm warm;
      auto* out = bgr.ptr<cv::Vec3b>(j);
      for (int i = 0; i < region.width; ++i) {
        tex::Bgr col;
        evaluate(c, region.x + i, region.y + j, warm, &col, nullptr);
        out[i] = cv::Vec3b(quantise(col.b), quantise(col.g), quantise(col.r));
      }
    }
  });
}

void SceneModel::evaluateMoved(const geo::Coeffs& c, const cv::Matx23d& to_head, cv::Mat* bgr,
                               std::vector<Sample>* samples) const {
  std::call_once(fine_once_, [this] {
    const double half_w = (size_.width / 2.0) / s_ + 2;
    skin_fine_ = paint(-half_w, -2, half_w, 482, 2, tex::skin);
  });
  const int w = size_.width, h = size_.height;
  if (bgr) bgr->create(h, w, CV_8UC3);
  if (samples) samples->resize(static_cast<size_t>(w) * h);
  cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      Warm warm;
      auto* out = bgr ? bgr->ptr<cv::Vec3b>(y) : nullptr;
      for (int x = 0; x < w; ++x) {
        const Backdrop at{double(x), double(y)};
        const double hx = to_head(0, 0) * x + to_head(0, 1) * y + to_head(0, 2);
        const double hy = to_head(1, 0) * x + to_head(1, 1) * y + to_head(1, 2);
        tex::Bgr col;
        Sample* smp = samples ? &(*samples)[static_cast<size_t>(y) * w + x] : nullptr;
        evaluate(c, hx, hy, warm, out ? &col : nullptr, smp, &at);
        if (out) out[x] = cv::Vec3b(quantise(col.b), quantise(col.g), quantise(col.r));
      }
    }
  });
}

void SceneModel::evaluateBackdrop(cv::Mat& bgr) const {
  bgr.create(size_.height, size_.width, CV_8UC3);
  for (int y = 0; y < size_.height; ++y) {
    auto* out = bgr.ptr<cv::Vec3b>(y);
    for (int x = 0; x < size_.width; ++x) {
      tex::Bgr col = sample(backdrop_, toUnits(x, y));
      out[x] = cv::Vec3b(quantise(col.b), quantise(col.g), quantise(col.r));
    }
  }
}

cv::Point2d SceneModel::imagePosition(Surface s, Side side, const geo::Coeffs& c, Vec u) const {
  Vec d;
  switch (s) {
    case Surface::kSkin:
      d = geo::skinDisplacement(side, c, u.x, u.y);
      break;
    case Surface::kLowerTeeth:
      d = geo::lowerTeethOffset(c);
      break;
    case Surface::kTongue:
      d = geo::tongueOffset(c);
      break;
    case Surface::kCavity:
      d = geo::cavityOffset(c);
      break;
    case Surface::kUpperTeeth:
    case Surface::kBackdrop:
      break;
  }
  return {cx_ + (u.x + d.x) * s_, (u.y + d.y) * s_};
}

double SceneModel::minJacobianDeterminant(const geo::Coeffs& c, double step_px) const {
  const double step = step_px / s_, h = 1e-4;
  double worst = 1e9;
  if (c.expressive()) {
    // The eyes and brows (upper side only).
    for (double y = 100; y <= 262; y += step) {
      for (double x = -120; x <= 120; x += step) {
        Vec a = geo::skinDisplacement(Side::kUpper, c, x - h, y), b = geo::skinDisplacement(Side::kUpper, c, x + h, y);
        Vec e = geo::skinDisplacement(Side::kUpper, c, x, y - h), f = geo::skinDisplacement(Side::kUpper, c, x, y + h);
        double j11 = 1 + (b.x - a.x) / (2 * h), j21 = (b.y - a.y) / (2 * h);
        double j12 = (f.x - e.x) / (2 * h), j22 = 1 + (f.y - e.y) / (2 * h);
        double det = j11 * j22 - j12 * j21;
        if (det < worst) worst = det;
      }
    }
  }
  for (int si = 0; si < 2; ++si) {
    Side side = si == 0 ? Side::kUpper : Side::kLower;
    for (double y = geo::kLineY - 90; y <= geo::kLineY + 110; y += step) {
      for (double x = -135; x <= 135; x += step) {
        double d = geo::lipD(x, y);
        if (side == Side::kUpper ? d > 0.5 : d < -3.5) continue;
        Vec a = geo::skinDisplacement(side, c, x - h, y), b = geo::skinDisplacement(side, c, x + h, y);
        Vec e = geo::skinDisplacement(side, c, x, y - h), f = geo::skinDisplacement(side, c, x, y + h);
        double j11 = 1 + (b.x - a.x) / (2 * h), j21 = (b.y - a.y) / (2 * h);
        double j12 = (f.x - e.x) / (2 * h), j22 = 1 + (f.y - e.y) / (2 * h);
        double det = j11 * j22 - j12 * j21;
        if (det < worst) worst = det;
      }
    }
  }
  return worst;
}

}  // namespace miketalk::synth
