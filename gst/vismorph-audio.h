// SPDX-License-Identifier: LGPL-2.1-or-later
// vismorph's `audio` src pad: the stretched speech, queued by the sink pad's
// streaming thread and pushed by the pad's own task (vismorph-pad-task.h says
// why), its flow folded into the element's flow combiner.
#pragma once

#include <gst/gst.h>

#include <functional>

#include "vismorph-pad-task.h"

namespace miketalk {

class VisMorphAudioOut {
 public:
  // `combine` folds this pad's flow into the element's (GstFlowCombiner, under
  // the element's shared lock) and is called from the task thread.
  VisMorphAudioOut(GstElement* element, GstPad* pad,
                   std::function<GstFlowReturn(GstPad*, GstFlowReturn)> combine);
  VisMorphAudioOut(const VisMorphAudioOut&) = delete;
  VisMorphAudioOut& operator=(const VisMorphAudioOut&) = delete;

  gboolean activate(gboolean active) { return queue_.activate(active); }

  // Queued in order and pushed by the task; these take ownership. Unbounded:
  // the streaming thread queues one utterance's audio before it renders that
  // utterance's frames, so the queue holds at most about one utterance;
  // bounding it could block the only thread that feeds video.
  void queueBuffer(GstBuffer* buffer) { queue_.queueBuffer(buffer); }
  void queueEvent(GstEvent* event) { queue_.queueEvent(event); }

  void flushStart(GstEvent* event) { queue_.flushStart(event); }
  void flushStop(GstEvent* event) { queue_.flushStop(event); }

  // Bytes of audio waiting in the queue (for debugging and tests).
  guint queuedBytes() { return queue_.queuedBytes(); }

 private:
  GstPad* pad_;  // not owned: the element owns its pads
  std::function<GstFlowReturn(GstPad*, GstFlowReturn)> combine_;
  PadTaskQueue queue_;

 public:
  PadTaskQueue& taskQueue() { return queue_; }
};

}  // namespace miketalk
