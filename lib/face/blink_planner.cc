// SPDX-License-Identifier: LGPL-2.1-or-later
#include "face/blink_planner.h"

#include <algorithm>

namespace miketalk::face {

namespace {
constexpr double kNsPerS = 1e9;
// Speech spans and cues further back than this are dropped.
constexpr int64_t kForgetNs = 30 * 1000000000LL;
}  // namespace

BlinkPlanner::BlinkPlanner(uint64_t seed, int64_t origin_ns)
    : seed_(seed), random_(seed), now_(origin_ns), last_start_(origin_ns - kMinIntervalNs) {
  planned_ = origin_ns + static_cast<int64_t>(random_.uniform(0.5, kRestMeanS) * kNsPerS);
}

void BlinkPlanner::addSpeech(int64_t start_ns, int64_t end_ns) {
  if (end_ns <= start_ns) return;
  auto at = std::upper_bound(speech_.begin(), speech_.end(), std::make_pair(start_ns, end_ns));
  speech_.insert(at, {start_ns, end_ns});
}

void BlinkPlanner::addCue(int64_t t_ns, CueKind kind) {
  auto at =
      std::upper_bound(cues_.begin(), cues_.end(), t_ns, [](int64_t t, const Cue& c) { return t < c.t_ns; });
  cues_.insert(at, {t_ns, kind});
}

bool BlinkPlanner::speaking(int64_t t) const {
  for (const auto& s : speech_)
    if (s.first <= t && t < s.second) return true;
  return false;
}

bool BlinkPlanner::takes(const Cue& cue) const {
  const double p = cue.kind == CueKind::kSentenceEnd ? kSentenceEndTakes : kPauseTakes;
  return unitFromHash(hash2(seed_, static_cast<uint64_t>(cue.t_ns) * 2 + (cue.kind == CueKind::kPause))) < p;
}

void BlinkPlanner::drawNext() {
  const double mean = speaking(last_start_) ? kSpeakingMeanS : kRestMeanS;
  const double min_s = static_cast<double>(kMinIntervalNs) / kNsPerS;
  planned_ = last_start_ + kMinIntervalNs + static_cast<int64_t>(random_.gamma2(mean - min_s) * kNsPerS);
}

void BlinkPlanner::advanceTo(int64_t t) {
  if (t <= now_) return;
  for (;;) {
    // The next blink: the one drawn, or the first cue before it, or up to
    // kCueReachNs after it, that takes it.
    int64_t next = planned_;
    for (const Cue& cue : cues_) {
      const int64_t b = cue.t_ns + kCueDelayNs;
      if (b <= now_ || b < last_start_ + kMinIntervalNs) continue;
      if (b >= planned_ + kCueReachNs) break;
      if (takes(cue)) {
        next = b;
        break;
      }
    }
    if (next > t) break;
    last_start_ = next;
    starts_.push_back(next);
    if (starts_.size() > kHistory) starts_.pop_front();
    ++count_;
    now_ = next;
    drawNext();
  }
  now_ = t;
  const int64_t forget = t - kForgetNs;
  cues_.erase(cues_.begin(),
              std::find_if(cues_.begin(), cues_.end(), [&](const Cue& c) { return c.t_ns >= forget; }));
  speech_.erase(std::remove_if(speech_.begin(), speech_.end(),
                               [&](const std::pair<int64_t, int64_t>& s) { return s.second < forget; }),
                speech_.end());
}

double BlinkPlanner::closureAt(int64_t t) const {
  double closure = 0;
  for (auto it = starts_.rbegin(); it != starts_.rend(); ++it) {
    if (*it + kDurationNs <= t) break;
    closure = std::max(closure, blinkAt(*it).at(t));
  }
  return closure;
}

}  // namespace miketalk::face
