// vismorph's `src` pad: caps negotiation at the model's size, a buffer pool,
// and conversion of rendered BGR frames to the negotiated format through
// GstVideoConverter. Used from the streaming thread only (sink STREAM_LOCK).
#pragma once

#include <gst/gst.h>
#include <gst/video/video.h>

#include <opencv2/core.hpp>

#include <string>

namespace miketalk {

class VisMorphVideoOut {
 public:
  VisMorphVideoOut(GstElement* element, GstPad* pad);
  ~VisMorphVideoOut();
  VisMorphVideoOut(const VisMorphVideoOut&) = delete;
  VisMorphVideoOut& operator=(const VisMorphVideoOut&) = delete;

  // The caps this pad can produce: the template at `size` (0x0: any size).
  static GstCaps* offeredCaps(GstPadTemplate* templ, cv::Size size);

  // Forget the negotiated caps, pool and converter (PAUSED->READY).
  void reset();
  // After a flush: caps stay (they are sticky), the stream starts again.
  void flush();

  // Negotiates with downstream at the model's `size` when not negotiated yet,
  // or when downstream asked to reconfigure and `may_change` (between
  // utterances: a frame plan is made for one frame rate). On failure posts a
  // not-negotiated error saying what vismorph offers and returns false.
  bool negotiate(cv::Size size, bool may_change);
  bool negotiated() const { return negotiated_; }
  int fpsN() const { return fps_n_; }
  int fpsD() const { return fps_d_; }

  // A segment to push before the next frame (sticky order: caps first).
  void setSegment(const GstSegment& segment);

  // Pushes `bgr` (CV_8UC3, the negotiated size) as a frame. With `repeat`,
  // pushes the last frame's memory again instead (the plan asked for the same
  // image), which costs no rendering or conversion.
  GstFlowReturn pushFrame(const cv::Mat& bgr, bool repeat, GstClockTime pts, GstClockTime duration);

  // Pushes a serialized event after the caps (dropped before caps: tags).
  void pushEvent(GstEvent* event);

 private:
  bool setupPool(GstCaps* caps);
  bool setupConverter(size_t bgr_stride);

  GstElement* element_;
  GstPad* pad_;
  bool negotiated_ = false;
  int fps_n_ = 30;
  int fps_d_ = 1;
  GstVideoInfo out_info_;
  GstVideoInfo bgr_info_;  // the rendered frame: BGR, its row stride
  GstVideoConverter* converter_ = nullptr;  // nullptr when the output is BGR
  GstBufferPool* pool_ = nullptr;
  GstBuffer* last_ = nullptr;  // the last frame pushed, for repeats
  bool segment_pending_ = false;
  GstSegment segment_;
  guint64 frames_pushed_ = 0;
};

}  // namespace miketalk
