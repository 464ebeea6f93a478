// SPDX-License-Identifier: LGPL-2.1-or-later
// vismorph's `src` pad: caps negotiation at the model's size, and a queue and
// a task of its own (vismorph-pad-task.h) that render the planned frames,
// convert them from BGR to the negotiated format through GstVideoConverter and
// push them.
//
// Why a task: a muxer that has taken all audio an utterance has (an encoder
// like opusenc keeps its last partial frame) waits for more audio before it
// takes the utterance's last frames. More audio comes only with the next
// utterance or EOS, which the sink pad can take only if it is not the thread
// blocked pushing those frames. So the sink thread queues frame lists here
// (up to kMaxQueuedJobs ahead) and goes on.
#pragma once

#include <gst/base/base.h>
#include <gst/gst.h>
#include <gst/video/video.h>

#include <opencv2/core.hpp>

#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "common/ordered_stages.h"

#include "face/face_state.h"
#include "morph/changed_bands.h"
#include "morph/exposure_average.h"
#include "morph/multi_morph.h"
#include "vismorph-pad-task.h"

namespace miketalk {

// One frame to show: the transition from -> to at alpha (phone map viseme
// indices), at pts for duration; with a shutter, the mean of `exposure`'s
// sub-frame morphs instead (empty: the sharp morph).
struct FrameJob {
  int from = 0;
  int to = 0;
  double alpha = 0.0;
  GstClockTime pts = 0;
  GstClockTime duration = 0;
  std::vector<MorphSample> exposure;
  // Coarticulation (issue 10): when not empty, the frame is this convex
  // blend of up to morph::kMaxBlend visemes (phone map indices) instead of
  // from -> to at alpha.
  std::vector<morph::VisemeWeight> blend;
  // Blinks, brows, gaze and head motion over the mouth (issue 11); at rest:
  // the mouth frame unchanged.
  face::FaceState face;
};

// What a rendered frame shows: a later frame that would show the same
// repeats it (a new buffer on the same memory) instead of rendering.
struct ShownFrame {
  bool valid = false;
  int from = -1, to = -1;
  double alpha = -1;
  std::vector<morph::VisemeWeight> blend;  // coarticulation: the blend rendered
  face::FaceState face;
  bool blurred = false;  // a mean of sub-frame morphs: never repeated
};

class VisMorphVideoOut {
 public:
  // Renders a part of one frame into a BGR image: kMouth renders the mouth
  // frame into `out`, kFace the living face over it in place (`alpha`
  // unused). False after posting an error. With two render threads each part
  // has its own thread (the mouth of the next frame renders while this one's
  // face does), and each is called for the frames in order.
  enum class RenderPart { kMouth, kFace };
  using RenderFn = std::function<bool(RenderPart part, const FrameJob& job, double alpha, cv::Mat& out)>;
  using CombineFn = std::function<GstFlowReturn(GstPad*, GstFlowReturn)>;

  VisMorphVideoOut(GstElement* element, GstPad* pad, RenderFn render, CombineFn combine);
  ~VisMorphVideoOut();
  VisMorphVideoOut(const VisMorphVideoOut&) = delete;
  VisMorphVideoOut& operator=(const VisMorphVideoOut&) = delete;

  // The caps this pad can produce: the template at `size` (0x0: any size).
  static GstCaps* offeredCaps(GstPadTemplate* templ, cv::Size size);

  // --- the sink pad's streaming thread ---

  // Negotiates with downstream at the model's `size` when not negotiated yet,
  // or when downstream asked to reconfigure and `may_change` (between
  // utterances: a frame plan is made for one frame rate). Queues the caps.
  // On failure posts a not-negotiated error saying what vismorph offers and
  // returns false.
  bool negotiate(cv::Size size, bool may_change);
  bool negotiated() const { return negotiated_; }
  int fpsN() const { return fps_n_; }
  int fpsD() const { return fps_d_; }

  // Queued in order behind the frames; take ownership.
  void queueEvent(GstEvent* event);
  // Blocks while kMaxQueuedJobs lists wait (unblocked by flushing).
  void queueFrames(std::vector<FrameJob> frames);

  // What the task's pushes came to (combined with `audio`): the sink
  // returns it upstream.
  GstFlowReturn lastFlow() const;

  // Flushing: forwards the event at once (unblocking a push in progress),
  // empties the queue, stops or restarts the task. Take ownership.
  void flushStart(GstEvent* event);
  void flushStop(GstEvent* event);

  // --- state changes ---

  // --- QoS (the src pad's event handler, any thread) ---

  // A QoS event from downstream: frames whose running time is not after the
  // event's timestamp + jitter would reach the sink too late, so they are
  // dropped (counted, with a QoS message) instead of rendered, while `qos`
  // is on. Does not take ownership.
  void handleQos(GstEvent* event);
  void setQosEnabled(bool enabled) { g_atomic_int_set(&qos_enabled_, enabled ? 1 : 0); }

  // Render threads: 1, the task renders each frame and pushes it in turn;
  // 2, a thread for the mouths and one for the faces (lib/common/ordered_stages.h)
  // work on two frames while the task converts and pushes a third, in order.
  // Set before the task runs (NULL->READY); the threads start with the
  // first frames.
  void setRenderThreads(int threads) { threads_wanted_ = threads < 2 ? 1 : 2; }

  // Pad activation (push mode): starts or stops the task.
  gboolean activate(gboolean active);
  // Forget the caps, pool and converter (PAUSED->READY, after deactivation).
  void reset();

  static constexpr guint kMaxQueuedJobs = 4;
  // With render threads: how many frames may be planned and not pushed yet
  // (one converted and pushed, the others' faces and mouths rendering or
  // waiting for their thread). Three, one per thread, left each stage idle
  // whenever its neighbour's frame took longer than its own: the mouth's and
  // the face's work vary from frame to frame (a new viseme set, a blink, the
  // head moving). Each frame in flight holds one BGR image (384x480: 0.55 MB).
  static constexpr size_t kFramesInFlight = 6;

 private:
  // The queue's hooks (task thread).
  GstFlowReturn pushFrames(std::unique_ptr<PadTaskJob> job);
  void pushEvent(GstEvent* event);
  void flushed();
  bool applyCaps(GstCaps* caps);  // task thread
  bool setupConverter(size_t bgr_stride);
  GstVideoConverter* newBandConverter(int rows);
  void freeConverters();
  void dropOutputState();
  void convertChangedBands(const cv::Mat& frame, GstVideoFrame* in, GstVideoFrame* out,
                           GstVideoFrame* prev_out);
  // A frame on its way out, in order: what pushFrames() decided for it.
  struct Pending {
    enum class Kind { kRender, kRepeat, kNotNegotiated, kNotLinked } kind = Kind::kRender;
    const FrameJob* job = nullptr;
    double alpha = 0.0;
    cv::Mat image;                     // kRender: the BGR frame its worker renders
    bool ok = false;                   // kRender: the render succeeded (written by the render threads)
    std::shared_ptr<PadTaskJob> list;  // the frame list `job` lives in, kept while it is pending
  };
  Pending plan(const FrameJob& job);  // and submits its render
  void submitRender(Pending* pending);
  GstFlowReturn finish(Pending& pending);  // waits for its render; converts and pushes
  bool tooLate(const FrameJob& job);       // task thread: drops it (QoS)
  void resetQos();

  GstElement* element_;
  GstPad* pad_;  // not owned
  RenderFn render_;
  CombineFn combine_;
  gint last_flow_ = GST_FLOW_OK;  // atomic

  // Sink thread: what was negotiated (the task applies it in order).
  bool negotiated_ = false;
  GstCaps* negotiated_caps_ = nullptr;
  int fps_n_ = 30;
  int fps_d_ = 1;

  // Task thread: the pad's caps, pool and converter, the last frame pushed.
  bool have_caps_ = false;
  GstVideoInfo out_info_;
  GstVideoInfo bgr_info_;  // the rendered frame: BGR, its row stride
  // Why bands: consecutive frames differ only around the mouth, and
  // converting all of every frame cost a third of vismorph's time. Each band of
  // kBandRows rows is converted only where its BGR rows changed since the
  // previous frame (lib/morph/changed_bands.h), and otherwise copied from the
  // previous output. kBandRows is even, so 4:2:0 chroma (from row pairs) never
  // straddles two bands, and the result is byte for byte the full-frame
  // conversion.
  static constexpr int kBandRows = 16;
  std::vector<RowBand> bands_;
  GstVideoConverter* converter_ = nullptr;       // one band; nullptr when the output is BGR
  GstVideoConverter* tail_converter_ = nullptr;  // the last, shorter band (height % kBandRows)
  GstBufferPool* pool_ = nullptr;
  cv::Mat prev_frame_;                 // the BGR of last_, to find the bands that changed
  std::vector<cv::Mat> spare_frames_;  // render targets not in use
  // Render threads: the frames' parts render side by side, in order.
  int threads_wanted_ = 1;
  std::unique_ptr<OrderedStages> stages_;
  std::deque<Pending> pending_;  // planned, not pushed yet, in order
  // What the last frame planned will have left in last_shown_ once pushed:
  // the repeats are decided when a frame is planned, before the frames ahead
  // of it are pushed.
  ShownFrame plan_shown_;
  GstBuffer* last_ = nullptr;  // the last frame pushed, for repeats
  ShownFrame last_shown_;      // what last_ shows
  guint64 frames_pushed_ = 0;

  // QoS: earliest_ (running time) and proportion_ under qos_lock_; the
  // segment of the frames and the counts in the task thread.
  gint qos_enabled_ = 1;  // atomic
  GMutex qos_lock_;
  GstClockTime earliest_ = GST_CLOCK_TIME_NONE;
  double proportion_ = 1.0;
  GstSegment segment_;
  guint64 processed_ = 0;
  guint64 dropped_ = 0;
  bool discont_next_ = false;  // a frame was dropped before the next one pushed

  // Last: its task uses everything above, and stops first when destroyed.
  PadTaskQueue queue_;

 public:
  PadTaskQueue& taskQueue() { return queue_; }
};

}  // namespace miketalk
