// SPDX-License-Identifier: LGPL-2.1-or-later
// Articulation arithmetic and the 16 viseme settings of the synthetic subject.
#include <algorithm>
#include <map>

#include "common/error.h"
#include "synth/synthetic_face.h"
#include "synth/procedural.h"  // last: no fused multiply-add in lerp

namespace miketalk::synth {

Articulation lerp(const Articulation& a, const Articulation& b, float t) {
  auto mix = [t](float x, float y) { return x + t * (y - x); };
  Articulation r;
  r.jaw_open = mix(a.jaw_open, b.jaw_open);
  r.lip_spread = mix(a.lip_spread, b.lip_spread);
  r.rounding = mix(a.rounding, b.rounding);
  r.protrusion = mix(a.protrusion, b.protrusion);
  r.upper_lip_raise = mix(a.upper_lip_raise, b.upper_lip_raise);
  r.lower_lip_raise = mix(a.lower_lip_raise, b.lower_lip_raise);
  r.lower_lip_tuck = mix(a.lower_lip_tuck, b.lower_lip_tuck);
  r.teeth = mix(a.teeth, b.teeth);
  r.tongue = mix(a.tongue, b.tongue);
  r.blink = mix(a.blink, b.blink);
  r.brow = mix(a.brow, b.brow);
  r.gaze = mix(a.gaze, b.gaze);
  return r;
}

Articulation clamped(const Articulation& a) {
  auto c01 = [](float v) { return std::clamp(v, 0.0f, 1.0f); };
  auto c11 = [](float v) { return std::clamp(v, -1.0f, 1.0f); };
  Articulation r;
  r.jaw_open = c01(a.jaw_open);
  r.lip_spread = c11(a.lip_spread);
  r.rounding = c01(a.rounding);
  r.protrusion = c01(a.protrusion);
  r.upper_lip_raise = c01(a.upper_lip_raise);
  r.lower_lip_raise = c11(a.lower_lip_raise);
  r.lower_lip_tuck = c01(a.lower_lip_tuck);
  r.teeth = c01(a.teeth);
  r.tongue = c01(a.tongue);
  r.blink = c01(a.blink);
  r.brow = c01(a.brow);
  r.gaze = c11(a.gaze);
  return r;
}

namespace {

// Builds a pose from the parameters a viseme sets; unnamed ones stay 0.
Articulation pose(float jaw, float spread, float rounding, float protrusion, float upper_raise,
                  float lower_raise, float tuck, float teeth, float tongue) {
  Articulation a;
  a.jaw_open = jaw;
  a.lip_spread = spread;
  a.rounding = rounding;
  a.protrusion = protrusion;
  a.upper_lip_raise = upper_raise;
  a.lower_lip_raise = lower_raise;
  a.lower_lip_tuck = tuck;
  a.teeth = teeth;
  a.tongue = tongue;
  return a;
}

struct VisemeTable {
  std::vector<std::string> names;
  std::map<std::string, Articulation> poses;
};

// The settings follow the paper's Figures 4-5 (see docs/synthetic-subject.md for
// the reasoning per viseme). Columns:
//   jaw spread round protr up-raise low-raise tuck teeth tongue
const VisemeTable& table() {
  static const VisemeTable t = [] {
    VisemeTable v;
    auto add = [&v](const char* name, Articulation a) {
      v.names.emplace_back(name);
      v.poses.emplace(name, a);
    };
    add("p", pose(0.00f, -0.10f, 0.00f, 0.15f, 0.00f, 0.45f, 0.00f, 0.00f, 0.00f));
    add("f", pose(0.10f, 0.05f, 0.00f, 0.00f, 0.40f, 0.00f, 1.00f, 0.70f, 0.00f));
    add("t", pose(0.18f, 0.30f, 0.00f, 0.00f, 0.15f, 0.00f, 0.00f, 0.80f, 0.80f));
    add("w", pose(0.10f, -0.80f, 1.00f, 0.90f, 0.00f, 0.00f, 0.00f, 0.00f, 0.00f));
    add("ch", pose(0.14f, -0.40f, 0.45f, 0.85f, 0.30f, -0.20f, 0.00f, 0.90f, 0.30f));
    add("k", pose(0.30f, 0.15f, 0.00f, 0.00f, 0.10f, 0.00f, 0.00f, 0.50f, 0.40f));
    add("i", pose(0.14f, 0.90f, 0.00f, 0.00f, 0.20f, 0.00f, 0.00f, 0.80f, 0.10f));
    add("e", pose(0.40f, 0.60f, 0.00f, 0.00f, 0.20f, 0.00f, 0.00f, 0.60f, 0.20f));
    add("aa", pose(1.00f, 0.10f, 0.00f, 0.00f, 0.25f, 0.00f, 0.00f, 0.40f, 0.10f));
    add("uh", pose(0.45f, 0.10f, 0.00f, 0.00f, 0.10f, 0.00f, 0.00f, 0.30f, 0.10f));
    add("@@", pose(0.30f, -0.20f, 0.30f, 0.40f, 0.20f, 0.00f, 0.00f, 0.40f, 0.20f));
    add("oo", pose(0.65f, -0.50f, 0.70f, 0.50f, 0.10f, 0.00f, 0.00f, 0.20f, 0.00f));
    add("u", pose(0.20f, -0.70f, 0.90f, 0.80f, 0.00f, 0.00f, 0.00f, 0.00f, 0.00f));
    add("w-au", pose(0.25f, -0.60f, 0.80f, 0.70f, 0.00f, 0.00f, 0.00f, 0.00f, 0.00f));
    add("o-ou", pose(0.50f, -0.40f, 0.75f, 0.50f, 0.05f, 0.00f, 0.00f, 0.10f, 0.00f));
    add("#", pose(0.00f, 0.00f, 0.00f, 0.00f, 0.00f, 0.00f, 0.00f, 0.00f, 0.00f));
    return v;
  }();
  return t;
}

}  // namespace

const std::vector<std::string>& visemeNames() { return table().names; }

const Articulation& visemeArticulation(const std::string& viseme) {
  const auto& t = table();
  auto it = t.poses.find(viseme);
  if (it == t.poses.end()) {
    std::string list;
    for (const auto& n : t.names) list += (list.empty() ? "" : " ") + n;
    throw Error("unknown viseme '" + viseme + "'; the synthetic subject knows: " + list, viseme);
  }
  return it->second;
}

std::string visemeSlug(const std::string& viseme) {
  if (viseme == "#") return "sil";
  if (viseme == "@@") return "er";
  return viseme;
}

}  // namespace miketalk::synth
