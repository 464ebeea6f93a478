// SPDX-License-Identifier: LGPL-2.1-or-later
// miketalk-flow-eval concat: direct flow against the concatenation of paper
// 5.2 / appendix (CONCATENATION-DOWN and -UP) and the mixed scheme, on the
// synthetic subject, whose in-between frames are renders at lerp poses.
#include <glib.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <string>

#include <opencv2/core/utility.hpp>

#include "evaluations.h"
#include "flow/flow_concat.h"
#include "flow/flow_estimator.h"
#include "flow/flow_metrics.h"
#include "ground_truth.h"
#include "timer.h"

namespace miketalk::floweval {

int runConcat(int argc, char** argv) {
  gchar* method = nullptr;
  gchar* step_method = nullptr;
  gint steps = 4;
  gboolean all = FALSE, per_pair = FALSE, quick = FALSE;
  GOptionEntry entries[] = {
      {"method", 'm', 0, G_OPTION_ARG_STRING, &method, "optical-flow method (default: the builder's)",
       "NAME"},
      {"step-method", 0, 0, G_OPTION_ARG_STRING, &step_method,
       "method for the flows between consecutive frames (default: --method)", "NAME"},
      {"steps", 'n', 0, G_OPTION_ARG_INT, &steps,
       "steps between the visemes: N-1 in-between frames (default 4)", "N"},
      {"quick", 'q', 0, G_OPTION_ARG_NONE, &quick, "direct and concat-down only", nullptr},
      {"all", 'a', 0, G_OPTION_ARG_NONE, &all, "all 240 pairs (default: the 30 pairs from or to '#')",
       nullptr},
      {"per-pair", 0, 0, G_OPTION_ARG_NONE, &per_pair, "print a row per pair", nullptr},
      {nullptr, 0, 0, G_OPTION_ARG_NONE, nullptr, nullptr, nullptr}};
  GOptionContext* ctx = g_option_context_new("");
  g_option_context_set_summary(
      ctx,
      "Endpoint error (moving pixels) of direct flow, CONCATENATION-DOWN, CONCATENATION-UP "
      "and the mixed scheme (direct to the middle frame, concatenated after) through N "
      "steps of rendered in-between frames, grouped by the pair's true largest displacement.");
  g_option_context_add_main_entries(ctx, entries, nullptr);
  GError* error = nullptr;
  const bool ok = g_option_context_parse(ctx, &argc, &argv, &error);
  g_option_context_free(ctx);
  if (!ok || steps < 2) {
    std::fprintf(stderr, "miketalk-flow-eval concat: %s\n",
                 ok ? "--steps must be at least 2" : error->message);
    g_clear_error(&error);
    return 2;
  }
  const std::string name = method ? method : FlowEstimator::defaultMethod();
  const std::string step_name = step_method ? step_method : name;
  g_free(method);
  g_free(step_method);
  cv::setNumThreads(1);
  GroundTruth gt;
  auto est = FlowEstimator::create(name);
  auto step_est = FlowEstimator::create(step_name);
  const auto pairs = all ? allPairs(int(gt.visemes().size())) : silencePairs(gt);

  // Bins of the true largest displacement, px.
  const double edges[] = {0, 10, 20, 30, 1e9};
  const char* labels[] = {"< 10 px", "10-20 px", "20-30 px", ">= 30 px"};
  constexpr int kBins = 4, kWays = 4;
  const char* ways[kWays] = {"direct", "concat-down", "concat-up", "mixed"};
  double sum[kBins][kWays] = {}, ms[kWays] = {};
  int count[kBins] = {}, wins[kBins][kWays] = {};
  if (per_pair) {
    std::printf(
        "| pair | true max px | direct | concat-down | concat-up | mixed |\n|---|---|---|---|---|---|\n");
  }
  cv::Mat flows[kWays];
  for (const auto& [i, j] : pairs) {
    const Truth& t = gt.truth(i, j);
    const std::vector<cv::Mat> frames = gt.frames(i, j, steps);
    Timer t0;
    est->compute(frames.front(), frames.back(), flows[0]);
    ms[0] += t0.ms();
    Timer t1;
    concatenatedFlow(frames, *step_est, ConcatOrder::kDown, flows[1]);
    ms[1] += t1.ms();
    if (quick) {
      flows[2] = flows[3] = flows[1];
    } else {
      Timer t2;
      concatenatedFlow(frames, *step_est, ConcatOrder::kUp, flows[2]);
      ms[2] += t2.ms();
      Timer t3;
      mixedFlow(frames, steps / 2, *est, *step_est, ConcatOrder::kDown, flows[3]);
      ms[3] += t3.ms();
    }
    double e[kWays];
    for (int w = 0; w < kWays; ++w) e[w] = endpointError(flows[w], t.flow, t.moving).mean;
    int bin = 0;
    while (t.max_displacement >= edges[bin + 1]) ++bin;
    ++count[bin];
    for (int w = 0; w < kWays; ++w) {
      sum[bin][w] += e[w];
      if (w > 0 && e[w] < e[0]) ++wins[bin][w];
    }
    if (per_pair) {
      std::printf("| %s > %s | %.1f | %.3f | %.3f | %.3f | %.3f |\n", gt.visemes()[size_t(i)].c_str(),
                  gt.visemes()[size_t(j)].c_str(), t.max_displacement, e[0], e[1], e[2], e[3]);
      std::fflush(stdout);
    }
    if (isatty(2))
      std::fprintf(stderr, "\r\033[K%s > %s", gt.visemes()[size_t(i)].c_str(),
                   gt.visemes()[size_t(j)].c_str());
  }
  if (isatty(2)) std::fprintf(stderr, "\r\033[K");
  std::printf(
      "\nmethod %s (steps: %s), %d steps (%d in-between frames), %zu pairs; mean EPE over moving valid "
      "pixels, px; 'wins' = pairs where the scheme beats direct flow%s\n\n",
      name.c_str(), step_name.c_str(), steps, steps - 1, pairs.size(),
      quick ? "; --quick: up and mixed not run (columns repeat down)" : "");
  std::printf(
      "| true largest displacement | pairs | direct | concat-down (wins) | concat-up (wins) | mixed (wins) "
      "|\n");
  std::printf("|---|---|---|---|---|---|\n");
  for (int b = 0; b < kBins; ++b) {
    if (count[b] == 0) continue;
    const double n = count[b];
    std::printf("| %s | %d | %.3f | %.3f (%d) | %.3f (%d) | %.3f (%d) |\n", labels[b], count[b],
                sum[b][0] / n, sum[b][1] / n, wins[b][1], sum[b][2] / n, wins[b][2], sum[b][3] / n,
                wins[b][3]);
  }
  std::printf("\ntime per pair: ");
  for (int w = 0; w < kWays; ++w)
    std::printf("%s %.0f ms%s", ways[w], ms[w] / double(pairs.size()), w + 1 < kWays ? ", " : "\n");
  return 0;
}

}  // namespace miketalk::floweval
