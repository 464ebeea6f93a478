#include "vismorph-video.h"

#include <string>

GST_DEBUG_CATEGORY_EXTERN(gst_vismorph_debug);
#define GST_CAT_DEFAULT gst_vismorph_debug

namespace miketalk {

namespace {

// The formats of the src pad template, for messages.
std::string formatList(GstCaps* caps) {
  std::string out;
  if (caps == nullptr || gst_caps_get_size(caps) == 0) return out;
  const GValue* formats = gst_structure_get_value(gst_caps_get_structure(caps, 0), "format");
  if (formats == nullptr) return out;
  if (GST_VALUE_HOLDS_LIST(formats)) {
    for (guint i = 0; i < gst_value_list_get_size(formats); ++i) {
      if (!out.empty()) out += ", ";
      out += g_value_get_string(gst_value_list_get_value(formats, i));
    }
  } else if (G_VALUE_HOLDS_STRING(formats)) {
    out = g_value_get_string(formats);
  }
  return out;
}

}  // namespace

VisMorphVideoOut::VisMorphVideoOut(GstElement* element, GstPad* pad) : element_(element), pad_(pad) {
  gst_video_info_init(&out_info_);
  gst_video_info_init(&bgr_info_);
  gst_segment_init(&segment_, GST_FORMAT_TIME);
}

VisMorphVideoOut::~VisMorphVideoOut() { reset(); }

GstCaps* VisMorphVideoOut::offeredCaps(GstPadTemplate* templ, cv::Size size) {
  GstCaps* caps = gst_caps_copy(gst_pad_template_get_caps(templ));
  if (size.width > 0 && size.height > 0) {
    gst_caps_set_simple(caps, "width", G_TYPE_INT, size.width, "height", G_TYPE_INT, size.height,
                        "pixel-aspect-ratio", GST_TYPE_FRACTION, 1, 1, nullptr);
  }
  return caps;
}

void VisMorphVideoOut::reset() {
  negotiated_ = false;
  if (converter_ != nullptr) gst_video_converter_free(converter_);
  converter_ = nullptr;
  gst_clear_buffer(&last_);
  if (pool_ != nullptr) {
    gst_buffer_pool_set_active(pool_, FALSE);
    gst_object_unref(pool_);
    pool_ = nullptr;
  }
  segment_pending_ = false;
  frames_pushed_ = 0;
}

void VisMorphVideoOut::flush() {
  gst_clear_buffer(&last_);
  segment_pending_ = false;
  frames_pushed_ = 0;
}

bool VisMorphVideoOut::negotiate(cv::Size size, bool may_change) {
  bool reconfigure = gst_pad_check_reconfigure(pad_);
  if (negotiated_ && !reconfigure) return true;
  if (negotiated_ && !may_change) {
    gst_pad_mark_reconfigure(pad_);  // later, at the next utterance
    return true;
  }

  GstPadTemplate* templ = gst_element_class_get_pad_template(GST_ELEMENT_GET_CLASS(element_), "src");
  GstCaps* ours = offeredCaps(templ, size);
  GstCaps* caps = gst_pad_peer_query_caps(pad_, ours);
  if (gst_caps_is_empty(caps)) {
    GstCaps* theirs = gst_pad_peer_query_caps(pad_, nullptr);
    gchar* theirs_str = gst_caps_to_string(theirs);
    gchar* ours_str = gst_caps_to_string(ours);
    std::string formats = formatList(ours);
    GST_ELEMENT_ERROR(element_, CORE, NEGOTIATION,
                      ("vismorph offers video/x-raw at the face model's size %dx%d in the formats %s, "
                       "at any frame rate from 1/1 to 1000/1, and downstream accepts none of that. "
                       "Put videoconvert (and videoscale or videorate as needed) after vismorph.",
                       size.width, size.height, formats.c_str()),
                      ("downstream accepts %s; vismorph offers %s", theirs_str, ours_str));
    g_free(theirs_str);
    g_free(ours_str);
    gst_caps_unref(theirs);
    gst_caps_unref(ours);
    gst_caps_unref(caps);
    gst_pad_mark_reconfigure(pad_);
    return false;
  }
  gst_caps_unref(ours);
  caps = gst_caps_truncate(caps);
  caps = gst_caps_make_writable(caps);
  GstStructure* s = gst_caps_get_structure(caps, 0);
  gst_structure_fixate_field_nearest_fraction(s, "framerate", 30, 1);
  caps = gst_caps_fixate(caps);

  GstVideoInfo info;
  if (!gst_video_info_from_caps(&info, caps) || GST_VIDEO_INFO_FPS_N(&info) <= 0) {
    gchar* str = gst_caps_to_string(caps);
    GST_ELEMENT_ERROR(element_, CORE, NEGOTIATION,
                      ("vismorph could not agree on video caps with downstream; it needs a fixed, "
                       "non-zero frame rate."),
                      ("fixated caps %s", str));
    g_free(str);
    gst_caps_unref(caps);
    return false;
  }

  GstCaps* current = gst_pad_get_current_caps(pad_);
  bool same = negotiated_ && current != nullptr && gst_caps_is_equal(current, caps);
  if (current != nullptr) gst_caps_unref(current);
  if (same) {
    gst_caps_unref(caps);
    return true;
  }

  GST_DEBUG_OBJECT(element_, "negotiated %" GST_PTR_FORMAT, caps);
  if (!gst_pad_set_caps(pad_, caps)) {
    gchar* str = gst_caps_to_string(caps);
    GST_ELEMENT_ERROR(element_, CORE, NEGOTIATION,
                      ("downstream of vismorph refused the video caps it had offered."), ("caps %s", str));
    g_free(str);
    gst_caps_unref(caps);
    return false;
  }
  out_info_ = info;
  fps_n_ = GST_VIDEO_INFO_FPS_N(&info);
  fps_d_ = GST_VIDEO_INFO_FPS_D(&info);
  if (converter_ != nullptr) gst_video_converter_free(converter_);
  converter_ = nullptr;
  gst_video_info_init(&bgr_info_);
  gst_clear_buffer(&last_);
  bool ok = setupPool(caps);
  gst_caps_unref(caps);
  negotiated_ = ok;
  return ok;
}

bool VisMorphVideoOut::setupPool(GstCaps* caps) {
  if (pool_ != nullptr) {
    gst_buffer_pool_set_active(pool_, FALSE);
    gst_object_unref(pool_);
  }
  // Downstream's allocation answer only tells how many buffers it keeps; our
  // own pool of plain system memory suits every encoder and converter.
  guint min_buffers = 2;
  GstQuery* query = gst_query_new_allocation(caps, TRUE);
  if (gst_pad_peer_query(pad_, query) && gst_query_get_n_allocation_pools(query) > 0) {
    guint size = 0, min = 0, max = 0;
    gst_query_parse_nth_allocation_pool(query, 0, nullptr, &size, &min, &max);
    if (min > min_buffers) min_buffers = min;
  }
  gst_query_unref(query);

  pool_ = gst_video_buffer_pool_new();
  GstStructure* config = gst_buffer_pool_get_config(pool_);
  gst_buffer_pool_config_set_params(config, caps, static_cast<guint>(GST_VIDEO_INFO_SIZE(&out_info_)),
                                    min_buffers, 0);
  if (!gst_buffer_pool_set_config(pool_, config) || !gst_buffer_pool_set_active(pool_, TRUE)) {
    GST_ELEMENT_ERROR(element_, RESOURCE, SETTINGS, ("vismorph could not set up its video buffer pool."),
                      ("%" GST_PTR_FORMAT, caps));
    gst_object_unref(pool_);
    pool_ = nullptr;
    return false;
  }
  return true;
}

bool VisMorphVideoOut::setupConverter(size_t bgr_stride) {
  if (GST_VIDEO_INFO_FORMAT(&bgr_info_) == GST_VIDEO_FORMAT_BGR &&
      static_cast<size_t>(GST_VIDEO_INFO_PLANE_STRIDE(&bgr_info_, 0)) == bgr_stride)
    return true;
  gst_video_info_set_format(&bgr_info_, GST_VIDEO_FORMAT_BGR, GST_VIDEO_INFO_WIDTH(&out_info_),
                            GST_VIDEO_INFO_HEIGHT(&out_info_));
  bgr_info_.stride[0] = static_cast<gint>(bgr_stride);
  bgr_info_.size = bgr_stride * GST_VIDEO_INFO_HEIGHT(&out_info_);
  GST_VIDEO_INFO_FPS_N(&bgr_info_) = fps_n_;
  GST_VIDEO_INFO_FPS_D(&bgr_info_) = fps_d_;
  if (converter_ != nullptr) gst_video_converter_free(converter_);
  converter_ = nullptr;
  if (GST_VIDEO_INFO_FORMAT(&out_info_) == GST_VIDEO_FORMAT_BGR) return true;
  GstStructure* config = gst_structure_new(
      "GstVideoConverter", GST_VIDEO_CONVERTER_OPT_DITHER_METHOD, GST_TYPE_VIDEO_DITHER_METHOD,
      GST_VIDEO_DITHER_NONE, GST_VIDEO_CONVERTER_OPT_THREADS, G_TYPE_UINT, g_get_num_processors(), nullptr);
  converter_ = gst_video_converter_new(&bgr_info_, &out_info_, config);
  if (converter_ == nullptr) {
    GST_ELEMENT_ERROR(element_, CORE, NEGOTIATION, ("vismorph cannot convert BGR to %s.",
                                                    gst_video_format_to_string(GST_VIDEO_INFO_FORMAT(&out_info_))),
                      (nullptr));
    return false;
  }
  return true;
}

void VisMorphVideoOut::setSegment(const GstSegment& segment) {
  segment_ = segment;
  segment_pending_ = true;
}

void VisMorphVideoOut::pushEvent(GstEvent* event) {
  if (!negotiated_ && GST_EVENT_TYPE(event) != GST_EVENT_EOS) {
    GST_DEBUG_OBJECT(pad_, "dropping %" GST_PTR_FORMAT " before caps", event);
    gst_event_unref(event);
    return;
  }
  if (segment_pending_ && negotiated_) {
    segment_pending_ = false;
    gst_pad_push_event(pad_, gst_event_new_segment(&segment_));
  }
  gst_pad_push_event(pad_, event);
}

GstFlowReturn VisMorphVideoOut::pushFrame(const cv::Mat& bgr, bool repeat, GstClockTime pts,
                                          GstClockTime duration) {
  if (!negotiated_) return GST_FLOW_NOT_NEGOTIATED;
  if (segment_pending_) {
    segment_pending_ = false;
    gst_pad_push_event(pad_, gst_event_new_segment(&segment_));
  }

  GstBuffer* buffer = nullptr;
  if (repeat && last_ != nullptr) {
    buffer = gst_buffer_copy(last_);  // new metadata, same (read-only) memory
    GST_BUFFER_FLAG_UNSET(buffer, GST_BUFFER_FLAG_DISCONT);
  } else {
    if (bgr.type() != CV_8UC3 || bgr.cols != GST_VIDEO_INFO_WIDTH(&out_info_) ||
        bgr.rows != GST_VIDEO_INFO_HEIGHT(&out_info_)) {
      GST_ELEMENT_ERROR(element_, CORE, FAILED, ("vismorph rendered a frame of the wrong size."),
                        ("%dx%d type %d, negotiated %dx%d", bgr.cols, bgr.rows, bgr.type(),
                         GST_VIDEO_INFO_WIDTH(&out_info_), GST_VIDEO_INFO_HEIGHT(&out_info_)));
      return GST_FLOW_ERROR;
    }
    if (!setupConverter(bgr.step[0])) return GST_FLOW_NOT_NEGOTIATED;
    GstFlowReturn ret = gst_buffer_pool_acquire_buffer(pool_, &buffer, nullptr);
    if (ret != GST_FLOW_OK) return ret;

    gsize bgr_size = bgr.step[0] * bgr.rows;
    GstBuffer* wrapped = gst_buffer_new_wrapped_full(GST_MEMORY_FLAG_READONLY, bgr.data, bgr_size, 0, bgr_size,
                                                     nullptr, nullptr);
    GstVideoFrame in, out;
    bool mapped_in = gst_video_frame_map(&in, &bgr_info_, wrapped, GST_MAP_READ);
    bool mapped_out = gst_video_frame_map(&out, &out_info_, buffer, GST_MAP_WRITE);
    if (mapped_in && mapped_out) {
      if (converter_ != nullptr)
        gst_video_converter_frame(converter_, &in, &out);
      else
        gst_video_frame_copy(&out, &in);
    }
    if (mapped_in) gst_video_frame_unmap(&in);
    if (mapped_out) gst_video_frame_unmap(&out);
    gst_buffer_unref(wrapped);
    if (!mapped_in || !mapped_out) {
      gst_buffer_unref(buffer);
      GST_ELEMENT_ERROR(element_, RESOURCE, FAILED, ("vismorph could not map a video frame."), (nullptr));
      return GST_FLOW_ERROR;
    }
    gst_buffer_replace(&last_, buffer);
  }

  GST_BUFFER_PTS(buffer) = pts;
  GST_BUFFER_DTS(buffer) = GST_CLOCK_TIME_NONE;
  GST_BUFFER_DURATION(buffer) = duration;
  GST_BUFFER_OFFSET(buffer) = frames_pushed_;
  GST_BUFFER_OFFSET_END(buffer) = frames_pushed_ + 1;
  if (frames_pushed_ == 0) GST_BUFFER_FLAG_SET(buffer, GST_BUFFER_FLAG_DISCONT);
  ++frames_pushed_;
  return gst_pad_push(pad_, buffer);
}

}  // namespace miketalk
