// SPDX-License-Identifier: LGPL-2.1-or-later
// Where in a recording each viseme is shown: the centres of the phones that map
// to it (paper section 4: the viseme is the mouth at the phone's nucleus). A
// diphthong has two targets, one at the centre of each half.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "phones/phone_map.h"
#include "timeline/utterance.h"

namespace miketalk {

struct VisemeCandidate {
  int viseme = 0;       // index in the phone map
  int64_t time_ns = 0;  // from the audio's first sample
  size_t phone = 0;     // index into the timeline's phones
  // The phone (or, for a diphthong, the half) the target stands for: the
  // frames the exemplar may come from when the centre's is not the clearest.
  int64_t start_ns = 0, end_ns = 0;
};

// Every target of every phone of `timeline`, in time order. A phone the map
// lacks throws miketalk::Error naming it. Pauses give '#' candidates at their
// centres.
std::vector<VisemeCandidate> visemeCandidates(const UtteranceTimeline& timeline, const PhoneMap& map);

// The frame showing time t (frame k shows k / fps): the nearest one.
int frameAt(int64_t t_ns, double fps);

// The frames a candidate's exemplar may come from, in order: the one at its
// centre and those up to `reach` frames either side that show a time inside
// its span (start_ns to end_ns, both included).
std::vector<int> spanFrames(const VisemeCandidate& c, double fps, int reach);

}  // namespace miketalk
