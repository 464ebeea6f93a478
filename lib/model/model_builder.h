// SPDX-License-Identifier: LGPL-2.1-or-later
// Builds a face model (docs/model-format.md) from viseme images: checks the
// inputs, computes C_ij for every ordered pair (directly, or through
// intermediate frames by the concatenation of paper 5.2), encodes the flows
// into one database and writes images, phone map and manifest.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "flow/flow_codec.h"
#include "flow/flow_concat.h"
#include "flow/flow_estimator.h"
#include "model/loaded_face_model.h"

namespace miketalk {

struct VisemeImage {
  std::string viseme;
  std::string path;
};

// Frames between two visemes, in order from `from` towards `to`, endpoints
// excluded. They serve both directions (reversed for to -> from).
struct IntermediateFrames {
  std::string from, to;
  std::vector<std::string> paths;
};

// visemes.txt: one `<viseme>\t<file>` per line, files relative to the list's
// folder (what miketalk-synth visemes writes). Empty lines are skipped; there
// are no comments, since '#' is a viseme. Throws miketalk::Error naming the
// list and line.
std::vector<VisemeImage> readVisemeList(const std::string& path);

// An intermediates list: one `<from>\t<to>\t<file>` per line, the frames of a
// pair in order, files relative to the list's folder.
std::vector<IntermediateFrames> readIntermediatesList(const std::string& path);

struct BuildSettings {
  std::string flow_method = FlowEstimator::defaultMethod();
  // Method for the small flows between consecutive frames of a concatenation.
  std::string step_method = FlowEstimator::defaultMethod();
  // Cheap method whose direct flow decides whether a pair with frames moves
  // more than concat_min_displacement (only its largest displacement is used).
  std::string probe_method = "dis-medium";
  FlowCodecSettings codec;  // scale 1: the default model's database fits in 64 MB at full resolution
  // Concatenation (paper 5.2) for pairs that have intermediate frames and
  // whose direct flow moves more than `concat_min_displacement` px.
  bool concatenate = true;
  double concat_min_displacement = 0;
  // Direct flow from the start viseme to intermediate frame `mixed_split`
  // (1-based among the frames), concatenated flow from there on; 0 is pure
  // concatenation (first step direct as well).
  int mixed_split = 0;
  ConcatOrder concat_order = ConcatOrder::kDown;
  int threads = 0;  // 0: one per core. The result does not depend on it.
  ModelProgress progress;
  // Expression layers (docs/model-format.md, "Expression layers"): a folder
  // with <name>.png and <name>-mask.png for any of blink, brow, gaze-left and
  // gaze-right, and optionally head-mask.png with background.png. Empty: none
  // (a version-1 model, as before).
  std::string expressions_dir;
  std::string rest_viseme = "#";  // the viseme the expression images share their mouth with
  // Problems the builder handles itself (a mask overlapping the mouth region); default: stderr.
  std::function<void(const std::string&)> warning;
};

struct BuildSummary {
  size_t flows = 0;
  size_t expressions = 0;  // expression layers written
  bool head_mask = false;
  size_t concatenated = 0;
  uint64_t flow_database_bytes = 0;
};

// Writes the model into `outdir` (created if missing). The model's viseme
// order is the phone map's, followed by any further visemes of `images` in
// their order, so model and phone map indices agree. Throws miketalk::Error
// naming the input at fault before any flow is computed.
BuildSummary buildModel(const std::vector<VisemeImage>& images, const std::string& phone_map_path,
                        const std::vector<IntermediateFrames>& intermediates, const BuildSettings& settings,
                        const std::string& outdir);

// File name of viseme `index` in a model: "NN-<slug>.png", the slug keeping
// letters, digits and '-' and spelling other bytes as xHH ('#' -> x23).
std::string visemeFileName(size_t index, const std::string& viseme);

}  // namespace miketalk
