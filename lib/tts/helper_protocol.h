// SPDX-License-Identifier: LGPL-2.1-or-later
// The wire format between FestivalEngine and miketalk-festival-helper, the
// process that runs Festival (docs/festivalsrc.md, "Festival in its own
// process"). Every message is a frame: a 4-byte type, a 4-byte payload
// length (both little-endian), then the payload. Payloads are built from
// fixed-width integers, doubles and length-prefixed byte strings, so user
// text travels as data and is never parsed by anything but the reader here.
// Readers check every length against what is left, and a frame is at most
// kMaxFrameBytes: a broken or hostile peer gets a clean error, never an
// unbounded allocation.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "tts/festival_engine.h"

namespace miketalk {

constexpr uint32_t kMaxFrameBytes = 256u << 20;  // a 200-token utterance at 48 kHz is under 10 MB

enum class HelperMessage : uint32_t {
  // helper -> engine
  kReady = 1,         // voices (string list): Festival is up
  kInitFailed = 2,    // message: Festival could not start
  kSynthesizing = 3,  // job, utterance id, its text: what a crash from now on would be blamed on
  kStepDone = 4,      // job, StepStatus, message, [utterance]
  kPhones = 5,        // ok, message, phone set name, phones
  // ok, message, word count, each word's phones (string list; empty: none)
  kPronunciations = 6,
  // engine -> helper
  kOpen = 16,      // job, voice, rate, skip, text, spellings
  kStep = 17,      // job: one step of its work
  kClose = 18,     // job: forget it
  kPhoneSet = 19,  // voice
  // voice, words (string list)
  kPronounce = 20,
};

enum class StepStatus : uint32_t {
  kProgress = 0,   // chunked or skipped something, nothing to deliver
  kUtterance = 1,  // an utterance follows
  kFinished = 2,   // the text is done
  kFailed = 3,     // the whole request failed (voice would not load): message
  kWarning = 4,    // an utterance was lost (Festival raised an error): message
};

class FrameWriter {
 public:
  void u32(uint32_t v);
  void u64(uint64_t v);
  void i64(int64_t v) { u64(static_cast<uint64_t>(v)); }
  void f64(double v);
  void str(const std::string& s);
  void strings(const std::vector<std::string>& list);
  void timeline(const UtteranceTimeline& t);
  void samples(const std::vector<int16_t>& s);
  const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_;
};

// Throws miketalk::Error("... malformed ...") on any read past the end.
class FrameReader {
 public:
  explicit FrameReader(const std::string& payload) : data_(payload) {}
  uint32_t u32();
  uint64_t u64();
  int64_t i64() { return static_cast<int64_t>(u64()); }
  double f64();
  std::string str();
  std::vector<std::string> strings();
  UtteranceTimeline timeline();
  std::vector<int16_t> samples();
  bool atEnd() const { return pos_ == data_.size(); }

 private:
  const char* take(size_t n);
  const std::string& data_;
  size_t pos_ = 0;
};

struct Frame {
  HelperMessage type{};
  std::string payload;
};

// Blocking frame I/O on a pipe (EINTR retried). writeFrame returns false
// when the peer has gone (EPIPE); readFrame returns false on end of file or
// a frame header announcing more than kMaxFrameBytes.
bool writeFrame(int fd, HelperMessage type, const std::string& payload);
bool readFrame(int fd, Frame* out);

}  // namespace miketalk
