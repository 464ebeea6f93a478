// SPDX-License-Identifier: LGPL-2.1-or-later
#include "align/dtw_timeline.h"

#include <algorithm>
#include <cmath>

#include "align/sphinx_aligner.h"
#include "common/error.h"
#include "timeline/integer_time.h"

namespace miketalk {

namespace {

// Festival's words grouped onto the transcript's: each transcript word takes
// the Festival word of the same spelling, or, when they differ (a number,
// "man's" said as "man 's"), every Festival word up to the one that spells
// the next transcript word. Returns the Festival word range [first, last)
// of each transcript word.
std::vector<std::pair<size_t, size_t>> groupWords(const std::vector<std::string>& festival,
                                                  const std::vector<std::string>& words) {
  std::vector<std::pair<size_t, size_t>> groups;
  size_t k = 0;
  for (size_t t = 0; t < words.size(); ++t) {
    if (k >= festival.size()) {
      std::string rest;
      for (size_t r = t; r < words.size(); ++r) rest += (rest.empty() ? "'" : " '") + words[r] + "'";
      throw Error("Festival's rendering of the transcript ends before its words " + rest +
                  " (does Festival say every word?)");
    }
    const size_t first = k++;
    const bool last = t + 1 == words.size();
    if (last)
      k = festival.size();
    else if (festival[first] != words[t])
      while (k < festival.size() && festival[k] != words[t + 1]) ++k;
    groups.emplace_back(first, k);
  }
  return groups;
}

std::string normalised(const std::string& festival_word) {
  std::string out;
  for (const auto& w : SphinxAligner::transcriptWords(festival_word)) out += w;
  return out;
}

}  // namespace

DtwAlignment dtwAlignToReference(const int16_t* samples, int64_t count, int rate,
                                 const DtwReference& reference, const std::vector<std::string>& words,
                                 uint64_t id, bool prefix, const DtwSettings& settings) {
  const UtteranceTimeline& ref = reference.timeline;
  if (words.empty()) throw Error("the transcript has no words to align (it is empty or only punctuation)");
  if (count <= 0) throw Error("there is no audio to align");
  if (ref.phones.empty() || reference.samples.empty())
    throw Error("Festival's rendering of the transcript is empty");
  const double upper = dtwUpperHz(rate, ref.sample_rate);
  const FeatureFrames query = dtwFeatures(samples, count, rate, upper, settings.geometry);
  const FeatureFrames refs =
      dtwFeatures(reference.samples.data(), static_cast<int64_t>(reference.samples.size()), ref.sample_rate,
                  upper, settings.geometry);
  DtwOptions warp = settings.warp;
  warp.open_end = prefix;
  const DtwPath path = dtwAlign(query, refs, warp);

  // A reference time (ns of Festival's audio) on the recording, as a sample.
  const DtwFeatureGeometry& g = settings.geometry;
  auto toSample = [&](int64_t ref_ns) {
    const double v = mapRefPosition(path, g.framePosition(static_cast<double>(ref_ns) * 1e-9));
    const auto s = static_cast<int64_t>(std::llround(g.frameCentreSeconds(v) * rate));
    return std::clamp<int64_t>(s, 0, count);
  };
  auto toNs = [&](int64_t sample) { return scaleFloor(sample, 1000000000, rate); };

  std::vector<std::string> festival_words;
  for (const auto& w : ref.words) festival_words.push_back(normalised(w.text));
  const auto groups = groupWords(festival_words, words);
  size_t taken = words.size();
  if (prefix) {
    // The words whose reference lies mostly inside the warped part.
    const double end_s = g.frameCentreSeconds(static_cast<double>(path.ref_end - 1)) + 0.5 / g.frame_rate;
    taken = 0;
    while (taken < groups.size()) {
      const auto& gr = groups[taken];
      const double s = static_cast<double>(ref.words[gr.first].start_ns) * 1e-9;
      const double e = static_cast<double>(ref.words[gr.second - 1].end_ns) * 1e-9;
      if ((s + e) / 2 > end_s) break;
      ++taken;
    }
    taken = std::max<size_t>(taken, 1);
  }
  const int64_t ref_end_ns = ref.words[groups[taken - 1].second - 1].end_ns;

  DtwAlignment out;
  out.mean_cost = path.mean_cost;
  out.reference_voice = ref.voice;
  UtteranceTimeline& t = out.timeline;
  t.id = id;
  t.voice = "speechalign";
  t.phone_set = "radio";
  t.sample_rate = rate;
  t.samples = count;
  int64_t at = 0;  // sample where the next phone starts
  for (const auto& p : ref.phones) {
    if (prefix && p.start_ns >= ref_end_ns) break;
    const bool final_phone = &p == &ref.phones.back() || (prefix && p.end_ns >= ref_end_ns);
    const int64_t end = final_phone && !prefix ? count : std::max(at, toSample(p.end_ns));
    if (!t.phones.empty() && t.phones.back().name == "pau" && p.name == "pau")
      t.phones.back().end_ns = toNs(end);
    else
      t.phones.push_back({p.name, toNs(at), toNs(end)});
    at = end;
  }
  if (at < count) {
    // A prefix: the audio after its last word rests.
    if (!t.phones.empty() && t.phones.back().name == "pau")
      t.phones.back().end_ns = toNs(count);
    else
      t.phones.push_back({"pau", toNs(at), toNs(count)});
  }
  t.phones.back().end_ns = t.duration_ns();
  for (size_t k = 0; k < taken; ++k) {
    const auto& gr = groups[k];
    const int64_t s = toSample(ref.words[gr.first].start_ns);
    const int64_t e = std::max(s, toSample(ref.words[gr.second - 1].end_ns));
    const int64_t start = t.words.empty() ? toNs(s) : std::max(t.words.back().start_ns, toNs(s));
    t.words.push_back({words[k], start, std::max(start, toNs(e))});
  }
  return out;
}

}  // namespace miketalk
