// SPDX-License-Identifier: LGPL-2.1-or-later
#include "tts/festival_helper.h"

#include <cstdint>
#include <map>
#include <memory>
#include <string>

#include "tts/festival_session.h"
#include "tts/helper_protocol.h"

namespace miketalk {

namespace {

// One request's chunking, as the engine opened it.
struct HelperJob {
  std::unique_ptr<FestivalChunker> chunker;
  std::string voice;
  double rate = 1.0;
  uint64_t skip = 0;
  uint64_t next_id = 0;
  std::map<std::string, std::string> spellings;
};

bool stepDone(int out, uint64_t job, StepStatus status, const std::string& message,
              const SynthesizedUtterance* u = nullptr) {
  FrameWriter w;
  w.u64(job);
  w.u32(static_cast<uint32_t>(status));
  w.str(message);
  if (u) {
    w.timeline(u->timeline);
    w.samples(u->samples);
  }
  return writeFrame(out, HelperMessage::kStepDone, w.bytes());
}

bool step(FestivalSession& session, int out, uint64_t id, HelperJob& job) {
  std::string error;
  if (!session.selectVoice(job.voice, &error)) return stepDone(out, id, StepStatus::kFailed, error);
  FestivalChunker& chunker = *job.chunker;
  if (!chunker.hasUtterance()) {
    if (!chunker.done()) session.feed(chunker);
    return stepDone(out, id, chunker.done() ? StepStatus::kFinished : StepStatus::kProgress, "");
  }
  const uint64_t utterance = job.next_id++;
  if (job.skip > 0) {
    --job.skip;
    session.skipUtterance(chunker);
    return stepDone(out, id, StepStatus::kProgress, "");
  }
  // Say what is about to be synthesised: if Festival takes this process
  // down, the engine names the text that did it.
  FrameWriter w;
  w.u64(id);
  w.u64(utterance);
  w.str(session.nextUtteranceText(chunker));
  if (!writeFrame(out, HelperMessage::kSynthesizing, w.bytes())) return false;
  SynthesizedUtterance u;
  if (!session.synthesizeUtterance(chunker, job.rate, job.spellings, &u, &error))
    return stepDone(out, id, StepStatus::kWarning,
                    error + " (utterance " + std::to_string(utterance) + "); its text was skipped.");
  if (u.samples.empty()) return stepDone(out, id, StepStatus::kProgress, "");  // tokens with nothing to say
  u.timeline.id = utterance;
  return stepDone(out, id, StepStatus::kUtterance, "", &u);
}

bool phoneSet(FestivalSession& session, int out, const std::string& voice) {
  std::string error, name;
  std::vector<std::string> phones;
  bool ok = session.selectVoice(voice, &error);
  if (ok) phones = session.phoneSetPhones(&name);
  FrameWriter w;
  w.u32(ok ? 1 : 0);
  w.str(error);
  w.str(name);
  w.strings(phones);
  return writeFrame(out, HelperMessage::kPhones, w.bytes());
}

bool pronounce(FestivalSession& session, int out, const std::string& voice,
               const std::vector<std::string>& words) {
  std::string error;
  std::vector<std::vector<std::string>> phones;
  bool ok = session.selectVoice(voice, &error);
  if (ok) phones = session.pronunciations(words);
  FrameWriter w;
  w.u32(ok ? 1 : 0);
  w.str(error);
  w.u32(static_cast<uint32_t>(phones.size()));
  for (const auto& p : phones) w.strings(p);
  return writeFrame(out, HelperMessage::kPronunciations, w.bytes());
}

}  // namespace

int runFestivalHelper(int in_fd, int out_fd, void* stack_top) {
  std::string error;
  std::unique_ptr<FestivalSession> session = FestivalSession::start(stack_top, &error);
  if (!session) {
    FrameWriter w;
    w.str(error);
    writeFrame(out_fd, HelperMessage::kInitFailed, w.bytes());
    return 1;
  }
  {
    FrameWriter w;
    w.strings(session->voices());
    if (!writeFrame(out_fd, HelperMessage::kReady, w.bytes())) return 1;
  }
  std::map<uint64_t, HelperJob> jobs;
  Frame frame;
  while (readFrame(in_fd, &frame)) {
    try {
      FrameReader r(frame.payload);
      bool ok = true;
      switch (frame.type) {
        case HelperMessage::kOpen: {
          uint64_t id = r.u64();
          HelperJob job;
          job.voice = r.str();
          job.rate = r.f64();
          job.skip = r.u64();
          job.next_id = 0;
          std::string text = r.str();
          uint32_t n = r.u32();
          for (uint32_t i = 0; i < n; ++i) {
            std::string name = r.str();
            job.spellings[name] = r.str();
          }
          job.chunker = session->newChunker(text);
          jobs[id] = std::move(job);
          break;
        }
        case HelperMessage::kClose:
          jobs.erase(r.u64());
          break;
        case HelperMessage::kStep: {
          uint64_t id = r.u64();
          auto it = jobs.find(id);
          ok = it == jobs.end() ? stepDone(out_fd, id, StepStatus::kFailed, "internal error: unknown job")
                                : step(*session, out_fd, id, it->second);
          break;
        }
        case HelperMessage::kPhoneSet:
          ok = phoneSet(*session, out_fd, r.str());
          break;
        case HelperMessage::kPronounce: {
          std::string voice = r.str();
          ok = pronounce(*session, out_fd, voice, r.strings());
          break;
        }
        default:
          return 2;  // not a message of ours: the engine restarts us
      }
      if (!ok) return 1;  // the engine has gone
    } catch (const std::exception&) {
      return 2;  // a malformed message
    }
  }
  return 0;
}

}  // namespace miketalk
