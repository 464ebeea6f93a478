// SPDX-License-Identifier: LGPL-2.1-or-later
// Runs one gst-launch-1.0 pipeline as a user would write it, then decodes what
// it wrote and checks it: the video frame count is vismorph's planned count
// (from its miketalk/vismorph-plan messages, printed by gst-launch -m), every
// frame's PTS is k/F on the stream's one frame grid (every difference one
// frame, across utterances) to the container's time base, ffprobe's
// r_frame_rate is the framerate, audio and
// video start together and end within one frame, and the mouth moves with the
// voice (the lag that best lines up mouth motion in the decoded pixels with
// the decoded audio's energy is within one frame).
//
// Usage: check_pipeline --launch 'PIPELINE with @OUT@' --out FILE [--audio]
//        [--workdir DIR] [--series FILE] [--min-correlation R]
// --min-correlation: the floor of the mouth-vs-voice correlation (default 0.3;
// the thresholds' measurements are above the checks, near the end).
// --series writes the mouth-motion and voice-energy series ('frame mouth
// energy' lines), to measure the lag check's spread over texts (docs/lip-sync.md,
// "A/V sync").
// ffprobe gives the container's timestamps, ffmpeg decodes pixels and samples:
// a second implementation, apart from the GStreamer that wrote the file.
#include <glib/gstdio.h>
#include <gst/gst.h>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <map>
#include <numeric>
#include <sstream>
#include <string>
#include <vector>

namespace {

int failures = 0;

void check(bool ok, const std::string& what) {
  std::printf("%s: %s\n", ok ? "ok" : "FAIL", what.c_str());
  if (!ok) ++failures;
}

bool run(const std::vector<std::string>& argv, std::string* out) {
  std::vector<gchar*> args;
  for (const auto& a : argv) args.push_back(const_cast<gchar*>(a.c_str()));
  args.push_back(nullptr);
  gchar* sout = nullptr;
  gchar* serr = nullptr;
  gint status = 0;
  GError* error = nullptr;
  bool ok = g_spawn_sync(nullptr, args.data(), nullptr, G_SPAWN_SEARCH_PATH, nullptr, nullptr, &sout, &serr,
                         &status, &error);
  if (!ok) {
    std::printf("cannot run %s: %s\n", argv[0].c_str(), error->message);
    g_error_free(error);
    return false;
  }
  ok = g_spawn_check_wait_status(status, nullptr);
  if (out != nullptr) *out = sout != nullptr ? sout : "";
  if (!ok) std::printf("%s failed:\n%s\n%s\n", argv[0].c_str(), sout, serr);
  g_free(sout);
  g_free(serr);
  return ok;
}

struct Plan {
  guint64 running = 0;   // running time of the utterance's first frame
  guint64 duration = 0;  // its output duration
  gint64 frames = 0;
  int fps_n = 0, fps_d = 1;
};

std::vector<Plan> parsePlans(const std::string& out) {
  std::vector<Plan> plans;
  std::istringstream lines(out);
  std::string line;
  while (std::getline(lines, line)) {
    size_t at = line.find("miketalk/vismorph-plan");
    if (at == std::string::npos) continue;
    GstStructure* s = gst_structure_from_string(line.c_str() + at, nullptr);
    if (s == nullptr) continue;
    Plan p;
    gst_structure_get_uint64(s, "running-time", &p.running);
    gst_structure_get_uint64(s, "duration", &p.duration);
    gst_structure_get_int64(s, "frames", &p.frames);
    gst_structure_get_fraction(s, "framerate", &p.fps_n, &p.fps_d);
    plans.push_back(p);
    gst_structure_free(s);
  }
  return plans;
}

struct Rational {
  gint64 num = 0, den = 1;
};

struct Stream {
  std::string type;
  Rational time_base;
  int width = 0, height = 0;
  std::string r_frame_rate;
  std::vector<gint64> pts, duration;  // packets, in time base units
};

// ffprobe -of flat lines: streams_stream_0_codec_type="video",
// packets_packet_12_pts=3000 ...
std::vector<Stream> probe(const std::string& file) {
  std::string out;
  std::vector<Stream> streams;
  if (!run({"ffprobe", "-v", "error", "-show_entries",
            "stream=index,codec_type,time_base,r_frame_rate,width,height:packet=stream_index,pts,duration",
            "-of", "flat=s=_", file},
           &out))
    return streams;
  std::map<int, std::map<std::string, std::string>> packets;
  std::istringstream lines(out);
  std::string line;
  while (std::getline(lines, line)) {
    size_t eq = line.find('=');
    if (eq == std::string::npos) continue;
    std::string key = line.substr(0, eq), value = line.substr(eq + 1);
    if (!value.empty() && value.front() == '"') value = value.substr(1, value.size() - 2);
    int index = 0;
    char field[64] = {0};
    if (std::sscanf(key.c_str(), "streams_stream_%d_%63s", &index, field) == 2) {
      if (static_cast<int>(streams.size()) <= index) streams.resize(static_cast<size_t>(index) + 1);
      Stream& s = streams[static_cast<size_t>(index)];
      std::string f = field;
      if (f == "codec_type") s.type = value;
      if (f == "time_base")
        std::sscanf(value.c_str(), "%" G_GINT64_FORMAT "/%" G_GINT64_FORMAT, &s.time_base.num,
                    &s.time_base.den);
      if (f == "r_frame_rate") s.r_frame_rate = value;
      if (f == "width") s.width = std::atoi(value.c_str());
      if (f == "height") s.height = std::atoi(value.c_str());
    } else if (std::sscanf(key.c_str(), "packets_packet_%d_%63s", &index, field) == 2) {
      packets[index][field] = value;
    }
  }
  for (auto& [i, p] : packets) {
    int si = std::atoi(p["stream_index"].c_str());
    if (si < 0 || si >= static_cast<int>(streams.size()) || p["pts"] == "N/A") continue;
    streams[static_cast<size_t>(si)].pts.push_back(g_ascii_strtoll(p["pts"].c_str(), nullptr, 10));
    streams[static_cast<size_t>(si)].duration.push_back(
        p["duration"] == "N/A" ? 0 : g_ascii_strtoll(p["duration"].c_str(), nullptr, 10));
  }
  return streams;
}

// ns of `ticks` in time base tb.
double ticksToNs(gint64 ticks, Rational tb) { return static_cast<double>(ticks) * 1e9 * tb.num / tb.den; }

std::vector<unsigned char> readFile(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::vector<unsigned char>(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

double pearson(const std::vector<double>& a, const std::vector<double>& b) {
  size_t n = std::min(a.size(), b.size());
  if (n < 3) return 0;
  double ma = std::accumulate(a.begin(), a.begin() + n, 0.0) / n,
         mb = std::accumulate(b.begin(), b.begin() + n, 0.0) / n;
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < n; ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return saa > 0 && sbb > 0 ? sab / std::sqrt(saa * sbb) : 0;
}

// The correlation of mouth(k) with energy(k + lag) over the frames both have.
double correlationAt(const std::vector<double>& mouth, const std::vector<double>& energy, int lag) {
  std::vector<double> a, b;
  for (size_t k = 0; k < mouth.size(); ++k) {
    long j = static_cast<long>(k) + lag;
    if (j < 0 || j >= static_cast<long>(energy.size())) continue;
    a.push_back(mouth[k]);
    b.push_back(energy[static_cast<size_t>(j)]);
  }
  return pearson(a, b);
}

// The lag (frames) at which mouth(k) best matches energy(k + lag), |lag| <= max.
int bestLag(const std::vector<double>& mouth, const std::vector<double>& energy, int max_lag,
            double* best_r) {
  int best = 0;
  *best_r = -2;
  for (int lag = -max_lag; lag <= max_lag; ++lag) {
    double r = correlationAt(mouth, energy, lag);
    if (r > *best_r) {
      *best_r = r;
      best = lag;
    }
  }
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  gst_init(&argc, &argv);
  std::string launch, out, workdir = ".", series;
  double min_r = 0.3;
  bool audio = false;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--launch" && i + 1 < argc)
      launch = argv[++i];
    else if (a == "--out" && i + 1 < argc)
      out = argv[++i];
    else if (a == "--workdir" && i + 1 < argc)
      workdir = argv[++i];
    else if (a == "--audio")
      audio = true;
    else if (a == "--series" && i + 1 < argc)
      series = argv[++i];
    else if (a == "--min-correlation" && i + 1 < argc)
      min_r = g_ascii_strtod(argv[++i], nullptr);
  }
  if (launch.empty() || out.empty()) {
    std::printf(
        "usage: check_pipeline --launch 'PIPELINE with @OUT@' --out FILE [--audio] [--workdir DIR] "
        "[--series FILE] [--min-correlation R]\n");
    return 2;
  }
  for (size_t at; (at = launch.find("@OUT@")) != std::string::npos;) launch.replace(at, 5, out);
  g_unlink(out.c_str());

  // 1. The pipeline, verbatim, through gst-launch-1.0 (its argv split as a shell would).
  gchar** words = nullptr;
  GError* error = nullptr;
  if (!g_shell_parse_argv(launch.c_str(), nullptr, &words, &error)) {
    std::printf("bad pipeline: %s\n", error->message);
    return 2;
  }
  std::vector<std::string> cmd = {"gst-launch-1.0", "-m"};
  for (gchar** w = words; *w != nullptr; ++w) cmd.push_back(*w);
  g_strfreev(words);
  std::printf("running: gst-launch-1.0 %s\n", launch.c_str());
  std::string log;
  check(run(cmd, &log), "gst-launch-1.0 exits with 0");
  std::vector<Plan> plans = parsePlans(log);
  check(!plans.empty(), "vismorph posted its plan (" + std::to_string(plans.size()) + " utterance(s))");
  if (failures > 0) return 1;
  int fps_n = plans[0].fps_n, fps_d = plans[0].fps_d;
  gint64 planned = 0;
  for (const Plan& p : plans) planned += p.frames;

  // 2. The container's timestamps.
  std::vector<Stream> streams = probe(out);
  const Stream* v = nullptr;
  const Stream* a = nullptr;
  for (const Stream& s : streams) {
    if (s.type == "video" && v == nullptr) v = &s;
    if (s.type == "audio" && a == nullptr) a = &s;
  }
  check(v != nullptr, "the file has a video stream");
  check(!audio || a != nullptr, audio ? "the file has an audio stream" : "no audio stream wanted");
  if (failures > 0) return 1;
  std::vector<gint64> vpts = v->pts;
  std::sort(vpts.begin(), vpts.end());
  check(static_cast<gint64>(vpts.size()) == planned,
        "video frames: " + std::to_string(vpts.size()) + ", planned " + std::to_string(planned));

  // Frame k of the stream at k/F, whichever utterance it shows: relative to
  // the first frame, to within one tick of the time base (the muxer rounds).
  double tick_ns = ticksToNs(1, v->time_base);
  double worst = 0, worst_step = 0;
  for (size_t k = 0; k < vpts.size(); ++k) {
    const double expected = static_cast<double>(gst_util_uint64_scale(k, fps_d * GST_SECOND, fps_n));
    worst = std::max(worst, std::fabs(ticksToNs(vpts[k] - vpts[0], v->time_base) - expected));
    if (k > 0) {
      const double step = static_cast<double>(gst_util_uint64_scale(k, fps_d * GST_SECOND, fps_n) -
                                              gst_util_uint64_scale(k - 1, fps_d * GST_SECOND, fps_n));
      worst_step = std::max(worst_step, std::fabs(ticksToNs(vpts[k] - vpts[k - 1], v->time_base) - step));
    }
  }
  check(!vpts.empty() && worst <= tick_ns + 1, "every frame's PTS is k/F on one grid (worst error " +
                                                   std::to_string(worst / 1e6) + " ms, time base " +
                                                   std::to_string(v->time_base.num) + "/" +
                                                   std::to_string(v->time_base.den) + ")");
  check(worst_step <= tick_ns + 1,
        "every PTS difference is one frame (worst error " + std::to_string(worst_step / 1e6) + " ms)");
  const std::string rate_text = std::to_string(fps_n) + "/" + std::to_string(fps_d);
  check(v->r_frame_rate == rate_text, "ffprobe's r_frame_rate is " + v->r_frame_rate + ", want " + rate_text);

  double frame_ns = 1e9 * fps_d / fps_n;
  double v_start = ticksToNs(vpts.front(), v->time_base);
  gint64 last_dur = 0;
  for (size_t i = 0; i < v->pts.size(); ++i)
    if (v->pts[i] == vpts.back()) last_dur = v->duration[i];
  double v_end = ticksToNs(vpts.back() + last_dur, v->time_base);
  double planned_end = static_cast<double>(plans.back().running - plans[0].running + plans.back().duration);
  check(std::fabs((v_end - v_start) - planned_end) <= frame_ns,
        "video lasts the planned " + std::to_string(planned_end / 1e9) + " s (" +
            std::to_string((v_end - v_start) / 1e9) + " s)");
  if (!audio) return failures > 0 ? 1 : 0;

  std::vector<gint64> apts = a->pts;
  std::sort(apts.begin(), apts.end());
  double a_start = ticksToNs(apts.front(), a->time_base);
  gint64 a_last_dur = 0;
  for (size_t i = 0; i < a->pts.size(); ++i)
    if (a->pts[i] == apts.back()) a_last_dur = a->duration[i];
  double a_end = ticksToNs(apts.back() + a_last_dur, a->time_base);
  check(std::fabs(a_start - v_start) <= frame_ns / 2, "audio and video start together (audio " +
                                                          std::to_string((a_start - v_start) / 1e6) +
                                                          " ms after video)");
  check(std::fabs(a_end - v_end) <= frame_ns, "audio and video end within one frame (audio " +
                                                  std::to_string((a_end - v_end) / 1e6) + " ms after video)");

  // 3. Decoded pixels and samples: does the mouth move with the voice?
  std::string raw_v = workdir + "/decoded-video.gray", raw_a = workdir + "/decoded-audio.s16";
  const int rate = 16000;
  check(run({"ffmpeg", "-v", "error", "-y", "-i", out, "-map", "0:v:0", "-fps_mode", "passthrough", "-f",
             "rawvideo", "-pix_fmt", "gray", raw_v},
            nullptr) &&
            run({"ffmpeg", "-v", "error", "-y", "-i", out, "-map", "0:a:0", "-f", "s16le", "-ac", "1", "-ar",
                 std::to_string(rate), raw_a},
                nullptr),
        "ffmpeg decodes video and audio");
  std::vector<unsigned char> pixels = readFile(raw_v);
  std::vector<unsigned char> bytes = readFile(raw_a);
  size_t frame_size = static_cast<size_t>(v->width) * static_cast<size_t>(v->height);
  size_t frames = frame_size > 0 ? pixels.size() / frame_size : 0;
  check(frames == vpts.size(), "decoded " + std::to_string(frames) + " frames");
  if (frames < 10) return 1;
  // The living face moves the whole head (vismorph's head-motion: sway and
  // nods, docs/living-face.md): each frame is first brought back onto the
  // first by the rigid motion that best aligns them (OpenCV's ECC, the
  // rotation and translation a viewer's eye follows), so that what is
  // measured below is the mouth's own motion, not the head's.
  {
    cv::Mat first(v->height, v->width, CV_8UC1, pixels.data()), first_f;
    first.convertTo(first_f, CV_32F);
    for (size_t f = 1; f < frames; ++f) {
      cv::Mat frame(v->height, v->width, CV_8UC1, pixels.data() + f * frame_size), frame_f;
      frame.convertTo(frame_f, CV_32F);
      cv::Mat warp = cv::Mat::eye(2, 3, CV_32F);
      try {
        cv::findTransformECC(first_f, frame_f, warp, cv::MOTION_EUCLIDEAN,
                             cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-5), cv::noArray(),
                             5);
      } catch (const cv::Exception&) {
        continue;  // no alignment found: the frame is measured as it is
      }
      cv::Mat aligned;
      cv::warpAffine(frame, aligned, warp, frame.size(), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                     cv::BORDER_REPLICATE);
      aligned.copyTo(frame);
    }
  }
  // The mouth: the pixels of the lower half that change most over the video. Its motion per
  // frame: how far it is from the first frame (the silence viseme at rest).
  std::vector<double> mean(frame_size, 0), var(frame_size, 0);
  for (size_t f = 0; f < frames; ++f)
    for (size_t i = 0; i < frame_size; ++i) mean[i] += pixels[f * frame_size + i];
  for (double& m : mean) m /= static_cast<double>(frames);
  for (size_t f = 0; f < frames; ++f)
    for (size_t i = 0; i < frame_size; ++i) {
      double d = pixels[f * frame_size + i] - mean[i];
      var[i] += d * d;
    }
  // Only the lower half of the frame: the living face's blinks, glances and
  // brows change the eyes and brows, in the upper half, as much as speech
  // changes the mouth, and not with the voice.
  const size_t mouth_from = static_cast<size_t>(v->height / 2) * static_cast<size_t>(v->width);
  double max_var = *std::max_element(var.begin() + static_cast<std::ptrdiff_t>(mouth_from), var.end());
  std::vector<size_t> mouth_pixels;
  for (size_t i = mouth_from; i < frame_size; ++i)
    if (var[i] >= 0.25 * max_var) mouth_pixels.push_back(i);
  std::vector<double> mouth(frames, 0), energy(frames, 0);
  for (size_t f = 0; f < frames; ++f) {
    double sum = 0;
    for (size_t i : mouth_pixels)
      sum += std::fabs(static_cast<double>(pixels[f * frame_size + i]) - pixels[i]);
    mouth[f] = sum / static_cast<double>(mouth_pixels.size());
  }
  const auto* samples = reinterpret_cast<const int16_t*>(bytes.data());
  size_t nsamples = bytes.size() / 2;
  for (size_t f = 0; f < frames; ++f) {
    // Frame f's interval, in the decoded audio's samples.
    double t0 = ticksToNs(vpts[f], v->time_base) - a_start;
    double t1 = f + 1 < frames ? ticksToNs(vpts[f + 1], v->time_base) - a_start : t0 + frame_ns;
    size_t s0 = static_cast<size_t>(std::max(0.0, t0 * rate / 1e9)),
           s1 = static_cast<size_t>(std::max(0.0, t1 * rate / 1e9));
    double e = 0;
    size_t cnt = 0;
    for (size_t s = s0; s < s1 && s < nsamples; ++s, ++cnt) e += static_cast<double>(samples[s]) * samples[s];
    energy[f] = cnt > 0 ? std::sqrt(e / static_cast<double>(cnt)) : 0;
  }
  if (!series.empty()) {
    std::ofstream f(series);
    for (size_t k = 0; k < frames; ++k) f << k << ' ' << mouth[k] << ' ' << energy[k] << '\n';
    check(static_cast<bool>(f), "the series are written to " + series);
  }
  double r = 0;
  int lag = bestLag(mouth, energy, 8, &r);
  std::printf("mouth region: %zu pixels; mouth motion vs voice energy: best lag %d frame(s), r = %.3f\n",
              mouth_pixels.size(), lag, r);
  // The whole curve, to see how clear the peak is, and the lags whose
  // correlation is within 0.05 of the best: one or two on a clear peak, a
  // span of three or more on a flat one (the measure does not resolve the
  // lag there; below).
  std::printf("correlation by lag -4..+4:");
  for (int l = -4; l <= 4; ++l) std::printf(" %.3f", correlationAt(mouth, energy, l));
  int near_from = lag, near_to = lag;
  for (int l = -8; l <= 8; ++l) {
    if (correlationAt(mouth, energy, l) >= r - 0.05)
      near_from = std::min(near_from, l), near_to = std::max(near_to, l);
  }
  std::printf("; within 0.05 of the best: lags %d..%d\n", near_from, near_to);
  // The thresholds against measurements (at eaf37bf, 2026-12-22, with --series and the line above;
  // docs/lip-sync.md, "A/V sync"). Nine Festival sentences of 3.9-6.1 s (the pipeline tests' texts
  // among them) at coarticulation 0, 0.5 and 1, mp4 + AAC, 27 runs: best lag +1 frame in 26, 0 in 1
  // (the parabolic centre of the peak +0.30 to +1.29 frames; the pipeline texts +0.72 to +0.89, webm +
  // Opus -0.33); r 0.43-0.72, the pipeline texts at the default 0.535-0.576. Three runs of pipeline-2
  // gave the same figures to the digit (pipeline-4: 0.576 and, in the full suite, 0.575), and x264enc
  // threads=1 (another machine's thread count) moved r by <= 0.001.
  // - r: what a mouth not moving with this voice gives: the mouth of one of those sentences against
  //   another's voice (72 pairs) r median 0.20, p90 0.31, largest 0.38, and 6 of the 72 pass r >= 0.3
  //   with a lag within one frame, none r >= 0.4; the head's motion left in (no ECC) 0.06, the eyes in
  //   the mouth region 0.17-0.18 (docs/living-face.md). Real speech through speechalign (another voice,
  //   an aligner's timing; pipeline-speechalign-transcripts' 12 clips) reads 0.386-0.731, hence the
  //   default 0.3, 0.086 under its lowest; the Festival pipelines ask for 0.4, 0.13 under their lowest.
  // - lag: within one frame passes a peak centred in (-1.5, 1.5); the pipeline texts sit 0.6 frames or
  //   more inside it (the nine sentences at any coarticulation: 0.21 or more). The measure's own lag
  //   is about +1 (the mouth opens before the sound; each frame's energy window starts at its PTS), so
  //   the check catches the voice one frame later or three frames earlier than vismorph sends it (the
  //   series shifted: +2, -2 on every sentence). The window is not centred on the measure's own +1
  //   on purpose: that own lag is +1 for Festival's voice through x264 + AAC (centres +0.30 to
  //   +1.29) but 0 through VP8 + Opus (-0.33) and for real speech through speechalign (0), and
  //   (-1.5, 1.5) holds all of them, 0.2 inside at each end; centred on +1, (-0.5, 2.5), webm's
  //   -0.33 would sit 0.17 from failing. So it is stricter on a late voice (fails at +1 frame, 33 ms)
  //   than on an early one (fails at -3, 100 ms), where viewers are the other way round (ITU-R
  //   BT.1359: detectable at 45 ms early, 125 ms late); the measure's resolution, one frame and a
  //   codec-dependent own lag, does not allow a tighter early side.
  // - a short phrase: the check is the same, and fails where the curve has no peak. Measured here
  //   (2026-12-22, this check's pipeline-2 form, default coarticulation), the lag and the lags within
  //   0.05 of its r: "Hello world" (32 frames) +3, 1..4 (r 0.78, 0.82, 0.82, 0.80 at +1..+4: one
  //   voiced stretch, one bump of mouth against one of energy); "Maybe you were all alone in a room."
  //   (58) +1 but 0..3, flat (it read +2 at coarticulation 0); "The cat sat on the mat by the door."
  //   (72) +1, 1..2 (+2 only 0.011 under); "Bob bought a big map." (45) +1, 1..1; "Peter picked a peck
  //   of pickled peppers in May." (90) +1, 1..1; the recording script (131) +1, 1..1. So length is
  //   not what matters but how many separate openings and closings the text has, and a flat curve
  //   gives a lag that is the bump's shape, not an offset. Failing there is right for a check: it
  //   cannot vouch for a sync it cannot measure, and passing would hide that; the failure says the
  //   peak is flat, so that it is not read as an offset. A flat peak whose best lag is within the
  //   window passes as before (pipeline-speechalign-transcripts' goforward clip, 2.8 s of real
  //   speech: +1, lags 0..2, with both aligners; its other clips 0..0 or 0..1). No test gives the
  //   check a phrase it fails on: pipeline-1 ("Hello world") checks no audio, the others speak
  //   sentences with clear peaks.
  // - the estimator check: every run above saw the voice moved 4 frames later as exactly 4.
  char floor_text[32];
  std::snprintf(floor_text, sizeof floor_text, "%.2f", min_r);
  check(r >= min_r,
        "the mouth moves with the voice (correlation " + std::to_string(r) + " >= " + floor_text + ")");
  const std::string flat = std::abs(lag) > 1 && near_to - near_from >= 2
                               ? "; the correlation's peak is flat (lags " + std::to_string(near_from) +
                                     ".." + std::to_string(near_to) +
                                     " within 0.05 of its r): the text does not resolve the "
                                     "lag; give several sentences"
                               : "";
  check(std::abs(lag) <= 1, "A/V offset from pixels and samples within one frame (" + std::to_string(lag) +
                                " frames; positive: the voice comes later" + flat + ")");
  // The estimator itself: shifting the audio by 4 frames must show as 4.
  std::vector<double> shifted(energy.size(), 0);
  for (size_t f = 4; f < energy.size(); ++f) shifted[f] = energy[f - 4];
  double r2 = 0;
  int lag2 = bestLag(mouth, shifted, 8, &r2);
  check(std::abs(lag2 - (lag + 4)) <= 1,
        "the offset measure sees the audio moved 4 frames later as " + std::to_string(lag2 - lag) + " (+-1)");
  g_unlink(raw_v.c_str());
  g_unlink(raw_a.c_str());
  return failures > 0 ? 1 : 0;
}
