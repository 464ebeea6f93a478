// SPDX-License-Identifier: LGPL-2.1-or-later
// Command-line arguments shared by the miketalk-bench commands.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "model/face_model.h"
#include "morph/multi_morph.h"
#include "morph/pair_morph.h"
#include "morph/synthetic_truth.h"

namespace miketalk::bench {

struct Args {
  std::vector<std::string> positional;
  bool json = false;
  std::string flows = "model";  // "model": a built model's flows; "truth": the synthetic subject's true ones
  std::string modelDir;         // empty: the default model
  morph::MorphOptions options;
  int limitPairs = 0;                 // quality: first N pairs only (0: all)
  int worst = 10;                     // quality: pairs listed worst first
  std::string from = "p", to = "aa";  // figure7
  int scale = 1;                      // figure7: pixel repeat
  int blends = 200;                   // multiway: random blends per size (3 and 4 visemes)
  int seed = 0;                       // multiway: 0 = the documented sets (3003, 4004); else N and N + 1
  double weightFloor = morph::kDefaultWeightFloor;  // multiway: the multi-way morphs' weight floor
  double occlusionPx = morph::kDefaultOcclusionPx;  // multiway: the occlusion layer's threshold (0: off)
};

// Parses argv[2..]; throws miketalk::Error naming a bad argument.
Args parseArgs(int argc, char** argv, int first);

// The model the flows come from: the built one (--model DIR or the default),
// or for --flows truth the synthetic subject with its true correspondences.
// `truth` is made at the model's size either way.
std::shared_ptr<const FaceModel> openModel(const Args& args, std::unique_ptr<morph::SyntheticTruth>& truth);

std::string optionsText(const morph::MorphOptions& o);

int morphSpeed(const Args& args);      // `morph`
int quality(const Args& args);         // `quality`
int figure7(const Args& args);         // `figure7 OUT.png`
int multiway(const Args& args);        // `multiway` (multiway.cc)
int multiwayFigure(const Args& args);  // `multiway-figure OUT.png`
int multiwayReferences(const Args& args);  // `multiway-references` (multiway_references.cc)
// The 3- and 4-way rows of `morph`: ms per frame beside the 2-way morph and a dissolve.
std::string multiwaySpeed(const std::shared_ptr<const FaceModel>& model, const morph::MorphOptions& options,
                          bool json);
int shutterQuality(const Args& args);  // `shutter`
int expressions(const Args& args);       // `expressions` (expressions.cc): compositor cost and truth PSNR
int expressionsStrip(const Args& args);  // `expressions-strip OUT.png`
int headMotion(const Args& args);        // `head-motion` (head_motion.cc): the head warp against its truth
int livingFace(const Args& args);        // `living-face` (living_face.cc): the compositor per frame, fast and plain

}  // namespace miketalk::bench
