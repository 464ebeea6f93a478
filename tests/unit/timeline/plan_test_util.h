// Small timelines and a toy phone map for the frame plan tests, so that the
// expected frames can be worked out by hand (1000 Hz audio: 1 sample = 1 ms).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "common/error.h"
#include "phones/phone_map.h"
#include "timeline/frame_plan.h"
#include "timeline/utterance.h"

namespace plan_test {

// Visemes a=0 b=1 p=2 #=3; phone `ai` is a diphthong a;b; `m` closes the lips.
inline miketalk::PhoneMap toyMap() {
  return miketalk::PhoneMap::parse(
      "[map]\nversion=1\nphone-set=toy\nvisemes=a;b;p;#\nsilence-viseme=#\n"
      "[phones]\nA=a\nB=b\nm=p\np=p\nsil=#\nai=a;b\n",
      "toy.phonemap");
}
constexpr int kA = 0, kB = 1, kP = 2, kSil = 3;

// phones as (name, length in ms) at 1000 Hz, contiguous from 0.
inline miketalk::UtteranceTimeline timeline(const std::vector<std::pair<std::string, int>>& phones,
                                            int rate = 1000) {
  miketalk::UtteranceTimeline u;
  u.id = 7;
  u.phone_set = "toy";
  u.sample_rate = rate;
  int64_t t = 0;
  for (const auto& [name, ms] : phones) {
    u.phones.push_back({name, t * 1000000, (t + ms) * 1000000});
    t += ms;
  }
  u.samples = (t * rate + 500) / 1000;  // the sample nearest the last end
  return u;
}

inline miketalk::FramePlanSettings settings(int fps_n, int fps_d, double max_disp) {
  miketalk::FramePlanSettings s;
  s.fps_n = fps_n;
  s.fps_d = fps_d;
  s.max_displacement = max_disp;
  return s;
}

inline miketalk::MaxDisplacementFn constantDisplacement(double px) {
  return [px](int, int) { return px; };
}

template <typename F>
std::string errorOf(F&& f) {
  try {
    f();
  } catch (const miketalk::Error& e) {
    return e.describe();
  }
  return "(no error)";
}

}  // namespace plan_test
