// SPDX-License-Identifier: LGPL-2.1-or-later
// vismorph: speech audio + its phone timeline in, a lip-synced talking face out
// (MikeTalk, Ezzat & Poggio 1998, section 7). docs/vismorph.md describes the
// pads, properties, timing and latency.
#pragma once

#include <gst/gst.h>

G_BEGIN_DECLS

#define GST_TYPE_VISMORPH (gst_vismorph_get_type())
G_DECLARE_FINAL_TYPE(GstVisMorph, gst_vismorph, GST, VISMORPH, GstElement)

GST_ELEMENT_REGISTER_DECLARE(vismorph);

G_END_DECLS

namespace miketalk {

// Name of the element message vismorph posts once per utterance it plans.
constexpr const char* kVisMorphPlanMessage = "miketalk/vismorph-plan";

}  // namespace miketalk
