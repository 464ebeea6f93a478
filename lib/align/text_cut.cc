// SPDX-License-Identifier: LGPL-2.1-or-later
#include "align/text_cut.h"

namespace miketalk {

namespace {

// The start of the held buffer that holds `sample` (the first held sample
// for one before it).
int64_t bufferStartHolding(const TextCutInput& in, int64_t sample) {
  int64_t cut = in.buffer_starts.front();
  for (int64_t b : in.buffer_starts)
    if (b <= sample) cut = b;
  return cut;
}

}  // namespace

TextCut decideTextCut(const TextCutInput& in) {
  using Kind = TextCut::Kind;
  const int64_t begin = in.buffer_starts.front();
  const bool front_open = in.front_start && !in.front_done;
  // The front text done and the next one starting in the held audio: the
  // held audio up to it is what followed the front's words, at rest.
  if (in.front_start && in.front_done) {
    if (in.next_start && *in.next_start < in.end) {
      const int64_t cut = bufferStartHolding(in, *in.next_start);
      if (cut > begin) return {Kind::kNeutral, cut, false};
      return {Kind::kDropFront, begin, false};
    }
  }
  if (!front_open) {
    // No text for the held audio (yet).
    if (in.audio_ended || in.text_ended || !in.live) return {Kind::kNeutral, in.end, false};
    if (in.end - begin >= in.max_hold) return {Kind::kNeutral, in.end, in.has_speech};
    return {Kind::kHold, 0, false};
  }
  if (*in.front_start >= in.end) return {Kind::kNeutral, in.end, false};  // before the text starts
  const int64_t own = bufferStartHolding(in, *in.front_start);
  if (own > begin) return {Kind::kNeutral, own, false};  // the gap before the text
  // The front text owns the held audio.
  if (in.next_start && *in.next_start < in.end) {
    const int64_t cut = bufferStartHolding(in, *in.next_start);
    if (cut > begin) return {Kind::kAlignAll, cut, false};
    return {Kind::kDropFront, begin, false};
  }
  if (in.audio_ended) return {Kind::kAlignAll, in.end, false};
  if (in.ends_in_pause || in.end - begin >= in.max_hold) return {Kind::kAlignPrefix, in.end, false};
  return {Kind::kHold, 0, false};
}

}  // namespace miketalk
