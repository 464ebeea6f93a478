// SPDX-License-Identifier: LGPL-2.1-or-later
// ExpressionCompositor: each expression is the pair morph (pair_morph.h) of
// the frame so far toward the expression image, on the layer's box only, and
// blended in through its feathered mask; head motion is one cv::warpAffine.
#include "morph/expression_compositor.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "morph/pair_morph.h"

namespace miketalk {

namespace {

// The mask is grown by this many pixels and then blurred over as many again,
// so the expression is at full strength over its whole mask and fades to the
// frame beside it (a hard edge would show where lids or brows meet skin that
// the morph moved by a fraction of a pixel).
constexpr int kFeatherPx = 3;

std::string sizeText(cv::Size s) { return std::to_string(s.width) + "x" + std::to_string(s.height); }

double largestDisplacement(const cv::Mat& flow) {
  double best = 0;
  for (int y = 0; y < flow.rows; ++y) {
    const auto* f = flow.ptr<cv::Vec2f>(y);
    for (int x = 0; x < flow.cols; ++x) best = std::max(best, double(std::hypot(f[x][0], f[x][1])));
  }
  return best;
}

void checkLayerMat(const cv::Mat& m, cv::Size size, int type, const std::string& what,
                   const std::string& dir) {
  if (m.size() != size || m.type() != type)
    throw Error("the expression compositor needs " + what + " as " + cv::typeToString(type) + " of " +
                    sizeText(size) + " (the model's size), not " + cv::typeToString(m.type()) + " of " +
                    sizeText(m.size()),
                dir);
}

// a * m / 255 + b * (255 - m) / 255 per channel, rounded.
void blendThroughMask(const cv::Mat& a, const cv::Mat& mask, cv::Mat& b) {
  for (int y = 0; y < b.rows; ++y) {
    const uint8_t* pa = a.ptr<uint8_t>(y);
    const uint8_t* pm = mask.ptr<uint8_t>(y);
    uint8_t* pb = b.ptr<uint8_t>(y);
    for (int x = 0; x < b.cols; ++x) {
      const int m = pm[x];
      if (m == 0) continue;
      for (int c = 0; c < 3; ++c) {
        const int i = 3 * x + c;
        pb[i] = uint8_t((pa[i] * m + pb[i] * (255 - m) + 127) / 255);
      }
    }
  }
}

// b = a's colour over b with a's alpha, rounded (a CV_8UC4, b CV_8UC3).
void blendBgraOver(const cv::Mat& a, cv::Mat& b) {
  for (int y = 0; y < b.rows; ++y) {
    const uint8_t* pa = a.ptr<uint8_t>(y);
    uint8_t* pb = b.ptr<uint8_t>(y);
    for (int x = 0; x < b.cols; ++x) {
      const int m = pa[4 * x + 3];
      if (m == 0) continue;
      for (int c = 0; c < 3; ++c)
        pb[3 * x + c] = uint8_t((pa[4 * x + c] * m + pb[3 * x + c] * (255 - m) + 127) / 255);
    }
  }
}

double checkedField(double v, const char* name) {
  if (!std::isfinite(v))
    throw Error(std::string("FaceState ") + name + " is not a finite number; give a value in its range",
                std::string("FaceState::") + name);
  return v;
}

}  // namespace

struct ExpressionCompositor::Impl {
  // One expression, cut to the box where its morph can change the frame.
  struct Layer {
    const ExpressionLayer* source = nullptr;
    cv::Rect box;
    cv::Mat image, from_rest, to_rest;  // crops (views of the model's layers)
    cv::Mat feather;                    // CV_8U crop: the grown and blurred mask
    cv::Mat rest;                       // the rest viseme's crop
    // The pair prepared from rest: used whenever the frame's crop is rest's
    // (the mouth does not reach the box and no earlier layer changed it), so
    // most frames skip prepare(). Same bytes as preparing afresh.
    std::shared_ptr<morph::MorphPair> rest_pair;
  };

  std::shared_ptr<const FaceModel> model;
  cv::Size size;
  const Layer* gaze_left = nullptr;
  const Layer* gaze_right = nullptr;
  const Layer* brow = nullptr;
  const Layer* blink = nullptr;
  std::vector<Layer> layers;
  cv::Point2d pivot;
  cv::Mat head_mask, background;
  bool parallel = true;

  morph::MorphOptions options;
  morph::MorphPair pair;
  morph::MorphRenderer renderer;
  cv::Mat before, morphed, warped, warped_mask, scratch;
  cv::Rect head_box;  // the head mask's bounding box

  static bool same(const cv::Mat& a, const cv::Mat& b) {
    const size_t row = size_t(a.cols) * a.elemSize();
    for (int y = 0; y < a.rows; ++y)
      if (std::memcmp(a.ptr(y), b.ptr(y), row) != 0) return false;
    return true;
  }

  void apply(const Layer& l, double amount, cv::Mat& frame) {
    if (amount <= 0 || l.box.empty()) return;
    const cv::Mat crop = frame(l.box);
    if (same(crop, l.rest)) {
      renderer.render(*l.rest_pair, amount, morphed, parallel);
    } else {
      crop.copyTo(before);
      pair.prepare(before, l.image, l.from_rest, l.to_rest, options, parallel);
      renderer.render(pair, amount, morphed, parallel);
    }
    cv::Mat roi = frame(l.box);
    blendThroughMask(morphed, l.feather, roi);
  }

  void moveHead(const face::FaceState& s, cv::Mat& frame) {
    cv::Mat m = cv::getRotationMatrix2D(pivot, s.head_angle_deg, 1.0);
    m.at<double>(0, 2) += s.head_dx_px;
    m.at<double>(1, 2) += s.head_dy_px;
    if (head_mask.empty()) {
      cv::warpAffine(frame, warped, m, size, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
      warped.copyTo(frame);
      return;
    }
    // Only the moved head's box is warped, from the head's box (grown by the
    // largest motion) with the mask as a fourth channel: one warp instead of
    // two, a quarter of the frame instead of all of it. Outside the moved box
    // the warped mask is 0 and the frame is the background. (warpAffine's
    // fixed-point coordinates depend on the boxes' origins: the result may
    // differ from whole-frame warps of frame and mask by 2 grey levels.)
    std::vector<cv::Point2f> corners = {cv::Point2f(float(head_box.x), float(head_box.y)),
                                        cv::Point2f(float(head_box.br().x), float(head_box.y)),
                                        cv::Point2f(float(head_box.x), float(head_box.br().y)),
                                        cv::Point2f(float(head_box.br().x), float(head_box.br().y))};
    cv::transform(corners, corners, m);
    const cv::Rect whole(cv::Point(0, 0), size);
    cv::Rect box = cv::boundingRect(corners);
    box = cv::Rect(box.x - 2, box.y - 2, box.width + 4, box.height + 4) & whole;
    const int reach = int(std::ceil(std::hypot(s.head_dx_px, s.head_dy_px) +
                                    std::fabs(s.head_angle_deg) * M_PI / 180 *
                                        std::hypot(double(size.width), double(size.height)))) +
                      3;
    const cv::Rect src = cv::Rect(head_box.x - reach, head_box.y - reach, head_box.width + 2 * reach,
                                  head_box.height + 2 * reach) &
                         whole;
    const cv::Mat planes[2] = {frame(src), head_mask(src)};
    const int from_to[] = {0, 0, 1, 1, 2, 2, 3, 3};
    scratch.create(src.size(), CV_8UC4);
    cv::mixChannels(planes, 2, &scratch, 1, from_to, 4);
    background.copyTo(frame);
    if (box.empty()) return;
    // dst_box = A (src_box + src offset) + t - box offset.
    cv::Mat shifted = m.clone();
    shifted.at<double>(0, 2) += m.at<double>(0, 0) * src.x + m.at<double>(0, 1) * src.y - box.x;
    shifted.at<double>(1, 2) += m.at<double>(1, 0) * src.x + m.at<double>(1, 1) * src.y - box.y;
    cv::warpAffine(scratch, warped, shifted, box.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT,
                   cv::Scalar::all(0));
    cv::Mat roi = frame(box);
    blendBgraOver(warped, roi);
  }
};

ExpressionCompositor::ExpressionCompositor(std::shared_ptr<const FaceModel> model) : impl_(new Impl) {
  Impl& d = *impl_;
  d.model = std::move(model);
  d.size = d.model->size();
  const ExpressionLayers& ex = d.model->expressions();
  const std::string& dir = d.model->directory();
  d.pivot = cv::Point2d(d.size.width / 2.0, d.size.height / 2.0);
  if (!ex.layers.empty()) {
    if (ex.rest_viseme < 0 || ex.rest_viseme >= int(d.model->visemes().size()))
      throw Error("the model's expression layers name rest viseme " + std::to_string(ex.rest_viseme) +
                      ", which it does not have",
                  dir);
  }
  d.layers.reserve(ex.layers.size());
  for (const auto& src : ex.layers) {
    const std::string what = "expression '" + src.name + "'";
    checkLayerMat(src.image, d.size, CV_8UC3, what + "'s image", dir);
    checkLayerMat(src.flow_from_rest, d.size, CV_32FC2, what + "'s flow from rest", dir);
    checkLayerMat(src.flow_to_rest, d.size, CV_32FC2, what + "'s flow to rest", dir);
    checkLayerMat(src.mask, d.size, CV_8U, what + "'s mask", dir);
    Impl::Layer l;
    l.source = &src;
    // Grow, then soften: full strength on the mask, a ramp of kFeatherPx beside it.
    cv::Mat grown, feather;
    cv::dilate(src.mask, grown,
               cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * kFeatherPx + 1, 2 * kFeatherPx + 1}));
    cv::blur(grown, feather, {2 * kFeatherPx + 1, 2 * kFeatherPx + 1}, {-1, -1}, cv::BORDER_CONSTANT);
    cv::bitwise_or(feather, src.mask, feather);
    const cv::Rect mask_box = cv::boundingRect(feather);
    if (mask_box.empty()) {
      d.layers.push_back(l);
      continue;
    }
    // Pixels from outside the mask may land in it (and those in it may come
    // from beside it): the morph's box is the mask's, grown by the largest motion.
    const int reach = int(std::ceil(std::max(largestDisplacement(src.flow_from_rest),
                                             largestDisplacement(src.flow_to_rest)))) +
                      2;
    cv::Rect box(mask_box.x - reach, mask_box.y - reach, mask_box.width + 2 * reach,
                 mask_box.height + 2 * reach);
    box &= cv::Rect(cv::Point(0, 0), d.size);
    l.box = box;
    l.image = src.image(box);
    l.from_rest = src.flow_from_rest(box).clone();
    l.to_rest = src.flow_to_rest(box).clone();
    l.feather = feather(box).clone();
    l.rest = d.model->image(ex.rest_viseme)(box).clone();
    l.rest_pair = std::make_shared<morph::MorphPair>();
    l.rest_pair->prepare(l.rest, l.image, l.from_rest, l.to_rest, d.options);
    d.layers.push_back(l);
  }
  for (const auto& l : d.layers) {
    if (l.source->name == kExpressionGazeLeft) d.gaze_left = &l;
    if (l.source->name == kExpressionGazeRight) d.gaze_right = &l;
    if (l.source->name == kExpressionBrow) d.brow = &l;
    if (l.source->name == kExpressionBlink) d.blink = &l;
  }
  if (!ex.head_mask.empty()) {
    checkLayerMat(ex.head_mask, d.size, CV_8U, "the head mask", dir);
    checkLayerMat(ex.background, d.size, CV_8UC3, "the background (it comes with the head mask)", dir);
    d.head_mask = ex.head_mask;
    d.background = ex.background;
    const cv::Rect head = cv::boundingRect(ex.head_mask);
    d.head_box = head;
    if (!head.empty()) d.pivot = cv::Point2d(head.x + head.width / 2.0, head.y + 0.8 * head.height);
  }
}

ExpressionCompositor::~ExpressionCompositor() = default;

bool ExpressionCompositor::hasBlink() const { return impl_->blink != nullptr; }
bool ExpressionCompositor::hasBrow() const { return impl_->brow != nullptr; }
bool ExpressionCompositor::hasGaze() const {
  return impl_->gaze_left != nullptr || impl_->gaze_right != nullptr;
}
bool ExpressionCompositor::hasHeadMask() const { return !impl_->head_mask.empty(); }
cv::Point2d ExpressionCompositor::headPivot() const { return impl_->pivot; }
void ExpressionCompositor::setParallel(bool allowed) { impl_->parallel = allowed; }

void ExpressionCompositor::compose(const cv::Mat& mouth, const face::FaceState& raw, cv::Mat& out) {
  Impl& d = *impl_;
  if (mouth.size() != d.size || mouth.type() != CV_8UC3)
    throw Error("the expression compositor needs the mouth frame as CV_8UC3 of " + sizeText(d.size) +
                    " (the model's size), not " + cv::typeToString(mouth.type()) + " of " +
                    sizeText(mouth.size()),
                d.model->directory());
  face::FaceState s;
  s.blink = std::clamp(checkedField(raw.blink, "blink"), 0.0, 1.0);
  s.brow = std::clamp(checkedField(raw.brow, "brow"), 0.0, 1.0);
  s.gaze = std::clamp(checkedField(raw.gaze, "gaze"), -1.0, 1.0);
  s.head_angle_deg = checkedField(raw.head_angle_deg, "head_angle_deg");
  s.head_dx_px = checkedField(raw.head_dx_px, "head_dx_px");
  s.head_dy_px = checkedField(raw.head_dy_px, "head_dy_px");
  if (out.data != mouth.data || out.size() != mouth.size() || out.type() != mouth.type()) mouth.copyTo(out);
  if (s.atRest()) return;
  if (s.gaze < 0 && d.gaze_left) d.apply(*d.gaze_left, -s.gaze, out);
  if (s.gaze > 0 && d.gaze_right) d.apply(*d.gaze_right, s.gaze, out);
  if (d.brow) d.apply(*d.brow, s.brow, out);
  if (d.blink) d.apply(*d.blink, s.blink, out);
  if (s.head_angle_deg != 0 || s.head_dx_px != 0 || s.head_dy_px != 0) d.moveHead(s, out);
}

}  // namespace miketalk
