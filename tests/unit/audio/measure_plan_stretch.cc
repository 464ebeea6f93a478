// SPDX-License-Identifier: LGPL-2.1-or-later
// measure-plan-stretch ORIGINAL.wav STRETCHED.wav SEGMENTS: how a real plan's
// stretch changed the audio, for docs/lip-sync.md. SEGMENTS has one line per
// plan segment, "in_start in_samples out_start out_samples" (miketalk-plan
// --segments). Prints f0 before/after for every stretched segment
// long enough to measure, and the largest sample step at the joins.
// Not a test: run on demand.
#include <cstdio>
#include <cmath>
#include <vector>
#include "audio_test_util.h"
#include <algorithm>
int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: measure-plan-stretch ORIGINAL.wav STRETCHED.wav SEGMENTS\n");
    return 2;
  }
  int rate = 0, rate2 = 0;
  auto x = audio_test::readWav16(argv[1], &rate);
  auto y = audio_test::readWav16(argv[2], &rate2);
  FILE* f = fopen(argv[3], "r");
  if (f == nullptr || x.empty() || y.empty()) {
    std::fprintf(stderr, "measure-plan-stretch: cannot read the inputs\n");
    return 1;
  }
  long a, n, o, m;
  int own = audio_test::largestStep(x, 0, x.size());
  int worst_join = 0, voiced = 0;
  double worst_rel = 0, sum_rel = 0;
  std::vector<double> changes;
  while (fscanf(f, "%ld %ld %ld %ld", &a, &n, &o, &m) == 4) {
    if (o > 0) worst_join = std::max(worst_join, std::abs(y[o] - y[o - 1]));
    if (m == n) continue;
    const long g = rate / 50;
    double p0 = audio_test::estimatePitch(x, a + g, a + n - g, rate);
    double p1 = audio_test::estimatePitch(y, o + g, o + m - g, rate);
    if (p0 > 0 && p1 > 0) {
      double rel = std::abs(p1 - p0) / p0;
      printf("segment at %ld: %ld -> %ld, f0 %.1f -> %.1f Hz (%.2f%%)\n", a, n, m, p0, p1, 100 * rel);
      worst_rel = std::max(worst_rel, rel);
      sum_rel += rel;
      ++voiced;
      changes.push_back(rel);
    } else {
      printf("segment at %ld: %ld -> %ld, not voiced enough to measure (%.1f, %.1f)\n", a, n, m, p0, p1);
    }
  }
  printf("input largest step %d, largest step at a join %d, output largest step %d\n", own, worst_join,
         audio_test::largestStep(y, 0, y.size()));
  std::sort(changes.begin(), changes.end());
  const double median = changes.empty() ? 0.0 : changes[changes.size() / 2];
  printf("median |f0 change| %.2f%%\n", 100 * median);
  printf("%d voiced stretched segments: mean |f0 change| %.2f%%, worst %.2f%%\n", voiced,
         voiced ? 100 * sum_rel / voiced : 0.0, 100 * worst_rel);
  fclose(f);
  return 0;
}
