// SPDX-License-Identifier: LGPL-2.1-or-later
// miketalk-face-stats: the living face's behaviour measured from the planner
// vismorph uses (lib/face/behaviour.h), sampled at vismorph's frame times
// (30 fps): over N seconds of silence (a live stream with nothing to say),
// and over a text Festival speaks (utterances back to back, as festivalsrc
// sends them; vismorph's default pace keeps the output time the input's).
//   miketalk-face-stats [--silence SECONDS] [--text TEXT] [--seed N] [--height PX] [--voice NAME]
//                       [--strip OUT.png [--model DIR]]
// --strip draws the text's first blink, first brow raise and first nod frame
// by frame as the planner gives them, rendered over the model's rest viseme
// by the compositor vismorph uses (the mouth stays at rest).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/data_dir.h"
#include "common/error.h"
#include "face/behaviour.h"
#include "model/loaded_face_model.h"
#include "morph/expression_compositor.h"
#include "tts/festival_engine.h"

namespace {

using miketalk::face::BlinkPlanner;
using miketalk::face::FaceBehaviour;
using miketalk::face::FaceState;

constexpr int64_t kFrameNum = 1000000000;  // frame n at n * 1e9 / 30 ns
constexpr int kFps = 30;

int64_t frameNs(int64_t n) { return n * kFrameNum / kFps; }

struct Stats {
  int64_t frames = 0;
  std::vector<int64_t> blink_starts;
  std::vector<int> blink_frames;   // frames with the eyes partly closed, per blink
  std::vector<int> closed_frames;  // frames with closure >= 0.9, per blink
  int glances = 0;
  int brow_onsets = 0;
  double max_angle = 0, max_dx = 0, max_dy = 0;
};

// Samples `face` at frames [from, to) into `stats`.
void sample(FaceBehaviour& face, int64_t from, int64_t to, Stats* stats) {
  static FaceState prev;
  static bool brow_rising = false;
  for (int64_t n = from; n < to; ++n) {
    const uint64_t before = face.blinks().count();
    const FaceState s = face.stateAt(frameNs(n));
    if (face.blinks().count() > before) {
      for (uint64_t k = before; k < face.blinks().count(); ++k) {
        const auto& starts = face.blinks().starts();
        stats->blink_starts.push_back(starts[starts.size() - (face.blinks().count() - k)]);
      }
      stats->blink_frames.push_back(0);
      stats->closed_frames.push_back(0);
    }
    if (s.blink > 0 && !stats->blink_frames.empty()) ++stats->blink_frames.back();
    if (s.blink >= 0.9 && !stats->closed_frames.empty()) ++stats->closed_frames.back();
    if (s.gaze != 0 && prev.gaze == 0) ++stats->glances;
    if (s.brow > prev.brow && !brow_rising) {
      ++stats->brow_onsets;
      brow_rising = true;
    }
    if (s.brow < prev.brow || s.brow == 0) brow_rising = false;
    stats->max_angle = std::max(stats->max_angle, std::abs(s.head_angle_deg));
    stats->max_dx = std::max(stats->max_dx, std::abs(s.head_dx_px));
    stats->max_dy = std::max(stats->max_dy, std::abs(s.head_dy_px));
    prev = s;
    ++stats->frames;
  }
}

void report(const char* what, Stats st, int height) {
  // A blink still under way when the sampling ended is not counted in the lengths.
  if (!st.blink_starts.empty() && st.blink_starts.back() + BlinkPlanner::kDurationNs > frameNs(st.frames)) {
    st.blink_frames.pop_back();
    st.closed_frames.pop_back();
  }
  const double seconds = static_cast<double>(st.frames) / kFps;
  std::printf("%s: %.1f s, %lld frames at %d fps\n", what, seconds, static_cast<long long>(st.frames), kFps);
  const size_t n = st.blink_starts.size();
  std::printf("  blinks: %zu (%.1f a minute)", n, 60.0 * static_cast<double>(n) / seconds);
  if (n >= 2) {
    double lo = 1e18, hi = 0;
    for (size_t i = 1; i < n; ++i) {
      const double d = static_cast<double>(st.blink_starts[i] - st.blink_starts[i - 1]) / 1e9;
      lo = std::min(lo, d);
      hi = std::max(hi, d);
    }
    std::printf(", intervals min %.2f s, mean %.2f s, max %.2f s", lo,
                static_cast<double>(st.blink_starts.back() - st.blink_starts.front()) / 1e9 /
                    static_cast<double>(n - 1),
                hi);
  }
  std::printf("\n");
  if (!st.blink_frames.empty()) {
    const auto [lo, hi] = std::minmax_element(st.blink_frames.begin(), st.blink_frames.end());
    const auto [clo, chi] = std::minmax_element(st.closed_frames.begin(), st.closed_frames.end());
    std::printf(
        "  blink length: %d..%d frames with the lids moving or shut (planned %.0f ms = %.1f frames), "
        "%d..%d of them >= 90%% shut\n",
        *lo, *hi, BlinkPlanner::kDurationNs / 1e6, BlinkPlanner::kDurationNs / 1e9 * kFps, *clo, *chi);
  }
  std::printf("  glances: %d (one every %.1f s)\n", st.glances, st.glances > 0 ? seconds / st.glances : 0.0);
  std::printf("  head: largest rotation %.2f deg, translation x %.2f px (%.2f%% of %d), y %.2f px (%.2f%%)\n",
              st.max_angle, st.max_dx, 100 * st.max_dx / height, height, st.max_dy, 100 * st.max_dy / height);
}

// Frame times of the first blink, brow raise and nod at or after `from`.
struct Gestures {
  int64_t blink = -1, brow = -1, nod = -1;
};

void drawStrip(const std::string& path, const std::string& model_dir,
               const miketalk::face::BehaviourSettings& settings,
               const std::vector<miketalk::face::SpeechCues>& speech, const Gestures& g) {
  auto model = miketalk::LoadedFaceModel::open(model_dir.empty() ? miketalk::defaultModelDir() : model_dir);
  if (model->expressions().layers.empty())
    throw miketalk::Error("the model has no expression layers (miketalk-model build --expressions)",
                          model->directory());
  miketalk::ExpressionCompositor comp(model);
  const cv::Mat& mouth = model->image(model->expressions().rest_viseme);
  const cv::Size size = model->size();
  const cv::Rect crop(size.width / 8, size.height / 10, size.width * 3 / 4, size.height * 7 / 10);
  const double k = 0.5;
  const int tw = static_cast<int>(crop.width * k), th = static_cast<int>(crop.height * k), gap = 4, left = 60,
            top = 24, cols = 10;
  struct Row {
    const char* label;
    int64_t frame;
    int step;  // frames between columns
  };
  const std::vector<Row> rows = {{"blink", g.blink, 1}, {"brows", g.brow, 3}, {"nod", g.nod, 2}};
  cv::Mat sheet(top + static_cast<int>(rows.size()) * (th + gap + 18), left + cols * (tw + gap), CV_8UC3,
                cv::Scalar::all(255));
  cv::Mat out, small;
  for (size_t r = 0; r < rows.size(); ++r) {
    const int y = top + static_cast<int>(r) * (th + gap + 18);
    cv::putText(sheet, rows[r].label, {6, y + th / 2}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar::all(0), 1);
    if (rows[r].frame < 0) continue;
    // The planner again from the start, so that each state is the one
    // vismorph would give that frame.
    FaceBehaviour face(settings, 0);
    size_t next = 0;
    const int step = rows[r].step;
    const int64_t first = std::max<int64_t>(0, rows[r].frame - step);
    for (int64_t frame = 0; frame < first + cols * step; ++frame) {
      while (next < speech.size() && speech[next].start_ns <= frameNs(frame)) face.addSpeech(speech[next++]);
      const FaceState s = face.stateAt(frameNs(frame));
      if (frame < first || (frame - first) % step != 0) continue;
      comp.compose(mouth, s, out);
      cv::resize(out(crop), small, {tw, th}, 0, 0, cv::INTER_AREA);
      const int x = left + static_cast<int>((frame - first) / step) * (tw + gap);
      small.copyTo(sheet(cv::Rect(x, y, tw, th)));
      char label[64];
      std::snprintf(label, sizeof label, "%.0f ms", (frameNs(frame) - frameNs(first)) / 1e6);
      cv::putText(sheet, label, {x + 2, y + th + 13}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar::all(0), 1);
    }
  }
  cv::putText(sheet,
              "miketalk-face-stats --strip: the planner's states at 30 fps over the rest viseme "
              "(ExpressionCompositor)",
              {left, 16}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar::all(0), 1);
  if (!cv::imwrite(path, sheet, {cv::IMWRITE_PNG_COMPRESSION, 9}))
    throw miketalk::Error("Could not write the picture; check the directory exists and is writable.", path);
  std::printf("%s: blink at frame %lld, brow raise at %lld, nod at %lld\n", path.c_str(),
              static_cast<long long>(g.blink), static_cast<long long>(g.brow), static_cast<long long>(g.nod));
}

}  // namespace

int main(int argc, char** argv) {
  double silence_s = 120;
  std::string text;
  unsigned seed = 0;
  int height = 0;
  std::string voice, strip, model_dir;
  for (int i = 1; i < argc; ++i) {
    auto value = [&]() -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s needs a value\n", argv[i]);
        std::exit(2);
      }
      return argv[++i];
    };
    if (std::strcmp(argv[i], "--silence") == 0)
      silence_s = std::atof(value());
    else if (std::strcmp(argv[i], "--text") == 0)
      text = value();
    else if (std::strcmp(argv[i], "--seed") == 0)
      seed = static_cast<unsigned>(std::strtoul(value(), nullptr, 10));
    else if (std::strcmp(argv[i], "--height") == 0)
      height = std::atoi(value());
    else if (std::strcmp(argv[i], "--voice") == 0)
      voice = value();
    else if (std::strcmp(argv[i], "--strip") == 0)
      strip = value();
    else if (std::strcmp(argv[i], "--model") == 0)
      model_dir = value();
    else {
      std::fprintf(stderr,
                   "usage: miketalk-face-stats [--silence SECONDS] [--text TEXT] [--seed N] --height PX "
                   "[--voice NAME] [--strip OUT.png [--model DIR]]\n");
      return 2;
    }
  }
  if (height <= 0) {
    std::fprintf(stderr,
                 "--height PX: the face model's image height (gst-inspect-1.0 vismorph: model-height)\n");
    return 2;
  }
  miketalk::face::BehaviourSettings settings;
  settings.seed = seed;
  settings.image_height = height;

  if (silence_s > 0) {
    FaceBehaviour face(settings, 0);
    Stats st;
    sample(face, 0, static_cast<int64_t>(silence_s * kFps), &st);
    report("silence", st, height);
  }
  if (text.empty()) return 0;

  try {
    miketalk::FestivalEngine& engine = miketalk::FestivalEngine::instance();
    miketalk::SynthesisRequest request;
    request.text = text;
    request.voice = voice.empty() ? engine.defaultVoice() : voice;
    auto job = engine.submit(request);
    FaceBehaviour face(settings, 0);
    Stats st;
    int64_t at = 0, frame = 0, words = 0, accented_words = 0, accents = 0, utterances = 0;
    std::vector<int64_t> cue_times;
    std::vector<miketalk::face::SpeechCues> all_cues;
    miketalk::SynthesizedUtterance u;
    while (job->next(&u) == miketalk::SynthesisJob::Next::kUtterance) {
      const miketalk::UtteranceTimeline& t = u.timeline;
      const miketalk::face::SpeechCues cues = miketalk::face::speechCues(
          t, [](const std::string& p) { return p == "pau" || p == "h#" || p == "sil"; },
          [&](int64_t in_ns) { return at + in_ns; });
      face.addSpeech(cues);
      all_cues.push_back(cues);
      for (int64_t p : cues.pauses_ns) cue_times.push_back(p);
      cue_times.push_back(cues.sentence_end_ns);
      ++utterances;
      words += static_cast<int64_t>(t.words.size());
      accents += static_cast<int64_t>(t.accents.size());
      accented_words += static_cast<int64_t>(cues.accents.size());
      at += t.duration_ns();
      int64_t end_frame = frame;
      while (frameNs(end_frame) < at) ++end_frame;
      sample(face, frame, end_frame, &st);
      frame = end_frame;
    }
    if (!job->error().empty()) throw miketalk::Error(job->error(), "synthesis");
    std::printf("text: %lld utterances, %lld words, %lld accented (%lld accents), voice %s\n",
                static_cast<long long>(utterances), static_cast<long long>(words),
                static_cast<long long>(accented_words), static_cast<long long>(accents),
                request.voice.c_str());
    report("speech", st, height);
    int at_cue = 0;
    for (int64_t b : st.blink_starts)
      for (int64_t c : cue_times)
        if (b == c + BlinkPlanner::kCueDelayNs) ++at_cue;
    std::printf("  blinks at a pause or sentence end: %d of %zu (%zu cues)\n", at_cue, st.blink_starts.size(),
                cue_times.size());
    std::printf(
        "  brow raises: %d, %.2f per accented word\n", st.brow_onsets,
        accented_words > 0 ? static_cast<double>(st.brow_onsets) / static_cast<double>(accented_words) : 0.0);
    if (!strip.empty()) {
      Gestures g;
      if (!st.blink_starts.empty()) g.blink = (st.blink_starts[0] * kFps + kFrameNum - 1) / kFrameNum;
      // The first accent 2 s or more into the text (at the stream's first
      // frame a raise would start already under way).
      for (const auto& c : all_cues)
        for (const auto& a : c.accents) {
          if (a.word_start_ns < 2 * kFrameNum || g.brow >= 0) continue;
          g.brow = ((a.word_start_ns - miketalk::face::BrowPlanner::kRiseNs) * kFps) / kFrameNum;
          g.nod = ((a.syllable_ns - miketalk::face::HeadMotion::kNodLeadNs) * kFps) / kFrameNum;
        }
      drawStrip(strip, model_dir, settings, all_cues, g);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "miketalk-face-stats: %s\n", e.what());
    return 1;
  }
  return 0;
}
