// SPDX-License-Identifier: LGPL-2.1-or-later
// SyntheticFace: rendering and exact ground-truth correspondence.
#include "synth/synthetic_face.h"

#include <cmath>
#include <string>

#include <opencv2/core/utility.hpp>

#include "common/error.h"
#include "synth/scene_model.h"

namespace miketalk::synth {

namespace {

cv::Size checkedSize(cv::Size size) {
  const std::string where = std::to_string(size.width) + "x" + std::to_string(size.height);
  if (size.width % 2 != 0 || size.height % 2 != 0)
    throw Error("the synthetic face needs an even width and height; round the size to even numbers", where);
  if (size.height < 240 || size.height > 8192)
    throw Error("the synthetic face needs a height between 240 and 8192 pixels", where);
  if (size.width * 4 < size.height * 3 || size.width > 4 * size.height)
    throw Error("the synthetic face needs a width between 0.75 and 4 times its height, so the head fits",
                where);
  return size;
}

}  // namespace

SyntheticFace::SyntheticFace() : SyntheticFace(cv::Size(kDefaultWidth, kDefaultHeight)) {}

SyntheticFace::SyntheticFace(cv::Size size) : scene_(new SceneModel(checkedSize(size))) {}

SyntheticFace::~SyntheticFace() { delete scene_; }

SyntheticFace::SyntheticFace(SyntheticFace&& other) noexcept : scene_(other.scene_) {
  other.scene_ = nullptr;
}

SyntheticFace& SyntheticFace::operator=(SyntheticFace&& other) noexcept {
  if (this != &other) {
    delete scene_;
    scene_ = other.scene_;
    other.scene_ = nullptr;
  }
  return *this;
}

cv::Size SyntheticFace::size() const { return scene_->size(); }

void SyntheticFace::render(const Articulation& pose, cv::Mat& bgr) const {
  scene_->evaluateImage(geo::coeffsOf(pose), &bgr, nullptr);
}

void SyntheticFace::renderBackground(cv::Mat& bgr) const { scene_->evaluateBackdrop(bgr); }

namespace {

// The head's matte from evaluated samples (CV_8U, coverage * 255 rounded).
void matteOf(const std::vector<SceneModel::Sample>& samples, cv::Size sz, cv::Mat& matte) {
  matte.create(sz, CV_8U);
  for (int y = 0; y < sz.height; ++y)
    for (int x = 0; x < sz.width; ++x) {
      double v = samples[static_cast<size_t>(y) * sz.width + x].head * 255.0 + 0.5;
      matte.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(v >= 255 ? 255 : (v <= 0 ? 0 : static_cast<int>(v)));
    }
}

// The inverse of the head's motion: which head point each pixel shows.
// Only + - * / (the renderer's rule, procedural.h).
cv::Matx23d imageToHead(const cv::Matx23d& m) {
  const double det = m(0, 0) * m(1, 1) - m(0, 1) * m(1, 0);
  if (!(std::abs(det) > 1e-9))
    throw Error("the head's motion must be an invertible transform (a rotation and translation)",
                "determinant " + std::to_string(det));
  const double a = m(1, 1) / det, b = -m(0, 1) / det, c = -m(1, 0) / det, d = m(0, 0) / det;
  return cv::Matx23d(a, b, -(a * m(0, 2) + b * m(1, 2)), c, d, -(c * m(0, 2) + d * m(1, 2)));
}

}  // namespace

void SyntheticFace::headMatte(const Articulation& pose, cv::Mat& matte) const {
  std::vector<SceneModel::Sample> samples;
  scene_->evaluateImage(geo::coeffsOf(pose), nullptr, &samples);
  matteOf(samples, size(), matte);
}

void SyntheticFace::renderRegion(const Articulation& pose, cv::Rect region, cv::Mat& bgr) const {
  scene_->evaluateRegion(geo::coeffsOf(pose), region, bgr);
}

void SyntheticFace::renderMovedHead(const Articulation& pose, const cv::Matx23d& head_to_image,
                                    cv::Mat& bgr) const {
  scene_->evaluateMoved(geo::coeffsOf(pose), imageToHead(head_to_image), &bgr, nullptr);
}

void SyntheticFace::movedHeadMatte(const Articulation& pose, const cv::Matx23d& head_to_image,
                                   cv::Mat& matte) const {
  std::vector<SceneModel::Sample> samples;
  scene_->evaluateMoved(geo::coeffsOf(pose), imageToHead(head_to_image), nullptr, &samples);
  matteOf(samples, size(), matte);
}

void SyntheticFace::surfaces(const Articulation& pose, cv::Mat& ids, cv::Mat* coverage) const {
  std::vector<SceneModel::Sample> samples;
  scene_->evaluateImage(geo::coeffsOf(pose), nullptr, &samples);
  const cv::Size sz = size();
  ids.create(sz, CV_8U);
  if (coverage) coverage->create(sz, CV_32F);
  for (int y = 0; y < sz.height; ++y) {
    for (int x = 0; x < sz.width; ++x) {
      const auto& s = samples[static_cast<size_t>(y) * sz.width + x];
      ids.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(s.front);
      if (coverage) coverage->at<float>(y, x) = s.coverage;
    }
  }
}

namespace {

// Does `at` show the same surface point as `ref`, cleanly?
bool sameClean(const SceneModel::Sample& ref, const SceneModel::Sample& at) {
  return at.pure && at.front == ref.front;
}

}  // namespace

void SyntheticFace::correspondence(const Articulation& from, const Articulation& to, cv::Mat& flow,
                                   cv::Mat& valid) const {
  const geo::Coeffs cf = geo::coeffsOf(from), ct = geo::coeffsOf(to);
  std::vector<SceneModel::Sample> sf, st;
  scene_->evaluateImage(cf, nullptr, &sf);
  scene_->evaluateImage(ct, nullptr, &st);
  const int w = size().width, h = size().height;
  flow.create(h, w, CV_32FC2);
  valid.create(h, w, CV_8U);
  auto at = [w](const std::vector<SceneModel::Sample>& v, int x, int y) -> const SceneModel::Sample& {
    return v[static_cast<size_t>(y) * w + x];
  };
  cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      auto* fo = flow.ptr<cv::Vec2f>(y);
      auto* va = valid.ptr<std::uint8_t>(y);
      for (int x = 0; x < w; ++x) {
        const auto& s = at(sf, x, y);
        cv::Point2d q = scene_->imagePosition(s.front, s.side, ct, s.u);
        fo[x] = cv::Vec2f(static_cast<float>(q.x - x), static_cast<float>(q.y - y));
        // Clean in `from`: the pixel and its 8 neighbours show this surface unblended.
        bool ok = s.pure && x > 0 && y > 0 && x + 1 < w && y + 1 < h;
        for (int dy = -1; ok && dy <= 1; ++dy)
          for (int dx = -1; ok && dx <= 1; ++dx) ok = sameClean(s, at(sf, x + dx, y + dy));
        // Clean in `to`: the four pixels a bilinear lookup at q reads show it too.
        if (ok) ok = q.x >= 0 && q.y >= 0 && q.x < w - 1 && q.y < h - 1;
        if (ok) {
          int qx = static_cast<int>(q.x), qy = static_cast<int>(q.y);
          ok = sameClean(s, at(st, qx, qy)) && sameClean(s, at(st, qx + 1, qy)) &&
               sameClean(s, at(st, qx, qy + 1)) && sameClean(s, at(st, qx + 1, qy + 1));
        }
        // And q itself shows this very point (not another part of the same
        // layer). Where q is a pixel (no motion), the `to` grid already says.
        if (ok && q.x == std::floor(q.x) && q.y == std::floor(q.y)) {
          const auto& g = at(st, static_cast<int>(q.x), static_cast<int>(q.y));
          double ex = g.u.x - s.u.x, ey = g.u.y - s.u.y;
          ok = ex * ex + ey * ey < 1e-4;
        } else if (ok) {
          SceneModel::Warm warm;
          warm.has_upper = warm.has_lower = true;
          warm.upper = warm.lower = {s.u.x - 1.0 / scene_->pxPerUnit(), s.u.y};
          SceneModel::Sample back;
          scene_->evaluate(ct, q.x, q.y, warm, nullptr, &back);
          double ex = back.u.x - s.u.x, ey = back.u.y - s.u.y;
          ok = back.pure && back.front == s.front && ex * ex + ey * ey < 1e-4;
        }
        va[x] = ok ? 255 : 0;
      }
    }
  });
}

bool SyntheticFace::mapPoint(const Articulation& from, const Articulation& to, cv::Point2d p,
                             cv::Point2d& q) const {
  SceneModel::Warm warm;
  SceneModel::Sample s;
  scene_->evaluate(geo::coeffsOf(from), p.x, p.y, warm, nullptr, &s);
  if (!s.pure) return false;
  q = scene_->imagePosition(s.front, s.side, geo::coeffsOf(to), s.u);
  return true;
}

double SyntheticFace::minJacobianDeterminant(const Articulation& pose, double step) const {
  return scene_->minJacobianDeterminant(geo::coeffsOf(pose), step);
}

}  // namespace miketalk::synth
