// SPDX-License-Identifier: LGPL-2.1-or-later
#include "morph/synthetic_truth.h"

#include <cmath>

#include <opencv2/imgproc.hpp>

namespace miketalk::morph {

namespace {

class TruthModel final : public FaceModel {
 public:
  explicit TruthModel(std::shared_ptr<const synth::SyntheticFace> face) : face_(std::move(face)) {
    names_ = synth::visemeNames();
    for (const std::string& n : names_) {
      cv::Mat img;
      face_->render(synth::visemeArticulation(n), img);
      images_.push_back(img);
    }
  }
  const std::string& directory() const override { return dir_; }
  cv::Size size() const override { return face_->size(); }
  const std::vector<std::string>& visemes() const override { return names_; }
  int visemeIndex(const std::string& name) const override {
    for (size_t i = 0; i < names_.size(); ++i)
      if (names_[i] == name) return int(i);
    return -1;
  }
  const PhoneMap& phoneMap() const override { return map_; }  // not needed to morph
  const cv::Mat& image(int v) const override { return images_.at(size_t(v)); }
  void flow(int i, int j, cv::Mat& out) const override {
    cv::Mat valid;
    face_->correspondence(synth::visemeArticulation(names_.at(size_t(i))),
                          synth::visemeArticulation(names_.at(size_t(j))), out, valid);
  }
  double maxDisplacement(int i, int j) const override {
    cv::Mat f;
    flow(i, j, f);
    std::vector<cv::Mat> xy;
    cv::split(f, xy);
    cv::Mat mag;
    cv::magnitude(xy[0], xy[1], mag);
    double hi = 0;
    cv::minMaxLoc(mag, nullptr, &hi);
    return hi;
  }

 private:
  std::shared_ptr<const synth::SyntheticFace> face_;
  std::string dir_ = "<synthetic subject, true flows>";
  std::vector<std::string> names_;
  std::vector<cv::Mat> images_;
  PhoneMap map_;
};

}  // namespace

SyntheticTruth::SyntheticTruth(cv::Size size)
    : face_(std::make_shared<synth::SyntheticFace>(size)), model_(std::make_shared<TruthModel>(face_)) {
  const int silence = model_->visemeIndex("#");
  cv::Mat changed = cv::Mat::zeros(size, CV_8U), diff;
  std::vector<cv::Mat> channels;
  for (size_t v = 0; v < model_->visemes().size(); ++v) {
    cv::absdiff(model_->image(int(v)), model_->image(silence), diff);
    cv::split(diff, channels);
    for (const cv::Mat& c : channels) changed |= c > 0;
  }
  const cv::Rect box = cv::boundingRect(changed);
  mouth_ = cv::Rect(box.x - 8, box.y - 8, box.width + 16, box.height + 16) & cv::Rect(cv::Point(), size);
}

void SyntheticTruth::inBetween(const std::string& from, const std::string& to, double alpha,
                               cv::Mat& out) const {
  face_->render(synth::lerp(synth::visemeArticulation(from), synth::visemeArticulation(to), float(alpha)),
                out);
}

void SyntheticTruth::inBetween(const std::string& from, const std::string& to, double alpha, cv::Rect region,
                               cv::Mat& out) const {
  face_->renderRegion(
      synth::lerp(synth::visemeArticulation(from), synth::visemeArticulation(to), float(alpha)), region, out);
}

cv::Matx23d SyntheticTruth::headMotion(const face::FaceState& s, cv::Point2d c) {
  // Counter-clockwise on screen with y down: (x - cx, y - cy) goes to
  // (cos * dx + sin * dy, -sin * dx + cos * dy).
  const double a = s.head_angle_deg * M_PI / 180, co = std::cos(a), si = std::sin(a);
  return cv::Matx23d(co, si, c.x - co * c.x - si * c.y + s.head_dx_px,  //
                     -si, co, c.y + si * c.x - co * c.y + s.head_dy_px);
}

void SyntheticTruth::movedHead(const std::string& mouth, const face::FaceState& state, cv::Point2d pivot,
                               cv::Mat& bgr, cv::Mat& matte) const {
  const cv::Matx23d m = headMotion(state, pivot);
  face_->renderMovedHead(synth::visemeArticulation(mouth), m, bgr);
  face_->movedHeadMatte(synth::visemeArticulation(mouth), m, matte);
}

}  // namespace miketalk::morph
