// SPDX-License-Identifier: LGPL-2.1-or-later
#include "recording/expression_finder.h"

#include <glib.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>

#include "common/error.h"

namespace miketalk {
namespace {

constexpr const char* kEyeCascade = "/usr/share/opencv4/haarcascades/haarcascade_eye.xml";

// Fixed proportions of the face cascade's box where the eye cascade fails
// (measured on the synthetic subject, where the eye cascade finds them: the
// eyes' centres at 0.33 and 0.71 of the box's width, 0.42 of its height,
// each eye 0.18 x 0.10 of it; a little larger here).
constexpr double kEyeX[2] = {0.33, 0.71}, kEyeY = 0.42, kEyeW = 0.20, kEyeH = 0.12;

cv::Rect clip(cv::Rect r, cv::Size s) { return r & cv::Rect(cv::Point(), s); }

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// Median absolute deviation: the spread of a measure over the recording,
// most of which is at rest, so it is the measure's noise.
double mad(const std::vector<double>& v, double m) {
  std::vector<double> d;
  for (double x : v) d.push_back(std::fabs(x - m));
  return median(d);
}

// Sub-pixel peak of three samples (parabola through them).
double parabola(double l, double c, double r) {
  const double den = l - 2 * c + r;
  return std::fabs(den) < 1e-9 ? 0 : std::clamp(0.5 * (l - r) / den, -0.5, 0.5);
}

}  // namespace

EyeRegions findEyeRegions(const cv::Mat& reference_bgr, const FaceLayout& layout) {
  EyeRegions r;
  const cv::Size size = reference_bgr.size();
  // The face box in crop coordinates.
  const cv::Point2d f0 = layout.toWorking({double(layout.face.x), double(layout.face.y)});
  const double fw = layout.face.width * layout.scale, fh = layout.face.height * layout.scale;
  const cv::Point2d face(f0.x - layout.crop.x, f0.y - layout.crop.y);
  for (int e = 0; e < 2; ++e) {
    const double cx = face.x + kEyeX[e] * fw, cy = face.y + kEyeY * fh;
    r.eye[e] = cv::Rect(int(std::lround(cx - kEyeW * fw / 2)), int(std::lround(cy - kEyeH * fh / 2)),
                        int(std::lround(kEyeW * fw)), int(std::lround(kEyeH * fh)));
  }
  static thread_local std::unique_ptr<cv::CascadeClassifier> cascade;
  if (!cascade && g_file_test(kEyeCascade, G_FILE_TEST_IS_REGULAR)) {
    cascade = std::make_unique<cv::CascadeClassifier>(kEyeCascade);
  }
  // The upper half of the face box, each side apart: one eye each.
  const cv::Rect upper = clip(cv::Rect(int(face.x), int(face.y), int(fw), int(fh * 0.6)), size);
  if (cascade && !cascade->empty() && !upper.empty()) {
    cv::Mat grey;
    cv::cvtColor(reference_bgr(upper), grey, cv::COLOR_BGR2GRAY);
    cv::equalizeHist(grey, grey);
    std::vector<cv::Rect> eyes;
    cascade->detectMultiScale(grey, eyes, 1.05, 3, 0, cv::Size(int(fw * 0.12), int(fw * 0.12)),
                              cv::Size(int(fw * 0.4), int(fw * 0.4)));
    cv::Rect best[2];
    for (const auto& e : eyes) {
      const int side = e.x + e.width / 2 < grey.cols / 2 ? 0 : 1;
      if (e.area() > best[side].area()) best[side] = e;
    }
    if (!best[0].empty() && !best[1].empty()) {
      // The cascade's box holds the brow's lower edge and the cheek's top: the
      // eye proper is its middle.
      for (int e = 0; e < 2; ++e) {
        const cv::Rect b = best[e] + upper.tl();
        r.eye[e] = cv::Rect(b.x + b.width / 10, b.y + b.height / 4, b.width * 8 / 10, b.height * 55 / 100);
      }
      r.found = true;
    }
  }
  for (auto& e : r.eye) e = clip(e, size);
  const cv::Rect both = r.eye[0] | r.eye[1];
  const int eh = std::max(r.eye[0].height, r.eye[1].height);
  // The brows sit about one eye height above the eyes and rise by up to as much.
  r.brows = clip(cv::Rect(both.x - eh / 2, both.y - 2 * eh, both.width + eh, 2 * eh + eh / 3), size);
  r.band = clip(cv::Rect(both.x - eh, both.y - 3 * eh, both.width + 2 * eh, 4 * eh + eh / 2), size);
  if (r.eye[0].empty() || r.eye[1].empty() || r.brows.empty())
    throw Error("the eyes are outside the model image; the face box is wrong (docs/recording.md, framing)");
  return r;
}

std::vector<cv::Rect> movingParts(const EyeRegions& r, const FaceLayout& layout) {
  std::vector<cv::Rect> out;
  for (const auto& e : r.eye) {
    const int g = e.height / 3;  // the lids' folds around the box
    out.push_back(cv::Rect(e.x - g, e.y - g, e.width + 2 * g, e.height + 2 * g) + layout.crop.tl());
  }
  out.push_back(r.brows + layout.crop.tl());
  return out;
}

cv::Mat expressionBand(const cv::Mat& registered_bgr, const EyeRegions& regions) {
  cv::Mat grey;
  cv::cvtColor(registered_bgr(regions.band), grey, cv::COLOR_BGR2GRAY);
  return grey;
}

ExpressionMeter::ExpressionMeter(const cv::Mat& rest_band, const EyeRegions& regions) : r_(regions) {
  const cv::Point o = regions.band.tl();
  for (auto& e : r_.eye) e -= o;
  r_.brows -= o;
  rest_band.convertTo(rest_, CV_32F);
  for (int e = 0; e < 2; ++e) {
    // The iris is the darkest blob of the eye: the minimum after a blur of
    // about its size.
    cv::Mat eye, blurred;
    rest_(r_.eye[e]).copyTo(eye);
    const double sigma = std::max(1.0, r_.eye[e].height / 6.0);
    cv::GaussianBlur(eye, blurred, cv::Size(0, 0), sigma);
    cv::Point lo;
    cv::minMaxLoc(blurred, nullptr, nullptr, &lo, nullptr);
    const int side = std::max(5, int(std::lround(r_.eye[e].height * 0.7)) | 1);
    iris_[e] = cv::Rect(lo.x - side / 2, lo.y - side / 2, side, side) + r_.eye[e].tl();
    iris_[e] &= cv::Rect(cv::Point(), rest_.size());
    rest_(iris_[e]).copyTo(iris_tpl_[e]);
  }
}

ExpressionSample ExpressionMeter::measure(const cv::Mat& band) const {
  ExpressionSample s;
  cv::Mat f;
  band.convertTo(f, CV_32F);
  double change = 0, match = 0, gaze = 0;
  int pixels = 0;
  for (int e = 0; e < 2; ++e) {
    cv::Mat d;
    cv::absdiff(f(r_.eye[e]), rest_(r_.eye[e]), d);
    change += cv::sum(d)[0], pixels += r_.eye[e].area();
    // The rest iris searched along the eye (and a little up and down).
    const int reach_x = r_.eye[e].width / 3, reach_y = std::max(1, r_.eye[e].height / 6);
    const cv::Rect search = cv::Rect(iris_[e].x - reach_x, iris_[e].y - reach_y, iris_[e].width + 2 * reach_x,
                                     iris_[e].height + 2 * reach_y) &
                            cv::Rect(cv::Point(), f.size());
    cv::Mat score;
    cv::matchTemplate(f(search), iris_tpl_[e], score, cv::TM_CCOEFF_NORMED);
    double best = 0;
    cv::Point at;
    cv::minMaxLoc(score, nullptr, &best, nullptr, &at);
    double dx = 0;
    if (at.x > 0 && at.x + 1 < score.cols)
      dx = parabola(score.at<float>(at.y, at.x - 1), best, score.at<float>(at.y, at.x + 1));
    gaze += search.x + at.x + dx - iris_[e].x;
    match += best;
  }
  s.eye_change = change / pixels;
  s.iris_match = match / 2;
  s.gaze_px = gaze / 2;
  cv::Mat win;
  cv::createHanningWindow(win, r_.brows.size(), CV_32F);
  s.brow_lift_px = -cv::phaseCorrelate(rest_(r_.brows), f(r_.brows), win).y;
  return s;
}

const std::vector<std::string>& expressionNames() {
  static const std::vector<std::string> names = {"gaze-left", "gaze-right", "brow", "blink"};
  return names;
}

std::optional<FoundExpression> findExpression(const std::string& name,
                                              const std::vector<ExpressionSample>& samples,
                                              const ExpressionSearch& search, std::optional<double> mark_s,
                                              std::string* why) {
  // One signal per expression, 0 at rest, larger the stronger; and the
  // threshold that keeps the noise out (a multiple of its spread, and at
  // least a size that is an expression, not a registration wobble).
  std::vector<double> match, gaze, lift;
  for (int f : search.usable) {
    match.push_back(samples[size_t(f)].iris_match);
    gaze.push_back(samples[size_t(f)].gaze_px);
    lift.push_back(samples[size_t(f)].brow_lift_px);
  }
  if (search.usable.empty()) {
    *why = "no frame of the recording was registered";
    return std::nullopt;
  }
  const double m_match = median(match), m_gaze = median(gaze), m_lift = median(lift);
  const double blink_threshold = std::max(0.2, 8 * mad(match, m_match));
  const double gaze_threshold = std::max(1.0, 6 * mad(gaze, m_gaze));
  const double lift_threshold = std::max(1.0, 6 * mad(lift, m_lift));
  const bool is_blink = name == "blink";
  auto signal = [&](int f) -> double {
    const ExpressionSample& s = samples[size_t(f)];
    const double closed = m_match - s.iris_match;
    if (is_blink) return closed;
    if (closed > blink_threshold / 2) return 0;  // eyes (half) shut: no glance or brow measure there
    if (name == "brow") return s.brow_lift_px - m_lift;
    if (name == "gaze-left") return m_gaze - s.gaze_px;
    if (name == "gaze-right") return s.gaze_px - m_gaze;
    throw Error("unknown expression; the expressions are blink, brow, gaze-left and gaze-right", name);
  };
  const double threshold = is_blink ? blink_threshold : name == "brow" ? lift_threshold : gaze_threshold;

  // How strong a frame of an event is: for a blink the eyes' change (it
  // grows with the closure to the end, where the iris match has long
  // dropped), else the signal itself.
  auto strength = [&](int f) { return is_blink ? samples[size_t(f)].eye_change : signal(f); };

  std::vector<bool> usable(samples.size(), false);
  for (int f : search.usable) usable[size_t(f)] = true;
  const int n = int(samples.size());
  const int blink_max = std::max(1, int(std::lround(search.blink_max_s * search.fps)));
  // Runs of consecutive usable frames over the threshold: the events.
  struct Event {
    int first, last, peak;
    double strength;
  };
  std::vector<Event> events;
  for (int f = 0; f < n;) {
    if (!usable[size_t(f)] || signal(f) <= threshold) {
      ++f;
      continue;
    }
    Event e{f, f, f, strength(f)};
    while (f < n && usable[size_t(f)] && signal(f) > threshold) {
      if (strength(f) > e.strength) e.peak = f, e.strength = strength(f);
      e.last = f++;
    }
    events.push_back(e);
  }
  if (is_blink) {
    events.erase(std::remove_if(events.begin(), events.end(),
                                [&](const Event& e) { return e.last - e.first + 1 > blink_max; }),
                 events.end());
  }
  const Event* chosen = nullptr;
  for (const auto& e : events) {
    if (mark_s) {
      const int mark = int(std::lround(*mark_s * search.fps));
      const int reach = int(std::lround(search.mark_window_s * search.fps));
      if (e.peak < mark - reach || e.peak > mark + reach) continue;
    }
    if (!chosen || e.strength > chosen->strength) chosen = &e;
  }
  if (!chosen) {
    char b[256];
    const char* what = is_blink              ? "the eyes never close as in a blink (under 0.5 s)"
                       : name == "brow"      ? "the brows never rise by more than"
                       : name == "gaze-left" ? "the irises never move to the image's left by more than"
                                             : "the irises never move to the image's right by more than";
    if (is_blink)
      std::snprintf(b, sizeof b, "%s%s", what, mark_s ? " near the time given" : "");
    else
      std::snprintf(b, sizeof b, "%s %.1f px%s", what, threshold, mark_s ? " near the time given" : "");
    *why = b;
    return std::nullopt;
  }
  FoundExpression out;
  out.name = name;
  out.peak = chosen->peak;
  out.strength = chosen->strength;
  out.marked = bool(mark_s);
  // The frames at nearly full strength around the peak: their median is the layer.
  for (int f = chosen->first; f <= chosen->last; ++f)
    if (strength(f) >= 0.9 * chosen->strength) out.frames.push_back(f);
  return out;
}

}  // namespace miketalk
