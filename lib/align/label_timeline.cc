// SPDX-License-Identifier: LGPL-2.1-or-later
#include "align/label_timeline.h"

#include <algorithm>
#include <limits>

#include "timeline/integer_time.h"

namespace miketalk {

namespace {

constexpr int64_t kForever = std::numeric_limits<int64_t>::max();

int64_t toSample(int64_t ns, int rate) { return ns == kOpenEnd ? kForever : nsToNearestSample(ns, rate); }

bool isSilence(const std::string& phone) { return phone == "pau" || phone == "h#" || phone == "brth"; }

int64_t samplesToNsFloor(int64_t k, int rate) { return scaleFloor(k, 1000000000, rate); }

}  // namespace

LabelTimeline::LabelTimeline(const LabelTrack& track, int sample_rate) : rate_(sample_rate) {
  for (const LabelPhone& p : track.phones) {
    Span s{p.phone, toSample(p.start_ns, rate_), toSample(p.end_ns, rate_)};
    last_end_ = std::max(last_end_, s.end == kForever ? s.begin : s.end);
    if (s.end > s.begin) phones_.push_back(std::move(s));
  }
  for (const TimedWord& w : track.words) {
    Span s{w.text, toSample(w.start_ns, rate_), toSample(w.end_ns, rate_)};
    last_end_ = std::max(last_end_, s.end == kForever ? s.begin : s.end);
    words_.push_back(std::move(s));
  }
}

bool LabelTimeline::isPause(int64_t position) const {
  // The phone holding `position` (spans are sorted and disjoint).
  auto it = std::upper_bound(phones_.begin(), phones_.end(), position,
                             [](int64_t pos, const Span& s) { return pos < s.begin; });
  if (it == phones_.begin()) return true;
  --it;
  return position >= it->end || isSilence(it->phone);
}

bool LabelTimeline::hasSpeech(int64_t begin, int64_t end) const {
  for (const Span& s : phones_)
    if (s.begin < end && s.end > begin && !isSilence(s.phone)) return true;
  return false;
}

int64_t LabelTimeline::lastLabelEnd() const { return last_end_; }

UtteranceTimeline LabelTimeline::slice(int64_t begin, int64_t end, uint64_t id,
                                       const std::string& voice) const {
  UtteranceTimeline t;
  t.id = id;
  t.voice = voice;
  t.phone_set = "radio";
  t.sample_rate = rate_;
  t.samples = std::max<int64_t>(0, end - begin);
  // Phone pieces in samples relative to begin, gaps filled with pau.
  std::vector<Span> pieces;
  int64_t at = 0;
  auto push = [&](const std::string& phone, int64_t b, int64_t e) {
    if (e <= b) return;
    if (!pieces.empty() && pieces.back().phone == "pau" && phone == "pau")
      pieces.back().end = e;  // one pause, not a gap and a pause label
    else
      pieces.push_back({phone, b, e});
  };
  for (const Span& s : phones_) {
    int64_t b = std::max(s.begin, begin) - begin;
    int64_t e = std::min(s.end, end) - begin;
    if (e <= b) continue;
    push("pau", at, b);
    push(s.phone, b, e);
    at = e;
  }
  push("pau", at, t.samples);
  if (pieces.empty()) pieces.push_back({"pau", 0, t.samples});
  for (const Span& p : pieces)
    t.phones.push_back({p.phone, samplesToNsFloor(p.begin, rate_), samplesToNsFloor(p.end, rate_)});
  for (const Span& w : words_) {
    int64_t b = std::max(w.begin, begin) - begin;
    int64_t e = std::min(w.end, end) - begin;
    if (w.begin >= end || (w.end <= begin && !(w.end == w.begin && w.begin == begin))) continue;
    if (e < b) continue;
    t.words.push_back({w.phone, samplesToNsFloor(b, rate_), samplesToNsFloor(e, rate_)});
  }
  return t;
}

UtteranceTimeline neutralTimeline(int64_t samples, int sample_rate, uint64_t id, const std::string& voice) {
  UtteranceTimeline t;
  t.id = id;
  t.voice = voice;
  t.phone_set = "radio";
  t.sample_rate = sample_rate;
  t.samples = samples;
  t.phones.push_back({"pau", 0, t.duration_ns()});
  return t;
}

}  // namespace miketalk
