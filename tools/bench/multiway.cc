// SPDX-License-Identifier: LGPL-2.1-or-later
// `miketalk-bench multiway`, `multiway-figure` and the 3-/4-way rows of
// `morph`: the multi-way morph (lib/morph/multi_morph.h) against the
// synthetic subject's truth, in a picture, and its cost (docs/morph.md).
#include <algorithm>
#include <cstdio>
#include <ctime>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "bench_args.h"
#include "bench_model.h"
#include "common/error.h"
#include "morph/blend_renderer.h"
#include "morph/image_metrics.h"
#include "morph/morph_quality.h"
#include "morph/morpher.h"
#include "morph/multi_quality.h"

namespace miketalk::bench {

namespace {

// Thread CPU time: the speed rows run on one thread, and on a loaded
// machine wall-clock time mostly measures the other processes.
struct Clock {
  using time_point = double;
  static double now() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
  }
};
double msSince(double t) { return Clock::now() - t; }

// Seeds of the measured blend sets (docs/morph.md quotes these).
constexpr uint64_t kSeed3 = 3003, kSeed4 = 4004;

std::string blendText(const FaceModel& model, const std::vector<morph::VisemeWeight>& blend) {
  std::string s;
  for (const auto& e : blend) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%s%s %.2f", s.empty() ? "" : ", ",
                  model.visemes()[size_t(e.viseme)].c_str(), e.weight);
    s += buf;
  }
  return s;
}

void printSummary(const char* label, const morph::MultiQualitySummary& s) {
  std::printf(
      "%-8s %6zu %9.2f %9.2f %9.2f %9.2f %9.2f %9.2f %8.4f %8.4f %8.4f %8.2f %7.1f%% %7.1f%% %7.1f%% %7.1f%% "
      "%7.1f%% %8.2f %9.2f %7.1f%% %9.2f %7.1f%%\n",
      label, s.blends, s.meanMultiPsnr, s.meanThroughRefPsnr, s.meanLargestRefPsnr, s.meanSmallestRefPsnr,
      s.meanBest2Psnr, s.meanDissolvePsnr, s.meanMultiSsim, s.meanBest2Ssim, s.meanDissolveSsim, s.meanGainDb,
      100 * s.fractionGain4Db, 100 * s.fractionThroughRefGain4Db, 100 * s.fractionLargestRefGain4Db,
      100 * s.fractionBeatsDissolve, 100 * s.fractionBeatsBest2, s.minGainDb, s.meanUnflooredPsnr,
      100 * s.fractionUnflooredGain4Db, s.meanNoLayerPsnr, 100 * s.fractionNoLayerGain4Db);
}

void jsonSummary(const char* label, const morph::MultiQualitySummary& s, bool comma) {
  std::printf(
      "  \"%s\": {\"blends\": %zu, \"multi_psnr\": %.3f, \"multi_through_ref_psnr\": %.3f, "
      "\"multi_largest_ref_psnr\": %.3f, \"multi_smallest_ref_psnr\": %.3f, \"best2_psnr\": %.3f, "
      "\"dissolve_psnr\": %.3f, \"multi_ssim\": %.4f, \"best2_ssim\": %.4f, \"dissolve_ssim\": %.4f, "
      "\"gain_db\": %.3f, \"fraction_gain_4db\": %.4f, \"fraction_beats_dissolve\": %.4f, "
      "\"fraction_through_ref_gain_4db\": %.4f, \"fraction_largest_ref_gain_4db\": %.4f, "
      "\"fraction_beats_best2\": %.4f, \"min_gain_db\": %.3f, \"unfloored_psnr\": %.3f, "
      "\"fraction_unfloored_gain_4db\": %.4f, \"no_layer_psnr\": %.3f, \"fraction_no_layer_gain_4db\": %.4f}%s\n",
      label, s.blends, s.meanMultiPsnr, s.meanThroughRefPsnr, s.meanLargestRefPsnr, s.meanSmallestRefPsnr,
      s.meanBest2Psnr, s.meanDissolvePsnr, s.meanMultiSsim, s.meanBest2Ssim, s.meanDissolveSsim, s.meanGainDb,
      s.fractionGain4Db, s.fractionBeatsDissolve, s.fractionThroughRefGain4Db, s.fractionLargestRefGain4Db,
      s.fractionBeatsBest2, s.minGainDb, s.meanUnflooredPsnr, s.fractionUnflooredGain4Db, s.meanNoLayerPsnr,
      s.fractionNoLayerGain4Db, comma ? "," : "");
}

}  // namespace

int multiway(const Args& args) {
  std::unique_ptr<morph::SyntheticTruth> truth;
  const auto model = openModel(args, truth);
  const size_t n = size_t(std::max(1, args.blends));
  // --seed N: other blend sets (N for 3 visemes, N + 1 for 4), to see the figures' spread.
  const uint64_t seed3 = args.seed ? uint64_t(args.seed) : kSeed3,
                 seed4 = args.seed ? uint64_t(args.seed) + 1 : kSeed4;
  const auto b3 = morph::randomBlends(*model, 3, n, seed3), b4 = morph::randomBlends(*model, 4, n, seed4);
  auto progress = [](size_t done, size_t total) {
    if (done % 50 == 0 || done == total) std::fprintf(stderr, "\r%zu/%zu blends", done, total);
    if (done == total) std::fputc('\n', stderr);
  };
  const auto r3 = morph::measureMultiQuality(model, *truth, b3, args.options, progress, args.weightFloor,
                                           args.occlusionPx);
  const auto r4 = morph::measureMultiQuality(model, *truth, b4, args.options, progress, args.weightFloor,
                                           args.occlusionPx);
  std::vector<morph::MultiQualityRow> all = r3;
  all.insert(all.end(), r4.begin(), r4.end());
  const auto s3 = morph::summarizeMulti(r3), s4 = morph::summarizeMulti(r4), sa = morph::summarizeMulti(all);
  if (args.json) {
    std::printf("{\"flows\": \"%s\", \"model\": \"%s\", \"options\": \"%s\", \"seeds\": [%llu, %llu],\n",
                args.flows.c_str(), model->directory().c_str(), optionsText(args.options).c_str(),
                (unsigned long long)seed3, (unsigned long long)seed4);
    jsonSummary("three", s3, true);
    jsonSummary("four", s4, true);
    jsonSummary("all", sa, false);
    std::printf("}\n");
    return 0;
  }
  std::printf("multi-way morph vs truth: %s flows (%s), %s, mouth box %dx%d, seeds %llu/%llu\n\n",
              args.flows.c_str(), model->directory().c_str(), optionsText(args.options).c_str(),
              truth->mouthBox().width, truth->mouthBox().height, (unsigned long long)seed3,
              (unsigned long long)seed4);
  std::printf("%-8s %6s %9s %9s %9s %9s %9s %9s %8s %8s %8s %8s %8s %8s %8s %8s %8s %8s %9s %8s %9s %8s\n", "visemes",
              "blends", "multi dB", "thruRef", "largeRef", "smallRef", "best2 dB", "dissol dB", "multi SS",
              "best2 SS", "dissolSS", "gain dB", ">=4dB", "tRef>=4", "lRef>=4", ">dissol", ">best2",
              "min gain", "nofloor", "nf>=4", "nolayer", "nl>=4");
  printSummary("3", s3);
  printSummary("4", s4);
  printSummary("3 and 4", sa);
  std::printf(
      "\nPSNR and SSIM over the mouth box; gain: multi-way minus dissolve; multi: each viseme warped\n"
      "along its own flows (the default); thruRef / largeRef / smallRef: through a reference instead,\n"
      "the flows' consistency (the default before) / the largest / the smallest weight (tRef>=4,\n"
      "lRef>=4: the gain >= 4 dB with them); nofloor / nf>=4: own flows with every entry rendered\n"
      "(weight floor 0; the others use --weight-floor, default the morph's); nolayer / nl>=4: own\n"
      "flows without the occlusion layer (the others use --occlusion, default the morph's);\n"
      "best2: the best-scoring 2-way morph of two of the blend's visemes (alpha w_l / (w_k + w_l)).\n");
  if (args.worst > 0) {
    std::sort(all.begin(), all.end(), [](const auto& a, const auto& b) {
      return a.multiPsnr - a.dissolvePsnr < b.multiPsnr - b.dissolvePsnr;
    });
    std::printf("\nworst %d blends by gain over the dissolve:\n", args.worst);
    for (size_t k = 0; k < std::min(all.size(), size_t(args.worst)); ++k)
      std::printf("  %6.2f dB  multi %6.2f  best2 %6.2f  dissolve %6.2f   %s\n",
                  all[k].multiPsnr - all[k].dissolvePsnr, all[k].multiPsnr, all[k].best2Psnr,
                  all[k].dissolvePsnr, blendText(*model, all[k].blend).c_str());
  }
  return 0;
}

int multiwayFigure(const Args& args) {
  if (args.positional.size() != 1)
    throw Error("multiway-figure takes one output file: miketalk-bench multiway-figure OUT.png");
  std::unique_ptr<morph::SyntheticTruth> truth;
  const auto model = openModelMatchingTruth(args, truth);
  auto v = [&](const char* name) {
    const int k = model->visemeIndex(name);
    if (k < 0) throw Error("The model lacks a viseme the figure shows.", name);
    return k;
  };
  // Blends that coarticulation asks for: rounding carried into an open
  // vowel, a tuck under a spread vowel, closure releasing into two vowels.
  const std::vector<std::vector<morph::VisemeWeight>> blends{
      {{v("aa"), 0.5}, {v("u"), 0.3}, {v("t"), 0.2}},
      {{v("f"), 0.45}, {v("i"), 0.35}, {v("oo"), 0.2}},
      {{v("e"), 0.4}, {v("w"), 0.3}, {v("p"), 0.2}, {v("aa"), 0.1}},
      {{v("o-ou"), 0.35}, {v("ch"), 0.3}, {v("i"), 0.2}, {v("#"), 0.15}},
  };
  const cv::Rect crop = truth->mouthBox();
  const int scale = std::max(1, args.scale);
  const int tw = crop.width * scale, th = crop.height * scale, gap = 6, top = 34, label = 22, head = 18;
  const char* heads[4] = {"truth", "multi-way", "best 2-way", "dissolve"};
  cv::Mat sheet(top + int(blends.size()) * (head + th + label + gap), 4 * (tw + gap) + gap, CV_8UC3,
                cv::Scalar::all(255));
  for (int c = 0; c < 4; ++c)
    cv::putText(sheet, heads[c], {gap + c * (tw + gap), 24}, cv::FONT_HERSHEY_SIMPLEX, 0.6,
                cv::Scalar::all(0), 1, cv::LINE_AA);
  morph::MultiMorphOptions multiOptions;  // the default geometry (own flows)
  multiOptions.morph = args.options;
  morph::MultiMorpher multi(model, multiOptions);
  Morpher pair(model, args.options);
  for (size_t b = 0; b < blends.size(); ++b) {
    const auto& blend = blends[b];
    cv::Mat imgs[4];
    morph::trueBlend(*model, *truth, blend, imgs[0]);
    multi.render(blend, imgs[1]);
    double best = -1;
    cv::Mat tmp;
    for (size_t k = 0; k < blend.size(); ++k)
      for (size_t l = k + 1; l < blend.size(); ++l) {
        pair.render(blend[k].viseme, blend[l].viseme, blend[l].weight / (blend[k].weight + blend[l].weight),
                    tmp);
        const double p = morph::psnr(tmp, imgs[0], crop);
        if (p > best) {
          best = p;
          imgs[2] = tmp.clone();
        }
      }
    morph::blendDissolve(*model, blend, imgs[3]);
    const int y = top + int(b) * (head + th + label + gap) + head;
    cv::putText(sheet, blendText(*model, blend), {gap, y - 5}, cv::FONT_HERSHEY_SIMPLEX, 0.5,
                cv::Scalar::all(0), 1, cv::LINE_AA);
    for (int c = 0; c < 4; ++c) {
      cv::Mat t;
      cv::resize(imgs[c](crop), t, cv::Size(), scale, scale, cv::INTER_NEAREST);
      t.copyTo(sheet(cv::Rect(gap + c * (tw + gap), y, tw, th)));
      char buf[32];
      std::snprintf(buf, sizeof buf,
                    c ? "%.1f dB" : "mouth-box PSNR:", c ? morph::psnr(imgs[c], imgs[0], crop) : 0.0);
      cv::putText(sheet, buf, {gap + c * (tw + gap), y + th + 16}, cv::FONT_HERSHEY_SIMPLEX, 0.5,
                  cv::Scalar::all(0), 1, cv::LINE_AA);
    }
  }
  if (!cv::imwrite(args.positional[0], sheet))
    throw Error("Could not write the picture.", args.positional[0]);
  std::printf("wrote %s (%dx%d)\n", args.positional[0].c_str(), sheet.cols, sheet.rows);
  return 0;
}

std::string multiwaySpeed(const std::shared_ptr<const FaceModel>& model, const morph::MorphOptions& options,
                          bool json) {
  const int threadsBefore = cv::getNumThreads();
  cv::setNumThreads(1);
  constexpr int kBlends = 12, kSteps = 5;  // a set of visemes held over 5 frames, the weights moving
  struct Row {
    int n;
    const char* flows;  // the multi-way geometry ("" for the 2-way Morpher)
    double dissolveMs, morphMs, firstMs;
  };
  std::vector<Row> rows;
  cv::Mat out;
  // 3 and 4 visemes with each geometry (the same blends, side by side): own
  // flows and through the flow-consistency reference (before), both with
  // every entry rendered (weight floor 0: the cost of an n-way frame); and
  // vismorph's path, BlendRenderer with the default weight floor (light
  // entries left out, a blend left with two visemes is the 2-way Morpher).
  struct Kind {
    int n;
    morph::WarpFlows flows;
    bool floored;
  };
  const Kind kinds[] = {{2, morph::WarpFlows::kOwn, false},
                        {3, morph::WarpFlows::kOwn, false},
                        {3, morph::WarpFlows::kOwn, true},
                        {3, morph::WarpFlows::kThroughReference, false},
                        {4, morph::WarpFlows::kOwn, false},
                        {4, morph::WarpFlows::kOwn, true},
                        {4, morph::WarpFlows::kThroughReference, false}};
  for (const auto& [n, flows, floored] : kinds) {
    const auto blends = morph::randomBlends(*model, n, kBlends, 77 + uint64_t(n));
    double d = 0, m = 0, f = 0;
    int frames = 0;
    morph::MultiMorphOptions mo;
    mo.morph = options;
    mo.flows = flows;
    mo.weightFloor = 0;
    morph::MultiMorpher multi(model, mo);
    multi.setParallel(false);
    Morpher pair(model, options);
    pair.setParallel(false);
    morph::BlendRenderer blender(model, &pair);
    blender.setParallel(false);
    for (const auto& base : blends) {
      for (int s = 0; s < kSteps; ++s) {
        auto blend = base;
        // Move weight from the last entry to the first, frame by frame.
        const double shift = blend.back().weight * 0.15 * s;
        blend.front().weight += shift;
        blend.back().weight -= shift;
        auto t0 = Clock::now();
        if (n == 2)
          pair.render(blend[0].viseme, blend[1].viseme, blend[1].weight, out);
        else if (floored)
          blender.render(blend, out);
        else
          multi.render(blend, out);
        const double ms = msSince(t0);
        if (s == 0) {
          f += ms;
          continue;
        }
        m += ms;
        t0 = Clock::now();
        if (n == 2)
          morph::crossDissolve(model->image(blend[0].viseme), model->image(blend[1].viseme), blend[1].weight,
                               out);
        else
          morph::blendDissolve(*model, blend, out);
        d += msSince(t0);
        ++frames;
      }
    }
    const char* name = n == 2                                         ? ""
                       : flows == morph::WarpFlows::kThroughReference ? "through-reference"
                       : floored                                      ? "own, floored"
                                                                      : "own";
    rows.push_back({n, name, d / frames, m / frames, f / kBlends});
  }
  cv::setNumThreads(threadsBefore);
  std::string s;
  char buf[256];
  if (json) {
    s = "[";
    for (size_t k = 0; k < rows.size(); ++k) {
      std::snprintf(buf, sizeof buf,
                    "%s{\"visemes\": %d, \"flows\": \"%s\", \"dissolve_ms\": %.4f, \"morph_ms\": %.4f, "
                    "\"first_frame_ms\": %.3f, \"ratio_to_2way\": %.3f}",
                    k ? ", " : "", rows[k].n, rows[k].flows, rows[k].dissolveMs, rows[k].morphMs,
                    rows[k].firstMs, rows[k].morphMs / rows[0].morphMs);
      s += buf;
    }
    return s + "]";
  }
  s = "multi-way morph, 1 thread (2: Morpher, 3 and 4: MultiMorpher), 12 random blends x 4 steady frames "
      "each:\n";
  std::snprintf(buf, sizeof buf, "%7s %-18s %12s %10s %10s %16s %14s\n", "visemes", "flows", "dissolve ms",
                "morph ms", "vs 2-way", "vs own dissolve", "1st frame ms");
  s += buf;
  for (const Row& r : rows) {
    std::snprintf(buf, sizeof buf, "%7d %-18s %12.4f %10.3f %10.2f %16.1f %14.3f\n", r.n, r.flows,
                  r.dissolveMs, r.morphMs, r.morphMs / rows[0].morphMs, r.morphMs / r.dissolveMs, r.firstMs);
    s += buf;
  }
  s += "flows: own = each viseme's flows to the others (the default, n(n-1) flows); through-reference =\n"
       "via the flow-consistency reference (2(n-1) flows and the composed lookups); both with every entry\n"
       "rendered (weight floor 0); own, floored = vismorph's BlendRenderer with the default weight floor\n"
       "(entries under it left out: fewer visemes, two left are the 2-way Morpher). steady: the blend's "
       "flows\n"
       "decoded before; 1st frame: decoding the flows (2-way: C_ij, C_ji and packing).\n"
       "2-way dissolve: cv::addWeighted; 3/4-way dissolve: float sum of the weighted images.\n";
  return s;
}

}  // namespace miketalk::bench
