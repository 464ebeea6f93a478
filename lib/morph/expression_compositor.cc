// SPDX-License-Identifier: LGPL-2.1-or-later
// ExpressionCompositor: each expression is the pair morph (pair_morph.h) of
// the frame so far toward the expression image, on the layer's box only, and
// blended in through its feathered mask; head motion is one cv::warpAffine.
#include "morph/expression_compositor.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "morph/head_composite.h"
#include "morph/head_warp.h"
#include "morph/mask_blend.h"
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

// The first byte in [from, to) where a and b differ (to when none), and the
// last one in [from, to) (from must differ): a word at a time, since a
// changed row differs over a short span of a long row.
int firstDifference(const uint8_t* a, const uint8_t* b, int from, int to) {
  int i = from;
  for (; i + 8 <= to; i += 8) {
    uint64_t x, y;
    std::memcpy(&x, a + i, 8);
    std::memcpy(&y, b + i, 8);
    if (x != y) break;
  }
  while (i < to && a[i] == b[i]) ++i;
  return i;
}
int lastDifference(const uint8_t* a, const uint8_t* b, int from, int to) {
  int i = to;
  for (; i - 8 >= from; i -= 8) {
    uint64_t x, y;
    std::memcpy(&x, a + i - 8, 8);
    std::memcpy(&y, b + i - 8, 8);
    if (x != y) break;
  }
  while (i > from && a[i - 1] == b[i - 1]) --i;
  return i - 1;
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
    // The last crop that was not rest's (the layer's own copy: the pair
    // keeps a view of it) and its prepared pair, when last_valid.
    cv::Mat last_from;
    morph::MorphPair last_pair;
    bool last_valid = false;
    // The last result: the crop it was applied to, the amount and the crop
    // after. A brow held up through a word, a glance held, lids held shut
    // give the same crop and amount frame after frame, and so these bytes
    // (the morph and the blend are functions of the two alone).
    cv::Mat held_from, held_out;
    double held_amount = 0;
    bool held_valid = false;
  };

  std::shared_ptr<const FaceModel> model;
  cv::Size size;
  Layer* gaze_left = nullptr;
  Layer* gaze_right = nullptr;
  Layer* brow = nullptr;
  Layer* blink = nullptr;
  std::vector<Layer> layers;
  cv::Point2d pivot;
  cv::Mat head_mask, background;
  bool parallel = true;
  bool plain = false;  // setPlain()

  morph::MorphOptions options;
  morph::MorphRenderer renderer;
  cv::Mat morphed, warped, warped_behind;
  // premultiplyRows()' cache.
  cv::Mat head_full, behind_full, premult_from;
  cv::Mat not_clear_full, not_solid_full;  // headClassRow() of each valid row (head_warp.h)
  morph::HeadWarpWorkspace head_warp;
  cv::Range premult_cols = cv::Range(0, 0);
  std::vector<uint8_t> premult_valid;
  // Where the head can be: the head mask's bounding box and every pixel where
  // a viseme differs from the background (the chin of an open mouth).
  cv::Rect content_box;

  static bool same(const cv::Mat& a, const cv::Mat& b) {
    const size_t row = size_t(a.cols) * a.elemSize();
    for (int y = 0; y < a.rows; ++y)
      if (std::memcmp(a.ptr(y), b.ptr(y), row) != 0) return false;
    return true;
  }

  void apply(Layer& l, double amount, cv::Mat& frame) {
    if (amount <= 0 || l.box.empty()) return;
    cv::Mat crop = frame(l.box);
    if (!plain && l.held_valid && amount == l.held_amount && same(crop, l.held_from)) {
      l.held_out.copyTo(crop);
      return;
    }
    if (!plain) {
      l.held_valid = false;  // until the blend is done
      crop.copyTo(l.held_from);
    }
    if (same(crop, l.rest)) {
      renderer.render(*l.rest_pair, amount, morphed, parallel);
    } else {
      // An earlier layer (a glance held for a second) gives the same crop
      // frame after frame: its pair is prepared once.
      if (plain || !l.last_valid || !same(crop, l.last_from)) {
        l.last_valid = false;  // until prepare() returns
        crop.copyTo(l.last_from);
        l.last_pair.prepare(l.last_from, l.image, l.from_rest, l.to_rest, options, parallel);
        l.last_valid = true;
      }
      renderer.render(l.last_pair, amount, morphed, parallel);
    }
    if (plain) {
      morph::blendThroughMaskPlain(morphed, l.feather, crop);
      return;
    }
    morph::blendThroughMask(morphed, l.feather, crop);
    crop.copyTo(l.held_out);
    l.held_amount = amount;
    l.held_valid = true;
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
    // The head is warped premultiplied: the frame is matte x head + (1 -
    // matte) x background, so the head's own part, frame - (1 - matte) x
    // background, is warped with the matte and composited over the
    // background once (warping the frame as it is would blend the edge
    // twice, docs/living-face.md "Head motion against the truth"). The matte
    // is the frame's: the model's head mask, raised where the frame differs
    // from the background (an open mouth's chin below the rest pose's
    // outline), see kHeadMatteRampLevels and premultiplyHead() (head_composite.h).
    //
    // Only the moved content's box is warped, from the content box (grown by
    // the largest motion): two 8-bit warps of a part of the frame. Outside
    // the moved box the frame is the background. (warpAffine's fixed-point
    // coordinates depend on the boxes' origins: the result may differ from
    // whole-frame warps by a grey level or two.) The fast path does the same
    // warps by parts (head_warp.h), from the premultiplied rows kept from the
    // frames before (premultiplyRows); setPlain() does them as written here.
    std::vector<cv::Point2f> corners = {cv::Point2f(float(content_box.x), float(content_box.y)),
                                        cv::Point2f(float(content_box.br().x), float(content_box.y)),
                                        cv::Point2f(float(content_box.x), float(content_box.br().y)),
                                        cv::Point2f(float(content_box.br().x), float(content_box.br().y))};
    cv::transform(corners, corners, m);
    const cv::Rect whole(cv::Point(0, 0), size);
    cv::Rect box = cv::boundingRect(corners);
    box = cv::Rect(box.x - 2, box.y - 2, box.width + 4, box.height + 4) & whole;
    const int reach = int(std::ceil(std::hypot(s.head_dx_px, s.head_dy_px) +
                                    std::fabs(s.head_angle_deg) * M_PI / 180 *
                                        std::hypot(double(size.width), double(size.height)))) +
                      3;
    const cv::Rect src = cv::Rect(content_box.x - reach, content_box.y - reach, content_box.width + 2 * reach,
                                  content_box.height + 2 * reach) &
                         whole;
    cv::Mat head_src, behind_src;
    if (plain) {
      morph::premultiplyHeadPlain(frame(src), head_mask(src), background(src), head_src, behind_src);
    } else {
      premultiplyRows(frame, src);
      head_src = head_full(src);
      behind_src = behind_full(src);
    }
    background.copyTo(frame);
    if (box.empty()) return;
    // dst_box = A (src_box + src offset) + t - box offset.
    cv::Mat shifted = m.clone();
    shifted.at<double>(0, 2) += m.at<double>(0, 0) * src.x + m.at<double>(0, 1) * src.y - box.x;
    shifted.at<double>(1, 2) += m.at<double>(1, 0) * src.x + m.at<double>(1, 1) * src.y - box.y;
    cv::Mat roi = frame(box);
    if (!plain) {
      // The same bytes by parts: the background stays where only background
      // lands, the colour alone where only the solid head does (head_warp.h).
      morph::HeadSource part;
      part.head = head_src;
      part.behind = behind_src;
      part.colour = premult_from(src);
      const cv::Rect counts(src.x, src.y, src.width + 1, src.height);
      part.not_clear = not_clear_full(counts);
      part.not_solid = not_solid_full(counts);
      morph::warpHeadOver(part, shifted, roi, head_warp, parallel);
      return;
    }
    cv::warpAffine(head_src, warped, shifted, box.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT,
                   cv::Scalar::all(0));
    cv::warpAffine(behind_src, warped_behind, shifted, box.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT,
                   cv::Scalar::all(0));
    morph::compositeHeadOverPlain(warped, warped_behind, roi);
  }

  // head_full and behind_full hold premultiplyHead() of the frame over `src`
  // (the warp takes views of them, so the bytes are those of premultiplying
  // the crop itself). A row is made again only where the frame's bytes differ
  // from those it was made from: the head mask and background never change,
  // and from one frame to the next only the mouth's and eyes' rows do (none
  // while the mouth holds).
  void premultiplyRows(const cv::Mat& frame, const cv::Rect& src) {
    if (head_full.empty()) {
      head_full.create(size, CV_8UC4);
      behind_full.create(size, CV_8UC3);
      premult_from.create(size, CV_8UC3);
      not_clear_full.create(size.height, size.width + 1, CV_32S);
      not_solid_full.create(size.height, size.width + 1, CV_32S);
      premult_valid.assign(size_t(size.height), 0);
    }
    if (src.x < premult_cols.start || src.br().x > premult_cols.end) {
      // Grown with a margin, so that a slowly growing sway does not remake every row each frame.
      constexpr int kMargin = 16;
      premult_cols = premult_cols.empty()
                         ? cv::Range(src.x, src.br().x)
                         : cv::Range(std::min(premult_cols.start, src.x), std::max(premult_cols.end, src.br().x));
      premult_cols = cv::Range(std::max(0, premult_cols.start - kMargin),
                               std::min(size.width, premult_cols.end + kMargin));
      std::fill(premult_valid.begin(), premult_valid.end(), 0);
    }
    // Per row, the pixels [x0, x1) that must be made again: the whole
    // range for a row not made yet, else the span of pixels whose bytes
    // differ from those it was made from (empty when none: the mouth moves
    // in its box, the eyes in theirs, so most of a changed row is kept).
    const int c0 = premult_cols.start, c1 = premult_cols.end;
    auto changed = [&](int y) -> cv::Range {
      if (!premult_valid[size_t(y)]) return cv::Range(c0, c1);
      const uint8_t* now = frame.ptr<uint8_t>(y);
      const uint8_t* was = premult_from.ptr<uint8_t>(y);
      const int first = firstDifference(now, was, 3 * c0, 3 * c1);
      if (first == 3 * c1) return cv::Range(0, 0);
      const int last = lastDifference(now, was, first, 3 * c1);
      return cv::Range(first / 3, last / 3 + 1);
    };
    for (int y = src.y; y < src.br().y;) {
      cv::Range span = changed(y);
      if (span.empty()) {
        ++y;
        continue;
      }
      // A run of changed rows is made as one block over the union of their spans.
      int y1 = y + 1;
      for (; y1 < src.br().y; ++y1) {
        const cv::Range next = changed(y1);
        if (next.empty()) break;
        span = cv::Range(std::min(span.start, next.start), std::max(span.end, next.end));
      }
      const cv::Rect run(span.start, y, span.size(), y1 - y);
      cv::Mat head = head_full(run), behind = behind_full(run);
      morph::premultiplyHead(frame(run), head_mask(run), background(run), head, behind, parallel);
      frame(run).copyTo(premult_from(run));
      // The prefix counts over the span; those after it move by what the
      // span's counts changed (mostly nothing: a mouth that moves inside the
      // head leaves its pixels solid). A row not made before has the whole
      // range for its span.
      const int n = span.size(), tail = c1 - span.end;
      for (int r = y; r < y1; ++r) {
        int32_t* not_clear = not_clear_full.ptr<int32_t>(r) + span.start;
        int32_t* not_solid = not_solid_full.ptr<int32_t>(r) + span.start;
        if (span.start == c0) not_clear[0] = not_solid[0] = 0;
        const int32_t clear_was = not_clear[n], solid_was = not_solid[n];
        morph::headClassRow(head_full.ptr<uint8_t>(r) + 4 * span.start,
                            background.ptr<uint8_t>(r) + 3 * span.start, n, not_clear, not_solid);
        const int32_t clear_by = not_clear[n] - clear_was, solid_by = not_solid[n] - solid_was;
        if (clear_by != 0 || solid_by != 0)
          for (int i = n + 1; i <= n + tail; ++i) not_clear[i] += clear_by, not_solid[i] += solid_by;
      }
      std::fill(premult_valid.begin() + y, premult_valid.begin() + y1, 1);
      y = y1;
    }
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
  for (auto& l : d.layers) {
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
    d.content_box = head;
    for (int v = 0; v < int(d.model->visemes().size()); ++v) {
      cv::Mat diff, ch[3];
      cv::absdiff(d.model->image(v), d.background, diff);
      cv::split(diff, ch);
      d.content_box |= cv::boundingRect((ch[0] | ch[1] | ch[2]) != 0);
    }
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
void ExpressionCompositor::setPlain(bool plain) { impl_->plain = plain; }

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
  // The head: a turn at most, and no farther than off the frame (the
  // behaviour model moves it by a few degrees and pixels).
  s.head_angle_deg = std::clamp(checkedField(raw.head_angle_deg, "head_angle_deg"), -180.0, 180.0);
  s.head_dx_px =
      std::clamp(checkedField(raw.head_dx_px, "head_dx_px"), -double(d.size.width), double(d.size.width));
  s.head_dy_px =
      std::clamp(checkedField(raw.head_dy_px, "head_dy_px"), -double(d.size.height), double(d.size.height));
  if (out.data != mouth.data || out.size() != mouth.size() || out.type() != mouth.type()) mouth.copyTo(out);
  if (s.atRest()) return;
  if (s.gaze < 0 && d.gaze_left) d.apply(*d.gaze_left, -s.gaze, out);
  if (s.gaze > 0 && d.gaze_right) d.apply(*d.gaze_right, s.gaze, out);
  if (d.brow) d.apply(*d.brow, s.brow, out);
  if (d.blink) d.apply(*d.blink, s.blink, out);
  if (s.head_angle_deg != 0 || s.head_dx_px != 0 || s.head_dy_px != 0) d.moveHead(s, out);
}

}  // namespace miketalk
