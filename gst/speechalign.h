// SPDX-License-Identifier: LGPL-2.1-or-later
// speechalign: speech audio in, the same audio out, and before each
// utterance's first sample the miketalk/utterance event festivalsrc sends,
// its timing read from a label file (docs/speechalign.md).
#pragma once

#include <gst/gst.h>

G_BEGIN_DECLS

#define GST_TYPE_SPEECH_ALIGN (gst_speech_align_get_type())
G_DECLARE_FINAL_TYPE(GstSpeechAlign, gst_speech_align, GST, SPEECH_ALIGN, GstElement)

GST_ELEMENT_REGISTER_DECLARE(speechalign);

G_END_DECLS
