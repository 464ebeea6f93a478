// SPDX-License-Identifier: LGPL-2.1-or-later
// The text queue of a live festivalsrc: what `speak`, the `text` property and
// the timed-text pad asked to say, in order, until the streaming thread takes
// it. Thread-safe (any thread queues; the streaming thread takes). Nothing is
// dropped except by cancel(): text faster than speech waits its turn, and
// size() lets an application apply back-pressure.
#pragma once

#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>
#include <string>

namespace miketalk {

struct LiveSpeech {
  uint64_t id = 0;  // from 1, in queueing order
  std::string text;
  // Running time (ns) to start at: timed text's PTS; nullopt = as soon as
  // possible (speak, the text property).
  std::optional<int64_t> at_ns;
  size_t bytes = 0;
};

class LiveQueue {
 public:
  // Queues `text` and returns its id (from 1). Text with nothing to say
  // (empty or whitespace only) is not queued and gets id 0.
  uint64_t push(std::string text, std::optional<int64_t> at_ns = std::nullopt);

  // The first waiting item when it is due by `horizon_ns` (it has no start
  // time, or its start time is not after the horizon); items stay in order,
  // so a timed item in the future holds those behind it.
  std::optional<LiveSpeech> takeDue(int64_t horizon_ns);

  // Drops every waiting item; returns how many.
  size_t cancel();

  size_t size() const;          // items waiting
  size_t waitingBytes() const;  // bytes of text waiting

 private:
  mutable std::mutex mutex_;  // guards everything below
  std::deque<LiveSpeech> waiting_;
  uint64_t last_id_ = 0;
  size_t bytes_ = 0;
};

}  // namespace miketalk
