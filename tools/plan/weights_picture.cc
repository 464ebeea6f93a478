// SPDX-License-Identifier: LGPL-2.1-or-later
#include "weights_picture.h"

#include <algorithm>
#include <cstdio>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "timeline/coarticulated_plan.h"

namespace miketalk {
namespace {

const cv::Scalar kInk(40, 40, 40), kGrid(225, 225, 225), kPhone(245, 240, 235), kReach(40, 40, 220);
constexpr int kWidth = 1800, kLeft = 150, kRight = 30;

void text(cv::Mat& img, const std::string& s, int x, int y, double scale = 0.42, const cv::Scalar& c = kInk) {
  cv::putText(img, s, {x, y}, cv::FONT_HERSHEY_SIMPLEX, scale, c, 1, cv::LINE_AA);
}

int textWidth(const std::string& s, double scale = 0.42) {
  int base = 0;
  return cv::getTextSize(s, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &base).width;
}

void centred(cv::Mat& img, const std::string& s, int x, int y, double scale = 0.42,
             const cv::Scalar& c = kInk) {
  text(img, s, x - textWidth(s, scale) / 2, y, scale, c);
}

// A colour per viseme, spread over the hue circle (BGR).
cv::Scalar colourOf(int v, int count) {
  cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar((v * 180 / std::max(1, count) * 7) % 180, 150, 235)), bgr;
  cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
  const cv::Vec3b c = bgr.at<cv::Vec3b>(0, 0);
  return cv::Scalar(c[0], c[1], c[2]);
}

}  // namespace

void drawWeightsPicture(const UtteranceTimeline& u, const PhoneMap& map, const FramePlan& blended,
                        const FramePlan& pairwise, double amount, const std::string& title,
                        const std::string& path) {
  const int height = 520;
  cv::Mat img(height, kWidth, CV_8UC3, cv::Scalar(255, 255, 255));
  const auto& visemes = map.visemes();
  const int nv = static_cast<int>(visemes.size());
  const double total_ns = static_cast<double>(std::max<int64_t>(1, blended.outputDurationNs()));
  auto x = [&](int64_t ns) {
    return kLeft + static_cast<int>((kWidth - kLeft - kRight) * ns / total_ns + 0.5);
  };
  text(img, title, 20, 28, 0.6);
  char summary[160];
  std::snprintf(summary, sizeof summary, "%zu frames at %d/%d fps; coarticulation %.2f (top) and 0 (bottom)",
                blended.frames.size(), blended.fps_n, blended.fps_d, amount);
  text(img, summary, kWidth - kRight - textWidth(summary, 0.5), 28, 0.5);

  // Time grid every 100 ms (output time; the input's where nothing is stretched).
  for (int64_t t = 0; t <= blended.outputDurationNs(); t += 100000000) {
    cv::line(img, {x(t), 50}, {x(t), 440}, kGrid, 1);
    if ((t / 100000000) % 2 == 0) centred(img, cv::format("%.1f s", t * 1e-9), x(t), 456, 0.38);
  }
  // The phones, at their output times.
  text(img, "phones", 10, 78);
  for (const TimedPhone& p : u.phones) {
    const int x0 = x(outputTimeNs(blended, p.start_ns)), x1 = x(outputTimeNs(blended, p.end_ns));
    cv::rectangle(img, {x0, 60}, {x1, 92}, kPhone, cv::FILLED);
    cv::rectangle(img, {x0, 60}, {x1, 92}, kInk, 1);
    if (textWidth(p.name, 0.45) < x1 - x0) centred(img, p.name, (x0 + x1) / 2, 81, 0.45);
  }

  // Each frame: a bar from its time to the next frame's, stacked by weight
  // (heaviest at the bottom), the heaviest viseme's name above the bar
  // where it changes.
  auto rows = [&](const FramePlan& plan, bool use_blend, int y0, int y1, const char* label, const char* sub) {
    text(img, label, 10, (y0 + y1) / 2);
    text(img, sub, 10, (y0 + y1) / 2 + 16, 0.38);
    int last_top = -1;
    for (size_t k = 0; k < plan.frames.size(); ++k) {
      const PlannedFrame& f = plan.frames[k];
      const std::vector<WeightedViseme> w = use_blend ? f.blend : pairwiseBlend(f);
      const int xa = x(plan.frameTimeNs(int64_t(k))), xb = x(plan.frameTimeNs(int64_t(k) + 1)) - 1;
      double below = 0.0;
      for (const WeightedViseme& e : w) {
        const int ya = y1 - static_cast<int>((below + e.weight) * (y1 - y0) + 0.5);
        const int yb = y1 - static_cast<int>(below * (y1 - y0) + 0.5);
        cv::rectangle(img, {xa, ya}, {xb, yb}, colourOf(e.viseme, nv), cv::FILLED);
        below += e.weight;
      }
      if (f.must_reach || (!use_blend && f.closed_lip)) cv::rectangle(img, {xa, y0}, {xb, y1}, kReach, 2);
      if (!w.empty() && w[0].viseme != last_top) {
        centred(img, visemes[static_cast<size_t>(w[0].viseme)], (xa + xb) / 2, y0 - 4, 0.36);
        last_top = w[0].viseme;
      }
    }
    cv::rectangle(img, {kLeft, y0}, {kWidth - kRight, y1}, kGrid, 1);
  };
  rows(blended, true, 125, 265, "weights", cv::format("coart. %.2f", amount).c_str());
  rows(pairwise, false, 300, 440, "weights", "pairwise (0)");

  // Legend: the visemes that appear.
  std::vector<bool> seen(static_cast<size_t>(nv), false);
  for (const FramePlan* plan : {&blended, &pairwise})
    for (const PlannedFrame& f : plan->frames) {
      for (const WeightedViseme& e : f.blend) seen[static_cast<size_t>(e.viseme)] = true;
      for (const WeightedViseme& e : pairwiseBlend(f)) seen[static_cast<size_t>(e.viseme)] = true;
    }
  int lx = kLeft, ly = 490;
  for (int v = 0; v < nv; ++v) {
    if (!seen[static_cast<size_t>(v)]) continue;
    cv::rectangle(img, {lx, ly - 11}, {lx + 18, ly + 3}, colourOf(v, nv), cv::FILLED);
    text(img, visemes[static_cast<size_t>(v)], lx + 22, ly);
    lx += 34 + textWidth(visemes[static_cast<size_t>(v)]);
  }
  cv::rectangle(img, {lx + 10, ly - 11}, {lx + 28, ly + 3}, kReach, 2);
  text(img, "frame showing a closure or lip tuck alone", lx + 34, ly);
  text(img,
       "each bar: one frame's viseme weights, heaviest at the bottom; the name above: the heaviest viseme",
       kLeft, 512, 0.38);
  if (!cv::imwrite(path, img))
    throw Error("cannot write the picture; check the directory exists and is writable", path);
}

}  // namespace miketalk
