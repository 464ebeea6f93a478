// SPDX-License-Identifier: LGPL-2.1-or-later
// miketalk-flow-eval model: a built model's stored flows (as the morph
// decodes them) against the synthetic subject's true correspondence, per
// ordered pair, per viseme and overall: which flows are poor, and where.
#include <glib.h>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "common/data_dir.h"
#include "common/error.h"
#include "evaluations.h"
#include "flow/flow_metrics.h"
#include "ground_truth.h"
#include "model/loaded_face_model.h"

namespace miketalk::floweval {

int runModel(int argc, char** argv) {
  gint worst = 20;
  GOptionEntry entries[] = {
      {"worst", 'w', 0, G_OPTION_ARG_INT, &worst, "pairs listed worst first (default 20)", "N"},
      {nullptr, 0, 0, G_OPTION_ARG_NONE, nullptr, nullptr, nullptr}};
  GOptionContext* ctx = g_option_context_new("[MODEL-DIR]");
  g_option_context_set_summary(
      ctx,
      "Endpoint error of a model's stored flows (default: the default model) against the synthetic "
      "subject's true correspondence: mean over valid pixels and over moving ones (|truth| > 0.5 px), "
      "every ordered pair, the worst pairs, and per viseme the mean over the pairs from it and to it.");
  g_option_context_add_main_entries(ctx, entries, nullptr);
  GError* error = nullptr;
  const bool ok = g_option_context_parse(ctx, &argc, &argv, &error);
  g_option_context_free(ctx);
  if (!ok) {
    std::fprintf(stderr, "miketalk-flow-eval model: %s\n", error->message);
    g_clear_error(&error);
    return 2;
  }
  const std::string dir = argc > 1 ? argv[1] : defaultModelDir();
  const auto model = LoadedFaceModel::open(dir);
  GroundTruth gt;
  const auto& names = model->visemes();
  const int n = int(names.size());
  std::vector<int> truthIndex(static_cast<size_t>(n), 0);
  for (int v = 0; v < n; ++v) truthIndex[size_t(v)] = gt.index(names[size_t(v)]);
  for (int v = 0; v < n; ++v)
    if (cv::norm(model->image(v), gt.image(truthIndex[size_t(v)]), cv::NORM_INF) != 0)
      throw Error("The model's viseme image is not the synthetic subject's render; rebuild the model.",
                  dir + ": viseme " + names[size_t(v)]);

  struct Row {
    int from, to;
    double valid, moving, truthMax;
  };
  std::vector<Row> rows;
  cv::Mat flow;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      if (i == j) continue;
      const Truth& t = gt.truth(truthIndex[size_t(i)], truthIndex[size_t(j)]);
      model->flow(i, j, flow);
      rows.push_back({i, j, endpointError(flow, t.flow, t.valid).mean,
                      endpointError(flow, t.flow, t.moving).mean, t.max_displacement});
    }
  double valid = 0, moving = 0;
  std::vector<double> fromSum(size_t(n), 0), toSum(size_t(n), 0);
  for (const Row& r : rows) {
    valid += r.valid, moving += r.moving;
    fromSum[size_t(r.from)] += r.moving;
    toSum[size_t(r.to)] += r.moving;
  }
  std::printf("model %s: %zu flows, mean EPE valid %.3f px, moving %.3f px\n\n", dir.c_str(), rows.size(),
              valid / double(rows.size()), moving / double(rows.size()));
  std::printf("| viseme | mean EPE moving, flows from it | flows to it |\n|---|---|---|\n");
  for (int v = 0; v < n; ++v)
    std::printf("| %s | %.3f | %.3f |\n", names[size_t(v)].c_str(), fromSum[size_t(v)] / (n - 1),
                toSum[size_t(v)] / (n - 1));
  std::sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) { return a.moving > b.moving; });
  std::printf("\n| pair | true max px | EPE valid | EPE moving |\n|---|---|---|---|\n");
  for (size_t k = 0; k < std::min(rows.size(), size_t(std::max(0, worst))); ++k)
    std::printf("| %s > %s | %.1f | %.3f | %.3f |\n", names[size_t(rows[k].from)].c_str(),
                names[size_t(rows[k].to)].c_str(), rows[k].truthMax, rows[k].valid, rows[k].moving);
  return 0;
}

}  // namespace miketalk::floweval
