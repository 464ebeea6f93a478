// SPDX-License-Identifier: LGPL-2.1-or-later
#include "bench_args.h"

#include <cstdlib>

#include "common/data_dir.h"
#include "common/error.h"

namespace miketalk::bench {

Args parseArgs(int argc, char** argv, int first) {
  Args a;
  for (int k = first; k < argc; ++k) {
    const std::string s = argv[k];
    auto value = [&]() -> std::string {
      if (k + 1 >= argc) throw Error("The option needs a value.", s);
      return argv[++k];
    };
    auto number = [&](const std::string& v) {
      char* end = nullptr;
      const long n = std::strtol(v.c_str(), &end, 10);
      if (v.empty() || *end || n < 0 || n > 1000000)
        throw Error("The option needs a whole number >= 0.", s + " " + v);
      return int(n);
    };
    if (s == "--json") {
      a.json = true;
    } else if (s == "--flows") {
      a.flows = value();
      if (a.flows != "model" && a.flows != "truth") throw Error("--flows takes 'model' or 'truth'.", a.flows);
    } else if (s == "--model") {
      a.modelDir = value();
    } else if (s == "--median") {
      const std::string v = value();
      if (v == "noise")
        a.options.median = morph::MedianScope::kNoise;
      else if (v == "full")
        a.options.median = morph::MedianScope::kFullFrame;
      else if (v == "none")
        a.options.median = morph::MedianScope::kNone;
      else
        throw Error("--median takes 'noise', 'full' or 'none'.", v);
    } else if (s == "--collisions") {
      const std::string v = value();
      if (v == "largest")
        a.options.collisions = morph::CollisionRule::kLargestMotion;
      else if (v == "last")
        a.options.collisions = morph::CollisionRule::kLastWriteWins;
      else
        throw Error("--collisions takes 'largest' or 'last'.", v);
    } else if (s == "--disagreement") {
      a.options.disagreement = number(value());
    } else if (s == "--pairs") {
      a.limitPairs = number(value());
    } else if (s == "--blends") {
      a.blends = number(value());
    } else if (s == "--seed") {
      a.seed = number(value());
      if (a.seed < 0)
        throw Error("--seed takes 0 (the documented blend sets) or a positive number.",
                    std::to_string(a.seed));
    } else if (s == "--weight-floor") {
      const std::string v = value();
      char* end = nullptr;
      a.weightFloor = std::strtod(v.c_str(), &end);
      if (v.empty() || *end != '\0' || !(a.weightFloor >= 0 && a.weightFloor <= morph::kMaxWeightFloor))
        throw Error("--weight-floor takes a number from 0 to " + std::to_string(morph::kMaxWeightFloor) + ".",
                    v);
    } else if (s == "--occlusion") {
      const std::string v = value();
      char* end = nullptr;
      a.occlusionPx = std::strtod(v.c_str(), &end);
      if (v.empty() || *end != '\0' || !(a.occlusionPx >= 0 && a.occlusionPx <= 1000))
        throw Error("--occlusion takes a threshold in px from 0 (off) to 1000.", v);
    } else if (s == "--worst") {
      a.worst = number(value());
    } else if (s == "--from") {
      a.from = value();
    } else if (s == "--scale") {
      a.scale = number(value());
      if (a.scale < 1 || a.scale > 8) throw Error("--scale takes 1 to 8.", std::to_string(a.scale));
    } else if (s == "--to") {
      a.to = value();
    } else if (!s.empty() && s[0] == '-') {
      throw Error("Unknown option; see miketalk-bench --help.", s);
    } else {
      a.positional.push_back(s);
    }
  }
  return a;
}

std::shared_ptr<const FaceModel> openModel(const Args& args, std::unique_ptr<morph::SyntheticTruth>& truth) {
  if (args.flows == "truth") {
    truth = std::make_unique<morph::SyntheticTruth>();
    return truth->model();
  }
  auto model = FaceModel::load(args.modelDir.empty() ? defaultModelDir() : args.modelDir);
  truth = std::make_unique<morph::SyntheticTruth>(model->size());
  return model;
}

std::string optionsText(const morph::MorphOptions& o) {
  std::string s =
      o.collisions == morph::CollisionRule::kLargestMotion ? "collisions=largest" : "collisions=last";
  s += o.median == morph::MedianScope::kNoise       ? " median=noise"
       : o.median == morph::MedianScope::kFullFrame ? " median=full"
                                                    : " median=none";
  s += " disagreement=" + std::to_string(o.disagreement);
  return s;
}

}  // namespace miketalk::bench
