// SPDX-License-Identifier: LGPL-2.1-or-later
// miketalk-plan: the frame plan of one utterance (docs/lip-sync.md), as a
// table and optionally a picture.
#include <glib.h>

#include <cstdio>
#include <map>
#include <memory>
#include <sstream>
#include <string>

#include "common/data_dir.h"
#include "common/error.h"
#include "model/face_model.h"
#include "model/phone_map_binding.h"
#include "phones/phone_map.h"
#include "coart_report.h"
#include "contact_sheet.h"
#include "motion_report.h"
#include "plan_picture.h"
#include "timeline/coarticulated_plan.h"
#include "timeline/coarticulation.h"
#include "timeline/frame_plan.h"
#include "timeline/timeline_text.h"
#include "audio/segment_stretcher.h"
#include "wav_file.h"
#include "weights_picture.h"

namespace {

using miketalk::Error;

struct Options {
  gboolean labels = FALSE;
  gint rate = 0;
  gint64 samples = -1;
  gchar* fps = nullptr;
  // vismorph's defaults (docs/lip-sync.md); the paper's mode is -d 3 --schedule linear.
  gdouble max_displacement = 0.0;
  gchar* schedule = nullptr;
  gdouble shutter = 0.0;
  gboolean motion = FALSE;
  gdouble max_stretch = 0.0;
  gchar* model = nullptr;
  gchar* max_disp_file = nullptr;
  gdouble max_disp = -1.0;
  gchar* phone_map = nullptr;
  gboolean frames = FALSE;
  gchar* picture = nullptr;
  gchar* title = nullptr;
  gchar* write_timeline = nullptr;
  gchar** stretch_wav = nullptr;
  gchar* segments = nullptr;
  gdouble coarticulation = 0.5;  // vismorph's default
  gchar* dominance = nullptr;
  gchar* weights = nullptr;
  gchar* contact_sheet = nullptr;
};

std::string readFile(const std::string& path) {
  gchar* contents = nullptr;
  gsize length = 0;
  GError* error = nullptr;
  if (!g_file_get_contents(path.c_str(), &contents, &length, &error)) {
    const std::string message = error->message;
    g_error_free(error);
    throw Error("cannot read the file (" + message + ")", path);
  }
  std::string text(contents, length);
  g_free(contents);
  return text;
}

void parseFps(const std::string& text, miketalk::FramePlanSettings& s) {
  int n = 0, d = 1;
  char extra = 0;
  const int got = std::sscanf(text.c_str(), "%d/%d%c", &n, &d, &extra);
  if (got < 1 || got > 2 || n <= 0 || d <= 0) {
    throw Error("--fps takes a frame rate such as 30 or 30000/1001", text);
  }
  s.fps_n = n;
  s.fps_d = d;
}

// "from to px" lines with viseme names ('*' matches any); later lines win.
// Comments start with ';' ('#' is the silence viseme's name).
miketalk::MaxDisplacementFn displacementFile(const std::string& path, const miketalk::PhoneMap& map) {
  const std::string text = readFile(path);
  const int n = static_cast<int>(map.visemes().size());
  auto table = std::make_shared<std::vector<double>>(static_cast<size_t>(n * n), -1.0);
  std::istringstream in(text);
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.find(';') != std::string::npos) line.resize(line.find(';'));
    std::istringstream words(line);
    std::string from, to, rest;
    double px = 0;
    if (!(words >> from)) continue;
    if (!(words >> to >> px) || (words >> rest) || px < 0) {
      throw Error("expected '<from viseme> <to viseme> <pixels>'", path + ":" + std::to_string(number));
    }
    auto indices = [&](const std::string& name) {
      std::vector<int> v;
      if (name == "*") {
        for (int i = 0; i < n; ++i) v.push_back(i);
      } else if (map.visemeIndex(name) >= 0) {
        v.push_back(map.visemeIndex(name));
      } else {
        throw Error("'" + name + "' is not a viseme of the phone map", path + ":" + std::to_string(number));
      }
      return v;
    };
    for (int i : indices(from)) {
      for (int j : indices(to)) (*table)[static_cast<size_t>(i * n + j)] = px;
    }
  }
  return [table, n, path, map](int i, int j) {
    const double v = (*table)[static_cast<size_t>(i * n + j)];
    if (v < 0) {
      throw Error("no displacement for '" + map.visemes()[i] + "' -> '" + map.visemes()[j] +
                      "'; add a line (or '* * px')",
                  path);
    }
    return v;
  };
}

std::string ms(int64_t samples, int rate) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", 1000.0 * static_cast<double>(samples) / rate);
  return b;
}

void printPlan(const miketalk::FramePlan& plan, const miketalk::FramePlan& plain,
               const miketalk::PhoneMap& map, const std::string& source, double max_disp, bool frames) {
  const auto& v = map.visemes();
  const int rate = plan.sample_rate;
  std::printf("utterance: %ld samples at %d Hz (%s ms) -> %ld samples (%s ms); %zu frames at %d/%d fps\n",
              static_cast<long>(plan.input_samples), rate, ms(plan.input_samples, rate).c_str(),
              static_cast<long>(plan.output_samples), ms(plan.output_samples, rate).c_str(),
              plan.frames.size(), plan.fps_n, plan.fps_d);
  std::printf("max displacement %.2f px per frame; displacements from %s\n\n", max_disp, source.c_str());
  std::printf("%4s %-5s %-5s %9s %8s %9s %8s %7s %8s %6s %6s  %s\n", "seg", "from", "to", "in_start",
              "in_len", "out_start", "out_len", "stretch", "disp_px", "frames", "dframes", "note");
  int transitions = 0, displaced = 0, closures = 0;
  for (size_t i = 0; i < plan.segments.size(); ++i) {
    const auto& s = plan.segments[i];
    const bool hold = s.from_viseme == s.to_viseme;
    transitions += hold ? 0 : 1;
    const bool by_disp = s.out_samples - s.closure_samples > s.in_samples;
    displaced += by_disp ? 1 : 0;
    closures += s.closure_samples > 0 ? 1 : 0;
    std::string note = hold ? "hold" : "";
    if (by_disp) note += "oversampled";
    if (s.closure_samples > 0)
      note += std::string(note.empty() ? "" : ", ") + "closure +" + std::to_string(s.closure_samples);
    std::printf("%4zu %-5s %-5s %9ld %8ld %9ld %8ld %7.3f %8.1f %6ld %+6ld  %s\n", i,
                v[s.from_viseme].c_str(), v[s.to_viseme].c_str(), static_cast<long>(s.in_start),
                static_cast<long>(s.in_samples), static_cast<long>(s.out_start),
                static_cast<long>(s.out_samples),
                static_cast<double>(s.out_samples) / static_cast<double>(s.in_samples), s.max_displacement,
                static_cast<long>(s.frame_count),
                static_cast<long>(s.frame_count - plain.segments[i].frame_count), note.c_str());
  }
  const int64_t added = plan.output_samples - plan.input_samples;
  std::printf("\n%d of %d transitions oversampled for displacement, %d lengthened for a closed-lip frame;\n",
              displaced, transitions, closures);
  std::printf("audio +%ld samples (+%s ms, +%.1f%%); frames %zu -> %zu\n", static_cast<long>(added),
              ms(added, rate).c_str(),
              100.0 * static_cast<double>(added) / static_cast<double>(plan.input_samples),
              plain.frames.size(), plan.frames.size());
  int snapped = 0;
  for (const auto& f : plan.frames) snapped += f.closed_lip ? 1 : 0;
  for (const auto& t : plan.targets) {
    if (std::find(plan.closed_lip_visemes.begin(), plan.closed_lip_visemes.end(), t.viseme) ==
        plan.closed_lip_visemes.end())
      continue;
    std::printf("closed-lip target '%s' at output sample %ld: frame %ld (%ld)\n", v[t.viseme].c_str(),
                static_cast<long>(t.out_sample), static_cast<long>(t.frame),
                static_cast<long>(plan.frameSample(t.frame)));
  }
  if (snapped > 0) std::printf("%d frame(s) snapped to a closed-lip viseme\n", snapped);
  if (!frames) return;
  std::printf("\n%6s %10s %4s %-5s %-5s %8s  %s\n", "frame", "time_ns", "seg", "from", "to", "alpha", "note");
  for (size_t k = 0; k < plan.frames.size(); ++k) {
    const auto& f = plan.frames[k];
    std::printf("%6zu %10ld %4d %-5s %-5s %8.5f  %s\n", k,
                static_cast<long>(plan.frameTimeNs(static_cast<int64_t>(k))), f.segment,
                v[f.from_viseme].c_str(), v[f.to_viseme].c_str(), f.alpha, f.closed_lip ? "closed-lip" : "");
  }
}

// Applies the plan's stretch to the utterance's wave, so it can be heard.
void stretchWave(const miketalk::FramePlan& plan, gchar** paths) {
  if (g_strv_length(paths) != 2)
    throw Error("--stretch-wav is given twice: the input wave, then the output wave");
  int rate = 0;
  const std::vector<int16_t> in = miketalk::readWav16(paths[0], &rate);
  if (rate != plan.sample_rate || static_cast<int64_t>(in.size()) != plan.input_samples) {
    throw Error("the wave has " + std::to_string(in.size()) + " samples at " + std::to_string(rate) +
                    " Hz but the timeline " + std::to_string(plan.input_samples) + " at " +
                    std::to_string(plan.sample_rate) + " Hz",
                paths[0]);
  }
  std::vector<miketalk::StretchRequest> requests;
  for (const auto& s : plan.segments) requests.push_back({s.in_samples, s.out_samples});
  miketalk::SegmentStretcher stretcher(rate);
  std::vector<int16_t> out;
  stretcher.stretch(in, requests, out);
  miketalk::writeWav16(paths[1], out, rate);
  std::printf("stretched audio: %s (%zu samples)\n", paths[1], out.size());
}

int run(int argc, char** argv) {
  Options o;
  GOptionEntry entries[] = {
      {"labels", 'l', 0, G_OPTION_ARG_NONE, &o.labels,
       "FILE is a Festival label file (utt.save.segs); needs --rate", nullptr},
      {"rate", 'r', 0, G_OPTION_ARG_INT, &o.rate, "sample rate of the audio (with --labels)", "HZ"},
      {"samples", 's', 0, G_OPTION_ARG_INT64, &o.samples,
       "length of the audio (with --labels; default: the last label's end)", "N"},
      {"fps", 'f', 0, G_OPTION_ARG_STRING, &o.fps, "frame rate (default 30/1)", "N[/D]"},
      {"max-displacement", 'd', 0, G_OPTION_ARG_DOUBLE, &o.max_displacement,
       "largest displacement per frame in px (default 0 = no oversampling, as vismorph; the paper: 3)", "PX"},
      {"schedule", 0, 0, G_OPTION_ARG_STRING, &o.schedule,
       "alpha schedule: cubic (continuous speed, default) or linear (the paper's eq. 10)", "NAME"},
      {"shutter", 0, 0, G_OPTION_ARG_DOUBLE, &o.shutter,
       "exposure as a fraction of the frame period, for the motion report (default 0, as vismorph; 0.5 is "
       "film's 180 degrees)",
       "F"},
      {"motion", 0, 0, G_OPTION_ARG_NONE, &o.motion,
       "report the speed jumps at the targets and the motion no exposure covers", nullptr},
      {"max-stretch", 0, 0, G_OPTION_ARG_DOUBLE, &o.max_stretch,
       "largest out/in ratio of one segment (0 = none)", "X"},
      {"model", 'm', 0, G_OPTION_ARG_FILENAME, &o.model,
       "face model whose maximal displacements and phone map to use (default: the default model)", "DIR"},
      {"max-disp-file", 0, 0, G_OPTION_ARG_FILENAME, &o.max_disp_file,
       "maximal displacements as '<from> <to> <px>' lines ('*' = any viseme, ';' comments) instead of a "
       "model",
       "FILE"},
      {"max-disp", 0, 0, G_OPTION_ARG_DOUBLE, &o.max_disp, "one maximal displacement for every transition",
       "PX"},
      {"phone-map", 'p', 0, G_OPTION_ARG_STRING, &o.phone_map,
       "phone map, a name under the data dir or a path (default radio; a model brings its own)", "MAP"},
      {"frames", 0, 0, G_OPTION_ARG_NONE, &o.frames, "also list every frame", nullptr},
      {"coarticulation", 'c', 0, G_OPTION_ARG_DOUBLE, &o.coarticulation,
       "how much the dominance model blends the visemes, 0 (the pairwise plan) to 1 (default 0.5, as "
       "vismorph): reported beside the pairwise plan",
       "X"},
      {"dominance", 0, 0, G_OPTION_ARG_FILENAME, &o.dominance,
       "dominance data (default <datadir>/phonemaps/<phone set>.dominance)", "FILE"},
      {"weights", 'w', 0, G_OPTION_ARG_FILENAME, &o.weights,
       "draw each frame's viseme weights under the phones into a PNG, coarticulated and pairwise", "OUT.png"},
      {"contact-sheet", 0, 0, G_OPTION_ARG_FILENAME, &o.contact_sheet,
       "render every frame's mouth with the model, pairwise above coarticulated, into a PNG", "OUT.png"},
      {"picture", 'o', 0, G_OPTION_ARG_FILENAME, &o.picture, "draw the plan into a PNG", "OUT.png"},
      {"title", 0, 0, G_OPTION_ARG_STRING, &o.title, "title of the picture", "TEXT"},
      {"write-timeline", 0, 0, G_OPTION_ARG_FILENAME, &o.write_timeline,
       "write the utterance in the timeline format (e.g. to convert labels)", "OUT"},
      {"segments", 0, 0, G_OPTION_ARG_FILENAME, &o.segments,
       "write 'in_start in_samples out_start out_samples' per segment (for measure-plan-stretch)", "OUT"},
      {"stretch-wav", 0, 0, G_OPTION_ARG_FILENAME_ARRAY, &o.stretch_wav,
       "stretch the utterance's audio as planned: --stretch-wav IN.wav --stretch-wav OUT.wav", "WAV"},
      {nullptr, 0, 0, G_OPTION_ARG_NONE, nullptr, nullptr, nullptr}};
  GOptionContext* context = g_option_context_new("FILE - the frame plan of an utterance");
  g_option_context_set_description(
      context,
      "FILE is a timeline: 'rate <Hz>', 'samples <N>', then '<phone> <start_ns> <end_ns>' lines\n"
      "(docs/lip-sync.md). Maximal displacements come from --max-disp-file, --max-disp, --model or\n"
      "the default model, in that order.\n");
  g_option_context_add_main_entries(context, entries, nullptr);
  GError* error = nullptr;
  const gboolean parsed = g_option_context_parse(context, &argc, &argv, &error);
  g_option_context_free(context);
  if (!parsed) {
    std::fprintf(stderr, "miketalk-plan: %s (see --help)\n", error->message);
    g_error_free(error);
    return 2;
  }
  if (argc != 2) {
    std::fprintf(stderr, "miketalk-plan: give one timeline FILE (see --help)\n");
    return 2;
  }
  const std::string input = argv[1];

  miketalk::FramePlanSettings settings;
  if (o.fps) parseFps(o.fps, settings);
  settings.max_displacement = o.max_displacement;
  settings.max_stretch = o.max_stretch;
  const std::string schedule = o.schedule ? o.schedule : "cubic";
  if (schedule == "cubic") {
    settings.schedule = miketalk::AlphaSchedule::kMonotoneCubic;
  } else if (schedule == "linear") {
    settings.schedule = miketalk::AlphaSchedule::kLinear;
  } else {
    throw Error("--schedule takes cubic or linear", schedule);
  }
  if (!(o.shutter >= 0.0 && o.shutter <= 1.0)) throw Error("--shutter takes a fraction in [0, 1]");

  miketalk::UtteranceTimeline utterance =
      o.labels ? miketalk::parseFestivalLabels(readFile(input), input, o.rate, o.samples)
               : miketalk::parseTimelineText(readFile(input), input);
  if (o.write_timeline &&
      !g_file_set_contents(o.write_timeline, miketalk::formatTimelineText(utterance).c_str(), -1, nullptr)) {
    throw Error("cannot write the timeline", o.write_timeline);
  }

  // Where the displacements (and the phone map) come from.
  std::shared_ptr<const miketalk::FaceModel> model;
  std::string source;
  if (!o.max_disp_file && o.max_disp < 0) {
    const std::string dir = o.model ? o.model : miketalk::defaultModelDir();
    try {
      model = miketalk::FaceModel::load(dir);
      source = "model " + dir;
    } catch (const Error& e) {
      if (o.model || settings.max_displacement > 0) {
        throw Error("no maximal displacements: the model did not load (" + e.describe() +
                        "); give --model, --max-disp-file or --max-disp, or --max-displacement 0",
                    dir);
      }
    }
  }
  const miketalk::PhoneMap map =
      model ? model->phoneMap()
            : miketalk::PhoneMap::load(o.phone_map == nullptr        ? miketalk::phoneMapPath("radio")
                                       : g_strrstr(o.phone_map, "/") ? o.phone_map
                                                                     : miketalk::phoneMapPath(o.phone_map));
  miketalk::MaxDisplacementFn displacement;
  if (o.max_disp_file) {
    displacement = displacementFile(o.max_disp_file, map);
    source = std::string("file ") + o.max_disp_file;
  } else if (o.max_disp >= 0) {
    const double px = o.max_disp;
    displacement = [px](int, int) { return px; };
    source = "--max-disp " + std::to_string(px) + " for every transition";
  } else if (model) {
    displacement = miketalk::boundDisplacement(model, miketalk::bindPhoneMap(*model, map));
  } else {
    source = "nowhere (oversampling off)";
  }

  const miketalk::FramePlan plan = miketalk::planFrames(utterance, map, displacement, settings);
  miketalk::FramePlanSettings off = settings;
  off.max_displacement = 0.0;
  const miketalk::FramePlan plain = miketalk::planFrames(utterance, map, displacement, off);
  printPlan(plan, plain, map, source, settings.max_displacement, o.frames);
  if (o.motion) miketalk::printMotionReport(plan, o.shutter);
  if (!(o.coarticulation >= 0.0 && o.coarticulation <= 1.0))
    throw Error("--coarticulation takes a fraction in [0, 1]");
  if (o.coarticulation > 0.0) {
    const miketalk::DominanceTable table = miketalk::DominanceTable::load(
        o.dominance ? std::string(o.dominance) : miketalk::dominancePath(map.phoneSet()), map);
    const miketalk::Coarticulation coart(utterance, map, table);
    for (const std::string& w : coart.warnings()) std::fprintf(stderr, "warning: %s\n", w.c_str());
    miketalk::FramePlan blended = plan;
    miketalk::coarticulateFrames(blended, coart, o.coarticulation);
    if (displacement) miketalk::printCoarticulationReport(plan, blended, coart, map, displacement);
    if (o.frames) {
      // Each frame's blend, heaviest first (what vismorph renders at this coarticulation).
      std::printf("\ncoarticulated frames (%.2f):\n%6s %10s  %s\n", o.coarticulation, "frame", "time_ns",
                  "blend");
      const auto& names = map.visemes();
      for (size_t k = 0; k < blended.frames.size(); ++k) {
        std::string text;
        for (const auto& e : blended.frames[k].blend) {
          char buf[48];
          std::snprintf(buf, sizeof buf, "%s%s %.3f", text.empty() ? "" : ", ",
                        names[size_t(e.viseme)].c_str(), e.weight);
          text += buf;
        }
        std::printf("%6zu %10ld  %s%s\n", k, static_cast<long>(blended.frameTimeNs(static_cast<int64_t>(k))),
                    text.c_str(), blended.frames[k].must_reach ? "  (must-reach)" : "");
      }
    }
    if (o.contact_sheet) {
      if (!model) throw Error("--contact-sheet renders with a face model; give --model or build the default");
      const std::string title = o.title ? o.title : input;
      miketalk::drawContactSheet(model, miketalk::bindPhoneMap(*model, map).to_model, plan, blended,
                                 o.coarticulation, title, o.contact_sheet);
      std::printf("contact sheet: %s\n", o.contact_sheet);
    }
    if (o.weights) {
      const std::string title = o.title ? o.title : input;
      miketalk::drawWeightsPicture(utterance, map, blended, plan, o.coarticulation, title, o.weights);
      std::printf("weights picture: %s\n", o.weights);
    }
  }
  if (o.picture) {
    const std::string title = o.title ? o.title : input;
    miketalk::drawPlanPicture(utterance, map, plan, plain, title, o.picture);
    std::printf("picture: %s\n", o.picture);
  }
  if (o.segments) {
    std::string lines;
    for (const auto& seg : plan.segments) {
      lines += std::to_string(seg.in_start) + " " + std::to_string(seg.in_samples) + " " +
               std::to_string(seg.out_start) + " " + std::to_string(seg.out_samples) + "\n";
    }
    if (!g_file_set_contents(o.segments, lines.c_str(), -1, nullptr)) throw Error("cannot write", o.segments);
  }
  if (o.stretch_wav) stretchWave(plan, o.stretch_wav);
  g_free(o.fps);
  g_free(o.schedule);
  g_free(o.model);
  g_free(o.max_disp_file);
  g_free(o.phone_map);
  g_free(o.picture);
  g_free(o.title);
  g_free(o.write_timeline);
  g_strfreev(o.stretch_wav);
  g_free(o.segments);
  g_free(o.dominance);
  g_free(o.weights);
  g_free(o.contact_sheet);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const Error& e) {
    std::fprintf(stderr, "miketalk-plan: %s\n", e.describe().c_str());
    return 1;
  }
}
