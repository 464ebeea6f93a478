// SPDX-License-Identifier: LGPL-2.1-or-later
// Small timelines and a toy phone map for the frame plan tests, so that the
// expected frames can be worked out by hand (1000 Hz audio: 1 sample = 1 ms).
#pragma once

#include <random>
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

// A generated utterance, its settings and a displacement table (visemes a b p #).
struct Case {
  miketalk::UtteranceTimeline utterance;
  miketalk::FramePlanSettings settings;
  double displacement[4][4] = {};
};

inline Case randomCase(std::mt19937& rng) {
  static const char* phones[] = {"A", "B", "m", "p", "sil", "ai"};
  static const int rates[] = {1000, 8000, 16000, 22050, 48000};
  static const int fps[][2] = {{10, 1}, {24, 1}, {25, 1}, {30, 1}, {30000, 1001}, {60, 1}};
  static const double max_disp[] = {0.0, 1.5, 3.0};
  Case c;
  std::vector<std::pair<std::string, int>> list = {{"sil", 1 + static_cast<int>(rng() % 300)}};
  const int n = 1 + static_cast<int>(rng() % 14);
  for (int i = 0; i < n; ++i) {
    // Mostly speech-like lengths, sometimes a very short phone.
    const int ms = rng() % 5 == 0 ? 1 + static_cast<int>(rng() % 20) : 20 + static_cast<int>(rng() % 200);
    list.push_back({phones[rng() % 6], ms});
  }
  if (rng() % 2) list.push_back({"sil", 1 + static_cast<int>(rng() % 300)});
  c.utterance = timeline(list, rates[rng() % 5]);
  const auto& f = fps[rng() % 6];
  c.settings = settings(f[0], f[1], max_disp[rng() % 3]);
  for (auto& row : c.displacement) {
    for (double& d : row) d = static_cast<double>(rng() % 4000) / 100.0;  // 0 .. 40 px
  }
  return c;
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
