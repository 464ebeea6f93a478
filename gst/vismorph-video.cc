// SPDX-License-Identifier: LGPL-2.1-or-later
#include "vismorph-video.h"

#include "locks.h"

#include <algorithm>
#include <cstring>
#include <string>
#include <utility>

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

bool sameBlend(const std::vector<morph::VisemeWeight>& a, const std::vector<morph::VisemeWeight>& b) {
  return std::equal(a.begin(), a.end(), b.begin(), b.end(), [](const auto& x, const auto& y) {
    return x.viseme == y.viseme && x.weight == y.weight;
  });
}

// A queued frame list.
struct FrameList : PadTaskJob {
  explicit FrameList(std::vector<FrameJob> f) : frames(std::move(f)) {}
  std::vector<FrameJob> frames;
};

}  // namespace

VisMorphVideoOut::VisMorphVideoOut(GstElement* element, GstPad* pad, RenderFn render, CombineFn combine)
    : element_(element),
      pad_(pad),
      render_(std::move(render)),
      combine_(std::move(combine)),
      queue_(element, pad, kMaxQueuedJobs,
             PadTaskQueue::Hooks{[this](GstBuffer* buffer, std::unique_ptr<PadTaskJob> job) {
                                   if (buffer != nullptr)
                                     gst_buffer_unref(buffer);  // never queued on this pad
                                   return pushFrames(std::move(job));
                                 },
                                 [this](GstEvent* event) { pushEvent(event); }, [this]() { flushed(); }}) {
  g_mutex_init(&qos_lock_);
  gst_segment_init(&segment_, GST_FORMAT_TIME);
  gst_video_info_init(&out_info_);
  gst_video_info_init(&bgr_info_);
}

VisMorphVideoOut::~VisMorphVideoOut() {
  reset();
  g_mutex_clear(&qos_lock_);
}

GstCaps* VisMorphVideoOut::offeredCaps(GstPadTemplate* templ, cv::Size size) {
  GstCaps* caps = gst_caps_copy(gst_pad_template_get_caps(templ));
  if (size.width > 0 && size.height > 0) {
    gst_caps_set_simple(caps, "width", G_TYPE_INT, size.width, "height", G_TYPE_INT, size.height,
                        "pixel-aspect-ratio", GST_TYPE_FRACTION, 1, 1, nullptr);
  }
  return caps;
}

void VisMorphVideoOut::freeConverters() {
  if (converter_ != nullptr) gst_video_converter_free(converter_);
  if (tail_converter_ != nullptr) gst_video_converter_free(tail_converter_);
  converter_ = nullptr;
  tail_converter_ = nullptr;
}

// What belongs to one negotiated output format: converters, the last
// buffer (reused for repeated frames) and our buffer pool.
void VisMorphVideoOut::dropOutputState() {
  freeConverters();
  gst_video_info_init(&bgr_info_);
  gst_clear_buffer(&last_);
  last_shown_.valid = false;
  if (pool_ != nullptr) {
    gst_buffer_pool_set_active(pool_, FALSE);
    gst_object_unref(pool_);
    pool_ = nullptr;
  }
}

void VisMorphVideoOut::reset() {
  negotiated_ = false;
  gst_clear_caps(&negotiated_caps_);
  have_caps_ = false;
  dropOutputState();
  stages_.reset();  // the task is stopped: no render runs
  pending_.clear();
  spare_frames_.clear();
  prev_frame_.release();
  frames_pushed_ = 0;
  g_atomic_int_set(&last_flow_, GST_FLOW_OK);
  resetQos();
}

void VisMorphVideoOut::resetQos() {
  {
    MutexGuard lock(&qos_lock_);
    earliest_ = GST_CLOCK_TIME_NONE;
    proportion_ = 1.0;
  }
  gst_segment_init(&segment_, GST_FORMAT_TIME);
  processed_ = 0;
  dropped_ = 0;
  discont_next_ = false;
}

// GstBaseTransform's rule: a frame starting at or before the running time
// downstream last reported plus its jitter would be late.
void VisMorphVideoOut::handleQos(GstEvent* event) {
  GstQOSType type;
  gdouble proportion = 1.0;
  GstClockTimeDiff diff = 0;
  GstClockTime timestamp = GST_CLOCK_TIME_NONE;
  gst_event_parse_qos(event, &type, &proportion, &diff, &timestamp);
  if (!GST_CLOCK_TIME_IS_VALID(timestamp)) return;
  {
    MutexGuard lock(&qos_lock_);
    proportion_ = proportion;
    earliest_ = diff >= 0 || timestamp > static_cast<GstClockTime>(-diff) ? timestamp + diff : 0;
  }
  GST_LOG_OBJECT(pad_, "QoS: earliest %" GST_TIME_FORMAT, GST_TIME_ARGS(timestamp + diff));
}

bool VisMorphVideoOut::tooLate(const FrameJob& job) {
  ++processed_;
  if (g_atomic_int_get(&qos_enabled_) == 0) return false;
  GstClockTime running = gst_segment_to_running_time(&segment_, GST_FORMAT_TIME, job.pts);
  GstClockTime earliest;
  double proportion;
  {
    MutexGuard lock(&qos_lock_);
    earliest = earliest_;
    proportion = proportion_;
  }
  if (!GST_CLOCK_TIME_IS_VALID(running) || !GST_CLOCK_TIME_IS_VALID(earliest) || running > earliest)
    return false;
  ++dropped_;
  discont_next_ = true;
  GST_DEBUG_OBJECT(pad_,
                   "QoS: dropping the frame at %" GST_TIME_FORMAT " (running time %" GST_TIME_FORMAT
                   ", earliest %" GST_TIME_FORMAT ")",
                   GST_TIME_ARGS(job.pts), GST_TIME_ARGS(running), GST_TIME_ARGS(earliest));
  GstMessage* m = gst_message_new_qos(GST_OBJECT(element_), FALSE, running,
                                      gst_segment_to_stream_time(&segment_, GST_FORMAT_TIME, job.pts),
                                      job.pts, job.duration);
  gst_message_set_qos_values(m, static_cast<gint64>(earliest - running), proportion, 1000000);
  gst_message_set_qos_stats(m, GST_FORMAT_BUFFERS, processed_, dropped_);
  gst_element_post_message(element_, m);
  return true;
}

gboolean VisMorphVideoOut::activate(gboolean active) {
  if (active) g_atomic_int_set(&last_flow_, GST_FLOW_OK);
  return queue_.activate(active);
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
  if (negotiated_ && negotiated_caps_ != nullptr && gst_caps_is_equal(negotiated_caps_, caps)) {
    gst_caps_unref(caps);
    return true;
  }
  GST_DEBUG_OBJECT(element_, "negotiated %" GST_PTR_FORMAT, caps);
  fps_n_ = GST_VIDEO_INFO_FPS_N(&info);
  fps_d_ = GST_VIDEO_INFO_FPS_D(&info);
  negotiated_ = true;
  gst_caps_replace(&negotiated_caps_, caps);
  GstEvent* event = gst_event_new_caps(caps);
  gst_caps_unref(caps);
  queue_.queueEvent(event);
  return true;
}

void VisMorphVideoOut::queueEvent(GstEvent* event) { queue_.queueEvent(event); }

void VisMorphVideoOut::queueFrames(std::vector<FrameJob> frames) {
  if (frames.empty()) return;
  const guint size = static_cast<guint>(frames.size());
  queue_.queueJob(std::make_unique<FrameList>(std::move(frames)), size);
}

GstFlowReturn VisMorphVideoOut::lastFlow() const {
  return static_cast<GstFlowReturn>(g_atomic_int_get(const_cast<gint*>(&last_flow_)));
}

void VisMorphVideoOut::flushStart(GstEvent* event) { queue_.flushStart(event); }

void VisMorphVideoOut::flushStop(GstEvent* event) { queue_.flushStop(event); }

// The task is paused: the next frame starts a new stream of buffers.
void VisMorphVideoOut::flushed() {
  gst_clear_buffer(&last_);
  last_shown_.valid = false;
  frames_pushed_ = 0;
  resetQos();
  g_atomic_int_set(&last_flow_, GST_FLOW_OK);
}

bool VisMorphVideoOut::applyCaps(GstCaps* caps) {
  GstVideoInfo info;
  if (!gst_video_info_from_caps(&info, caps)) return false;
  out_info_ = info;
  dropOutputState();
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
  have_caps_ = true;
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
  GST_VIDEO_INFO_FPS_N(&bgr_info_) = GST_VIDEO_INFO_FPS_N(&out_info_);
  GST_VIDEO_INFO_FPS_D(&bgr_info_) = GST_VIDEO_INFO_FPS_D(&out_info_);
  freeConverters();
  if (GST_VIDEO_INFO_FORMAT(&out_info_) == GST_VIDEO_FORMAT_BGR) return true;
  const int height = GST_VIDEO_INFO_HEIGHT(&out_info_);
  converter_ = newBandConverter(std::min(kBandRows, height));
  bool tail_ok = true;
  if (height > kBandRows && height % kBandRows != 0) {
    tail_converter_ = newBandConverter(height % kBandRows);
    tail_ok = tail_converter_ != nullptr;
  }
  if (converter_ == nullptr || !tail_ok) {
    freeConverters();
    GST_ELEMENT_ERROR(
        element_, CORE, NEGOTIATION,
        ("vismorph cannot convert BGR to %s.", gst_video_format_to_string(GST_VIDEO_INFO_FORMAT(&out_info_))),
        (nullptr));
    return false;
  }
  return true;
}

// A converter for `rows` rows of the frame, at its width and row strides.
GstVideoConverter* VisMorphVideoOut::newBandConverter(int rows) {
  GstVideoInfo in = bgr_info_, out = out_info_;
  GST_VIDEO_INFO_HEIGHT(&in) = rows;
  GST_VIDEO_INFO_HEIGHT(&out) = rows;
  // One thread: a band is small, and the morph has the cores already.
  GstStructure* config = gst_structure_new("GstVideoConverter", GST_VIDEO_CONVERTER_OPT_DITHER_METHOD,
                                           GST_TYPE_VIDEO_DITHER_METHOD, GST_VIDEO_DITHER_NONE,
                                           GST_VIDEO_CONVERTER_OPT_THREADS, G_TYPE_UINT, 1u, nullptr);
  return gst_video_converter_new(&in, &out, config);
}

namespace {

// `frame` seen from row y0 on, `rows` rows high: the same memory and strides.
GstVideoFrame bandOf(const GstVideoFrame* frame, int y0, int rows) {
  GstVideoFrame band = *frame;
  GST_VIDEO_INFO_HEIGHT(&band.info) = rows;
  const GstVideoFormatInfo* finfo = frame->info.finfo;
  for (guint c = 0; c < GST_VIDEO_FORMAT_INFO_N_COMPONENTS(finfo); ++c) {
    guint p = GST_VIDEO_FORMAT_INFO_PLANE(finfo, c);
    band.data[p] = static_cast<guint8*>(frame->data[p]) +
                   static_cast<gsize>(GST_VIDEO_FORMAT_INFO_SCALE_HEIGHT(finfo, c, y0)) *
                       GST_VIDEO_FRAME_PLANE_STRIDE(frame, p);
  }
  return band;
}

// Copies rows [y0, y0 + rows) of every plane from `from` to `to` (same format and size).
void copyBand(const GstVideoFrame* from, GstVideoFrame* to, int y0, int rows) {
  const GstVideoFormatInfo* finfo = from->info.finfo;
  for (guint p = 0; p < GST_VIDEO_FRAME_N_PLANES(from); ++p) {
    guint c = 0;
    while (GST_VIDEO_FORMAT_INFO_PLANE(finfo, c) != p) ++c;
    const int r0 = GST_VIDEO_FORMAT_INFO_SCALE_HEIGHT(finfo, c, y0);
    const int r1 = GST_VIDEO_FORMAT_INFO_SCALE_HEIGHT(finfo, c, y0 + rows);
    const gint from_stride = GST_VIDEO_FRAME_PLANE_STRIDE(from, p),
               to_stride = GST_VIDEO_FRAME_PLANE_STRIDE(to, p);
    const gsize bytes = static_cast<gsize>(std::min(from_stride, to_stride));
    for (int r = r0; r < r1; ++r)
      std::memcpy(static_cast<guint8*>(to->data[p]) + static_cast<gsize>(r) * to_stride,
                  static_cast<const guint8*>(from->data[p]) + static_cast<gsize>(r) * from_stride, bytes);
  }
}

}  // namespace

// Converts the bands whose BGR rows differ from prev_frame_'s, and copies the
// others from prev_out (the previous output); all bands when prev_out is null.
void VisMorphVideoOut::convertChangedBands(const cv::Mat& frame, GstVideoFrame* in, GstVideoFrame* out,
                                           GstVideoFrame* prev_out) {
  const int height = GST_VIDEO_INFO_HEIGHT(&out_info_);
  findChangedBands(frame, prev_out != nullptr ? prev_frame_ : cv::Mat(), kBandRows, bands_);
  for (const RowBand& b : bands_) {
    if (!b.changed) {
      copyBand(prev_out, out, b.y0, b.rows);
      continue;
    }
    GstVideoConverter* converter = b.rows == kBandRows || height < kBandRows ? converter_ : tail_converter_;
    GstVideoFrame band_in = bandOf(in, b.y0, b.rows), band_out = bandOf(out, b.y0, b.rows);
    gst_video_converter_frame(converter, &band_in, &band_out);
  }
}

namespace {
bool sameFace(const face::FaceState& a, const face::FaceState& b) {
  return a.blink == b.blink && a.brow == b.brow && a.gaze == b.gaze && a.head_angle_deg == b.head_angle_deg &&
         a.head_dx_px == b.head_dx_px && a.head_dy_px == b.head_dy_px;
}

ShownFrame shownBy(const FrameJob& job, double alpha) {
  return ShownFrame{true, job.from, job.to, alpha, job.blend, job.face, !job.exposure.empty()};
}

// Whether `job` (at `alpha`) would show what `shown` shows; a frame with
// sub-frame exposure, or after one, is always rendered.
bool showsTheSame(const ShownFrame& shown, const FrameJob& job, double alpha) {
  return shown.valid && job.exposure.empty() && !shown.blurred && job.from == shown.from &&
         job.to == shown.to && alpha == shown.alpha && sameBlend(job.blend, shown.blend) &&
         sameFace(job.face, shown.face);
}
}  // namespace

// Decides what `job` needs, in order behind the frames planned before it:
// nothing to render (no caps, nobody linked), a repeat of the frame before, or
// a render (its target taken from the spare frames).
VisMorphVideoOut::Pending VisMorphVideoOut::plan(const FrameJob& job) {
  Pending p;
  p.job = &job;
  if (!have_caps_) {
    p.kind = Pending::Kind::kNotNegotiated;
    return p;
  }
  if (!gst_pad_is_linked(pad_)) {  // nobody watches: render nothing
    p.kind = Pending::Kind::kNotLinked;
    return p;
  }
  p.alpha = job.from == job.to ? 0.0 : job.alpha;  // a hold: every alpha shows the same image
  if (showsTheSame(plan_shown_, job, p.alpha)) {
    p.kind = Pending::Kind::kRepeat;
    return p;
  }
  p.kind = Pending::Kind::kRender;
  plan_shown_ = shownBy(job, p.alpha);
  if (!spare_frames_.empty()) {
    p.image = spare_frames_.back();
    spare_frames_.pop_back();
  }
  return p;
}

GstFlowReturn VisMorphVideoOut::finish(Pending& p) {
  const FrameJob& job = *p.job;
  if (p.kind == Pending::Kind::kNotNegotiated) return GST_FLOW_NOT_NEGOTIATED;
  if (p.kind == Pending::Kind::kNotLinked) return GST_FLOW_NOT_LINKED;
  GstBuffer* buffer = nullptr;
  if (p.kind == Pending::Kind::kRepeat && last_ != nullptr) {
    buffer = gst_buffer_copy(last_);  // new metadata, same (read-only) memory: no render, no conversion
    GST_BUFFER_FLAG_UNSET(buffer, GST_BUFFER_FLAG_DISCONT);
  } else if (p.kind == Pending::Kind::kRepeat) {
    GST_ELEMENT_ERROR(element_, CORE, FAILED, ("vismorph lost the frame it was to repeat."), (nullptr));
    return GST_FLOW_ERROR;
  } else {
    last_shown_.valid = false;
    stages_->waitOldest();  // this frame's render: the oldest outstanding
    if (!p.ok) return GST_FLOW_ERROR;
    const cv::Mat& frame = p.image;
    if (frame.type() != CV_8UC3 || frame.cols != GST_VIDEO_INFO_WIDTH(&out_info_) ||
        frame.rows != GST_VIDEO_INFO_HEIGHT(&out_info_)) {
      GST_ELEMENT_ERROR(element_, CORE, FAILED, ("vismorph rendered a frame of the wrong size."),
                        ("%dx%d type %d, negotiated %dx%d", frame.cols, frame.rows, frame.type(),
                         GST_VIDEO_INFO_WIDTH(&out_info_), GST_VIDEO_INFO_HEIGHT(&out_info_)));
      return GST_FLOW_ERROR;
    }
    if (!setupConverter(frame.step[0])) return GST_FLOW_NOT_NEGOTIATED;
    GstFlowReturn ret = gst_buffer_pool_acquire_buffer(pool_, &buffer, nullptr);
    if (ret != GST_FLOW_OK) return ret;
    gsize bgr_size = frame.step[0] * frame.rows;
    GstBuffer* wrapped = gst_buffer_new_wrapped_full(GST_MEMORY_FLAG_READONLY, frame.data, bgr_size, 0,
                                                     bgr_size, nullptr, nullptr);
    GstVideoFrame in, out;
    bool mapped_in = gst_video_frame_map(&in, &bgr_info_, wrapped, GST_MAP_READ);
    bool mapped_out = gst_video_frame_map(&out, &out_info_, buffer, GST_MAP_WRITE);
    if (mapped_in && mapped_out) {
      if (converter_ != nullptr) {
        // The previous output and its BGR, when they are of this stream and these caps.
        GstVideoFrame prev;
        bool have_prev = last_ != nullptr && prev_frame_.size() == frame.size() &&
                         prev_frame_.type() == frame.type() &&
                         gst_video_frame_map(&prev, &out_info_, last_, GST_MAP_READ);
        convertChangedBands(frame, &in, &out, have_prev ? &prev : nullptr);
        if (have_prev) gst_video_frame_unmap(&prev);
      } else {
        gst_video_frame_copy(&out, &in);
      }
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
    if (converter_ != nullptr) {  // keep last_'s BGR; the one before becomes a spare render target
      if (!prev_frame_.empty()) spare_frames_.push_back(prev_frame_);
      prev_frame_ = p.image;
      p.image = cv::Mat();
    }
    last_shown_ = shownBy(job, p.alpha);
  }
  GST_BUFFER_PTS(buffer) = job.pts;
  GST_BUFFER_DTS(buffer) = GST_CLOCK_TIME_NONE;
  GST_BUFFER_DURATION(buffer) = job.duration;
  GST_BUFFER_OFFSET(buffer) = frames_pushed_;
  GST_BUFFER_OFFSET_END(buffer) = frames_pushed_ + 1;
  if (frames_pushed_ == 0 || discont_next_) GST_BUFFER_FLAG_SET(buffer, GST_BUFFER_FLAG_DISCONT);
  discont_next_ = false;
  ++frames_pushed_;
  return gst_pad_push(pad_, buffer);
}

// Caps are applied here, in order behind the frames made for the caps before.
void VisMorphVideoOut::pushEvent(GstEvent* event) {
  GstEventType type = GST_EVENT_TYPE(event);
  if (type == GST_EVENT_CAPS) {
    GstCaps* caps = nullptr;
    gst_event_parse_caps(event, &caps);
    GstCaps* held = gst_caps_ref(caps);
    bool ok = gst_pad_push_event(pad_, event) && applyCaps(held);
    gst_caps_unref(held);
    if (!ok) {
      GST_ELEMENT_ERROR(element_, CORE, NEGOTIATION,
                        ("downstream of vismorph refused the video caps it had offered."), (nullptr));
      g_atomic_int_set(&last_flow_, GST_FLOW_NOT_NEGOTIATED);
    }
    return;
  }
  if (type == GST_EVENT_SEGMENT) {
    const GstSegment* segment = nullptr;
    gst_event_parse_segment(event, &segment);
    if (segment->format == GST_FORMAT_TIME) gst_segment_copy_into(segment, &segment_);
  }
  gst_pad_push_event(pad_, event);
}

// The mouth, then the face over it; the face only after a good mouth.
void VisMorphVideoOut::submitRender(Pending* p) {
  auto mouth = [this, p]() { p->ok = render_(RenderPart::kMouth, *p->job, p->alpha, p->image); };
  auto face = [this, p]() {
    if (p->ok) p->ok = render_(RenderPart::kFace, *p->job, p->alpha, p->image);
  };
  if (stages_->stages() == 1)
    stages_->submit({[mouth, face]() {
      mouth();
      face();
    }});
  else
    stages_->submit({mouth, face});
}

// The frames of one list, in order. With two render threads, up to
// kFramesInFlight frames are planned ahead (QoS, repeat or render) while the
// oldest is converted and pushed, and the lists queued behind this one go on
// in the same row: draining the stages at the end of every list (a list is
// 100 ms of audio, three frames) left both render threads idle at each end,
// one after the other. An event queued between two lists waits for every
// frame before it to be pushed, as it did. With one render thread each frame
// is planned, rendered and pushed in turn, one list per call, as before
// render threads.
GstFlowReturn VisMorphVideoOut::pushFrames(std::unique_ptr<PadTaskJob> job) {
  if (!stages_ || stages_->stages() != threads_wanted_)
    stages_ = std::make_unique<OrderedStages>(threads_wanted_);
  const bool threaded = threads_wanted_ > 1;
  const size_t ahead = threaded ? kFramesInFlight : 1;
  // Nothing is pending between calls: the plan starts from what was pushed.
  plan_shown_ = last_shown_;
  plan_shown_.valid = last_shown_.valid && last_ != nullptr;
  GstFlowReturn ret = GST_FLOW_OK;
  std::shared_ptr<PadTaskJob> list(std::move(job));
  size_t next = 0;
  for (;;) {
    while (pending_.size() < ahead) {
      const std::vector<FrameJob>& frames = static_cast<FrameList*>(list.get())->frames;
      if (next == frames.size()) {
        std::unique_ptr<PadTaskJob> more = threaded ? queue_.takeQueuedJob() : nullptr;
        if (!more) break;
        GST_LOG_OBJECT(pad_, "on to the next frame list, %zu frames in flight", pending_.size());
        list = std::move(more);
        next = 0;
        continue;
      }
      const FrameJob& frame = frames[next++];
      if (tooLate(frame)) continue;
      pending_.push_back(plan(frame));
      Pending* p = &pending_.back();  // a deque: stays put while others are added and removed
      p->list = list;
      if (p->kind == Pending::Kind::kRender) submitRender(p);
    }
    if (pending_.empty()) break;
    ret = finish(pending_.front());
    if (!pending_.front().image.empty()) spare_frames_.push_back(pending_.front().image);
    pending_.pop_front();
    GstFlowReturn combined = combine_(pad_, ret);
    g_atomic_int_set(&last_flow_, combined);
    // An unlinked or finished `src` is normal while `audio` flows (the
    // combiner decides); anything else ends this list.
    if (ret != GST_FLOW_OK && ret != GST_FLOW_NOT_LINKED && ret != GST_FLOW_EOS) break;
  }
  // Ended early (flushing, an error): the renders still running are waited
  // for and dropped.
  while (!pending_.empty()) {
    Pending& p = pending_.front();
    if (p.kind == Pending::Kind::kRender) stages_->waitOldest();
    if (!p.image.empty()) spare_frames_.push_back(p.image);
    pending_.pop_front();
  }
  return ret;
}

}  // namespace miketalk
