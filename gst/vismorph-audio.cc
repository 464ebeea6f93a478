#include "vismorph-audio.h"

GST_DEBUG_CATEGORY_EXTERN(gst_vismorph_debug);
#define GST_CAT_DEFAULT gst_vismorph_debug

namespace miketalk {

namespace {

gboolean neverFull(GstDataQueue*, guint, guint, guint64, gpointer) { return FALSE; }

// A GDestroyNotify by its own type: calling a function through a pointer to
// another function type is undefined (UBSan's -fsanitize=function).
void freeItem(gpointer data) {
  auto* item = static_cast<GstDataQueueItem*>(data);
  if (item->object != nullptr) gst_mini_object_unref(item->object);
  g_free(item);
}

}  // namespace

VisMorphAudioOut::VisMorphAudioOut(GstPad* pad, std::function<GstFlowReturn(GstPad*, GstFlowReturn)> combine)
    : pad_(pad), combine_(std::move(combine)), queue_(gst_data_queue_new(neverFull, nullptr, nullptr, this)) {
  gst_data_queue_set_flushing(queue_, TRUE);
  g_mutex_init(&sticky_lock_);
}

VisMorphAudioOut::~VisMorphAudioOut() {
  gst_data_queue_set_flushing(queue_, TRUE);
  gst_data_queue_flush(queue_);
  g_object_unref(queue_);
  gst_clear_event(&stream_start_);
  gst_clear_event(&caps_);
  g_mutex_clear(&sticky_lock_);
}

gboolean VisMorphAudioOut::activate(gboolean active) {
  if (active) {
    gst_data_queue_set_flushing(queue_, FALSE);
    return gst_pad_start_task(pad_, loop, this, nullptr);
  }
  gst_data_queue_set_flushing(queue_, TRUE);
  gboolean ok = gst_pad_stop_task(pad_);
  gst_data_queue_flush(queue_);
  g_mutex_lock(&sticky_lock_);
  gst_clear_event(&stream_start_);
  gst_clear_event(&caps_);
  g_mutex_unlock(&sticky_lock_);
  return ok;
}

void VisMorphAudioOut::queueItem(GstMiniObject* object, guint size, GstClockTime duration) {
  GstDataQueueItem* item = g_new0(GstDataQueueItem, 1);
  item->object = object;
  item->size = size;
  item->duration = duration;
  item->visible = TRUE;
  item->destroy = freeItem;
  // Refused only while flushing: the data belongs to a stream being flushed away.
  if (!gst_data_queue_push(queue_, item)) item->destroy(item);
}

void VisMorphAudioOut::queueBuffer(GstBuffer* buffer) {
  queueItem(GST_MINI_OBJECT_CAST(buffer), static_cast<guint>(gst_buffer_get_size(buffer)),
            GST_BUFFER_DURATION(buffer));
}

void VisMorphAudioOut::queueEvent(GstEvent* event) {
  if (GST_EVENT_TYPE(event) == GST_EVENT_STREAM_START || GST_EVENT_TYPE(event) == GST_EVENT_CAPS) {
    g_mutex_lock(&sticky_lock_);
    gst_event_replace(GST_EVENT_TYPE(event) == GST_EVENT_CAPS ? &caps_ : &stream_start_, event);
    g_mutex_unlock(&sticky_lock_);
  }
  queueItem(GST_MINI_OBJECT_CAST(event), 0, 0);
}

void VisMorphAudioOut::flushStart(GstEvent* event) {
  gst_data_queue_set_flushing(queue_, TRUE);
  gst_pad_push_event(pad_, event);
  gst_pad_pause_task(pad_);
  gst_data_queue_flush(queue_);
}

void VisMorphAudioOut::flushStop(GstEvent* event) {
  gst_data_queue_flush(queue_);
  gst_pad_push_event(pad_, event);
  gst_data_queue_set_flushing(queue_, FALSE);
  g_mutex_lock(&sticky_lock_);
  GstEvent* wanted[] = {stream_start_ != nullptr ? gst_event_ref(stream_start_) : nullptr,
                        caps_ != nullptr ? gst_event_ref(caps_) : nullptr};
  g_mutex_unlock(&sticky_lock_);
  for (GstEvent* e : wanted) {
    if (e == nullptr) continue;
    GstEvent* on_pad = gst_pad_get_sticky_event(pad_, GST_EVENT_TYPE(e), 0);
    if (on_pad == e)
      gst_event_unref(e);
    else
      queueItem(GST_MINI_OBJECT_CAST(e), 0, 0);  // flushed before it reached the pad
    if (on_pad != nullptr) gst_event_unref(on_pad);
  }
  gst_pad_start_task(pad_, loop, this, nullptr);
}

guint VisMorphAudioOut::queuedBytes() {
  GstDataQueueSize level;
  gst_data_queue_get_level(queue_, &level);
  return level.bytes;
}

void VisMorphAudioOut::loop(gpointer user_data) {
  auto* self = static_cast<VisMorphAudioOut*>(user_data);
  GstDataQueueItem* item = nullptr;
  if (!gst_data_queue_pop(self->queue_, &item)) {
    GST_DEBUG_OBJECT(self->pad_, "queue flushing, pausing the audio task");
    gst_pad_pause_task(self->pad_);
    return;
  }
  GstMiniObject* object = item->object;
  item->object = nullptr;
  item->destroy(item);

  if (GST_IS_EVENT(object)) {
    GstEvent* event = GST_EVENT_CAST(object);
    bool eos = GST_EVENT_TYPE(event) == GST_EVENT_EOS;
    gst_pad_push_event(self->pad_, event);
    if (eos) {
      GST_DEBUG_OBJECT(self->pad_, "EOS pushed, pausing the audio task");
      gst_pad_pause_task(self->pad_);
    }
    return;
  }

  GstFlowReturn ret = gst_pad_push(self->pad_, GST_BUFFER_CAST(object));
  GstFlowReturn combined = self->combine_(self->pad_, ret);
  if (ret == GST_FLOW_OK || ret == GST_FLOW_NOT_LINKED || ret == GST_FLOW_EOS) {
    // An unlinked or finished `audio` pad is normal: its audio is dropped and
    // the video goes on (the combiner decides what the element returns).
    return;
  }
  if (ret == GST_FLOW_FLUSHING) {
    GST_DEBUG_OBJECT(self->pad_, "flushing, pausing the audio task");
    gst_pad_pause_task(self->pad_);
    return;
  }
  GST_DEBUG_OBJECT(self->pad_, "push returned %s (combined %s), pausing", gst_flow_get_name(ret),
                   gst_flow_get_name(combined));
  GstElement* element = GST_ELEMENT(gst_pad_get_parent_element(self->pad_));
  if (element != nullptr) {
    GST_ELEMENT_FLOW_ERROR(element, ret);
    gst_object_unref(element);
  }
  gst_pad_push_event(self->pad_, gst_event_new_eos());
  gst_pad_pause_task(self->pad_);
}

}  // namespace miketalk
