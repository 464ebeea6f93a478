// SPDX-License-Identifier: LGPL-2.1-or-later
// `miketalk-bench morph`: ms per frame of the morph (region-restricted and
// full-frame) and of a cross-dissolve (cv::addWeighted) of the same frames,
// single-threaded and with all cores, side by side in one run.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <thread>

#include <opencv2/core/utility.hpp>

#include "bench_args.h"
#include "morph/image_metrics.h"
#include "morph/morph_quality.h"
#include "morph/morpher.h"
#include "morph/reference_morph.h"

namespace miketalk::bench {

namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

constexpr int kFramesPerTransition = 4;  // a ~130 ms phone at 30 fps
const std::vector<double> kAlphas{0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9};

struct Timing {
  int threads = 1;
  double dissolveMs = 0, regionMs = 0, fullMs = 0;  // per steady frame (transition cached)
  double regionFirstMs = 0, fullFirstMs = 0;        // first frame of a transition (decode + prepare + render)
  double regionAllInMs = 0;                         // per frame, kFramesPerTransition frames per transition
  double regionFraction = 0;                        // mean region area / frame area
};

Timing measure(const std::shared_ptr<const FaceModel>& model, const std::vector<std::pair<int, int>>& pairs,
               const morph::MorphOptions& options, int threads) {
  cv::setNumThreads(threads);
  Timing t;
  t.threads = threads;
  morph::MorphOptions fullOptions = options;
  fullOptions.restrictToRegion = false;
  Morpher region(model, options), full(model, fullOptions);
  region.setParallel(threads > 1);
  full.setParallel(threads > 1);
  cv::Mat out(model->size(), CV_8UC3);
  const int reps = 3;
  std::vector<double> dissolve, reg, ful, regFirst, fulFirst;
  for (int rep = 0; rep < reps; ++rep) {
    double d = 0, r = 0, f = 0, rf = 0, ff = 0;
    for (const auto& [i, j] : pairs) {
      // Cycling through more pairs than the cache holds makes each first frame a miss.
      auto t0 = Clock::now();
      region.render(i, j, 0.05, out);
      rf += msSince(t0);
      t0 = Clock::now();
      full.render(i, j, 0.05, out);
      ff += msSince(t0);
      for (double a : kAlphas) {
        t0 = Clock::now();
        morph::crossDissolve(model->image(i), model->image(j), a, out);
        d += msSince(t0);
        t0 = Clock::now();
        region.render(i, j, a, out);
        r += msSince(t0);
        t0 = Clock::now();
        full.render(i, j, a, out);
        f += msSince(t0);
      }
    }
    const double frames = double(pairs.size() * kAlphas.size());
    dissolve.push_back(d / frames);
    reg.push_back(r / frames);
    ful.push_back(f / frames);
    regFirst.push_back(rf / double(pairs.size()));
    fulFirst.push_back(ff / double(pairs.size()));
  }
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  t.dissolveMs = median(dissolve);
  t.regionMs = median(reg);
  t.fullMs = median(ful);
  t.regionFirstMs = median(regFirst);
  t.fullFirstMs = median(fulFirst);
  t.regionAllInMs = (t.regionFirstMs + (kFramesPerTransition - 1) * t.regionMs) / kFramesPerTransition;
  return t;
}

}  // namespace

int morphSpeed(const Args& args) {
  std::unique_ptr<morph::SyntheticTruth> truth;
  const auto model = openModel(args, truth);
  // True flows are computed, not decoded: 24 pairs keep that run short.
  const size_t limit = args.limitPairs > 0 ? size_t(args.limitPairs) : args.flows == "truth" ? 24 : 0;
  const auto pairs = morph::spreadPairs(morph::allOrderedPairs(*model), limit);
  double regionFraction = 0;
  {
    // Region sizes, straight from the pair morph.
    morph::MorphPair p;
    cv::Mat c0, c1;
    for (const auto& [i, j] : pairs) {
      model->flow(i, j, c0);
      model->flow(j, i, c1);
      p.prepare(model->image(i), model->image(j), c0, c1, args.options);
      regionFraction += double(p.region().area()) / double(model->size().area());
    }
    regionFraction /= double(pairs.size());
  }
  const int cores = std::max(1, int(std::thread::hardware_concurrency()));
  std::vector<Timing> timings{measure(model, pairs, args.options, 1)};
  if (cores > 1) timings.push_back(measure(model, pairs, args.options, cores));
  cv::setNumThreads(-1);

  // The plain full-frame reference, a few frames, for scale.
  double referenceMs = 0;
  {
    cv::Mat c0, c1, out;
    const auto [i, j] = pairs.front();
    model->flow(i, j, c0);
    model->flow(j, i, c1);
    const auto t0 = Clock::now();
    for (double a : {0.25, 0.5, 0.75})
      morph::referenceMorph(model->image(i), model->image(j), c0, c1, a, args.options, out);
    referenceMs = msSince(t0) / 3.0;
  }

  const cv::Size size = model->size();
  if (args.json) {
    std::printf(
        "{\"flows\": \"%s\", \"model\": \"%s\", \"size\": [%d, %d], \"pairs\": %zu, \"alphas\": %zu, "
        "\"options\": \"%s\", "
        "\"region_fraction\": %.4f, \"frames_per_transition\": %d, \"reference_ms\": %.3f, \"runs\": [",
        args.flows.c_str(), model->directory().c_str(), size.width, size.height, pairs.size(), kAlphas.size(),
        optionsText(args.options).c_str(), regionFraction, kFramesPerTransition, referenceMs);
    for (size_t k = 0; k < timings.size(); ++k) {
      const Timing& t = timings[k];
      std::printf(
          "%s\n  {\"threads\": %d, \"dissolve_ms\": %.4f, \"morph_region_ms\": %.4f, \"morph_full_ms\": "
          "%.4f, "
          "\"ratio_region\": %.3f, \"ratio_full\": %.3f, \"first_frame_region_ms\": %.3f, "
          "\"first_frame_full_ms\": %.3f, "
          "\"all_in_region_ms\": %.4f}",
          k ? "," : "", t.threads, t.dissolveMs, t.regionMs, t.fullMs, t.regionMs / t.dissolveMs,
          t.fullMs / t.dissolveMs, t.regionFirstMs, t.fullFirstMs, t.regionAllInMs);
    }
    std::printf("], \"multiway\": %s}\n", multiwaySpeed(model, args.options, true).c_str());
    return 0;
  }
  std::printf("morph speed: %dx%d, %s flows (%s), %zu pairs x %zu alphas, %s\n", size.width, size.height,
              args.flows.c_str(), model->directory().c_str(), pairs.size(), kAlphas.size(),
              optionsText(args.options).c_str());
  std::printf("moving region: %.1f%% of the frame on average\n\n", 100 * regionFraction);
  std::printf("%7s %12s %16s %7s %14s %7s %18s %18s %14s\n", "threads", "dissolve ms", "morph region ms",
              "ratio", "morph full ms", "ratio", "1st frame reg. ms", "1st frame full ms", "all-in reg. ms");
  for (const Timing& t : timings)
    std::printf("%7d %12.4f %16.4f %7.2f %14.4f %7.2f %18.3f %18.3f %14.4f\n", t.threads, t.dissolveMs,
                t.regionMs, t.regionMs / t.dissolveMs, t.fullMs, t.fullMs / t.dissolveMs, t.regionFirstMs,
                t.fullFirstMs, t.regionAllInMs);
  std::printf(
      "\nsteady frames: the transition's flows already prepared; 1st frame: flow decode of C_ij and C_ji,\n"
      "region and packing, then the frame; all-in: %d frames per transition, the first of them a cache "
      "miss.\n"
      "reference (plain full-frame code, tests' specification): %.2f ms per frame\n",
      kFramesPerTransition, referenceMs);
  std::printf("\n%s", multiwaySpeed(model, args.options, false).c_str());
  return 0;
}

}  // namespace miketalk::bench
