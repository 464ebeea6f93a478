// SPDX-License-Identifier: LGPL-2.1-or-later
// miketalk-flow-eval codec: what the flow database's encoding costs in
// accuracy (round-trip endpoint error) and buys in size, at each scale.
#include <glib.h>

#include <cstdio>

#include <opencv2/core/utility.hpp>

#include "evaluations.h"
#include "flow/flow_codec.h"
#include "flow/flow_estimator.h"
#include "flow/flow_metrics.h"
#include "ground_truth.h"
#include "timer.h"

namespace miketalk::floweval {

int runCodec(int argc, char** argv) {
  gboolean all = FALSE;
  GOptionEntry entries[] = {{"all", 'a', 0, G_OPTION_ARG_NONE, &all,
                             "all 240 pairs (default: the 30 pairs from or to '#')", nullptr},
                            {nullptr, 0, 0, G_OPTION_ARG_NONE, nullptr, nullptr, nullptr}};
  GOptionContext* ctx = g_option_context_new("");
  g_option_context_set_summary(
      ctx,
      "Round-trip error and size of the int16 cropped flow encoding at scales 1, 2, 4, "
      "on the builder's flows of the synthetic subject.");
  g_option_context_add_main_entries(ctx, entries, nullptr);
  GError* error = nullptr;
  const bool ok = g_option_context_parse(ctx, &argc, &argv, &error);
  g_option_context_free(ctx);
  if (!ok) {
    std::fprintf(stderr, "miketalk-flow-eval codec: %s\n", error->message);
    g_clear_error(&error);
    return 2;
  }
  cv::setNumThreads(1);
  GroundTruth gt;
  auto est = FlowEstimator::create(FlowEstimator::defaultMethod());
  const auto pairs = all ? allPairs(int(gt.visemes().size())) : silencePairs(gt);
  const int scales[] = {1, 2, 4};
  struct Sum {
    double rt_mean = 0, rt_max = 0, truth_before = 0, truth_after = 0, bytes = 0, decode_ms = 0;
  } sums[3];
  cv::Mat flow, decoded;
  for (const auto& [i, j] : pairs) {
    est->compute(gt.image(i), gt.image(j), flow);
    const Truth& t = gt.truth(i, j);
    const double before = endpointError(flow, t.flow, t.moving).mean;
    for (int s = 0; s < 3; ++s) {
      FlowCodecSettings settings;
      settings.scale = scales[s];
      const EncodedFlow e = encodeFlow(flow, settings);
      Timer timer;
      decodeFlow(e.box, e.fraction_bits, e.bytes.data(), flow.size(), scales[s], decoded);
      sums[s].decode_ms += timer.ms();
      const EndpointError rt = endpointError(decoded, flow);
      sums[s].rt_mean += rt.mean;
      sums[s].rt_max = std::max(sums[s].rt_max, rt.max);
      sums[s].truth_before += before;
      sums[s].truth_after += endpointError(decoded, t.flow, t.moving).mean;
      sums[s].bytes += double(e.bytes.size());
    }
  }
  const double n = double(pairs.size());
  std::printf("method %s, %zu pairs, image %dx%d\n\n", FlowEstimator::defaultMethod(), pairs.size(),
              gt.image(0).cols, gt.image(0).rows);
  std::printf(
      "| scale | round-trip EPE mean | round-trip EPE max | EPE vs truth (moving) before -> after | "
      "KiB per flow | 240 flows, MiB | decode ms |\n|---|---|---|---|---|---|---|\n");
  for (int s = 0; s < 3; ++s) {
    std::printf("| 1/%d | %.4f | %.3f | %.3f -> %.3f | %.1f | %.1f | %.2f |\n", scales[s],
                sums[s].rt_mean / n, sums[s].rt_max, sums[s].truth_before / n, sums[s].truth_after / n,
                sums[s].bytes / n / 1024, sums[s].bytes / n * 240 / (1024 * 1024), sums[s].decode_ms / n);
  }
  return 0;
}

}  // namespace miketalk::floweval
