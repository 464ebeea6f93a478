// SPDX-License-Identifier: LGPL-2.1-or-later
// `miketalk-bench shutter`: vismorph's motion-blurred frame (the mean of
// sub-frame morphs no more than 1 px apart, lib/morph/exposure_average.h)
// and the sharp morph, both against the synthetic subject's true exposure:
// the mean of true in-betweens over the same interval (docs/vismorph.md,
// "Shutter"): 32 for shutter 0.5, 64 for shutter 1, on one grid so that the
// wider exposure reuses the narrower's renders. Every ordered pair, at alpha
// 0.25, 0.5, 0.75, in a transition three frames long (a 100 ms diphone at
// 30 fps): the exposure spans shutter / 3 of alpha, centred on the frame's.
#include <atomic>
#include <functional>
#include <cmath>
#include <cstdio>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>

#include "bench_args.h"
#include "morph/exposure_average.h"
#include "morph/image_metrics.h"
#include "morph/morph_quality.h"
#include "morph/morpher.h"

namespace miketalk::bench {
namespace {

constexpr int kTruthSamples = 32;  // for shutter 0.5; twice as many for 1
constexpr double kFramesPerTransition = 3.0;

struct Row {
  double shutter = 0, alpha = 0;
  int samples = 0;
  double blurPsnr = 0, sharpPsnr = 0, blurSsim = 0, sharpSsim = 0;
};

}  // namespace

int shutterQuality(const Args& args) {
  std::unique_ptr<morph::SyntheticTruth> truth;
  const auto model = openModel(args, truth);
  morph::checkModelMatchesTruth(*model, *truth);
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
    cv::Mat sharp, blurred, real, one, inner, outer;
    for (int p = range.start; p < range.end; ++p) {
      const auto [i, j] = pairs[size_t(p)];
      const std::string &from = model->visemes()[size_t(i)], &to = model->visemes()[size_t(j)];
      const double px = model->maxDisplacement(i, j);
      size_t r = size_t(p) * per_pair;
      for (double alpha : alphas) {
        // The true exposures: 64 renders at the middles of 1/192 steps over
        // alpha +- 1/6; the inner 32 are the one of alpha +- 1/12.
        const double step = 1.0 / (2 * kTruthSamples * kFramesPerTransition);
        for (int k = 0; k < 2 * kTruthSamples; ++k) {
          truth->inBetween(from, to, alpha + (k + 0.5 - kTruthSamples) * step, one);
          const bool in_inner = k >= kTruthSamples / 2 && k < kTruthSamples * 3 / 2;
          if (k == 0)
            one.convertTo(outer, CV_32SC3);
          else
            cv::add(outer, one, outer, cv::noArray(), CV_32S);
          if (k == kTruthSamples / 2)
            one.convertTo(inner, CV_32SC3);
          else if (in_inner)
            cv::add(inner, one, inner, cv::noArray(), CV_32S);
        }
        for (double shutter : shutters) {
          const double width = shutter / kFramesPerTransition;
          const double a = alpha - width / 2, b = alpha + width / 2;
          if (shutter == 0.5)
            inner.convertTo(real, CV_8U, 1.0 / kTruthSamples);
          else
            outer.convertTo(real, CV_8U, 1.0 / (2 * kTruthSamples));
          morpher.render(i, j, alpha, sharp);
          // The sub-frame rule of lib/timeline/exposure.h: no two morphs more than 1 px apart.
          const int n = std::max(1, int(std::ceil(width * px - 1e-9)));
          std::vector<MorphSample> samples;
          for (int k = 0; k < n; ++k) samples.push_back({i, j, a + (k + 0.5) * (b - a) / n});
          if (n == 1) samples[0].alpha = alpha;
          average.render([&](const MorphSample& s, cv::Mat& o) { morpher.render(s.from, s.to, s.alpha, o); },
                         samples, blurred);
          Row& row = rows[r++];
          row.shutter = shutter;
          row.alpha = alpha;
          row.samples = n;
          row.blurPsnr = morph::psnr(blurred, real, mouth);
          row.sharpPsnr = morph::psnr(sharp, real, mouth);
          row.blurSsim = morph::ssim(blurred, real, mouth);
          row.sharpSsim = morph::ssim(sharp, real, mouth);
        }
      }
    }
  });
  std::printf(
      "shutter against the true exposure (mean of %d true in-betweens at shutter 0.5, %d at 1), %zu pairs, "
      "mouth box %dx%d, transition of %.0f frames\n",
      kTruthSamples, 2 * kTruthSamples, pairs.size(), mouth.width, mouth.height, kFramesPerTransition);
  std::printf("%-8s %-6s %6s %10s %10s %9s %9s %8s %8s\n", "shutter", "alpha", "morphs", "blur dB",
              "sharp dB", "blur SSIM", "sharp SSIM", "blur>=", "frames");
  for (double shutter : shutters) {
    for (double alpha : {-1.0, 0.25, 0.5, 0.75}) {
      double bp = 0, sp = 0, bs = 0, ss = 0, m = 0;
      int n = 0, better = 0;
      for (const Row& row : rows) {
        if (row.shutter != shutter || (alpha >= 0 && row.alpha != alpha)) continue;
        bp += row.blurPsnr;
        sp += row.sharpPsnr;
        bs += row.blurSsim;
        ss += row.sharpSsim;
        m += row.samples;
        better += row.blurPsnr >= row.sharpPsnr ? 1 : 0;
        ++n;
      }
      if (n == 0) continue;
      char label[16];
      std::snprintf(label, sizeof label, alpha < 0 ? "all" : "%.2f", alpha);
      std::printf("%-8.2f %-6s %6.1f %10.2f %10.2f %9.4f %9.4f %7.1f%% %8d\n", shutter, label, m / n, bp / n,
                  sp / n, bs / n, ss / n, 100.0 * better / n, n);
    }
  }
  return 0;
}

}  // namespace miketalk::bench
