// SPDX-License-Identifier: LGPL-2.1-or-later
// `miketalk-bench shutter`: vismorph's motion-blurred frame (the mean of
// sub-frame morphs no more than 1 px apart, lib/morph/exposure_average.h)
// and the sharp morph, both against the synthetic subject's true exposure:
// the mean of true in-betweens over the same interval (docs/lip-sync.md,
// "Shutter: quality against the truth"). Every ordered pair (or --pairs N
// spread over them), at alpha 0.25, 0.5, 0.75, in a transition three frames
// long (a 100 ms diphone at 30 fps): the exposure spans shutter / 3 of alpha,
// centred on the frame's. The true in-betweens lie on one grid of alpha
// (middles of 1/192 steps), so shutter 0.5 averages 32 of them and 1 64, and
// a render that two exposures share (the wider shutter, neighbouring alphas)
// is made once: 160 per pair.
//
// Where the time goes: the true renders (Newton solves per pixel) were 95%
// of it (perf, 16 pairs); they are made over the mouth box only (all that is
// compared), each grid render once per pair, and pairs run over
// cv::parallel_for_.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>

#include "bench_args.h"
#include "bench_model.h"
#include "morph/exposure_average.h"
#include "morph/image_metrics.h"
#include "morph/morph_quality.h"
#include "morph/morpher.h"

namespace miketalk::bench {
namespace {

constexpr int kGridPerAlpha = 192;  // true in-betweens at the middles of 1/192 steps of alpha
constexpr double kFramesPerTransition = 3.0;

struct Row {
  double shutter = 0, alpha = 0;
  int samples = 0, truth_samples = 0;
  double blurPsnr = 0, sharpPsnr = 0, blurSsim = 0, sharpSsim = 0;
};

}  // namespace

int shutterQuality(const Args& args) {
  const auto started = std::chrono::steady_clock::now();
  std::unique_ptr<morph::SyntheticTruth> truth;
  const auto model = openModelMatchingTruth(args, truth);
  const auto pairs = morph::spreadPairs(morph::allOrderedPairs(*model), size_t(args.limitPairs));
  const std::vector<double> alphas{0.25, 0.5, 0.75};
  const std::vector<double> shutters{0.5, 1.0};
  const cv::Rect mouth = truth->mouthBox();
  const size_t per_pair = alphas.size() * shutters.size();
  std::vector<Row> rows(pairs.size() * per_pair);
  cv::parallel_for_(cv::Range(0, int(pairs.size())), [&](const cv::Range& range) {
    Morpher morpher(model, args.options);
    morpher.setParallel(false);
    ExposureAverage average;
    cv::Mat sharp, blurred, real, sum;
    for (int p = range.start; p < range.end; ++p) {
      const auto [i, j] = pairs[size_t(p)];
      const std::string &from = model->visemes()[size_t(i)], &to = model->visemes()[size_t(j)];
      const double px = model->maxDisplacement(i, j);
      // Grid render m is the truth at alpha (m + 0.5) / 192, mouth box only.
      std::map<int, cv::Mat> grid;
      auto at = [&](int m) -> const cv::Mat& {
        cv::Mat& g = grid[m];
        if (g.empty()) truth->inBetween(from, to, (m + 0.5) / kGridPerAlpha, mouth, g);
        return g;
      };
      size_t r = size_t(p) * per_pair;
      for (double alpha : alphas) {
        morpher.render(i, j, alpha, sharp);
        for (double shutter : shutters) {
          const double width = shutter / kFramesPerTransition;
          const double a = alpha - width / 2, b = alpha + width / 2;
          // The true exposure: every grid render in [a, b) (a and b are on the grid).
          const int m0 = int(std::lround(a * kGridPerAlpha)), m1 = int(std::lround(b * kGridPerAlpha));
          for (int m = m0; m < m1; ++m) {
            if (m == m0)
              at(m).convertTo(sum, CV_32SC3);
            else
              cv::add(sum, at(m), sum, cv::noArray(), CV_32S);
          }
          sum.convertTo(real, CV_8U, 1.0 / (m1 - m0));
          // The sub-frame rule of lib/timeline/exposure.h: no two morphs more than 1 px apart.
          const int n = std::max(1, int(std::ceil(width * px - 1e-9)));
          std::vector<MorphSample> samples;
          for (int k = 0; k < n; ++k) samples.push_back({i, j, a + (k + 0.5) * (b - a) / n, {}});
          if (n == 1) samples[0].alpha = alpha;
          average.render([&](const MorphSample& s, cv::Mat& o) { morpher.render(s.from, s.to, s.alpha, o); },
                         samples, blurred);
          Row& row = rows[r++];
          row.shutter = shutter;
          row.alpha = alpha;
          row.samples = n;
          row.truth_samples = m1 - m0;
          row.blurPsnr = morph::psnr(blurred(mouth), real);
          row.sharpPsnr = morph::psnr(sharp(mouth), real);
          row.blurSsim = morph::ssim(blurred(mouth), real);
          row.sharpSsim = morph::ssim(sharp(mouth), real);
        }
      }
    }
  });
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  std::printf(
      "shutter against the true exposure (mean of 32 and 64 true in-betweens at shutter 0.5 and 1), "
      "%zu pairs, mouth box %dx%d at (%d, %d), transition of %.0f frames, %.1f s\n",
      pairs.size(), mouth.width, mouth.height, mouth.x, mouth.y, kFramesPerTransition, seconds);
  std::printf("%-8s %-6s %6s %6s %10s %10s %9s %10s %8s %8s %10s\n", "shutter", "alpha", "morphs", "truth",
              "blur dB", "sharp dB", "blur SSIM", "sharp SSIM", "blur>=", "frames", "worst blur");
  for (double shutter : shutters) {
    for (double alpha : {-1.0, 0.25, 0.5, 0.75}) {
      double bp = 0, sp = 0, bs = 0, ss = 0, m = 0, t = 0, worst = 1e9;
      int n = 0, better = 0;
      for (const Row& row : rows) {
        if (row.shutter != shutter || (alpha >= 0 && row.alpha != alpha)) continue;
        bp += row.blurPsnr;
        sp += row.sharpPsnr;
        bs += row.blurSsim;
        ss += row.sharpSsim;
        m += row.samples;
        t += row.truth_samples;
        worst = std::min(worst, row.blurPsnr);
        better += row.blurPsnr >= row.sharpPsnr ? 1 : 0;
        ++n;
      }
      if (n == 0) continue;
      char label[16];
      std::snprintf(label, sizeof label, alpha < 0 ? "all" : "%.2f", alpha);
      std::printf("%-8.2f %-6s %6.1f %6.0f %10.2f %10.2f %9.4f %10.4f %7.1f%% %8d %10.2f\n", shutter, label,
                  m / n, t / n, bp / n, sp / n, bs / n, ss / n, 100.0 * better / n, n, worst);
    }
  }
  return 0;
}

}  // namespace miketalk::bench
