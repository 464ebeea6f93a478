// SPDX-License-Identifier: LGPL-2.1-or-later
// Coarticulation: dominance blending of viseme targets after Cohen and
// Massaro (1993) (docs/lip-sync.md, "Coarticulation"). Each phone's viseme
// target has a dominance that peaks at the phone's centre and decays before
// and after it; at time t the viseme weights are the normalised dominances
// of the targets, the strongest four kept, for the multi-way morph
// (lib/morph/multi_morph.h). Must-reach gestures (p/b/m closure, f/v lip
// tuck) silence the others inside their phone, reaching weight 1 at their
// centre. The parameters come from a data file beside the phone map
// (data/phonemaps/radio.dominance). Integer time in, no frame grid here: the
// frame plan asks for the weights at its frames' times.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "phones/phone_map.h"
#include "timeline/utterance.h"
#include "timeline/weighted_viseme.h"

namespace miketalk {

// One class of phones (or one phone's override) of the dominance data.
struct DominanceParams {
  std::string name;         // class name, e.g. "bilabial"
  double magnitude = 0;     // peak dominance, (0, 100]
  double anticipation = 0;  // 1/s before the centre, [0, 1000]
  double carryover = 0;     // 1/s after the centre, [0, 1000]
  double exponent = 1;      // (0, 4]
  bool must_reach = false;  // never skipped: weight 1 at the phone's centre
  // At its peak throughout the phone, decaying from the phone's edges instead
  // of its centre (silence: the mouth rests for the whole pause).
  bool hold = false;

  // magnitude * exp(-(rate * |tau|)^exponent), tau = t - centre in ns.
  double dominance(int64_t tau_ns) const;
};

class DominanceTable {
 public:
  // Loads and validates a dominance file against `map` (every class phone
  // must be a phone of the map). Throws miketalk::Error naming the file, the
  // class or phone, and the field: a missing value, a negative or non-finite
  // rate, a magnitude <= 0, an exponent outside (0, 4], a phone in two
  // classes, a phone the map lacks, a missing [class:default].
  static DominanceTable load(const std::string& path, const PhoneMap& map);
  // `source` names the text in errors.
  static DominanceTable parse(const std::string& text, const std::string& source, const PhoneMap& map);

  // The parameters of a phone; nullptr when it is in no class (the caller
  // takes fallback() and warns).
  const DominanceParams* find(const std::string& phone) const;
  const DominanceParams& fallback() const { return fallback_; }
  const std::string& source() const { return source_; }

 private:
  std::string source_;
  std::map<std::string, DominanceParams> phones_;
  DominanceParams fallback_;
};

// dataDir()/phonemaps/<name>.dominance
std::string dominancePath(const std::string& name);

struct CoarticulationTarget {
  int viseme = 0;
  int phone = 0;          // index into UtteranceTimeline::phones
  int64_t centre_ns = 0;  // the phone's middle, or its half's for a diphthong
  int64_t start_ns = 0;   // the phone (or half) it stands for
  int64_t end_ns = 0;
  DominanceParams params;
};

class Coarticulation {
 public:
  static constexpr int kMaxVisemes = 4;

  // The targets of `utterance` (checked with checkTimeline() first: phones
  // contiguous, all mapped). A phone with no dominance entry takes the
  // table's fallback and adds a warning naming it to warnings().
  Coarticulation(const UtteranceTimeline& utterance, const PhoneMap& map, const DominanceTable& table);

  // The viseme weights at t (ns from the utterance start): up to four, each
  // > 0, summing to 1, heaviest first (ties: lower viseme index first), one
  // entry per viseme. At a must-reach target's centre: that viseme alone.
  std::vector<WeightedViseme> at(int64_t t_ns) const;

  // For a frame displayed at t standing for [t - half, t + half): at() of a
  // must-reach centre inside that window (the nearest to t), else at(t).
  // So every closure and tuck shows at weight 1 on the frame nearest it.
  std::vector<WeightedViseme> atFrame(int64_t t_ns, int64_t half_ns) const;

  // The pairwise plan's weights for comparison (coarticulation 0): linear
  // from each target's centre to the next one's, as the frame plan's eq. 10.
  std::vector<WeightedViseme> pairwiseAt(int64_t t_ns) const;

  const std::vector<CoarticulationTarget>& targets() const { return targets_; }
  // Centres of the must-reach targets, in time order.
  std::vector<int64_t> mustReachTimes() const;
  const std::vector<std::string>& warnings() const { return warnings_; }

 private:
  std::vector<CoarticulationTarget> targets_;
  std::vector<std::string> warnings_;
};

}  // namespace miketalk
