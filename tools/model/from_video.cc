// SPDX-License-Identifier: LGPL-2.1-or-later
// miketalk-model from-video RECORDING --transcript TEXT OUTDIR: align the speech
// to the transcript (PocketSphinx), take the frames at the centres of each
// viseme's phones, register them to one reference on the stable part of the
// face, choose each viseme's medoid, keep the recorded frames between chosen
// pairs for the paper's flow concatenation (5.2), and build the model as
// `build` does, into a temporary directory renamed to OUTDIR at the end.
#include "from_video.h"

#include <glib.h>
#include <glib/gstdio.h>
#include <signal.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdarg>
#include <memory>
#include <optional>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <mutex>
#include <thread>
#include <set>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "align/sphinx_aligner.h"
#include "common/data_dir.h"
#include "common/error.h"
#include "model/model_builder.h"
#include "model/model_files.h"
#include "recording/exemplar_choice.h"
#include "recording/expression_finder.h"
#include "recording/clean_face.h"
#include "recording/face_layout.h"
#include "recording/head_matte.h"
#include "recording/head_registration.h"
#include "recording/script_coverage.h"
#include "recording/static_plate.h"
#include "recording/still_mouth.h"
#include "recording/viseme_candidates.h"
#include "from_video_background.h"
#include "from_video_expressions.h"
#include "recording_audio.h"
#include "recording_report.h"

namespace miketalk {
namespace {

void progress(const char* fmt, ...) G_GNUC_PRINTF(1, 2);
void progress(const char* fmt, ...) {
  if (!isatty(STDERR_FILENO)) return;
  va_list ap;
  va_start(ap, fmt);
  std::fputs("\r\033[K", stderr);
  std::vfprintf(stderr, fmt, ap);
  va_end(ap);
  std::fflush(stderr);
}
void progressEnd() {
  if (isatty(STDERR_FILENO)) std::fputc('\n', stderr);
}

std::string readText(const std::string& path) {
  const std::vector<uint8_t> b = readModelFile(path, "transcript");
  return std::string(b.begin(), b.end());
}

double rms(const std::vector<int16_t>& s) {
  double sum = 0;
  for (int16_t v : s) sum += double(v) * v;
  return s.empty() ? 0 : std::sqrt(sum / double(s.size()));
}

// A frame source over OpenCV's FFmpeg backend; frames come upright (the
// container's rotation is applied), each with its presentation time.
struct Video {
  cv::VideoCapture cap;
  double fps = 0;
  int rotation = 0;  // degrees the container asked for
  std::string path;
  explicit Video(const std::string& p) : path(p) { open(); }
  void open() {
    if (!cap.open(path, cv::CAP_FFMPEG))
      throw Error("OpenCV cannot read the recording's video; check it plays, or convert it to MP4 (H.264)",
                  path);
    cap.set(cv::CAP_PROP_ORIENTATION_AUTO, 1);
    rotation = int(cap.get(cv::CAP_PROP_ORIENTATION_META));
    fps = cap.get(cv::CAP_PROP_FPS);
    if (!(fps > 1 && fps < 1000))
      throw Error("the recording's video has no usable frame rate; re-encode it at a constant rate", path);
  }
};

struct Candidate {
  VisemeCandidate c;
  int frame = 0;  // its registered mouth: MouthFrames
  HeadRegistration reg;
  bool usable = true;
  std::vector<int> window;  // the frames of its phone it may take instead (spanFrames)
};

// A registered frame of some candidate's window. Its mouth region is in the
// work folder (mouthPng), not here: a take's thousands of mouths would make
// memory grow with its length (docs/recording.md, "Memory").
struct RegisteredFrame {
  HeadRegistration reg;
  bool usable = true;
};

// A registered frame's mouth region (CV_8UC3), read back from the work folder.
using MouthFrames = std::function<cv::Mat(int frame)>;

// Frames either side of a phone's centre its exemplar may come from: the
// aligner's centre is within a frame of the truth on the synthetic recording
// (docs/recording.md), and the clearest frame of a phone within two.
constexpr int kSpanReach = 2;

// Frames averaged into an exemplar (stillMouthFrames): those whose mouth
// differs from it by no more than kSameMouth times the median registration
// residual (the RMS noise between two registered frames, measured on the
// stable region), at most kMaxAveraged of them. Measured on the synthetic
// recording (docs/recording.md): 1.0 finds almost none (not even the p
// closures), 1.25 lowers the flow EPE from 0.573 to 0.505 px, 1.5 to 0.494 px
// but blurs moving shapes (w-au 1.1 dB further from its true render).
constexpr double kSameMouth = 1.25;
constexpr size_t kMaxAveraged = 8;

// For each exemplar (its frame and mouth), the registered frames (not its
// own, usable ones) whose mouth shows the exemplar's within the noise:
// averaged into its model image. Each mouth is read once, for all exemplars.
std::vector<std::vector<int>> stillMouthFrames(const std::vector<int>& frame,
                                               const std::vector<cv::Mat>& mouth,
                                               const std::map<int, RegisteredFrame>& frames,
                                               const MouthFrames& mouth_of, double noise_rms) {
  std::vector<SameMouthSearch> search;
  for (const cv::Mat& m : mouth) search.emplace_back(m, kSameMouth * noise_rms, kMaxAveraged);
  for (const auto& [f, r] : frames) {
    if (!r.usable) continue;
    const cv::Mat other = mouth_of(f);
    for (size_t v = 0; v < frame.size(); ++v)
      if (f != frame[v]) search[v].offer(other, size_t(f));
  }
  std::vector<std::vector<int>> out;
  for (const auto& s : search) {
    out.emplace_back();
    for (size_t f : s.found()) out.back().push_back(int(f));
  }
  return out;
}

// Flows between recorded frames: DIS with twice the default's variational
// smoothness (alpha 40). Sensor noise and x264 make the default find motion
// in noise; on the synthetic recording this lowered the flow EPE from 0.59 to
// 0.51 px (docs/recording.md), where on clean stills it is 8% worse
// (docs/optical-flow.md).
constexpr const char* kRecordedFlowMethod = "dis-fine-smooth";

// Each viseme's exemplar (an index into `cands`, -1 when it has no usable
// candidate): among the frames of its usable candidates' windows, the most
// distinct one (mostDistinctIndex: furthest from the recording's average
// mouth towards the mean of its phones' centre frames; towards their medoid
// it chose 1.2 dB worse frames on the synthetic recording, docs/recording.md). The winning
// candidate takes that frame and its registration. count: distinct centre
// frames per viseme; usable_count: the usable ones. The mouths are read from
// the work folder as they are needed (mouth): each about twice.
std::vector<int> chooseExemplars(std::vector<Candidate>& cands, const std::map<int, RegisteredFrame>& frames,
                                 const MouthFrames& mouth, size_t nv, std::vector<int>& count,
                                 std::vector<int>& usable_count) {
  std::vector<int> centres;
  for (const auto& c : cands)
    if (c.usable) centres.push_back(c.frame);
  const cv::Mat mean =
      centres.empty() ? cv::Mat() : meanImage(centres.size(), [&](size_t k) { return mouth(centres[k]); });
  std::vector<int> exemplar(nv, -1);
  count.assign(nv, 0), usable_count.assign(nv, 0);
  for (size_t v = 0; v < nv; ++v) {
    std::vector<int> mouths;                   // the usable centre frames
    std::vector<std::pair<size_t, int>> from;  // the pool: candidate, frame
    std::set<int> centres_seen, pooled;        // two phones on one frame are one candidate
    for (size_t k = 0; k < cands.size(); ++k) {
      if (cands[k].c.viseme != int(v) || !centres_seen.insert(cands[k].frame).second) continue;
      ++count[v];
      if (!cands[k].usable) continue;
      mouths.push_back(cands[k].frame);
      for (int f : cands[k].window) {
        const auto it = frames.find(f);
        if (it == frames.end() || !it->second.usable || !pooled.insert(f).second) continue;
        from.push_back({k, f});
      }
    }
    usable_count[v] = int(mouths.size());
    if (mouths.empty()) continue;
    const cv::Mat typical = meanImage(mouths.size(), [&](size_t k) { return mouth(mouths[k]); });
    const int best = mostDistinctIndex(
        from.size(), [&](size_t k) { return mouth(from[k].second); }, typical, mean);
    Candidate& c = cands[from[size_t(best)].first];
    const RegisteredFrame& r = frames.at(from[size_t(best)].second);
    c.frame = from[size_t(best)].second, c.reg = r.reg;
    exemplar[v] = int(from[size_t(best)].first);
  }
  return exemplar;
}

// A registered frame's mouth region (MouthFrames); PNG's fastest
// compression: it is read back about four times.
std::string mouthPng(const std::string& work, int frame) {
  char name[64];
  std::snprintf(name, sizeof name, "/mouth-%06d.png", frame);
  return work + name;
}

std::string framePng(const std::string& work, int frame) {
  char name[64];
  std::snprintf(name, sizeof name, "/frame-%06d.png", frame);
  return work + name;
}

// With --background: what of the person a registered frame shows (shownPerson).
std::string shownPng(const std::string& work, int frame) {
  char name[64];
  std::snprintf(name, sizeof name, "/shown-%06d.png", frame);
  return work + name;
}

// A registered frame before the still face is put around its speech region.
std::string rawPng(const std::string& work, int frame) {
  char name[64];
  std::snprintf(name, sizeof name, "/registered-%06d.png", frame);
  return work + name;
}

// Every image of the work folder is read back later (cv::imread gives an empty
// image for a missing file, which would end as a black exemplar or a crash far
// from its cause), so a write that fails (the disk full, the folder not
// writable) stops the run here, naming the file. OpenCV reports it as false
// or, from some encoders, as a cv::Exception: both end the same way.
void writeWorkImage(const std::string& path, const cv::Mat& img, const std::vector<int>& params = {}) {
  bool written = false;
  try {
    written = cv::imwrite(path, img, params);
  } catch (const cv::Exception&) {
    written = false;
  }
  if (!written)
    throw Error("cannot write into the work folder; is the disk full, or the folder not writable?", path);
}

long peakRssKb() {
  struct rusage u {};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss;
}

// Removes a directory and its plain files (the work folder of this run).
void removeTree(const std::string& dir) {
  GDir* d = g_dir_open(dir.c_str(), 0, nullptr);
  if (d == nullptr) return;
  while (const char* n = g_dir_read_name(d)) g_remove((dir + "/" + n).c_str());
  g_dir_close(d);
  g_rmdir(dir.c_str());
}

// Ctrl-C and SIGTERM: the folders of this run are removed before the process
// ends. The signals are blocked in every thread (the builder's workers
// inherit the mask) and taken by one thread with sigwait(), so the cleanup
// runs as ordinary code, not in a signal handler.
struct Cleanup {
  std::mutex lock;
  std::vector<std::string> dirs;
};
Cleanup& cleanup() {
  static Cleanup c;
  return c;
}
void removeOnSignal(const std::string& dir) {
  std::lock_guard<std::mutex> g(cleanup().lock);
  cleanup().dirs.push_back(dir);
}

void watchSignals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  std::thread([set] {
    int sig = 0;
    sigwait(&set, &sig);
    std::lock_guard<std::mutex> g(cleanup().lock);
    for (const auto& d : cleanup().dirs) removeTree(d);
    std::fprintf(stderr, "\nmiketalk-model: interrupted; no model written\n");
    _exit(128 + sig);
  }).detach();
}

}  // namespace

int fromVideoCommand(int argc, char** argv) {
  gchar* transcript = nullptr;
  gchar* transcript_file = nullptr;
  gchar* phonemap = nullptr;
  gchar* report = nullptr;
  gint height = 480, threads = 0;
  gdouble concat_min = 10;
  gchar* flow_method = nullptr;
  gchar* background = nullptr;
  gboolean check_only = FALSE, check_script = FALSE, head_scale = FALSE, whole_speech_region = FALSE;
  GOptionEntry entries[] = {
      {"transcript", 't', 0, G_OPTION_ARG_STRING, &transcript, "the words read in the recording", "TEXT"},
      {"transcript-file", 0, 0, G_OPTION_ARG_FILENAME, &transcript_file, "the words, from a UTF-8 text file",
       "FILE"},
      {"phonemap", 'p', 0, G_OPTION_ARG_FILENAME, &phonemap, "phone map the model is for (default: radio)",
       "MAP"},
      {"height", 0, 0, G_OPTION_ARG_INT, &height,
       "height of the model's images in px (even, 240..4096; default 480); the width follows the face", "PX"},
      {"report", 0, 0, G_OPTION_ARG_FILENAME, &report,
       "where the report goes: PREFIX.json and PREFIX.png (default: OUTDIR.report)", "PREFIX"},
      {"concat-min-displacement", 0, 0, G_OPTION_ARG_DOUBLE, &concat_min,
       "concatenate through the recorded frames only pairs whose direct flow moves more than PX (default 10, "
       "as the default model)",
       "PX"},
      {"flow-method", 0, 0, G_OPTION_ARG_STRING, &flow_method,
       "optical flow method for the model's flows (default dis-fine-smooth: smoother than build's default, "
       "which suits noisy recorded frames; see miketalk-flow-eval methods --help for the names)",
       "NAME"},
      {"threads", 'j', 0, G_OPTION_ARG_INT, &threads, "worker threads for the flows (default: one per core)",
       "N"},
      {"head-scale", 0, 0, G_OPTION_ARG_NONE, &head_scale,
       "the head moves toward and away from the camera: register with a similarity (rotation, scale, "
       "translation) instead of a rigid motion (default off: more accurate on a take without scale changes)",
       nullptr},
      {"background", 0, 0, G_OPTION_ARG_FILENAME, &background,
       "a still image or short video of the empty scene, shot from the recording's camera position with its "
       "light: the model gets a head mask and background (head motion, as the default model has; "
       "docs/recording.md, the head mask). Default: none, no head motion",
       "EMPTY"},
      {"whole-speech-region", 0, 0, G_OPTION_ARG_NONE, &whole_speech_region,
       "keep each image's own recorded pixels in the whole speech region (below the nose, full width), noise "
       "and all, instead of the still face wherever the image does not differ from it (default off: the "
       "cleaner model; for comparison, docs/recording.md)",
       nullptr},
      {"check-script", 0, 0, G_OPTION_ARG_NONE, &check_script,
       "only check the transcript: how often it shows each viseme (give no RECORDING or OUTDIR)", nullptr},
      {"check-only", 0, 0, G_OPTION_ARG_NONE, &check_only,
       "stop after choosing the frames: write the report and contact sheet, no model", nullptr},
      {nullptr, 0, 0, G_OPTION_ARG_NONE, nullptr, nullptr, nullptr}};
  GOptionContext* ctx = g_option_context_new("RECORDING OUTDIR");
  g_option_context_set_summary(
      ctx, "Build a face model from a video of one person reading a script (docs/recording.md).");
  g_option_context_add_main_entries(ctx, entries, nullptr);
  ExpressionOptions expression_options;
  std::vector<GOptionEntry> expression_entries = expressionOptionEntries(expression_options);
  expression_entries.push_back({nullptr, 0, 0, G_OPTION_ARG_NONE, nullptr, nullptr, nullptr});
  g_option_context_add_main_entries(ctx, expression_entries.data(), nullptr);
  GError* gerr = nullptr;
  const bool parsed = g_option_context_parse(ctx, &argc, &argv, &gerr);
  g_option_context_free(ctx);
  if (!parsed) {
    std::fprintf(stderr, "miketalk-model: %s (see --help)\n", gerr->message);
    g_clear_error(&gerr);
    return 2;
  }
  if (check_script ? argc != 1 : argc != 3) {
    std::fprintf(stderr, "miketalk-model from-video: give RECORDING and OUTDIR (see --help)\n");
    return 2;
  }
  if ((transcript == nullptr) == (transcript_file == nullptr)) {
    std::fprintf(stderr,
                 "miketalk-model from-video: give the words read with --transcript or --transcript-file\n");
    return 2;
  }
  const std::string recording = check_script ? "" : argv[1], out = check_script ? "" : argv[2];
  const std::string prefix = report ? std::string(report) : out + ".report";
  const auto start = std::chrono::steady_clock::now();
  std::string work;
  try {
    if (check_script) {
      const std::string text = transcript ? std::string(transcript) : readText(transcript_file);
      const PhoneMap map = PhoneMap::load(phonemap ? std::string(phonemap) : phoneMapPath("radio"));
      SphinxAligner dictionary(kRecordingAudioRate);
      const ScriptCoverage c = scriptCoverage(
          SphinxAligner::transcriptWords(text),
          [&](const std::string& w) { return dictionary.pronunciation(w); }, map);
      for (size_t v = 0; v < c.counts.size(); ++v)
        std::printf("%-5s %3d%s\n", map.visemes()[v].c_str(), c.counts[v],
                    int(v) == map.silenceViseme() ? " (and every pause)"
                    : c.counts[v] < 3             ? "  (fewer than 3)"
                                                  : "");
      for (const auto& w : c.unknown_words) std::printf("not in the dictionary: %s\n", w.c_str());
      if (!c.missing.empty()) throw Error(missingVisemesMessage(c.missing), "transcript");
      return c.unknown_words.empty() ? 0 : 1;
    }
    if (height < 240 || height > 4096 || height % 2)
      throw Error("--height must be even, 240..4096", std::to_string(height));
    if (!check_only && g_file_test(out.c_str(), G_FILE_TEST_EXISTS))
      throw Error("the output already exists; remove it or name another directory", out);
    if (!g_file_test(recording.c_str(), G_FILE_TEST_IS_REGULAR))
      throw Error("the recording is not a readable file", recording);
    // Before any thread starts (GStreamer's and the video decoder's inherit
    // the blocked mask; one started earlier would take SIGTERM's default
    // action and leave the run's folders behind).
    watchSignals();
    const std::string text = transcript ? std::string(transcript) : readText(transcript_file);
    const std::string map_path = phonemap ? std::string(phonemap) : phoneMapPath("radio");
    const PhoneMap map = PhoneMap::load(map_path);
    const size_t nv = map.visemes().size();

    // ---- 1. The script: every viseme must be read at least once.
    // Two decoders: PocketSphinx 0.8's dictionary look-ups before an
    // alignment spoil that alignment's segmentation (measured: every phone
    // shifted by seconds), so the script check has its own.
    SphinxAligner dictionary(kRecordingAudioRate);
    const std::vector<std::string> words = SphinxAligner::transcriptWords(text);
    if (words.empty()) throw Error("the transcript has no words; give the words read in the recording");
    const ScriptCoverage coverage = scriptCoverage(
        words, [&](const std::string& w) { return dictionary.pronunciation(w); }, map);
    if (!coverage.unknown_words.empty()) {
      std::string names;
      for (const auto& w : coverage.unknown_words) names += (names.empty() ? "'" : ", '") + w + "'";
      throw Error("the pronunciation dictionary lacks " + names + "; spell the word(s) out in the transcript",
                  "transcript");
    }
    if (!coverage.missing.empty()) throw Error(missingVisemesMessage(coverage.missing), "transcript");

    // ---- 2. Sound, alignment, candidates.
    progress("from-video: decoding the sound");
    const std::vector<int16_t> audio = decodeRecordingAudio(recording);
    if (rms(audio) < 30)  // about -60 dBFS: nothing was recorded
      throw Error("the recording's sound is silent; check the microphone (the aligner needs the speech)",
                  recording);
    progress("from-video: aligning %.1f s of speech to %zu words", double(audio.size()) / kRecordingAudioRate,
             words.size());
    SphinxAlignment alignment;
    SphinxAligner aligner(kRecordingAudioRate);
    try {
      alignment = aligner.align(audio.data(), int64_t(audio.size()), text, 0);
    } catch (const Error& e) {
      throw Error(std::string("the speech does not match the transcript: ") + e.what() +
                      "; give the words exactly as read",
                  recording);
    }
    const std::vector<VisemeCandidate> targets = visemeCandidates(alignment.timeline, map);

    // ---- 3. The video: frames at the candidates' times.
    Video video(recording);
    const double fps = video.fps;
    const int frame_count = int(video.cap.get(cv::CAP_PROP_FRAME_COUNT));
    std::vector<Candidate> cands;
    std::set<int> wanted;  // every frame of every candidate's window
    for (const auto& t : targets) {
      Candidate c;
      c.c = t;
      c.frame = frameAt(t.time_ns, fps);
      c.window = spanFrames(t, fps, kSpanReach);
      wanted.insert(c.window.begin(), c.window.end());
      cands.push_back(c);
    }
    RecordingExpressions expressions(expression_options, fps);
    std::map<int, RegisteredFrame> by_frame;  // the registered frames of `wanted`

    work = out + ".work-XXXXXX";
    if (g_mkdtemp(work.data()) == nullptr) throw Error("cannot create a work folder beside the output", work);
    removeOnSignal(work);

    // The still face outside the speech region: the median of up to
    // kPlateFrames registered candidate frames spread over the recording.
    constexpr size_t kPlateFrames = 48;
    const size_t plate_stride = std::max<size_t>(1, wanted.size() / kPlateFrames);
    size_t plate_seen = 0;
    std::vector<cv::Mat> plate_frames;
    std::optional<FaceLayout> layout;
    std::optional<EmptyPlate> empty;  // --background: the head's matte and the plate behind it
    std::unique_ptr<HeadRegistrar> registrar;
    int reference_frame = -1;
    HeadRegistration last_reg;
    int last_registered = -1000000;
    cv::Size frame_size;
    cv::Mat frame;
    int index = 0;
    const double nominal = 1000.0 / fps;
    double last_ms = -1;
    for (; video.cap.read(frame); ++index) {
      double ms = video.cap.get(cv::CAP_PROP_POS_MSEC);
      // OpenCV's FFmpeg backend reports 0 for the last frame of some files.
      if (index > 0 && ms <= 0) ms = last_ms + nominal;
      if (index > 0 && std::fabs((ms - last_ms) - nominal) > 0.25 * nominal) {
        char buf[320];
        std::snprintf(
            buf, sizeof buf,
            "the recording has a variable frame rate: frame %d comes %.1f ms after the last, not %.1f ms "
            "(%.3f fps); re-encode it at a constant rate (ffmpeg -i IN -vf fps=%.0f -c:a copy OUT.mp4)",
            index, ms - last_ms, nominal, fps, std::round(fps));
        throw Error(buf, recording);
      }
      last_ms = ms;
      if (!layout) {
        // The face is found once, in the first second; the reference is that frame.
        if (index > int(fps)) {
          throw Error(
              "no face found in the recording's first second; face the camera, the whole face in the "
              "picture and lit from the front (docs/recording.md)",
              recording);
        }
        const auto face = detectFace(frame);
        if (!face) continue;
        frame_size = frame.size();
        layout = faceLayout(*face, frame.size(), height);
        // The eyes and brows move by themselves: registration leaves them out
        // of its first estimate, and the expressions are measured there.
        const cv::Mat reference = layout->working_image(frame);
        RegistrationSettings rs;
        rs.robust = expressions.enabled() || head_scale;
        rs.scale = head_scale;
        if (rs.robust) {
          const EyeRegions eyes = findEyeRegions(reference(layout->crop), *layout);
          registrar = std::make_unique<HeadRegistrar>(reference, *layout, rs, movingParts(eyes, *layout));
          expressions.start(eyes, work);
        } else {
          registrar = std::make_unique<HeadRegistrar>(reference, *layout);
        }
        reference_frame = index;
        if (background != nullptr) {
          progress("from-video: the head mask from the empty scene");
          empty = emptyPlate(background, frame, *layout);
        }
      }
      const bool is_wanted = wanted.count(index) > 0;
      // Expressions are looked for in every frame (a blink lasts 7 frames at 25 fps).
      if (!is_wanted && !expressions.enabled()) continue;
      progress("from-video: frame %d/%d (%s)", index, frame_count, is_wanted ? "candidates" : "eyes and brows");
      const cv::Mat w = layout->working_image(frame);
      // The last registered frame, if it is at most half a second back, is the start.
      HeadRegistration reg = registrar->estimate(w, index - last_registered <= fps / 2 ? &last_reg : nullptr);
      last_reg = reg, last_registered = index;
      const cv::Mat img = registrar->registered(w, reg);
      if (expressions.enabled()) expressions.addFrame(index, img, reg);
      if (!is_wanted) continue;
      writeWorkImage(rawPng(work, index), img);
      if (empty) writeWorkImage(shownPng(work, index), shownPerson(w, reg, *registrar, *empty));
      if (plate_frames.size() < kPlateFrames && plate_seen++ % plate_stride == 0) plate_frames.push_back(img);
      writeWorkImage(mouthPng(work, index), img(layout->mouth), {cv::IMWRITE_PNG_COMPRESSION, 1});
      by_frame[index] = {reg, true};
    }
    if (!layout)
      throw Error(
          "no face found in the recording's first second; face the camera, the whole face in the "
          "picture and lit from the front (docs/recording.md)",
          recording);
    const int frames_read = index;
    if (plate_frames.empty())
      throw Error("the recording ends before its speech; record the whole script with the face in view",
                  recording);
    progress("from-video: the still face from %zu frames", plate_frames.size());
    const cv::Mat plate = medianImage(plate_frames);
    plate_frames.clear();
    const cv::Mat mask = speechMask(layout->crop.size(), layout->speech, layout->feather);
    // Inside the speech region too, each image keeps its own pixels only where
    // it differs from the still face beyond its noise (clean_face.h); the
    // settings scale with the image (measured at 360 px, docs/recording.md).
    const cv::Mat speech_region = mask > 0;
    const MovingMaskSettings moving = movingMaskSettings(layout->crop.height);
    std::vector<std::string> warnings;
    expressions.choose(plate, [&](const std::string& w) { warnings.push_back(w); });
    // A registered frame on the still face: the model's image of it.
    // With --background, the empty scene behind the head (onBackground).
    // `frames`: those the image is made of (their shownPng are joined).
    auto finish = [&](const cv::Mat& registered, int frame_index, const std::vector<int>& frames) {
      cv::Mat image = onPlate(registered, plate,
                              whole_speech_region ? mask : mask.mul(movingMask(registered, plate, speech_region, moving)));
      if (empty) {
        cv::Mat shown = cv::Mat::zeros(image.size(), CV_8U);
        for (int f : frames) shown |= cv::imread(shownPng(work, f), cv::IMREAD_GRAYSCALE);
        image = onBackground(image, empty->background, empty->matte, shown);
      }
      writeWorkImage(framePng(work, frame_index), image);
    };
    for (auto& c : cands) {
      const auto it = by_frame.find(c.frame);
      if (it == by_frame.end()) {
        c.usable = false;  // past the video's end, or before the reference
        continue;
      }
      c.reg = it->second.reg;
    }

    // ---- 4. Exemplars: the most distinct registered frame of each viseme's
    // phones (chooseExemplars), registration failures (not converged, or a
    // residual over 3 times the median) left out.
    std::vector<double> res;
    for (const auto& [f, r] : by_frame) res.push_back(r.reg.residual);
    std::sort(res.begin(), res.end());
    const double median = res.empty() ? 0 : res[res.size() / 2];
    for (auto& [f, r] : by_frame)
      if (!r.reg.converged || r.reg.residual > 3 * median + 1) r.usable = false;
    for (auto& c : cands)
      if (c.usable && !by_frame.at(c.frame).usable) c.usable = false;
    const MouthFrames mouth = [&work](int f) {
      cv::Mat m = cv::imread(mouthPng(work, f), cv::IMREAD_COLOR);
      if (m.empty())
        throw Error("cannot read a registered frame back from the work folder; was it removed?",
                    mouthPng(work, f));
      return m;
    };
    std::vector<int> count, usable_count;
    const std::vector<int> exemplar = chooseExemplars(cands, by_frame, mouth, nv, count, usable_count);
    std::vector<std::string> lacking;
    for (size_t v = 0; v < nv; ++v)
      if (exemplar[v] < 0) lacking.push_back(map.visemes()[v]);
    if (!lacking.empty()) {
      std::string names;
      for (const auto& v : lacking) names += (names.empty() ? "'" : ", '") + v + "'";
      throw Error(
          "the recording shows fewer than " + std::to_string(nv) + " visemes: no usable frame for " + names +
              " (their phones fall outside the video, or the head could not be registered there); record "
              "the whole script with the face in view",
          recording);
    }

    // ---- 5. Recorded transitions between chosen pairs: for each pair of
    // visemes met one after the other, the occurrence whose ends look most
    // like the two exemplars.
    struct Transition {
      size_t a, b;  // candidate indices
      double score;
    };
    std::vector<cv::Mat> exemplar_mouth;
    std::vector<int> exemplar_frame;
    for (size_t v = 0; v < nv; ++v) {
      exemplar_frame.push_back(cands[size_t(exemplar[v])].frame);
      exemplar_mouth.push_back(mouth(exemplar_frame.back()));
    }
    // Each usable candidate's distance to its viseme's exemplar, its mouth read once.
    std::vector<double> to_exemplar(cands.size(), 0);
    for (size_t k = 0; k < cands.size(); ++k)
      if (cands[k].usable)
        to_exemplar[k] = cv::norm(mouth(cands[k].frame), exemplar_mouth[size_t(cands[k].c.viseme)]);
    std::map<std::pair<int, int>, Transition> best;
    for (size_t k = 0; k + 1 < cands.size(); ++k) {
      const Candidate &a = cands[k], &b = cands[k + 1];
      if (!a.usable || !b.usable || a.c.viseme == b.c.viseme || b.frame <= a.frame) continue;
      const double score = to_exemplar[k] + to_exemplar[k + 1];
      const auto key = std::minmax(a.c.viseme, b.c.viseme);
      auto it = best.find(key);
      if (it == best.end() || score < it->second.score) best[key] = {k, k + 1, score};
    }
    std::vector<IntermediateFrames> inter;
    std::set<int> needed;
    std::vector<std::pair<std::pair<int, int>, std::vector<int>>> inter_frames;
    for (const auto& [key, t] : best) {
      const Candidate &a = cands[t.a], &b = cands[t.b];
      std::vector<int> fr;
      if (int(t.a) != exemplar[size_t(a.c.viseme)]) fr.push_back(a.frame);
      for (int f = a.frame + 1; f < b.frame; ++f) fr.push_back(f);
      if (int(t.b) != exemplar[size_t(b.c.viseme)]) fr.push_back(b.frame);
      fr.erase(std::unique(fr.begin(), fr.end()), fr.end());
      if (fr.empty()) continue;
      for (int f : fr) needed.insert(f);
      inter_frames.push_back({{a.c.viseme, b.c.viseme}, fr});
    }

    // ---- 6. Second pass: register the in-between frames.
    if (!check_only && !needed.empty()) {
      video.cap.release();
      video.open();
      int i = 0;
      for (; video.cap.read(frame) && i <= *needed.rbegin(); ++i) {
        if (!needed.count(i) || by_frame.count(i)) continue;
        progress("from-video: frame %d/%d (in-betweens)", i, frames_read);
        const cv::Mat w = layout->working_image(frame);
        const HeadRegistration reg = registrar->estimate(w);
        if (empty) writeWorkImage(shownPng(work, i), shownPerson(w, reg, *registrar, *empty));
        finish(registrar->registered(w, reg), i, {i});
      }
    }
    std::set<int> finished;
    for (size_t v = 0; v < nv; ++v) finished.insert(cands[size_t(exemplar[v])].frame);
    for (int f : needed)
      if (by_frame.count(f)) finished.insert(f);
    for (int f : finished) finish(cv::imread(rawPng(work, f)), f, {f});
    // Each exemplar's image: the mean of its frame and the frames that show
    // the same mouth (less noise for the flows; see still_mouth.h).
    std::vector<int> averaged(nv, 0);
    const std::vector<std::vector<int>> same_mouth =
        stillMouthFrames(exemplar_frame, exemplar_mouth, by_frame, mouth, median);
    for (size_t v = 0; v < nv; ++v) {
      const Candidate& c = cands[size_t(exemplar[v])];
      const std::vector<int>& same = same_mouth[v];
      averaged[v] = int(same.size());
      if (same.empty()) continue;
      std::vector<cv::Mat> imgs{cv::imread(rawPng(work, c.frame))};
      for (int f : same) imgs.push_back(cv::imread(rawPng(work, f)));
      cv::Mat mean8;
      meanImage(imgs).convertTo(mean8, CV_8UC3);
      std::vector<int> made_of{c.frame};
      made_of.insert(made_of.end(), same.begin(), same.end());
      finish(mean8, c.frame, made_of);
    }
    // ---- 6b. Expression layers over the rest viseme's image.
    // Into the work folder itself (its removal is of plain files only); the
    // builder reads the layers' names there and nothing else.
    const std::string expression_dir = work;
    size_t expression_layers = 0;
    if (expressions.enabled()) {
      if (map.silenceViseme() < 0)
        throw Error("the phone map has no silence viseme; expression layers share its rest mouth", map_path);
      progress("from-video: expression layers");
      const cv::Mat rest = cv::imread(framePng(work, cands[size_t(exemplar[size_t(map.silenceViseme())])].frame));
      expression_layers = expressions.writeLayers(recording, expression_dir, rest, plate, *layout, *registrar);
    }
    if (empty) {
      // Beside the expression layers, as `build --expressions DIR` reads them.
      writeWorkImage(expression_dir + "/head-mask.png", empty->matte);
      writeWorkImage(expression_dir + "/background.png", empty->background);
    }
    for (const auto& [pair, fr] : inter_frames) {
      IntermediateFrames f;
      f.from = map.visemes()[size_t(pair.first)];
      f.to = map.visemes()[size_t(pair.second)];
      for (int x : fr) f.paths.push_back(framePng(work, x));
      inter.push_back(f);
    }
    progressEnd();

    // ---- 7. Report and contact sheet.
    RecordingReport rep;
    rep.recording = recording;
    rep.fps = fps;
    rep.frames = frames_read;
    rep.frame_size = frame_size;
    rep.rotation = video.rotation;
    rep.layout = *layout;
    rep.reference_frame = reference_frame;
    rep.audio_seconds = double(audio.size()) / kRecordingAudioRate;
    for (size_t v = 0; v < nv; ++v) {
      const Candidate& c = cands[size_t(exemplar[v])];
      ReportedViseme r;
      r.viseme = map.visemes()[v];
      r.frame = c.frame;
      r.time_s = double(c.c.time_ns) * 1e-9;
      r.phone = alignment.timeline.phones[c.c.phone].name;
      r.candidates = count[v];
      r.usable = usable_count[v];
      r.reg = c.reg;
      r.averaged = averaged[v];
      r.warp_frame_px = toFramePixels(c.reg.warp, *layout);
      r.image = cv::imread(framePng(work, c.frame));
      rep.visemes.push_back(r);
    }
    for (const auto& p : alignment.timeline.phones)
      rep.phones.push_back({p.name, double(p.start_ns) * 1e-9, double(p.end_ns) * 1e-9});
    for (const auto& [pair, fr] : inter_frames)
      rep.transitions.push_back({map.visemes()[size_t(pair.first)], map.visemes()[size_t(pair.second)], fr});
    rep.expressions = expressions.reported();
    rep.expression_regions_found = expressions.regions().found;
    if (empty) {
      rep.head_mask_pixels = cv::countNonZero(empty->matte > 127);
      rep.background_differing_share = empty->differing_share;
    }
    rep.peak_rss_kb = peakRssKb();
    for (const auto& w : warnings) std::fprintf(stderr, "miketalk-model: warning: %s\n", w.c_str());

    if (check_only) {
      writeRecordingReport(rep, prefix);
      removeTree(work);
      std::printf(
          "%s: %d frames, 16 visemes chosen (check only, no model); report %s.json, contact sheet %s.png\n",
          recording.c_str(), frames_read, prefix.c_str(), prefix.c_str());
      return 0;
    }

    // ---- 8. The model, built into a temporary directory renamed at the end:
    // an interrupted run leaves no directory named OUTDIR.
    std::vector<VisemeImage> images;
    for (size_t v = 0; v < nv; ++v)
      images.push_back({map.visemes()[v], framePng(work, cands[size_t(exemplar[v])].frame)});
    BuildSettings s;
    s.threads = threads;
    s.flow_method = s.step_method = flow_method ? std::string(flow_method) : std::string(kRecordedFlowMethod);
    s.concat_min_displacement = concat_min;
    if (expression_layers > 0 || empty) {
      if (map.silenceViseme() < 0)
        throw Error("the phone map has no silence viseme; the head mask goes with its rest mouth", map_path);
      s.expressions_dir = expression_dir;
      s.rest_viseme = map.visemes()[size_t(map.silenceViseme())];
    }
    s.progress = [](size_t done, size_t total, const std::string& what) {
      progress("from-video: build [%zu/%zu] %s", done, total, what.c_str());
      if (done == total) progressEnd();
    };
    std::string partial = out + ".partial-XXXXXX";
    if (g_mkdtemp(partial.data()) == nullptr)
      throw Error("cannot create a folder beside the output", partial);
    removeOnSignal(partial);
    BuildSummary summary;
    try {
      summary = buildModel(images, map_path, inter, s, partial);
    } catch (...) {
      removeTree(partial);
      throw;
    }
    {
      // No interruption between the rename and forgetting the partial folder.
      std::lock_guard<std::mutex> g(cleanup().lock);
      if (g_rename(partial.c_str(), out.c_str()) != 0) {
        removeTree(partial);
        throw Error("cannot rename the finished model into place; does the output exist now?", out);
      }
      auto& d = cleanup().dirs;
      d.erase(std::remove(d.begin(), d.end(), partial), d.end());
    }
    rep.peak_rss_kb = peakRssKb();
    rep.concatenated = summary.concatenated;
    writeRecordingReport(rep, prefix);
    removeTree(work);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::string layers;
    for (const auto& e : rep.expressions)
      if (e.mask_pixels > 0) layers += (layers.empty() ? "" : ", ") + e.name;
    if (!layers.empty()) layers = "; expression layers: " + layers;
    std::printf(
        "%s: %zu visemes from %d frames, %zu flows (%zu concatenated through recorded frames), %.1f s%s; "
        "report %s.json, contact sheet %s.png\n",
        out.c_str(), nv, frames_read, summary.flows, summary.concatenated, seconds, layers.c_str(),
        prefix.c_str(), prefix.c_str());
  } catch (const Error& e) {
    progressEnd();
    if (!work.empty() && work.find("XXXXXX") == std::string::npos) removeTree(work);
    std::fprintf(stderr, "miketalk-model: %s\n", e.describe().c_str());
    return 1;
  }
  return 0;
}

}  // namespace miketalk
