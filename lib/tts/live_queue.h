// SPDX-License-Identifier: LGPL-2.1-or-later
// The text queue of a live festivalsrc: what `speak`, the `text` property and
// the timed-text pad asked to say, in order, until the streaming thread takes
// it. Thread-safe (any thread queues; the streaming thread takes). Nothing is
// dropped except by cancel(): text faster than speech waits its turn, and
// pending() lets an application apply back-pressure.
//
// It also keeps what the streaming thread holds of it (texts taken and not
// finished: LiveSchedule has at most two) and the cancel request for those,
// so that `cancel` and `queued`, called from any thread, need no other lock.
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
  // so a timed item in the future holds those behind it. The item taken
  // counts as in hand until finished() is called for it.
  std::optional<LiveSpeech> takeDue(int64_t horizon_ns);

  // A text taken by takeDue() is finished (spoken, failed or dropped).
  void finished();

  // Drops every waiting item and asks the streaming thread to drop what it
  // holds (takeCancelRequest()); returns how many waiting items were dropped.
  size_t cancel();

  // True once after cancel(): the streaming thread drops the texts in hand.
  bool takeCancelRequest();

  // Drops every waiting item and any cancel request: a new stream starts
  // with an empty queue (the texts in hand are the stream's to finish).
  void clear();

  size_t size() const;          // items waiting
  size_t waitingBytes() const;  // bytes of text waiting
  size_t inHand() const;        // taken and not finished
  size_t pending() const;       // size() + inHand(): the `queued` property

 private:
  mutable std::mutex mutex_;  // guards everything below
  std::deque<LiveSpeech> waiting_;
  uint64_t last_id_ = 0;
  size_t bytes_ = 0;
  size_t in_hand_ = 0;
  bool cancel_requested_ = false;
};

}  // namespace miketalk
