// SPDX-License-Identifier: LGPL-2.1-or-later
// miketalk-align-speed: PocketSphinx forced-alignment speed on one recording,
// model loading (once) and alignment (each run, on the same decoder, as
// speechalign aligns every utterance of a stream) timed apart.
//
// Usage: miketalk-align-speed RAW_S16LE_MONO RATE "TRANSCRIPT" [RUNS] [strict]
// (strict: the grammar without near-miss skips and phone loops)
#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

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
