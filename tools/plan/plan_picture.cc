// SPDX-License-Identifier: LGPL-2.1-or-later
#include "plan_picture.h"

#include <algorithm>
#include <cstdio>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/error.h"

namespace miketalk {
namespace {

const cv::Scalar kInk(40, 40, 40), kGrid(225, 225, 225), kHold(215, 215, 215), kTransition(240, 205, 160),
    kOversampled(80, 170, 250), kClosure(90, 90, 230), kPhone(245, 240, 235), kFrame(170, 90, 30),
    kAdded(0, 120, 255), kClosedLip(40, 40, 220);
constexpr int kWidth = 1800, kLeft = 120, kRight = 30;

struct Axis {
  double px_per_sample;
  int x(int64_t sample) const {
    return kLeft + static_cast<int>(px_per_sample * static_cast<double>(sample) + 0.5);
  }
};

void text(cv::Mat& img, const std::string& s, int x, int y, double scale = 0.42, const cv::Scalar& c = kInk,
          int thickness = 1) {
  cv::putText(img, s, {x, y}, cv::FONT_HERSHEY_SIMPLEX, scale, c, thickness, cv::LINE_AA);
}

void centred(cv::Mat& img, const std::string& s, int x, int y, double scale = 0.42,
             const cv::Scalar& c = kInk) {
  int base = 0;
  const cv::Size size = cv::getTextSize(s, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &base);
  text(img, s, x - size.width / 2, y, scale, c);
}

int textWidth(const std::string& s, double scale = 0.42) {
  int base = 0;
  return cv::getTextSize(s, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &base).width;
}

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

}  // namespace

void drawPlanPicture(const UtteranceTimeline& u, const PhoneMap& map, const FramePlan& plan,
                     const FramePlan& plain, const std::string& title, const std::string& path) {
  const int height = 640;
  cv::Mat img(height, kWidth, CV_8UC3, cv::Scalar(255, 255, 255));
  const Axis axis{static_cast<double>(kWidth - kLeft - kRight) /
                  static_cast<double>(std::max(plan.output_samples, plan.input_samples))};
  const auto& visemes = map.visemes();
  text(img, title, 20, 28, 0.6, kInk, 1);
  const double in_ms = 1000.0 * static_cast<double>(plan.input_samples) / plan.sample_rate;
  const double out_ms = 1000.0 * static_cast<double>(plan.output_samples) / plan.sample_rate;
  char summary[200];
  std::snprintf(summary, sizeof summary, "frames %zu -> %zu at %d/%d fps;  audio %.0f -> %.0f ms (+%.1f%%)",
                plain.frames.size(), plan.frames.size(), plan.fps_n, plan.fps_d, in_ms, out_ms,
                100.0 * (out_ms - in_ms) / in_ms);
  text(img, summary, kWidth - kRight - textWidth(summary, 0.5), 28, 0.5);

  // Time grid every 100 ms of output.
  const int64_t tick = plan.sample_rate / 10;
  for (int64_t s = 0; s <= plan.output_samples; s += tick) {
    cv::line(img, {axis.x(s), 200}, {axis.x(s), 520}, kGrid, 1);
    if ((s / tick) % 2 == 0)
      centred(img, fmt("%.1f s", static_cast<double>(s) / plan.sample_rate), axis.x(s), 536, 0.38);
  }

  // Row 1: phones and viseme targets on the input axis.
  const int py0 = 52, py1 = 84;
  text(img, "phones", 10, 72);
  text(img, "(input)", 10, 88, 0.38);
  for (const TimedPhone& p : u.phones) {
    const int64_t a = p.start_ns * u.sample_rate / 1000000000, b = p.end_ns * u.sample_rate / 1000000000;
    cv::rectangle(img, {axis.x(a), py0}, {axis.x(b), py1}, kPhone, cv::FILLED);
    cv::rectangle(img, {axis.x(a), py0}, {axis.x(b), py1}, kInk, 1);
    centred(img, p.name, (axis.x(a) + axis.x(b)) / 2, 73, 0.45);
  }
  text(img, "targets", 10, 108);
  for (const VisemeTarget& t : plan.targets) {
    const int x = axis.x(t.in_sample);
    const bool closed = std::find(plan.closed_lip_visemes.begin(), plan.closed_lip_visemes.end(), t.viseme) !=
                        plan.closed_lip_visemes.end();
    cv::line(img, {x, py1}, {x, py1 + 10}, closed ? kClosedLip : kInk, 2);
    centred(img, visemes[static_cast<size_t>(t.viseme)], x, 108, 0.4, closed ? kClosedLip : kInk);
  }

  // Row 2: the stretch from input to output, segment boundary by boundary.
  const int sy0 = 170, sy1 = 205;
  text(img, "segments", 10, 188);
  text(img, "(output)", 10, 204, 0.38);
  for (const PlanSegment& s : plan.segments) {
    cv::line(img, {axis.x(s.in_start), 118}, {axis.x(s.out_start), sy0}, s.oversampled ? kAdded : kGrid, 1,
             cv::LINE_AA);
  }
  cv::line(img, {axis.x(plan.input_samples), 118}, {axis.x(plan.output_samples), sy0}, kGrid, 1, cv::LINE_AA);
  for (size_t i = 0; i < plan.segments.size(); ++i) {
    const PlanSegment& s = plan.segments[i];
    const int x0 = axis.x(s.out_start), x1 = axis.x(s.out_start + s.out_samples);
    const int xd = axis.x(s.out_start + s.out_samples - s.closure_samples);
    const bool hold = s.from_viseme == s.to_viseme;
    const bool displaced = s.out_samples - s.closure_samples > s.in_samples;
    cv::rectangle(img, {x0, sy0}, {xd, sy1},
                  hold        ? kHold
                  : displaced ? kOversampled
                              : kTransition,
                  cv::FILLED);
    if (s.closure_samples > 0) cv::rectangle(img, {xd, sy0}, {x1, sy1}, kClosure, cv::FILLED);
    cv::rectangle(img, {x0, sy0}, {x1, sy1}, kInk, 1);
    const std::string label =
        visemes[static_cast<size_t>(s.from_viseme)] + ">" + visemes[static_cast<size_t>(s.to_viseme)];
    if (textWidth(label, 0.36) + 4 < x1 - x0) centred(img, label, (x0 + x1) / 2, 192, 0.36);
    if (!hold && textWidth("00.0px", 0.34) < x1 - x0) {
      centred(img, fmt("%.1fpx", s.max_displacement), (x0 + x1) / 2, 220, 0.34);
    }
    // Frames added by oversampling, against the plan without it.
    const int64_t added = s.frame_count - plain.segments[i].frame_count;
    if (added > 0 && s.oversampled)
      centred(img, "+" + std::to_string(added), (x0 + x1) / 2, 162, 0.45, kAdded);
  }

  // Row 3: alpha per frame.
  const int ay0 = 250, ay1 = 490;
  text(img, "alpha", 10, 372);
  text(img, "per frame", 10, 388, 0.38);
  for (double a : {0.0, 0.5, 1.0}) {
    const int y = ay1 - static_cast<int>(a * (ay1 - ay0));
    cv::line(img, {kLeft, y}, {kWidth - kRight, y}, kGrid, 1);
    text(img, fmt("%.1f", a), kLeft - 30, y + 4, 0.38);
  }
  cv::Point previous(-1, -1);
  int previous_segment = -1;
  for (size_t k = 0; k < plan.frames.size(); ++k) {
    const PlannedFrame& f = plan.frames[k];
    const PlanSegment& s = plan.segments[static_cast<size_t>(f.segment)];
    const cv::Point p(axis.x(plan.frameSample(static_cast<int64_t>(k))),
                      ay1 - static_cast<int>(f.alpha * (ay1 - ay0) + 0.5));
    if (f.segment == previous_segment && s.from_viseme != s.to_viseme)
      cv::line(img, previous, p, kGrid, 1, cv::LINE_AA);
    const bool hold = f.from_viseme == f.to_viseme;
    cv::circle(img, p, 4,
               hold            ? cv::Scalar(150, 150, 150)
               : s.oversampled ? kAdded
                               : kFrame,
               cv::FILLED, cv::LINE_AA);
    for (int v : plan.closed_lip_visemes) {
      if (f.renders(v)) cv::circle(img, p, 8, kClosedLip, 2, cv::LINE_AA);
    }
    previous = p;
    previous_segment = f.segment;
  }

  // The mouth's pixel speed of the schedule (px/frame), over the alpha row,
  // scaled to its own maximum (right axis).
  double top_speed = 0.0;
  std::vector<double> speed(static_cast<size_t>(kWidth - kLeft - kRight + 1), 0.0);
  for (size_t i = 0; i < speed.size(); ++i) {
    const double x = static_cast<double>(i) / axis.px_per_sample;
    if (x >= static_cast<double>(plan.output_samples)) break;
    const PlanSegment& seg = plan.segments[static_cast<size_t>(plan.segmentAt(x))];
    if (seg.from_viseme == seg.to_viseme) continue;
    const double t = (x - static_cast<double>(seg.out_start)) / static_cast<double>(seg.out_samples);
    speed[i] =
        seg.max_displacement / static_cast<double>(seg.out_samples) * seg.slopeAt(t) * plan.frameSamples();
    top_speed = std::max(top_speed, speed[i]);
  }
  if (top_speed > 0.0) {
    const cv::Scalar kSpeed(40, 40, 200);
    for (size_t i = 1; i < speed.size(); ++i) {
      const int x0 = kLeft + static_cast<int>(i) - 1, x1 = kLeft + static_cast<int>(i);
      const int y0 = ay1 - static_cast<int>(speed[i - 1] / top_speed * (ay1 - ay0) + 0.5);
      const int y1 = ay1 - static_cast<int>(speed[i] / top_speed * (ay1 - ay0) + 0.5);
      cv::line(img, {x0, y0}, {x1, y1}, kSpeed, 1, cv::LINE_AA);
    }
    text(img, fmt("speed %.1f px/frame", top_speed),
         kWidth - kRight - textWidth(fmt("speed %.1f px/frame", top_speed), 0.38), ay0 - 6, 0.38, kSpeed);
  }

  // Legend.
  int lx = kLeft, ly = 575;
  auto swatch = [&](const cv::Scalar& c, const std::string& label) {
    cv::rectangle(img, {lx, ly - 11}, {lx + 22, ly + 3}, c, cv::FILLED);
    cv::rectangle(img, {lx, ly - 11}, {lx + 22, ly + 3}, kInk, 1);
    text(img, label, lx + 28, ly);
    lx += 40 + textWidth(label);
  };
  swatch(kHold, "hold");
  swatch(kTransition, "transition (audio as is)");
  swatch(kOversampled, "oversampled: lengthened for max displacement");
  swatch(kClosure, "lengthened to put a frame on a closed-lip target");
  lx = kLeft;
  ly = 605;
  cv::circle(img, {lx + 11, ly - 4}, 4, kFrame, cv::FILLED, cv::LINE_AA);
  text(img, "frame (eq. 10)", lx + 28, ly);
  lx += 40 + textWidth("frame (eq. 10)");
  cv::circle(img, {lx + 11, ly - 4}, 4, kAdded, cv::FILLED, cv::LINE_AA);
  text(img, "frame of an oversampled transition", lx + 28, ly);
  lx += 40 + textWidth("frame of an oversampled transition");
  cv::circle(img, {lx + 11, ly - 4}, 8, kClosedLip, 2, cv::LINE_AA);
  text(img, "frame showing the closed-lip viseme exactly", lx + 28, ly);
  lx += 40 + textWidth("frame showing the closed-lip viseme exactly");
  text(img, "+n  frames more than without oversampling", lx, ly, 0.42, kAdded);

  if (!cv::imwrite(path, img))
    throw Error("cannot write the picture; check the directory exists and is writable", path);
}

}  // namespace miketalk
