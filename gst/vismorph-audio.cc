// SPDX-License-Identifier: LGPL-2.1-or-later
#include "vismorph-audio.h"

#include <utility>

namespace miketalk {

VisMorphAudioOut::VisMorphAudioOut(GstElement* element, GstPad* pad,
                                   std::function<GstFlowReturn(GstPad*, GstFlowReturn)> combine)
    : pad_(pad),
      combine_(std::move(combine)),
      queue_(element, pad, 0,
             PadTaskQueue::Hooks{[this](GstBuffer* buffer, std::unique_ptr<PadTaskJob>) {
                                   GstFlowReturn ret = gst_pad_push(pad_, buffer);
                                   combine_(pad_, ret);
                                   return ret;
                                 },
                                 nullptr, nullptr}) {}

}  // namespace miketalk
