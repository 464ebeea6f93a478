// SPDX-License-Identifier: LGPL-2.1-or-later
#include "tts/live_queue.h"

#include <utility>

#include "tts/text_input.h"

namespace miketalk {

uint64_t LiveQueue::push(std::string text, std::optional<int64_t> at_ns) {
  if (isBlank(text)) return 0;
  std::lock_guard<std::mutex> lock(mutex_);
  LiveSpeech item;
  item.id = ++last_id_;
  item.bytes = text.size();
  item.text = std::move(text);
  item.at_ns = at_ns;
  bytes_ += item.bytes;
  waiting_.push_back(std::move(item));
  return last_id_;
}

std::optional<LiveSpeech> LiveQueue::takeDue(int64_t horizon_ns) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (waiting_.empty()) return std::nullopt;
  const LiveSpeech& front = waiting_.front();
  if (front.at_ns && *front.at_ns > horizon_ns) return std::nullopt;
  LiveSpeech item = std::move(waiting_.front());
  waiting_.pop_front();
  bytes_ -= item.bytes;
  ++in_hand_;
  return item;
}

void LiveQueue::finished() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (in_hand_ > 0) --in_hand_;
}

size_t LiveQueue::cancel() {
  std::lock_guard<std::mutex> lock(mutex_);
  size_t n = waiting_.size();
  waiting_.clear();
  bytes_ = 0;
  cancel_requested_ = true;
  return n;
}

bool LiveQueue::takeCancelRequest() {
  std::lock_guard<std::mutex> lock(mutex_);
  bool requested = cancel_requested_;
  cancel_requested_ = false;
  return requested;
}

void LiveQueue::clear() {
  std::lock_guard<std::mutex> lock(mutex_);
  waiting_.clear();
  bytes_ = 0;
  cancel_requested_ = false;
}

size_t LiveQueue::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return waiting_.size();
}

size_t LiveQueue::waitingBytes() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return bytes_;
}

size_t LiveQueue::inHand() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return in_hand_;
}

size_t LiveQueue::pending() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return waiting_.size() + in_hand_;
}

}  // namespace miketalk
