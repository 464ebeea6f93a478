// SPDX-License-Identifier: LGPL-2.1-or-later
// TimedTextPad: the `text` request sink pad that festivalsrc and speechalign
// share (timed text: subtitles, a translation; text/x-raw, utf8 or
// pango-markup). It is GStreamer glue only: it maps and copies each buffer,
// repairs invalid UTF-8 where the element asks it to, strips markup (lib/tts's
// markupText), reads the PTS as running time through the pad's TIME segment,
// answers caps from the template, and hands the element what is left. What a
// text means (speak it, align audio to it) is the element's, through the
// handlers. The one-pad rule, the pad's name and the warnings are the same for
// both elements.
#pragma once

#include <gst/gst.h>

#include <functional>
#include <string>

namespace miketalk {

// The element's side. Every handler runs in the text pad's streaming thread
// (its chain or a serialized event), under callGuarded; each may be empty.
struct TimedTextHandlers {
  // Called first for each buffer: false drops the buffer (the handler says
  // why). Empty: every buffer is taken.
  std::function<bool()> accepts;
  // A text (valid UTF-8 when repair_utf8, markup stripped) and the running
  // time it is for: GST_CLOCK_TIME_NONE when the buffer has no PTS or its PTS
  // lies outside the segment (then it is for now).
  std::function<void(std::string text, GstClockTime running_time)> text;
  // A GAP event: no text comes before this running time (its end).
  std::function<void(GstClockTime running_time)> gap;
  // EOS on the text pad: no more text (the element's other pads go on).
  std::function<void()> eos;
  // FLUSH_STOP on the text pad (the pad's segment is reset already).
  std::function<void()> flush_stop;
};

struct TimedTextPadConfig {
  // The element's kind ("festivalsrc"): in warnings and callGuarded's names.
  std::string element;
  // Not empty: invalid UTF-8 in a buffer is replaced (U+FFFD) and this
  // warning is posted. Empty: the bytes go on as they came (festivalsrc's
  // engine repairs and warns itself, as for the text property).
  std::string invalid_utf8_warning;
  // Appended to the markup error of a text that is not valid Pango markup
  // (which is dropped): what that means for this element.
  std::string markup_error_suffix;
};

class TimedTextPad {
 public:
  TimedTextPad(GstElement* element, TimedTextPadConfig config, TimedTextHandlers handlers);
  TimedTextPad(const TimedTextPad&) = delete;
  TimedTextPad& operator=(const TimedTextPad&) = delete;

  // GstElementClass::request_new_pad: the new pad, added to the element, or
  // null (with a warning) for a name other than "text" or a second request.
  GstPad* request(GstPadTemplate* templ, const gchar* name);
  // GstElementClass::release_pad: deactivates and removes `pad`.
  void release(GstPad* pad);

  // The requested pad or null. Call with the element's object lock held.
  GstPad* pad() const { return pad_; }

 private:
  static GstFlowReturn chainFunction(GstPad* pad, GstObject* parent, GstBuffer* buffer);
  static gboolean eventFunction(GstPad* pad, GstObject* parent, GstEvent* event);
  static gboolean queryFunction(GstPad* pad, GstObject* parent, GstQuery* query);
  GstFlowReturn chain(GstBuffer* buffer);
  gboolean event(GstEvent* event);
  void warn(const std::string& message);

  GstElement* element_;  // the owner, which outlives this
  const TimedTextPadConfig config_;
  const TimedTextHandlers handlers_;
  const std::string guard_name_;  // "festivalsrc's text pad", for callGuarded
  GstPad* pad_ = nullptr;         // the element's object lock
  // The text pad's stream lock (its chain and serialized events); reset at
  // request, before the pad is added.
  GstSegment segment_;
  bool is_markup_ = false;
};

}  // namespace miketalk
