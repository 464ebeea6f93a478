// SPDX-License-Identifier: LGPL-2.1-or-later
// The queue and task behind each of vismorph's src pads (`src` and `audio`):
// the sink pad's streaming thread queues events and data in order, and a task
// of the pad's own pushes them, so that the voice and the face reach a muxer
// from two threads (one thread pushing both deadlocks `x264enc ! mp4mux`
// without queues, and a muxer waiting for the next utterance's audio must not
// block the thread that feeds it). Both pads share this one implementation:
// what differs (how a data item is pushed, what a caps event sets up) comes in
// as hooks.
#pragma once

#include <gst/base/base.h>
#include <gst/gst.h>

#include <functional>
#include <memory>

namespace miketalk {

// A unit of work queued behind the events (the video pad's frame lists).
struct PadTaskJob {
  virtual ~PadTaskJob() = default;
};

class PadTaskQueue {
 public:
  struct Hooks {
    // Task thread: push one data item (exactly one of buffer and job is set;
    // takes ownership). Its return decides whether the task goes on.
    std::function<GstFlowReturn(GstBuffer* buffer, std::unique_ptr<PadTaskJob> job)> push_data;
    // Task thread: push one event (takes ownership). Unset: gst_pad_push_event.
    std::function<void(GstEvent* event)> push_event;
    // The task is stopped or paused and the queue empty: forget per-stream
    // output state (at FLUSH_STOP, before the task restarts).
    std::function<void()> flushed;
  };

  // `max_jobs`: how many data items may wait before queueing blocks (0: no
  // limit). Events never count.
  PadTaskQueue(GstElement* element, GstPad* pad, guint max_jobs, Hooks hooks);
  ~PadTaskQueue();
  PadTaskQueue(const PadTaskQueue&) = delete;
  PadTaskQueue& operator=(const PadTaskQueue&) = delete;

  // Pad activation (push mode): starts or stops the task.
  gboolean activate(gboolean active);

  // --- the sink pad's streaming thread; these take ownership ---
  void queueEvent(GstEvent* event);
  void queueBuffer(GstBuffer* buffer);
  // Blocks while max_jobs items wait (unblocked by flushing).
  void queueJob(std::unique_ptr<PadTaskJob> job, guint size);

  // Flushing: forwards the event at once (unblocking a push in progress),
  // empties the queue, pauses or restarts the task. The stream-start and caps
  // last queued that had not reached the pad are queued again at flushStop.
  void flushStart(GstEvent* event);
  void flushStop(GstEvent* event);

  // Bytes of data waiting in the queue (for debugging and tests).
  guint queuedBytes();

  // --- the task thread, inside push_data ---

  // The next item when it is a job already queued (not an event, not a
  // buffer, not flushing), taken off the queue; nullptr otherwise. Never
  // blocks. Why: the video pad keeps its render threads busy across frame
  // lists instead of draining them at the end of each (docs/vismorph.md,
  // Threads); an event must still wait until the frames before it are out.
  std::unique_ptr<PadTaskJob> takeQueuedJob();

  // This queue's max_jobs stops holding while `partner`'s queue is empty, and
  // `partner` draining wakes a queueJob() blocked here. Why (multiqueue's
  // rule): in PAUSED a sink waits for one buffer to preroll; if this queue is
  // full behind a prerolled sink and the partner's sink still waits for data,
  // the streaming thread blocked here can never feed it. Call before
  // activation; `partner` must outlive this queue's use.
  void liftLimitWhileStarved(PadTaskQueue* partner);

 private:
  static void loop(gpointer user_data);
  static gboolean isFull(GstDataQueue*, guint visible, guint, guint64, gpointer self);
  static void drained(GstDataQueue*, gpointer self);
  void step();
  void queueItem(GstMiniObject* object, std::unique_ptr<PadTaskJob> job, guint size, GstClockTime duration,
                 bool visible);
  void requeueSticky();
  void clearSticky();

  GstElement* element_;  // not owned: the element owns the pad and this queue
  GstPad* pad_;
  Hooks hooks_;
  guint max_jobs_;
  PadTaskQueue* starved_partner_ = nullptr;  // its emptiness lifts max_jobs_
  PadTaskQueue* wake_on_drain_ = nullptr;    // woken when this queue runs empty
  GstDataQueue* queue_;
  // sticky_lock_: the last stream-start and caps queued (the streaming thread
  // writes them, flushStop reads them).
  GMutex sticky_lock_;
  GstEvent* stream_start_ = nullptr;
  GstEvent* caps_ = nullptr;
};

}  // namespace miketalk
