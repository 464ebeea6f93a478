// SPDX-License-Identifier: LGPL-2.1-or-later
// `miketalk-bench living-face`: what the living face costs per frame over a
// run of frames as vismorph makes them (docs/living-face.md, "Speed"): the
// mouth frames of a few transitions and holds, with the FaceStates that
// FaceBehaviour plans for them at 30 fps (seed 0: blinks, glances, the sway),
// composited by the compositor vismorph uses (its fast path: rows and pairs
// kept from the frame before, vectorised loops) and by the same compositor
// made plain (setPlain: every frame from scratch), side by side on the same
// frames in one run. Fails unless both give the same bytes on every frame.
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <thread>

#include <time.h>

#include <opencv2/core/utility.hpp>

#include "bench_args.h"
#include "bench_model.h"
#include "common/error.h"
#include "face/behaviour.h"
#include "morph/expression_compositor.h"
#include "morph/morpher.h"

namespace miketalk::bench {

namespace {

// Process CPU time (all threads, OpenCV's pool's included): on a shared
// machine other processes inflate the wall clock far more than this.
struct Clock {
  using time_point = double;
  static double now() {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec / 1e6;
  }
};
double msSince(double t) { return Clock::now() - t; }

struct Timing {
  double mouth = 0, fast = 0, plain = 0;  // ms per frame
  int frames = 0, moved = 0, eyes = 0;    // frames; with the head moved; with blink, brow or gaze
};

// The mouth of frame n: 6-frame transitions along a phrase, then a 9-frame hold at rest.
struct MouthRun {
  std::vector<int> visemes;
  static constexpr int kSteps = 6, kHold = 9;
  int length() const { return int(visemes.size() - 1) * kSteps + kHold; }
  void at(int n, int& from, int& to, double& alpha) const {
    n %= length();
    const int t = n / kSteps;
    if (t >= int(visemes.size()) - 1) {
      from = to = visemes.back();
      alpha = 0;
      return;
    }
    from = visemes[size_t(t)];
    to = visemes[size_t(t) + 1];
    alpha = double(n % kSteps) / kSteps;
  }
};

Timing run(const std::shared_ptr<const FaceModel>& model, int threads, int frames) {
  cv::setNumThreads(threads);
  Morpher morpher(model);
  morpher.setParallel(threads > 1);
  ExpressionCompositor fast(model), plain(model);
  fast.setParallel(threads > 1);
  plain.setParallel(threads > 1);
  plain.setPlain(true);
  face::BehaviourSettings settings;
  settings.image_height = model->size().height;
  face::FaceBehaviour behaviour(settings, 0);
  MouthRun mouth_run;
  for (const char* v : {"#", "p", "aa", "i", "oo", "f", "e", "#"})
    mouth_run.visemes.push_back(model->visemeIndex(v));
  cv::Mat mouth, out_fast, out_plain;
  Timing t;
  for (int n = 0; n < frames; ++n) {
    int from = 0, to = 0;
    double alpha = 0;
    mouth_run.at(n, from, to, alpha);
    const face::FaceState s = behaviour.stateAt(int64_t(n) * 1000000000 / 30);
    auto t0 = Clock::now();
    morpher.render(from, to, alpha, mouth);
    t.mouth += msSince(t0);
    // Alternate which goes first, so that neither always finds the caches warm.
    for (int k = 0; k < 2; ++k) {
      const bool is_fast = (n + k) % 2 == 0;
      cv::Mat& out = is_fast ? out_fast : out_plain;
      t0 = Clock::now();
      (is_fast ? fast : plain).compose(mouth, s, out);
      (is_fast ? t.fast : t.plain) += msSince(t0);
    }
    const size_t bytes = out_fast.total() * out_fast.elemSize();
    if (std::memcmp(out_fast.data, out_plain.data, bytes) != 0)
      throw Error("frame " + std::to_string(n) + ": the compositor's fast path and its plain path differ",
                  model->directory());
    t.moved += s.head_angle_deg != 0 || s.head_dx_px != 0 || s.head_dy_px != 0;
    t.eyes += s.blink != 0 || s.brow != 0 || s.gaze != 0;
  }
  t.frames = frames;
  t.mouth /= frames;
  t.fast /= frames;
  t.plain /= frames;
  return t;
}

}  // namespace

int livingFace(const Args& args) {
  std::unique_ptr<morph::SyntheticTruth> truth;
  const auto model = openModelWithLayers(args, truth);
  const int cores = std::max(1, int(std::thread::hardware_concurrency()));
  constexpr int kFrames = 600;  // 20 s at 30 fps: several blinks and glances
  std::printf(
      "living face per frame, ms of CPU (all threads): %s, %dx%d, %d frames at 30 fps (seed 0), median of 3 "
      "runs\n",
      model->directory().c_str(), model->size().width, model->size().height, kFrames);
  std::printf("%-10s %8s %14s %15s %11s %12s %12s\n", "threads", "mouth ms", "compose ms", "plain ms",
              "plain/fast", "head moved", "eyes moved");
  for (int threads : {1, cores}) {
    std::vector<Timing> runs;
    for (int r = 0; r < 3; ++r) runs.push_back(run(model, threads, kFrames));
    std::sort(runs.begin(), runs.end(), [](const Timing& a, const Timing& b) { return a.fast < b.fast; });
    const Timing& t = runs[1];
    std::printf("%-10d %8.3f %14.3f %15.3f %11.2f %12d %12d\n", threads, t.mouth, t.fast, t.plain,
                t.plain / t.fast, t.moved, t.eyes);
    if (cores == 1) break;
  }
  cv::setNumThreads(-1);
  std::printf(
      "(compose: the compositor as vismorph runs it; plain: setPlain, the same bytes on every frame)\n");
  return 0;
}

}  // namespace miketalk::bench
