// SPDX-License-Identifier: LGPL-2.1-or-later
// miketalk-coart: samples the coarticulation model (lib/timeline/
// coarticulation.h) at a frame rate over a Festival utterance and measures
// over-articulation beside the pairwise plan (coarticulation 0): the mouth's
// path length per second and its largest per-frame motion, in the synthetic
// subject's articulation space (each frame's pose is sum_k w_k pose(viseme_k),
// the pose the multi-way morph renders), and how many closures and tucks
// show at weight 1 (docs/lip-sync.md, "Coarticulation").
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

#include "common/data_dir.h"
#include "common/error.h"
#include "synth/synthetic_face.h"
#include "timeline/coarticulation.h"
#include "timeline/timeline_text.h"
#include "timeline/viseme_targets.h"

namespace {

using namespace miketalk;

const char kUsage[] =
    "usage: miketalk-coart LABELS.lab [--rate HZ] [--fps N] [--dominance FILE] [--csv OUT.csv]\n"
    "  LABELS.lab: Festival segment labels (utt.save.segs); --rate: the audio's rate (default 16000)\n"
    "  --fps: frame rate sampled (default 30); --dominance: the data (default "
    "<datadir>/phonemaps/radio.dominance)\n"
    "  --csv: per frame, time and the (viseme, weight) lists of both plans\n";

struct Measure {
  double path = 0, jawPath = 0, maxStep = 0, maxJawStep = 0;
  int64_t maxStepFrame = 0;
};

std::vector<float> pose(const PhoneMap& map, const std::vector<WeightedViseme>& w) {
  std::vector<float> p(sizeof(synth::Articulation) / sizeof(float), 0.f);
  for (const WeightedViseme& e : w) {
    const synth::Articulation& a = synth::visemeArticulation(map.visemes()[size_t(e.viseme)]);
    const float* q = &a.jaw_open;
    for (size_t k = 0; k < p.size(); ++k) p[k] += float(e.weight) * q[k];
  }
  return p;
}

std::string listText(const PhoneMap& map, const std::vector<WeightedViseme>& w) {
  std::string s;
  for (const WeightedViseme& e : w) {
    char buf[48];
    std::snprintf(buf, sizeof buf, "%s%s:%.3f", s.empty() ? "" : " ", map.visemes()[size_t(e.viseme)].c_str(),
                  e.weight);
    s += buf;
  }
  return s;
}

int run(int argc, char** argv) {
  std::string labels, dominance, csv;
  int rate = 16000, fps = 30;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    auto value = [&]() -> std::string {
      if (k + 1 >= argc) throw Error("The option needs a value.", a);
      return argv[++k];
    };
    if (a == "--rate")
      rate = std::stoi(value());
    else if (a == "--fps")
      fps = std::stoi(value());
    else if (a == "--dominance")
      dominance = value();
    else if (a == "--csv")
      csv = value();
    else if (a == "--help" || a == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (!a.empty() && a[0] == '-')
      throw Error("Unknown option; see miketalk-coart --help.", a);
    else
      labels = a;
  }
  if (labels.empty()) {
    std::fputs(kUsage, stderr);
    return 2;
  }
  if (fps < 1 || fps > 240) throw Error("--fps takes 1 to 240.", std::to_string(fps));
  std::ifstream in(labels);
  if (!in) throw Error("Cannot read the label file.", labels);
  std::stringstream text;
  text << in.rdbuf();
  UtteranceTimeline u = parseFestivalLabels(text.str(), labels, rate, -1);
  const PhoneMap map = PhoneMap::load(phoneMapPath("radio"));
  checkTimeline(u, map);
  const DominanceTable table =
      DominanceTable::load(dominance.empty() ? dominancePath("radio") : dominance, map);
  const Coarticulation coart(u, map, table);
  for (const std::string& w : coart.warnings()) std::fprintf(stderr, "warning: %s\n", w.c_str());

  const int64_t duration = u.duration_ns();
  const int64_t frames = int64_t((__int128(duration) * fps) / 1000000000) + 1;
  const int64_t half = 1000000000 / (2 * int64_t(fps));
  std::FILE* out = csv.empty() ? nullptr : std::fopen(csv.c_str(), "w");
  if (!csv.empty() && !out) throw Error("Cannot write the CSV file.", csv);
  if (out) std::fprintf(out, "frame,time_ns,pairwise,coarticulated\n");
  Measure m0, m1;
  std::vector<float> prev0, prev1;
  std::vector<std::vector<WeightedViseme>> shown0, shown1;
  for (int64_t f = 0; f < frames; ++f) {
    const int64_t t = int64_t((__int128(f) * 1000000000) / fps);
    // Pairwise: the frame nearest a target shows it exactly, as the plan snaps closures.
    std::vector<WeightedViseme> w0 = coart.pairwiseAt(t);
    for (const CoarticulationTarget& c : coart.targets())
      if (c.params.must_reach && c.centre_ns >= t - half && c.centre_ns < t + half) w0 = {{c.viseme, 1.0}};
    const std::vector<WeightedViseme> w1 = coart.atFrame(t, half);
    shown0.push_back(w0);
    shown1.push_back(w1);
    if (out)
      std::fprintf(out, "%lld,%lld,%s,%s\n", (long long)f, (long long)t, listText(map, w0).c_str(),
                   listText(map, w1).c_str());
    const std::vector<float> p0 = pose(map, w0), p1 = pose(map, w1);
    auto step = [&](Measure& m, const std::vector<float>& prev, const std::vector<float>& p) {
      if (prev.empty()) return;
      double d = 0;
      for (size_t k = 0; k < p.size(); ++k) d += double(p[k] - prev[k]) * double(p[k] - prev[k]);
      d = std::sqrt(d);
      const double jaw = std::fabs(double(p[0] - prev[0]));
      m.path += d;
      m.jawPath += jaw;
      if (d > m.maxStep) {
        m.maxStep = d;
        m.maxStepFrame = f;
      }
      m.maxJawStep = std::max(m.maxJawStep, jaw);
    };
    step(m0, prev0, p0);
    step(m1, prev1, p1);
    prev0 = p0;
    prev1 = p1;
  }
  if (out) std::fclose(out);
  // Closures (p) and tucks (f) shown: a frame at weight 1 on the frame nearest each.
  auto countShown = [&](const std::vector<std::vector<WeightedViseme>>& shown, const char* viseme,
                        int& expected) {
    const int v = map.visemeIndex(viseme);
    int ok = 0;
    expected = 0;
    for (const CoarticulationTarget& c : coart.targets()) {
      if (c.viseme != v) continue;
      ++expected;
      const int64_t f = (int64_t((__int128(c.centre_ns) * fps + 500000000) / 1000000000));
      if (f < int64_t(shown.size()) && shown[size_t(f)].size() == 1 && shown[size_t(f)][0].viseme == v) ++ok;
    }
    return ok;
  };
  int nP = 0, nF = 0;
  const int p0 = countShown(shown0, "p", nP), p1 = countShown(shown1, "p", nP);
  const int f0 = countShown(shown0, "f", nF), f1 = countShown(shown1, "f", nF);
  const double seconds = double(duration) * 1e-9;
  std::printf("%s: %zu phones, %.2f s, %lld frames at %d fps, %s\n\n", labels.c_str(), u.phones.size(),
              seconds, (long long)frames, fps, table.source().c_str());
  std::printf("%-22s %14s %14s %14s %14s %12s %12s\n", "plan", "path /s", "jaw path /s", "max step",
              "max jaw step", "closures", "tucks");
  std::printf("%-22s %14.3f %14.3f %14.3f %14.3f %7d/%-4d %7d/%-4d\n", "pairwise (coart. 0)",
              m0.path / seconds, m0.jawPath / seconds, m0.maxStep, m0.maxJawStep, p0, nP, f0, nF);
  std::printf("%-22s %14.3f %14.3f %14.3f %14.3f %7d/%-4d %7d/%-4d\n", "coarticulated", m1.path / seconds,
              m1.jawPath / seconds, m1.maxStep, m1.maxJawStep, p1, nP, f1, nF);
  std::printf("\nratio coarticulated / pairwise: path %.3f, max step %.3f\n", m1.path / m0.path,
              m1.maxStep / m0.maxStep);
  std::printf(
      "units: the synthetic subject's articulation parameters (9, each 0..1 or -1..1; Euclidean); jaw: "
      "jaw_open.\n"
      "closures/tucks: p and f targets shown alone (weight 1) on the frame nearest their centre.\n");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const miketalk::Error& e) {
    std::fprintf(stderr, "miketalk-coart: %s\n", e.describe().c_str());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "miketalk-coart: %s\n", e.what());
    return 1;
  }
}
