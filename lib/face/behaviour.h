// SPDX-License-Identifier: LGPL-2.1-or-later
// The living face's behaviour (issue 11; the paper's section 8, "nonverbal
// mechanisms ... eye blinks, eye gaze changes, eyebrow movements, and head
// nods"): a seeded, deterministic planner of the FaceState at any time of
// the output, speaking or silent. Blinks (blink_planner.h), glances
// (glance_planner.h), brow raises on accented words (brow_planner.h) and
// the head's sway and nods (head_motion.h) each draw from a generator of
// their own, derived from the one seed, so turning one off leaves the
// others as they were.
//
// Time only moves forward: stateAt() is asked at non-decreasing times
// (earlier times read what is still remembered, without planning); speech
// is added before the first frame it covers is asked for. Every component
// is continuous in time, and speech added at any moment starts nothing in
// the past, so a face neither jumps when speech starts or ends nor differs
// between two runs given the same seed and the same calls.
#pragma once

#include <cstdint>

#include "face/blink_planner.h"
#include "face/brow_planner.h"
#include "face/face_state.h"
#include "face/glance_planner.h"
#include "face/head_motion.h"
#include "face/speech_cues.h"

namespace miketalk::face {

struct BehaviourSettings {
  uint32_t seed = 0;
  bool blinks = true;
  bool brows = true;
  bool gaze = true;
  double head_motion = 1.0;  // 0..1; 0 keeps the head still
  int image_height = 0;      // px: head translation scales with it
};

class FaceBehaviour {
 public:
  // Plans from `origin_ns` on (the stream's start).
  FaceBehaviour(const BehaviourSettings& settings, int64_t origin_ns);

  void addSpeech(const SpeechCues& cues);
  FaceState stateAt(int64_t t_ns);

  // What is shown may change at any time (blinks, brows, gaze,
  // head_motion); the seed and the image height stay those of the
  // constructor. Every component is planned whether shown or not, so
  // showing one again shows it as if it had been on all along.
  void show(const BehaviourSettings& settings);

  // All off: every state is the rest state.
  bool still() const;
  const BehaviourSettings& settings() const { return settings_; }
  const BlinkPlanner& blinks() const { return blinks_; }
  const BrowPlanner& brows() const { return brows_; }
  const HeadMotion& head() const { return head_; }
  GlancePlanner& glances() { return glances_; }

 private:
  BehaviourSettings settings_;
  int64_t now_;
  BlinkPlanner blinks_;
  GlancePlanner glances_;
  BrowPlanner brows_;
  HeadMotion head_;
};

}  // namespace miketalk::face
