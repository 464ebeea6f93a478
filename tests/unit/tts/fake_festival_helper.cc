// SPDX-License-Identifier: LGPL-2.1-or-later
// A stand-in for miketalk-festival-helper that speaks its protocol without
// Festival, so that the engine's handling of a helper that crashes or hangs
// can be tested exactly: each word of a text is one utterance (10 ms of
// silence, its word as the word text); the word "crash" makes it die of
// SIGSEGV while synthesising, "hang" makes it stop answering.
#include <signal.h>
#include <unistd.h>

#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "tts/helper_protocol.h"

using namespace miketalk;

namespace {

struct Job {
  std::vector<std::string> words;
  uint64_t skip = 0;
  uint64_t next = 0;
};

void stepDone(uint64_t key, StepStatus status, const SynthesizedUtterance* u = nullptr) {
  FrameWriter w;
  w.u64(key);
  w.u32(static_cast<uint32_t>(status));
  w.str("");
  if (u) {
    w.timeline(u->timeline);
    w.samples(u->samples);
  }
  writeFrame(1, HelperMessage::kStepDone, w.bytes());
}

}  // namespace

int main() {
  signal(SIGPIPE, SIG_IGN);
  FrameWriter ready;
  ready.strings({"kal_diphone"});
  writeFrame(1, HelperMessage::kReady, ready.bytes());
  std::map<uint64_t, Job> jobs;
  Frame f;
  while (readFrame(0, &f)) {
    FrameReader r(f.payload);
    if (f.type == HelperMessage::kOpen) {
      uint64_t key = r.u64();
      r.str();
      r.f64();
      Job job;
      job.skip = r.u64();
      std::istringstream words(r.str());
      for (std::string w; words >> w;) job.words.push_back(w);
      jobs[key] = job;
    } else if (f.type == HelperMessage::kClose) {
      jobs.erase(r.u64());
    } else if (f.type == HelperMessage::kStep) {
      uint64_t key = r.u64();
      Job& job = jobs[key];
      if (job.next >= job.words.size()) {
        stepDone(key, StepStatus::kFinished);
        continue;
      }
      const uint64_t id = job.next++;
      if (id < job.skip) {
        stepDone(key, StepStatus::kProgress);
        continue;
      }
      FrameWriter w;
      w.u64(key);
      w.u64(id);
      w.str(job.words[id]);
      writeFrame(1, HelperMessage::kSynthesizing, w.bytes());
      if (job.words[id] == "crash") {
        // The default action, not a sanitizer's handler (which would turn
        // the crash into an abort): die of SIGSEGV as Festival does.
        signal(SIGSEGV, SIG_DFL);
        raise(SIGSEGV);
      }
      while (job.words[id] == "hang") pause();
      SynthesizedUtterance u;
      u.timeline.id = id;
      u.timeline.voice = "kal_diphone";
      u.timeline.phone_set = "radio";
      u.timeline.sample_rate = 16000;
      u.timeline.samples = 160;
      u.timeline.phones.push_back({"pau", 0, 10000000});
      u.timeline.words.push_back({job.words[id], 0, 10000000});
      u.samples.assign(160, 0);
      stepDone(key, StepStatus::kUtterance, &u);
    } else if (f.type == HelperMessage::kPhoneSet) {
      FrameWriter w;
      w.u32(1);
      w.str("");
      w.str("radio");
      w.strings({"pau"});
      writeFrame(1, HelperMessage::kPhones, w.bytes());
    }
  }
  return 0;
}
