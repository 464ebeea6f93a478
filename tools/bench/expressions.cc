// SPDX-License-Identifier: LGPL-2.1-or-later
// `miketalk-bench expressions`: the expression compositor's cost per frame
// beside the mouth morph's, side by side in one run (1 thread and all cores),
// and its PSNR against the synthetic subject's truth (docs/morph.md,
// "Expression layers"). `miketalk-bench expressions-strip OUT.png`: a blink,
// a brow raise and a nod, frame by frame, from the real code.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <thread>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "bench_args.h"
#include "bench_model.h"
#include "common/error.h"
#include "morph/expression_compositor.h"
#include "morph/expression_quality.h"
#include "morph/morpher.h"

namespace miketalk::bench {

namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

face::FaceState state(double blink, double brow, double gaze, double angle = 0, double dx = 0,
                      double dy = 0) {
  face::FaceState s;
  s.blink = blink;
  s.brow = brow;
  s.gaze = gaze;
  s.head_angle_deg = angle;
  s.head_dx_px = dx;
  s.head_dy_px = dy;
  return s;
}

struct Row {
  const char* name;
  face::FaceState s;
};

const std::vector<Row> kRows = {
    {"rest (copy)", state(0, 0, 0)},
    {"blink 0.5", state(0.5, 0, 0)},
    {"brow 0.5", state(0, 0.5, 0)},
    {"gaze 0.5", state(0, 0, 0.5)},
    {"blink+brow+gaze", state(0.5, 0.5, -0.5)},
    {"head 1 deg, 2.3 px", state(0, 0, 0, 1.0, 0.7, 2.3)},
    {"everything", state(0.5, 0.5, -0.5, 1.0, 0.7, 2.3)},
};

// Median ms per frame of the mouth morph (steady frames of a few transitions)
// and of compose() for each row, at `threads`.
std::vector<double> measure(const std::shared_ptr<const FaceModel>& model, int threads) {
  cv::setNumThreads(threads);
  Morpher morpher(model);
  morpher.setParallel(threads > 1);
  ExpressionCompositor comp(model);
  comp.setParallel(threads > 1);
  const std::vector<std::pair<std::string, std::string>> pairs = {
      {"#", "aa"}, {"aa", "i"}, {"oo", "p"}, {"f", "e"}};
  cv::Mat mouth, out;
  std::vector<std::vector<double>> runs(kRows.size() + 1);
  for (int rep = 0; rep < 5; ++rep) {
    double morph_ms = 0;
    std::vector<double> row_ms(kRows.size(), 0);
    int frames = 0;
    for (const auto& [a, b] : pairs) {
      const int i = model->visemeIndex(a), j = model->visemeIndex(b);
      morpher.render(i, j, 0.05, mouth);  // decode and prepare outside the timing
      for (double alpha : {0.2, 0.4, 0.6, 0.8}) {
        auto t0 = Clock::now();
        morpher.render(i, j, alpha, mouth);
        morph_ms += msSince(t0);
        for (size_t r = 0; r < kRows.size(); ++r) {
          t0 = Clock::now();
          comp.compose(mouth, kRows[r].s, out);
          row_ms[r] += msSince(t0);
        }
        ++frames;
      }
    }
    runs[0].push_back(morph_ms / frames);
    for (size_t r = 0; r < kRows.size(); ++r) runs[r + 1].push_back(row_ms[r] / frames);
  }
  std::vector<double> med;
  for (auto& v : runs) {
    std::sort(v.begin(), v.end());
    med.push_back(v[v.size() / 2]);
  }
  return med;
}

}  // namespace

int expressions(const Args& args) {
  std::unique_ptr<morph::SyntheticTruth> truth;
  const auto model = openModelWithLayers(args, truth);
  const int cores = std::max(1, int(std::thread::hardware_concurrency()));
  std::vector<std::vector<double>> timings{measure(model, 1)};
  if (cores > 1) timings.push_back(measure(model, cores));
  cv::setNumThreads(-1);
  const auto cases = morph::expressionQuality(model, truth->face());
  const cv::Rect eyes = morph::expressionBox(*model);
  // Per state: min and mean over the mouths.
  struct Summary {
    double min_eyes = 1e9, mean_eyes = 0, min_frame = 1e9, mean_before = 0;
    int n = 0;
  };
  std::vector<std::string> order;
  std::map<std::string, Summary> by_state;
  for (const auto& c : cases) {
    if (!by_state.count(c.state)) order.push_back(c.state);
    Summary& s = by_state[c.state];
    s.min_eyes = std::min(s.min_eyes, c.psnr_eyes);
    s.min_frame = std::min(s.min_frame, c.psnr_frame);
    s.mean_eyes += c.psnr_eyes;
    s.mean_before += c.psnr_eyes_before;
    ++s.n;
  }
  if (args.json) {
    std::printf("{\"model\": \"%s\", \"eyes_box\": [%d, %d, %d, %d], \"speed\": [",
                model->directory().c_str(), eyes.x, eyes.y, eyes.width, eyes.height);
    for (size_t t = 0; t < timings.size(); ++t) {
      std::printf("%s\n  {\"threads\": %d, \"mouth_morph_ms\": %.4f", t ? "," : "", t == 0 ? 1 : cores,
                  timings[t][0]);
      for (size_t r = 0; r < kRows.size(); ++r)
        std::printf(", \"%s\": %.4f", kRows[r].name, timings[t][r + 1]);
      std::printf("}");
    }
    std::printf("],\n \"quality\": [");
    for (size_t k = 0; k < cases.size(); ++k)
      std::printf(
          "%s\n  {\"mouth\": \"%s\", \"state\": \"%s\", \"psnr_frame\": %.2f, \"psnr_eyes\": %.2f, "
          "\"psnr_eyes_uncomposited\": %.2f}",
          k ? "," : "", cases[k].mouth.c_str(), cases[k].state.c_str(), cases[k].psnr_frame,
          cases[k].psnr_eyes, cases[k].psnr_eyes_before);
    std::printf("]}\n");
    return 0;
  }
  std::printf(
      "expression compositor: %s, %dx%d; eyes and brows box %dx%d at (%d, %d) = %.1f%% of the frame\n\n",
      model->directory().c_str(), model->size().width, model->size().height, eyes.width, eyes.height, eyes.x,
      eyes.y, 100.0 * eyes.area() / model->size().area());
  std::printf("ms per frame (median of 5 runs over 16 frames of 4 transitions)\n%-22s", "");
  for (size_t t = 0; t < timings.size(); ++t)
    std::printf(" %10s %7s", t == 0 ? "1 thread" : "all cores", "ratio");
  std::printf("\n%-22s", "mouth morph");
  for (const auto& t : timings) std::printf(" %10.3f %7s", t[0], "1.00");
  std::printf("\n");
  for (size_t r = 0; r < kRows.size(); ++r) {
    std::printf("compose: %-13s", kRows[r].name);
    for (const auto& t : timings) std::printf(" %10.3f %7.2f", t[r + 1], t[r + 1] / t[0]);
    std::printf("\n");
  }
  std::printf("(ratio: compose / mouth morph of the same frames)\n\n");
  std::printf(
      "PSNR against the synthetic subject's truth (mouth pose and expressions rendered together),\n"
      "over %zu mouths (visemes and transition morphs)\n",
      cases.size() / order.size());
  std::printf("%-24s %14s %15s %16s %18s\n", "state", "eyes min dB", "eyes mean dB", "frame min dB",
              "uncomposited dB");
  for (const auto& name : order) {
    const Summary& s = by_state[name];
    std::printf("%-24s %14.2f %15.2f %16.2f %18.2f\n", name.c_str(), s.min_eyes, s.mean_eyes / s.n,
                s.min_frame, s.mean_before / s.n);
  }
  std::printf(
      "(eyes: the box of the expressions' masks; uncomposited: the mouth frame without the expression, "
      "mean)\n");
  return 0;
}

int expressionsStrip(const Args& args) {
  if (args.positional.size() != 1)
    throw Error("expressions-strip takes one output file: miketalk-bench expressions-strip OUT.png");
  std::unique_ptr<morph::SyntheticTruth> truth;
  const auto model = openModelWithLayers(args, truth);
  struct Frame {
    const char* label;
    face::FaceState s;
  };
  // 40 ms frames: a blink closes in ~100 ms, holds, opens in ~150 ms; a brow
  // raise; a nod of 1.5% of the height with a degree of roll.
  const std::vector<std::pair<const char*, std::vector<Frame>>> rows = {
      {"blink",
       {{"0 ms", state(0, 0, 0)},
        {"40", state(0.4, 0, 0)},
        {"80", state(0.8, 0, 0)},
        {"120", state(1, 0, 0)},
        {"160", state(0.75, 0, 0)},
        {"200", state(0.45, 0, 0)},
        {"240", state(0.15, 0, 0)}}},
      {"brows",
       {{"0 ms", state(0, 0, 0)},
        {"80", state(0, 0.35, 0)},
        {"160", state(0, 0.7, 0)},
        {"240", state(0, 1, 0)},
        {"320", state(0, 0.7, 0)},
        {"400", state(0, 0.35, 0)},
        {"480", state(0, 0, 0)}}},
      {"nod",
       {{"0 ms", state(0, 0, 0)},
        {"80", state(0, 0, 0, 0.5, 0, 2.4)},
        {"160", state(0, 0, 0, 1.2, 0, 5.4)},
        {"240", state(0, 0, 0, 1.5, 0, 7.2)},
        {"320", state(0, 0, 0, 1.2, 0, 5.4)},
        {"400", state(0, 0, 0, 0.5, 0, 2.4)},
        {"480", state(0, 0, -0.6)}}},
  };
  ExpressionCompositor comp(model);
  const int rest = model->expressions().rest_viseme;
  const cv::Mat& mouth = model->image(rest);
  // From above the hair's top to below the chin, at 3/4 size.
  const cv::Size size = model->size();
  const cv::Rect crop(size.width / 8, size.height / 10, size.width * 3 / 4, size.height * 7 / 10);
  const double k = 0.75;
  const int tw = int(crop.width * k), th = int(crop.height * k), gap = 4, left = 70, top = 24;
  const int cols = int(rows[0].second.size());
  cv::Mat sheet(top + int(rows.size()) * (th + gap + 18), left + cols * (tw + gap), CV_8UC3,
                cv::Scalar::all(255));
  cv::Mat out, t;
  for (size_t r = 0; r < rows.size(); ++r) {
    const int y = top + int(r) * (th + gap + 18);
    cv::putText(sheet, rows[r].first, {6, y + th / 2}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar::all(0), 1);
    for (int c = 0; c < cols; ++c) {
      const Frame& f = rows[r].second[size_t(c)];
      comp.compose(mouth, f.s, out);
      cv::resize(out(crop), t, {tw, th}, 0, 0, cv::INTER_AREA);
      const int x = left + c * (tw + gap);
      t.copyTo(sheet(cv::Rect(x, y, tw, th)));
      cv::putText(sheet, f.label, {x + 4, y + th + 14}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar::all(0),
                  1);
    }
  }
  cv::putText(sheet,
              "miketalk-bench expressions-strip: ExpressionCompositor over the rest viseme; times from the start of each gesture",
              {left, 16}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar::all(0), 1);
  const std::string path = args.positional[0];
  if (!cv::imwrite(path, sheet, {cv::IMWRITE_PNG_COMPRESSION, 9}))
    throw Error("Could not write the picture; check the directory exists and is writable.", path);
  std::printf("%s: %zu rows of %d frames from %s\n", path.c_str(), rows.size(), cols,
              model->directory().c_str());
  return 0;
}

}  // namespace miketalk::bench
