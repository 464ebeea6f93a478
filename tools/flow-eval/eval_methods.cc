// SPDX-License-Identifier: LGPL-2.1-or-later
// miketalk-flow-eval methods: every optical-flow configuration against the
// synthetic subject's true correspondence, single-threaded so that times
// compare. Prints the Markdown table of docs/optical-flow.md.
#include <glib.h>
#include <unistd.h>

#include <cstdio>
#include <set>
#include <sstream>
#include <string>

#include <opencv2/core/utility.hpp>

#include "common/error.h"
#include "evaluations.h"
#include "flow/flow_estimator.h"
#include "flow/flow_metrics.h"
#include "ground_truth.h"
#include "timer.h"

namespace miketalk::floweval {
namespace {

// Methods that take seconds per pair run on the 30 pairs from or to '#'.
const std::set<std::string> kSlow = {"deepflow", "dualtvl1", "rlof", "pcaflow"};

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string item; std::getline(in, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

}  // namespace

int runMethods(int argc, char** argv) {
  gchar* methods = nullptr;
  gboolean subset_only = FALSE;
  GOptionEntry entries[] = {
      {"methods", 'm', 0, G_OPTION_ARG_STRING, &methods, "comma-separated methods (default: all)", "LIST"},
      {"subset", 0, 0, G_OPTION_ARG_NONE, &subset_only, "run every method on the 30 '#' pairs only", nullptr},
      {nullptr, 0, 0, G_OPTION_ARG_NONE, nullptr, nullptr, nullptr}};
  GOptionContext* ctx = g_option_context_new("");
  g_option_context_set_summary(
      ctx,
      "Mean endpoint error of each optical-flow method against the synthetic subject's true "
      "correspondence, over valid pixels and over moving ones (|truth| > 0.5 px), per pair "
      "and overall. Fast methods run on all 240 ordered viseme pairs, slow ones on the 30 "
      "pairs from or to '#'.");
  g_option_context_add_main_entries(ctx, entries, nullptr);
  GError* error = nullptr;
  const bool ok = g_option_context_parse(ctx, &argc, &argv, &error);
  g_option_context_free(ctx);
  if (!ok) {
    std::fprintf(stderr, "miketalk-flow-eval methods: %s\n", error->message);
    g_clear_error(&error);
    return 2;
  }
  const std::vector<std::string> names = methods ? split(methods) : flowMethodNames();
  g_free(methods);
  cv::setNumThreads(1);
  GroundTruth gt;
  const auto all = allPairs(int(gt.visemes().size()));
  const auto sil = silencePairs(gt);
  std::set<std::pair<int, int>> in_sil(sil.begin(), sil.end());

  std::printf(
      "| method | pairs | mean EPE valid, '#' pairs | mean EPE moving, '#' pairs | mean EPE valid, all | "
      "mean "
      "EPE moving, all | worst pair (EPE moving) | ms/pair |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  for (const auto& name : names) {
    auto est = FlowEstimator::create(name);
    const bool slow = subset_only || kSlow.count(name) > 0;
    const auto& pairs = slow ? sil : all;
    double sum_valid = 0, sum_moving = 0, sil_valid = 0, sil_moving = 0, ms = 0, worst = -1;
    std::string worst_pair;
    cv::Mat flow;
    for (const auto& [i, j] : pairs) {
      const Truth& t = gt.truth(i, j);
      Timer timer;
      est->compute(gt.image(i), gt.image(j), flow);
      ms += timer.ms();
      const double ev = endpointError(flow, t.flow, t.valid).mean;
      const double em = endpointError(flow, t.flow, t.moving).mean;
      sum_valid += ev, sum_moving += em;
      if (in_sil.count({i, j})) sil_valid += ev, sil_moving += em;
      if (em > worst) worst = em, worst_pair = gt.visemes()[size_t(i)] + " > " + gt.visemes()[size_t(j)];
      if (isatty(2))
        std::fprintf(stderr, "\r\033[K%s %s > %s", name.c_str(), gt.visemes()[size_t(i)].c_str(),
                     gt.visemes()[size_t(j)].c_str());
    }
    if (isatty(2)) std::fprintf(stderr, "\r\033[K");
    const double n = double(pairs.size()), ns = double(sil.size());
    char all_valid[32] = "-", all_moving[32] = "-";
    if (!slow) {
      std::snprintf(all_valid, sizeof all_valid, "%.3f", sum_valid / n);
      std::snprintf(all_moving, sizeof all_moving, "%.3f", sum_moving / n);
    }
    std::printf("| %s | %zu | %.3f | %.3f | %s | %s | %s (%.2f) | %.0f |\n", name.c_str(), pairs.size(),
                sil_valid / ns, sil_moving / ns, all_valid, all_moving, worst_pair.c_str(), worst, ms / n);
    std::fflush(stdout);
  }
  std::printf("\n| method | parameters |\n|---|---|\n");
  for (const auto& name : names)
    std::printf("| %s | %s |\n", name.c_str(), FlowEstimator::create(name)->parameters().c_str());
  return 0;
}

}  // namespace miketalk::floweval
