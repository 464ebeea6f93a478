// SPDX-License-Identifier: LGPL-2.1-or-later
#include "face/behaviour.h"

#include <algorithm>

#include "face/random.h"

namespace miketalk::face {

namespace {
// Each component's generator: the seed mixed with the component's number.
uint64_t componentSeed(uint32_t seed, uint64_t component) { return hash2(seed, component); }
}  // namespace

FaceBehaviour::FaceBehaviour(const BehaviourSettings& s, int64_t origin_ns)
    : settings_(s),
      now_(origin_ns),
      blinks_(componentSeed(s.seed, 1), origin_ns),
      glances_(componentSeed(s.seed, 2), origin_ns),
      brows_(componentSeed(s.seed, 3)),
      head_(componentSeed(s.seed, 4), s.image_height, s.head_motion) {}

bool FaceBehaviour::still() const {
  return !settings_.blinks && !settings_.brows && !settings_.gaze && settings_.head_motion <= 0;
}

void FaceBehaviour::show(const BehaviourSettings& s) {
  settings_.blinks = s.blinks;
  settings_.brows = s.brows;
  settings_.gaze = s.gaze;
  settings_.head_motion = s.head_motion;
  head_.setAmplitude(s.head_motion);
}

void FaceBehaviour::addSpeech(const SpeechCues& cues) {
  blinks_.addSpeech(cues.start_ns, cues.end_ns);
  for (int64_t pause : cues.pauses_ns) blinks_.addCue(pause, CueKind::kPause);
  blinks_.addCue(cues.sentence_end_ns, CueKind::kSentenceEnd);
  for (const AccentCue& a : cues.accents) {
    brows_.addAccentedWord(a.word_start_ns, a.word_end_ns, now_);
    head_.addNod(a.syllable_ns, now_);
  }
}

FaceState FaceBehaviour::stateAt(int64_t t) {
  FaceState state;
  if (t > now_) {
    now_ = t;
    blinks_.advanceTo(t);
  }
  if (settings_.blinks) state.blink = blinks_.closureAt(t);
  if (settings_.brows) state.brow = brows_.browAt(t);
  const double gaze = glances_.gazeAt(t);  // planned even when not shown
  if (settings_.gaze) state.gaze = gaze;
  if (settings_.head_motion > 0) {
    const HeadPose pose = head_.poseAt(t);
    state.head_angle_deg = pose.angle_deg;
    state.head_dx_px = pose.dx_px;
    state.head_dy_px = pose.dy_px;
  }
  return state;
}

}  // namespace miketalk::face
