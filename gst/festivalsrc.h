// SPDX-License-Identifier: LGPL-2.1-or-later
// festivalsrc: speaks its `text` property with the process's embedded
// Festival (lib/tts FestivalEngine) and sends, before the first sample of
// each utterance, the sticky miketalk/utterance event with the utterance's
// phone timeline (docs/festivalsrc.md, docs/timeline-event.md).
#pragma once

#include <gst/base/gstbasesrc.h>
#include <gst/gst.h>

G_BEGIN_DECLS

#define GST_TYPE_FESTIVAL_SRC (gst_festival_src_get_type())
G_DECLARE_FINAL_TYPE(GstFestivalSrc, gst_festival_src, GST, FESTIVAL_SRC, GstBaseSrc)

GST_ELEMENT_REGISTER_DECLARE(festivalsrc);

G_END_DECLS
