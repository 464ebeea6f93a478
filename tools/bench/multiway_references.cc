// SPDX-License-Identifier: LGPL-2.1-or-later
// `miketalk-bench multiway-references`: the multi-way morph of the
// `multiway` blends with every one of their visemes as the reference
// (multiMorph() with the model's flows), so that reference rules compare
// with each other and with the best reference of each blend (an oracle),
// and each viseme's cost as a reference shows (docs/morph.md, "Reference").
#include <algorithm>
#include <cstdio>
#include <map>

#include "bench_args.h"
#include "bench_model.h"
#include "morph/image_metrics.h"
#include "morph/morph_quality.h"
#include "morph/multi_morph.h"
#include "morph/multi_quality.h"

namespace miketalk::bench {

int multiwayReferences(const Args& args) {
  std::unique_ptr<morph::SyntheticTruth> truth;
  const auto model = openModelMatchingTruth(args, truth);
  const size_t n = size_t(std::max(1, args.blends));
  auto blends = morph::randomBlends(*model, 3, n, 3003);  // the seeds of `multiway`
  const auto b4 = morph::randomBlends(*model, 4, n, 4004);
  blends.insert(blends.end(), b4.begin(), b4.end());
  const cv::Rect box = truth->mouthBox();
  morph::MultiMorpher scorer(model);  // its consistencyError(), the default rule's scores
  std::map<std::pair<int, int>, cv::Mat> flows;
  auto flow = [&](int i, int j) -> const cv::Mat& {
    auto it = flows.find({i, j});
    if (it == flows.end())
      it = flows.emplace(std::make_pair(i, j), cv::Mat()).first, model->flow(i, j, it->second);
    return it->second;
  };
  struct Score {
    double psnr = 0;
    size_t gain4 = 0;
    double minGain = 1e9;
    void add(double p, double d) {
      psnr += p;
      gain4 += p - d >= 4.0;
      minGain = std::min(minGain, p - d);
    }
  };
  const char* names[] = {"largest weight", "smallest weight", "flow consistency (default)",
                         "oracle: best of each blend"};
  Score rules[4];
  std::map<int, std::pair<double, int>> deficit;  // viseme -> (sum of dB below the blend's best, blends)
  for (size_t b = 0; b < blends.size(); ++b) {
    const auto& blend = blends[b];
    const int k = int(blend.size());
    std::vector<cv::Mat> images;
    std::vector<double> w;
    for (const auto& e : blend) {
      images.push_back(model->image(e.viseme));
      w.push_back(e.weight);
    }
    const std::vector<int> q = morph::quantizeWeights(w);
    cv::Mat real, out, dis;
    morph::trueBlend(*model, *truth, blend, real);
    morph::blendDissolve(*model, blend, dis);
    const double d = morph::psnr(dis, real, box);
    std::vector<double> p(static_cast<size_t>(k)), score(static_cast<size_t>(k), 0.0);
    for (int r = 0; r < k; ++r) {
      std::vector<cv::Mat> to(static_cast<size_t>(k)), from(static_cast<size_t>(k));
      for (int m = 0; m < k; ++m)
        if (m != r) {
          to[size_t(m)] = flow(blend[size_t(m)].viseme, blend[size_t(r)].viseme);
          from[size_t(m)] = flow(blend[size_t(r)].viseme, blend[size_t(m)].viseme);
          score[size_t(r)] += double(q[size_t(m)]) *
                              scorer.consistencyError(blend[size_t(m)].viseme, blend[size_t(r)].viseme);
        }
      morph::multiMorph(images, q, r, to, from, args.options, out);
      p[size_t(r)] = morph::psnr(out, real, box);
    }
    int largest = 0, smallest = 0, consistent = 0;
    for (int r = 1; r < k; ++r) {
      if (q[size_t(r)] > q[size_t(largest)]) largest = r;
      if (q[size_t(r)] < q[size_t(smallest)]) smallest = r;
      if (score[size_t(r)] < score[size_t(consistent)] ||
          (score[size_t(r)] == score[size_t(consistent)] && q[size_t(r)] > q[size_t(consistent)]))
        consistent = r;
    }
    const double best = *std::max_element(p.begin(), p.end());
    rules[0].add(p[size_t(largest)], d);
    rules[1].add(p[size_t(smallest)], d);
    rules[2].add(p[size_t(consistent)], d);
    rules[3].add(best, d);
    for (int r = 0; r < k; ++r) {
      auto& e = deficit[blend[size_t(r)].viseme];
      e.first += best - p[size_t(r)];
      e.second += 1;
    }
    if (b % 50 == 49) std::fprintf(stderr, "\r%zu/%zu blends", b + 1, blends.size());
  }
  std::fprintf(stderr, "\n");
  const double total = double(blends.size());
  std::printf(
      "multi-way morph with each reference rule: %zu blends of 3 and 4 visemes, %s flows (%s), %s\n\n",
      blends.size(), args.flows.c_str(), model->directory().c_str(), optionsText(args.options).c_str());
  std::printf("| reference | mouth-box PSNR | gain >= 4 dB | smallest gain |\n|---|---|---|---|\n");
  for (int r = 0; r < 4; ++r)
    std::printf("| %s | %.2f dB | %.1f%% | %.2f dB |\n", names[r], rules[r].psnr / total,
                100.0 * double(rules[r].gain4) / total, rules[r].minGain);
  std::vector<std::pair<double, int>> perViseme;
  for (const auto& [v, e] : deficit) perViseme.push_back({e.first / e.second, v});
  std::sort(perViseme.rbegin(), perViseme.rend());
  std::printf(
      "\n| viseme as reference | blends with it | mean dB below the blend's best reference "
      "|\n|---|---|---|\n");
  for (const auto& [mean, v] : perViseme)
    std::printf("| %s | %d | %.2f |\n", model->visemes()[size_t(v)].c_str(), deficit[v].second, mean);
  return 0;
}

}  // namespace miketalk::bench
