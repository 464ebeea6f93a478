// SPDX-License-Identifier: LGPL-2.1-or-later
// The one wire format of the utterance timeline: the sticky, serialized custom
// downstream event `miketalk/utterance` (and the identical element message).
// Fields are documented in docs/timeline-event.md.
#pragma once

#include <gst/gst.h>

#include <string>
#include <vector>

#include "timeline/utterance.h"

namespace miketalk {

// Structure name of the event and of festivalsrc's element message.
constexpr const char* kUtteranceEventName = "miketalk/utterance";

// The structure for `utterance`, starting at `stream_start` (stream time of
// its first sample, ns). Caller owns the result.
GstStructure* utteranceStructureNew(const UtteranceTimeline& utterance, GstClockTime stream_start);

// A sticky serialized custom downstream event carrying utteranceStructureNew().
GstEvent* utteranceEventNew(const UtteranceTimeline& utterance, GstClockTime stream_start);

// True when `event` is a miketalk/utterance event (well-formed or not).
bool isUtteranceEvent(GstEvent* event);

// Parses defensively: on any malformed field returns false and says which
// field and why in *error; never trusts counts or times it has not checked.
// The optional fields (the accents) cost only themselves: when they are
// malformed the utterance parses without accents, and a warning naming the
// field goes to *warnings (when given; a consumer that uses accents should
// pass it and report it).
bool parseUtteranceStructure(const GstStructure* s, UtteranceTimeline* out, GstClockTime* stream_start,
                             std::string* error, std::vector<std::string>* warnings = nullptr);
bool parseUtteranceEvent(GstEvent* event, UtteranceTimeline* out, GstClockTime* stream_start,
                         std::string* error, std::vector<std::string>* warnings = nullptr);

}  // namespace miketalk
