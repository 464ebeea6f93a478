// SPDX-License-Identifier: LGPL-2.1-or-later
// miketalk-align-speed: PocketSphinx forced-alignment speed on one recording,
// model loading (once) and alignment (each run, on the same decoder, as
// speechalign aligns every utterance of a stream) timed apart.
//
// With --dtw VOICE, the DTW aligner instead: Festival's rendering of the
// transcript in VOICE (its helper process), the features and the warp, and
// the confidence's phone loop, each timed apart, runs alternating.
//
// Usage: miketalk-align-speed RAW_S16LE_MONO RATE "TRANSCRIPT" [RUNS] [--dtw VOICE | strict]
// (strict: the grammar without near-miss skips and phone loops)
#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <fstream>
#include <vector>

#include "align/dtw_aligner.h"
#include "align/sphinx_aligner.h"
#include "common/error.h"

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: %s RAW_S16LE_MONO RATE \"TRANSCRIPT\" [RUNS]\n", argv[0]);
    return 2;
  }
  std::ifstream f(argv[1], std::ios::binary | std::ios::ate);
  if (!f) {
    std::fprintf(stderr, "%s: cannot open\n", argv[1]);
    return 1;
  }
  std::vector<int16_t> samples(static_cast<size_t>(f.tellg()) / 2);
  f.seekg(0);
  f.read(reinterpret_cast<char*>(samples.data()), static_cast<std::streamsize>(samples.size() * 2));
  const int rate = std::atoi(argv[2]);
  const int runs = argc > 4 ? std::atoi(argv[4]) : 5;
  using Clock = std::chrono::steady_clock;
  // CPU time of this thread as well as wall time: on a shared machine the
  // wall clock mostly measures the other jobs.
  auto cpu = [] {
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
  };
  double load = 0, align = 0, bare = 0, align_cpu = 0, bare_cpu = 0;
  if (argc > 6 && std::strcmp(argv[5], "--dtw") == 0) {
    const double audio = static_cast<double>(samples.size()) / rate;
    try {
      miketalk::SphinxAligner scorer(rate);
      miketalk::DtwAligner dtw(rate, argv[6]);
      const std::vector<std::string> words = miketalk::SphinxAligner::transcriptWords(argv[3]);
      const auto n = static_cast<int64_t>(samples.size());
      // One untimed run: Festival's helper starts and loads the voice, the
      // phone loop's decoder is made.
      miketalk::DtwAlignment first = dtw.align(samples.data(), n, words, 0);
      std::vector<double> wc;
      scorer.scoreTimeline(samples.data(), n, first.timeline, &wc);
      double render = 0, warp = 0, score = 0, render_cpu = 0, warp_cpu = 0, score_cpu = 0;
      for (int k = 0; k < runs; ++k) {
        auto t0 = Clock::now();
        double c0 = cpu();
        miketalk::DtwReference ref = dtw.render(words);
        render_cpu += cpu() - c0;
        render += std::chrono::duration<double>(Clock::now() - t0).count();
        auto t1 = Clock::now();
        double c1 = cpu();
        miketalk::DtwAlignment a =
            miketalk::dtwAlignToReference(samples.data(), n, rate, ref, words, 0, false);
        warp_cpu += cpu() - c1;
        warp += std::chrono::duration<double>(Clock::now() - t1).count();
        auto t2 = Clock::now();
        double c2 = cpu();
        const double c = scorer.scoreTimeline(samples.data(), n, a.timeline, &wc);
        score_cpu += cpu() - c2;
        score += std::chrono::duration<double>(Clock::now() - t2).count();
        if (k == 0) std::printf("confidence %.3f, mean warp cost %.3f\n", c, a.mean_cost);
      }
      std::printf("%.3f s of audio at %d Hz, %d runs, DTW against %s\n", audio, rate, runs, argv[6]);
      std::printf(
          "wall per run: Festival rendering %.3f s, features + warp %.3f s, confidence %.3f s: "
          "%.1fx real time (%.1fx without the confidence)\n",
          render / runs, warp / runs, score / runs, audio / ((render + warp + score) / runs),
          audio / ((render + warp) / runs));
      std::printf(
          "CPU of this thread per run (Festival runs in its helper process, not counted): rendering "
          "%.3f s, features + warp %.3f s = %.1fx real time, confidence %.3f s\n",
          render_cpu / runs, warp_cpu / runs, audio / (warp_cpu / runs), score_cpu / runs);
    } catch (const miketalk::Error& e) {
      std::fprintf(stderr, "%s\n", e.describe().c_str());
      return 1;
    }
    return 0;
  }
  try {
    // One decoder for all runs, as speechalign keeps one per stream.
    auto t0 = Clock::now();
    miketalk::SphinxAligner a(rate);
    if (argc > 5 && std::string(argv[5]) == "strict") a.setNearMiss(false);
    load = std::chrono::duration<double>(Clock::now() - t0).count() * runs;
    // One run untimed: the confidence's phone-loop decoder is made at the
    // first alignment (a second model load, once per stream).
    a.align(samples.data(), static_cast<int64_t>(samples.size()), argv[3], 0);
    // Alternating runs with and without the confidence's phone loop, so the
    // two figures share the machine's load.
    for (int k = 0; k < runs; ++k) {
      a.setConfidence(true);
      auto t1 = Clock::now();
      double c1 = cpu();
      miketalk::SphinxAlignment r = a.align(samples.data(), static_cast<int64_t>(samples.size()), argv[3], 0);
      align_cpu += cpu() - c1;
      align += std::chrono::duration<double>(Clock::now() - t1).count();
      if (k == 0) std::printf("confidence %.3f\n", r.confidence);
      a.setConfidence(false);
      auto t2 = Clock::now();
      double c2 = cpu();
      a.align(samples.data(), static_cast<int64_t>(samples.size()), argv[3], 0);
      bare_cpu += cpu() - c2;
      bare += std::chrono::duration<double>(Clock::now() - t2).count();
    }
  } catch (const miketalk::Error& e) {
    std::fprintf(stderr, "%s\n", e.describe().c_str());
    return 1;
  }
  const double audio = static_cast<double>(samples.size()) / rate;
  std::printf(
      "%.3f s of audio at %d Hz, %d runs: model load %.3f s (once), alignment %.3f s = %.1fx real time "
      "(%.1fx with the load)\n",
      audio, rate, runs, load / runs, align / runs, audio / (align / runs), audio / ((load + align) / runs));
  std::printf("without the confidence's phone loop: alignment %.3f s = %.1fx real time (loop cost %.2fx)\n",
              bare / runs, audio / (bare / runs), align / bare);
  std::printf(
      "CPU time per run: alignment + confidence %.3f s = %.1fx real time, alignment alone %.3f s = %.1fx\n",
      align_cpu / runs, audio / (align_cpu / runs), bare_cpu / runs, audio / (bare_cpu / runs));
  return 0;
}
