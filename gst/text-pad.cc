// SPDX-License-Identifier: LGPL-2.1-or-later
#include "text-pad.h"

#include <cstring>
#include <utility>

#include "callback-guard.h"
#include "common/error.h"
#include "locks.h"
#include "tts/markup_text.h"

GST_DEBUG_CATEGORY_STATIC(text_pad_debug);

namespace {

// Initialised once, by the first pad glue made (a thread-safe static).
GstDebugCategory* textPadCategory() {
  static GstDebugCategory* category = [] {
    GST_DEBUG_CATEGORY_INIT(text_pad_debug, "miketalk-text-pad", 0,
                            "the text request pad of festivalsrc and speechalign");
    return text_pad_debug;
  }();
  return category;
}

}  // namespace

#define GST_CAT_DEFAULT textPadCategory()

namespace miketalk {

TimedTextPad::TimedTextPad(GstElement* element, TimedTextPadConfig config, TimedTextHandlers handlers)
    : element_(element),
      config_(std::move(config)),
      handlers_(std::move(handlers)),
      guard_name_(config_.element + "'s text pad") {
  textPadCategory();
  gst_segment_init(&segment_, GST_FORMAT_TIME);
}

void TimedTextPad::warn(const std::string& message) {
  GST_ELEMENT_WARNING(element_, STREAM, FORMAT, ("%s", message.c_str()),
                      ("text pad of %s", GST_ELEMENT_NAME(element_)));
}

GstPad* TimedTextPad::request(GstPadTemplate* templ, const gchar* name) {
  if (name != nullptr && std::strcmp(name, "text") != 0) {
    GST_WARNING_OBJECT(element_, "the timed-text pad is called \"text\", not \"%s\"", name);
    return nullptr;
  }
  GstPad* pad = gst_pad_new_from_template(templ, "text");
  gst_pad_set_element_private(pad, this);
  gst_pad_set_chain_function(pad, chainFunction);
  gst_pad_set_event_function(pad, eventFunction);
  gst_pad_set_query_function(pad, queryFunction);
  GST_PAD_SET_ACCEPT_TEMPLATE(pad);
  {
    ObjectLockGuard lock(element_);
    if (pad_ != nullptr) {
      lock.unlock();
      GST_WARNING_OBJECT(element_, "%s has one text pad, and it is already requested",
                         config_.element.c_str());
      gst_object_unref(pad);
      return nullptr;
    }
    pad_ = pad;
  }
  gst_segment_init(&segment_, GST_FORMAT_TIME);
  is_markup_ = false;
  // Added while PAUSED or PLAYING, the element activates it.
  gst_element_add_pad(element_, pad);
  return pad;
}

void TimedTextPad::release(GstPad* pad) {
  {
    ObjectLockGuard lock(element_);
    if (pad_ == pad) pad_ = nullptr;
  }
  gst_pad_set_active(pad, FALSE);
  gst_element_remove_pad(element_, pad);
}

GstFlowReturn TimedTextPad::chain(GstBuffer* buffer) {
  std::string text;
  GstMapInfo map;
  if (gst_buffer_map(buffer, &map, GST_MAP_READ)) {
    text.assign(reinterpret_cast<const char*>(map.data), map.size);
    gst_buffer_unmap(buffer, &map);
  }
  const GstClockTime pts = GST_BUFFER_PTS(buffer);
  gst_buffer_unref(buffer);
  if (handlers_.accepts && !handlers_.accepts()) return GST_FLOW_OK;
  if (!config_.invalid_utf8_warning.empty() &&
      !g_utf8_validate(text.data(), static_cast<gssize>(text.size()), nullptr)) {
    gchar* valid = g_utf8_make_valid(text.data(), static_cast<gssize>(text.size()));
    warn(config_.invalid_utf8_warning);
    text = valid;
    g_free(valid);
  }
  if (is_markup_) {
    try {
      text = markupText(text);
    } catch (const Error& e) {
      warn(e.what() + config_.markup_error_suffix);
      return GST_FLOW_OK;
    }
  }
  // gst_segment_to_running_time gives NONE for a PTS outside the segment.
  const GstClockTime rt = GST_CLOCK_TIME_IS_VALID(pts)
                              ? gst_segment_to_running_time(&segment_, GST_FORMAT_TIME, pts)
                              : GST_CLOCK_TIME_NONE;
  if (handlers_.text) handlers_.text(std::move(text), rt);
  return GST_FLOW_OK;
}

gboolean TimedTextPad::event(GstEvent* event) {
  gboolean ok = TRUE;
  switch (GST_EVENT_TYPE(event)) {
    case GST_EVENT_CAPS: {
      GstCaps* caps;
      gst_event_parse_caps(event, &caps);
      const gchar* format = gst_structure_get_string(gst_caps_get_structure(caps, 0), "format");
      is_markup_ = format != nullptr && std::strcmp(format, "pango-markup") == 0;
      break;
    }
    case GST_EVENT_SEGMENT: {
      const GstSegment* segment;
      gst_event_parse_segment(event, &segment);
      if (segment->format == GST_FORMAT_TIME) {
        gst_segment_copy_into(segment, &segment_);
      } else {
        warn(std::string("The text pad needs a TIME segment (it got ") +
             gst_format_get_name(segment->format) + "); its buffers' PTS cannot be read as running time.");
        ok = FALSE;
      }
      break;
    }
    case GST_EVENT_GAP: {
      GstClockTime ts, duration;
      gst_event_parse_gap(event, &ts, &duration);
      if (handlers_.gap && GST_CLOCK_TIME_IS_VALID(ts)) {
        const GstClockTime rt = gst_segment_to_running_time(
            &segment_, GST_FORMAT_TIME, ts + (GST_CLOCK_TIME_IS_VALID(duration) ? duration : 0));
        if (GST_CLOCK_TIME_IS_VALID(rt)) handlers_.gap(rt);
      }
      break;
    }
    case GST_EVENT_EOS:
      GST_DEBUG_OBJECT(element_, "EOS on the text pad: no more timed text");
      if (handlers_.eos) handlers_.eos();
      break;
    case GST_EVENT_FLUSH_STOP:
      gst_segment_init(&segment_, GST_FORMAT_TIME);
      if (handlers_.flush_stop) handlers_.flush_stop();
      break;
    default:
      // The text stream's other events (stream-start, tags) stay here: they
      // are not the element's other streams'.
      break;
  }
  gst_event_unref(event);
  return ok;
}

GstFlowReturn TimedTextPad::chainFunction(GstPad* pad, GstObject* parent, GstBuffer* buffer) {
  auto* self = static_cast<TimedTextPad*>(gst_pad_get_element_private(pad));
  return callGuarded(GST_ELEMENT(parent), self->guard_name_.c_str(), GST_FLOW_ERROR,
                     [&] { return self->chain(buffer); });
}

gboolean TimedTextPad::eventFunction(GstPad* pad, GstObject* parent, GstEvent* event) {
  auto* self = static_cast<TimedTextPad*>(gst_pad_get_element_private(pad));
  return callGuarded(GST_ELEMENT(parent), self->guard_name_.c_str(), FALSE,
                     [&] { return self->event(event); });
}

gboolean TimedTextPad::queryFunction(GstPad* pad, GstObject* parent, GstQuery* query) {
  // Caps from the template; nothing else is answered for the text stream.
  if (GST_QUERY_TYPE(query) == GST_QUERY_CAPS || GST_QUERY_TYPE(query) == GST_QUERY_ACCEPT_CAPS)
    return gst_pad_query_default(pad, parent, query);
  return FALSE;
}

}  // namespace miketalk
