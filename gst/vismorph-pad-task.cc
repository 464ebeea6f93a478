// SPDX-License-Identifier: LGPL-2.1-or-later
#include "vismorph-pad-task.h"

#include <exception>
#include <utility>

#include "locks.h"

GST_DEBUG_CATEGORY_EXTERN(gst_vismorph_debug);
#define GST_CAT_DEFAULT gst_vismorph_debug

namespace miketalk {

namespace {

struct Item {
  GstDataQueueItem base;
  std::unique_ptr<PadTaskJob> job;
};

void freeItem(gpointer data) {
  Item* item = static_cast<Item*>(data);
  if (item->base.object != nullptr) gst_mini_object_unref(item->base.object);
  delete item;
}

}  // namespace

PadTaskQueue::PadTaskQueue(GstElement* element, GstPad* pad, guint max_jobs, Hooks hooks)
    : element_(element),
      pad_(pad),
      hooks_(std::move(hooks)),
      max_jobs_(max_jobs),
      queue_(gst_data_queue_new(isFull, nullptr, drained, this)) {
  gst_data_queue_set_flushing(queue_, TRUE);
  g_mutex_init(&sticky_lock_);
}

PadTaskQueue::~PadTaskQueue() {
  gst_data_queue_set_flushing(queue_, TRUE);
  gst_data_queue_flush(queue_);
  g_object_unref(queue_);
  clearSticky();
  g_mutex_clear(&sticky_lock_);
}

void PadTaskQueue::clearSticky() {
  MutexGuard lock(&sticky_lock_);
  gst_clear_event(&stream_start_);
  gst_clear_event(&caps_);
}

gboolean PadTaskQueue::activate(gboolean active) {
  if (active) {
    gst_data_queue_set_flushing(queue_, FALSE);
    return gst_pad_start_task(pad_, loop, this, nullptr);
  }
  gst_data_queue_set_flushing(queue_, TRUE);
  gboolean ok = gst_pad_stop_task(pad_);
  gst_data_queue_flush(queue_);
  clearSticky();
  return ok;
}

void PadTaskQueue::queueItem(GstMiniObject* object, std::unique_ptr<PadTaskJob> job, guint size,
                             GstClockTime duration, bool visible) {
  Item* item = new Item();
  item->base.object = object;
  item->base.size = size;
  item->base.duration = duration;
  item->base.visible = visible;
  item->base.destroy = freeItem;
  item->job = std::move(job);
  // Refused only while flushing: it belongs to a stream being flushed away.
  if (!gst_data_queue_push(queue_, &item->base)) freeItem(item);
}

void PadTaskQueue::queueEvent(GstEvent* event) {
  GstEventType type = GST_EVENT_TYPE(event);
  if (type == GST_EVENT_STREAM_START || type == GST_EVENT_CAPS) {
    MutexGuard lock(&sticky_lock_);
    gst_event_replace(type == GST_EVENT_CAPS ? &caps_ : &stream_start_, event);
  }
  queueItem(GST_MINI_OBJECT_CAST(event), nullptr, 0, 0, false);
}

void PadTaskQueue::queueBuffer(GstBuffer* buffer) {
  queueItem(GST_MINI_OBJECT_CAST(buffer), nullptr, static_cast<guint>(gst_buffer_get_size(buffer)),
            GST_BUFFER_DURATION(buffer), true);
}

void PadTaskQueue::queueJob(std::unique_ptr<PadTaskJob> job, guint size) {
  queueItem(nullptr, std::move(job), size, 0, true);
}

void PadTaskQueue::flushStart(GstEvent* event) {
  gst_data_queue_set_flushing(queue_, TRUE);
  gst_pad_push_event(pad_, event);
  gst_pad_pause_task(pad_);
  gst_data_queue_flush(queue_);
}

// The stream-start and caps last queued must still come before any data:
// those the flush dropped before they reached the pad are queued again.
void PadTaskQueue::requeueSticky() {
  GstEvent* wanted[2];
  {
    MutexGuard lock(&sticky_lock_);
    wanted[0] = stream_start_ != nullptr ? gst_event_ref(stream_start_) : nullptr;
    wanted[1] = caps_ != nullptr ? gst_event_ref(caps_) : nullptr;
  }
  for (GstEvent* e : wanted) {
    if (e == nullptr) continue;
    GstEvent* on_pad = gst_pad_get_sticky_event(pad_, GST_EVENT_TYPE(e), 0);
    if (on_pad == e)
      gst_event_unref(e);
    else
      queueItem(GST_MINI_OBJECT_CAST(e), nullptr, 0, 0, false);
    if (on_pad != nullptr) gst_event_unref(on_pad);
  }
}

void PadTaskQueue::flushStop(GstEvent* event) {
  gst_data_queue_flush(queue_);
  gst_pad_push_event(pad_, event);
  if (hooks_.flushed) hooks_.flushed();  // the task is paused
  gst_data_queue_set_flushing(queue_, FALSE);
  requeueSticky();
  gst_pad_start_task(pad_, loop, this, nullptr);
}

guint PadTaskQueue::queuedBytes() {
  GstDataQueueSize level;
  gst_data_queue_get_level(queue_, &level);
  return level.bytes;
}

// Only the task pops, and a flush (flushStart, activate(FALSE)) empties the
// queue only after the task function returned (gst_pad_pause_task and
// gst_pad_stop_task wait for it): the item peeked is the one popped. A flush
// starting in between sets flushing, and the pop then refuses.
std::unique_ptr<PadTaskJob> PadTaskQueue::takeQueuedJob() {
  GstDataQueueItem* base = nullptr;
  if (gst_data_queue_is_empty(queue_) || !gst_data_queue_peek(queue_, &base)) return nullptr;
  if (base->object != nullptr || !reinterpret_cast<Item*>(base)->job) return nullptr;
  if (!gst_data_queue_pop(queue_, &base)) return nullptr;
  Item* item = reinterpret_cast<Item*>(base);
  std::unique_ptr<PadTaskJob> job = std::move(item->job);
  freeItem(item);
  return job;
}

gboolean PadTaskQueue::isFull(GstDataQueue*, guint visible, guint, guint64, gpointer self) {
  auto* q = static_cast<PadTaskQueue*>(self);
  if (q->max_jobs_ == 0 || visible < q->max_jobs_) return FALSE;
  // Lock order: this queue's lock (held here), then the partner's.
  return q->starved_partner_ == nullptr || !gst_data_queue_is_empty(q->starved_partner_->queue_);
}

// Called by gst_data_queue_pop without this queue's lock when it finds it empty.
void PadTaskQueue::drained(GstDataQueue*, gpointer self) {
  auto* q = static_cast<PadTaskQueue*>(self);
  if (q->wake_on_drain_ != nullptr) gst_data_queue_limits_changed(q->wake_on_drain_->queue_);
}

void PadTaskQueue::liftLimitWhileStarved(PadTaskQueue* partner) {
  starved_partner_ = partner;
  partner->wake_on_drain_ = this;
}

// A GstTaskFunction: nothing thrown by a hook may cross into GStreamer.
void PadTaskQueue::loop(gpointer user_data) {
  auto* self = static_cast<PadTaskQueue*>(user_data);
  try {
    self->step();
  } catch (const std::exception& e) {
    GST_ELEMENT_ERROR(self->element_, STREAM, FAILED,
                      ("vismorph failed while pushing on its %s pad: %s", GST_PAD_NAME(self->pad_), e.what()),
                      (nullptr));
    gst_pad_push_event(self->pad_, gst_event_new_eos());
    gst_pad_pause_task(self->pad_);
  } catch (...) {
    GST_ELEMENT_ERROR(self->element_, STREAM, FAILED,
                      ("vismorph failed while pushing on its %s pad.", GST_PAD_NAME(self->pad_)), (nullptr));
    gst_pad_push_event(self->pad_, gst_event_new_eos());
    gst_pad_pause_task(self->pad_);
  }
}

void PadTaskQueue::step() {
  GstDataQueueItem* base = nullptr;
  if (!gst_data_queue_pop(queue_, &base)) {
    GST_DEBUG_OBJECT(pad_, "queue flushing, pausing the task");
    gst_pad_pause_task(pad_);
    return;
  }
  Item* item = reinterpret_cast<Item*>(base);
  GstMiniObject* object = item->base.object;
  std::unique_ptr<PadTaskJob> job = std::move(item->job);
  item->base.object = nullptr;
  freeItem(item);

  if (object != nullptr && GST_IS_EVENT(object)) {
    GstEvent* event = GST_EVENT_CAST(object);
    const bool eos = GST_EVENT_TYPE(event) == GST_EVENT_EOS;
    if (hooks_.push_event)
      hooks_.push_event(event);
    else
      gst_pad_push_event(pad_, event);
    if (eos) {
      GST_DEBUG_OBJECT(pad_, "EOS pushed, pausing the task");
      gst_pad_pause_task(pad_);
    }
    return;
  }

  GstBuffer* buffer = object != nullptr ? GST_BUFFER_CAST(object) : nullptr;
  GstFlowReturn ret = hooks_.push_data(buffer, std::move(job));
  // An unlinked or finished pad is normal while the other pad flows: its
  // data is dropped (the element's flow combiner decides what upstream sees).
  if (ret == GST_FLOW_OK || ret == GST_FLOW_NOT_LINKED || ret == GST_FLOW_EOS) return;
  if (ret == GST_FLOW_FLUSHING) {
    GST_DEBUG_OBJECT(pad_, "flushing, pausing the task");
    gst_pad_pause_task(pad_);
    return;
  }
  GST_DEBUG_OBJECT(pad_, "push returned %s, pausing", gst_flow_get_name(ret));
  if (ret <= GST_FLOW_NOT_NEGOTIATED) GST_ELEMENT_FLOW_ERROR(element_, ret);
  gst_pad_push_event(pad_, gst_event_new_eos());
  gst_pad_pause_task(pad_);
}

}  // namespace miketalk
