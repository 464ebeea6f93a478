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
};

// Every target of every phone of `timeline`, in time order. A phone the map
// lacks throws miketalk::Error naming it. Pauses give '#' candidates at their
// centres.
std::vector<VisemeCandidate> visemeCandidates(const UtteranceTimeline& timeline, const PhoneMap& map);

}  // namespace miketalk
