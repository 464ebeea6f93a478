// SPDX-License-Identifier: LGPL-2.1-or-later
// `miketalk-bench quality`: the morph and a cross-dissolve against the
// synthetic subject's true in-betweens, for every ordered pair at alpha
// 0.25, 0.5 and 0.75.
#include <chrono>
#include <cstdio>
#include <map>
#include <unistd.h>

#include "bench_args.h"
#include "bench_model.h"
#include "morph/morph_quality.h"

namespace miketalk::bench {

namespace {

void printSummaryText(const char* label, const morph::QualitySummary& s) {
  std::printf(
      "%-10s %5zu frames  PSNR morph %6.2f dB  dissolve %6.2f dB  gain %+5.2f dB  "
      "SSIM morph %.4f  dissolve %.4f  (mouth box: %.4f vs %.4f)  morph better on %5.1f%% of pairs, %5.1f%% "
      "of frames\n",
      label, s.frames, s.meanMorphPsnr, s.meanDissolvePsnr, s.meanMorphPsnr - s.meanDissolvePsnr,
      s.meanMorphSsim, s.meanDissolveSsim, s.meanMorphSsimMouth, s.meanDissolveSsimMouth,
      100 * s.pairsMorphBetter, 100 * s.framesMorphBetter);
}

void printSummaryJson(const morph::QualitySummary& s) {
  std::printf(
      "{\"pairs\": %zu, \"frames\": %zu, \"morph_psnr\": %.3f, \"dissolve_psnr\": %.3f, \"gain_db\": %.3f, "
      "\"morph_ssim\": %.5f, \"dissolve_ssim\": %.5f, \"morph_ssim_mouth\": %.5f, \"dissolve_ssim_mouth\": "
      "%.5f, "
      "\"pairs_morph_better\": %.4f, \"frames_morph_better\": %.4f, \"min_pair_gain_db\": %.3f, "
      "\"sharpness_vs_endpoints_mean\": %.4f, \"sharpness_vs_endpoints_min\": %.4f, "
      "\"sharpness_vs_truth_mean\": %.4f}",
      s.pairs, s.frames, s.meanMorphPsnr, s.meanDissolvePsnr, s.meanMorphPsnr - s.meanDissolvePsnr,
      s.meanMorphSsim, s.meanDissolveSsim, s.meanMorphSsimMouth, s.meanDissolveSsimMouth, s.pairsMorphBetter,
      s.framesMorphBetter, s.minGainDb, s.meanSharpnessVsEndpoints, s.minSharpnessVsEndpoints,
      s.meanSharpnessVsTruth);
}

}  // namespace

int quality(const Args& args) {
  std::unique_ptr<morph::SyntheticTruth> truth;
  const auto model = openModelMatchingTruth(args, truth);
  const auto pairs = morph::spreadPairs(morph::allOrderedPairs(*model), size_t(args.limitPairs));
  const std::vector<double> alphas{0.25, 0.5, 0.75};
  const bool tty = isatty(2);
  const auto t0 = std::chrono::steady_clock::now();
  const auto rows =
      morph::measureMorphQuality(model, *truth, pairs, alphas, args.options, [&](size_t done, size_t total) {
        if (tty) std::fprintf(stderr, "\rmeasuring pairs: %zu / %zu", done, total);
      });
  if (tty) std::fprintf(stderr, "\n");
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const morph::QualitySummary all = morph::summarize(rows);
  std::map<double, std::vector<morph::QualityRow>> byAlpha;
  for (const auto& r : rows) byAlpha[r.alpha].push_back(r);
  const auto gains = morph::pairGains(rows);
  const auto& names = model->visemes();
  const size_t worst = std::min(gains.size(), size_t(args.worst));

  if (args.json) {
    std::printf(
        "{\"flows\": \"%s\", \"model\": \"%s\", \"options\": \"%s\", \"size\": [%d, %d], \"mouth_box\": [%d, "
        "%d, %d, %d], "
        "\"seconds\": %.1f,\n \"all\": ",
        args.flows.c_str(), model->directory().c_str(), optionsText(args.options).c_str(),
        model->size().width, model->size().height, truth->mouthBox().x, truth->mouthBox().y,
        truth->mouthBox().width, truth->mouthBox().height, seconds);
    printSummaryJson(all);
    std::printf(",\n \"by_alpha\": {");
    bool first = true;
    for (const auto& [alpha, rs] : byAlpha) {
      std::printf("%s\n  \"%.2f\": ", first ? "" : ",", alpha);
      printSummaryJson(morph::summarize(rs));
      first = false;
    }
    std::printf("},\n \"pairs\": [");
    for (size_t k = 0; k < gains.size(); ++k)
      std::printf(
          "%s\n  {\"from\": \"%s\", \"to\": \"%s\", \"gain_db\": %.3f, \"morph_psnr\": %.3f, "
          "\"dissolve_psnr\": %.3f}",
          k ? "," : "", names[size_t(gains[k].i)].c_str(), names[size_t(gains[k].j)].c_str(), gains[k].gainDb,
          gains[k].morphPsnr, gains[k].dissolvePsnr);
    std::printf("]}\n");
    return 0;
  }
  std::printf("morph quality against the synthetic subject's true in-betweens\n");
  std::printf("flows: %s (%s), %dx%d, %s, mouth box %dx%d at (%d, %d), %.1f s\n\n", args.flows.c_str(),
              model->directory().c_str(), model->size().width, model->size().height,
              optionsText(args.options).c_str(), truth->mouthBox().width, truth->mouthBox().height,
              truth->mouthBox().x, truth->mouthBox().y, seconds);
  printSummaryText("all", all);
  for (const auto& [alpha, rs] : byAlpha) {
    char label[32];
    std::snprintf(label, sizeof label, "alpha %.2f", alpha);
    printSummaryText(label, morph::summarize(rs));
  }
  std::printf(
      "\nsharpness (Laplacian variance, mouth box): morph / lower endpoint mean %.3f, min %.3f; morph / "
      "truth mean %.3f\n",
      all.meanSharpnessVsEndpoints, all.minSharpnessVsEndpoints, all.meanSharpnessVsTruth);
  std::printf("\nworst %zu pairs by PSNR gain (mean over the alphas):\n", worst);
  std::printf("  %-6s %-6s %9s %9s %9s\n", "from", "to", "gain dB", "morph", "dissolve");
  for (size_t k = 0; k < worst; ++k)
    std::printf("  %-6s %-6s %+9.2f %9.2f %9.2f\n", names[size_t(gains[k].i)].c_str(),
                names[size_t(gains[k].j)].c_str(), gains[k].gainDb, gains[k].morphPsnr,
                gains[k].dissolvePsnr);
  return 0;
}

}  // namespace miketalk::bench
