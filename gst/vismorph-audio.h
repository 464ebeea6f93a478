// vismorph's `audio` src pad: a queue and a task of its own, so the voice and
// the face reach a muxer from two threads. One thread pushing both would
// deadlock `x264enc ! mp4mux` without queues: x264enc holds many frames
// before it outputs one while mp4mux waits for video before taking more audio.
#pragma once

#include <gst/base/base.h>
#include <gst/gst.h>

#include <functional>

namespace miketalk {

class VisMorphAudioOut {
 public:
  // `combine` folds this pad's flow into the element's (GstFlowCombiner, under
  // the element's flow lock) and is called from the task thread.
  VisMorphAudioOut(GstPad* pad, std::function<GstFlowReturn(GstPad*, GstFlowReturn)> combine);
  ~VisMorphAudioOut();
  VisMorphAudioOut(const VisMorphAudioOut&) = delete;
  VisMorphAudioOut& operator=(const VisMorphAudioOut&) = delete;

  // Pad activation (push mode): starts or stops the task.
  gboolean activate(gboolean active);

  // Queued in order and pushed by the task; these take ownership.
  void queueBuffer(GstBuffer* buffer);
  void queueEvent(GstEvent* event);

  // Flushing: forwards the event at once (unblocking a push in progress),
  // empties the queue and stops or restarts the task. Take ownership.
  void flushStart(GstEvent* event);
  void flushStop(GstEvent* event);

  // Bytes of audio waiting in the queue (for debugging and tests).
  guint queuedBytes();

 private:
  static void loop(gpointer user_data);
  void queueItem(GstMiniObject* object, guint size, GstClockTime duration);

  GstPad* pad_;  // not owned: the element owns its pads
  std::function<GstFlowReturn(GstPad*, GstFlowReturn)> combine_;
  // Unbounded: the streaming thread queues one utterance's audio before it
  // renders that utterance's frames, so the queue holds at most about one
  // utterance; bounding it could block the only thread that feeds video.
  GstDataQueue* queue_;
  // The last stream-start and caps queued: a flush empties the queue, and
  // those that had not reached the pad yet must still come before any data.
  GMutex sticky_lock_;
  GstEvent* stream_start_ = nullptr;
  GstEvent* caps_ = nullptr;
};

}  // namespace miketalk
