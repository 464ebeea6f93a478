// SPDX-License-Identifier: LGPL-2.1-or-later
#include "common/ordered_stages.h"

#include <stdexcept>
#include <string>
#include <utility>

namespace miketalk {

OrderedStages::OrderedStages(int stages) : stages_(stages < 1 ? 1 : stages) {
  queues_.resize(static_cast<size_t>(stages_));
  if (stages_ == 1) return;  // the caller's thread runs the jobs
  threads_.reserve(static_cast<size_t>(stages_));
  for (int s = 0; s < stages_; ++s) threads_.emplace_back([this, s]() { run(s); });
}

OrderedStages::~OrderedStages() {
  {
    std::unique_lock<std::mutex> lock(lock_);
    // Every item runs to its end: a job may own what its submitter waits for elsewhere.
    wake_.wait(lock, [this]() {
      for (const auto& item : order_)
        if (!item->done) return false;
      return true;
    });
    stopping_ = true;
  }
  wake_.notify_all();
  for (std::thread& t : threads_) t.join();
}

void OrderedStages::run(int stage) {
  std::deque<std::shared_ptr<Item>>& queue = queues_[static_cast<size_t>(stage)];
  std::unique_lock<std::mutex> lock(lock_);
  for (;;) {
    wake_.wait(lock, [&]() { return stopping_ || !queue.empty(); });
    if (queue.empty()) return;  // stopping, and nothing left
    std::shared_ptr<Item> item = std::move(queue.front());
    queue.pop_front();
    lock.unlock();
    std::exception_ptr error;
    const Job& job = item->jobs[static_cast<size_t>(stage)];
    if (job) {
      try {
        job();
      } catch (...) {
        error = std::current_exception();
      }
    }
    lock.lock();
    if (error || stage + 1 == stages_) {
      item->error = error;
      item->done = true;
    } else {
      queues_[static_cast<size_t>(stage) + 1].push_back(std::move(item));
    }
    wake_.notify_all();
  }
}

void OrderedStages::submit(std::vector<Job> jobs) {
  if (jobs.size() != static_cast<size_t>(stages_))
    throw std::invalid_argument("OrderedStages::submit(): " + std::to_string(jobs.size()) + " jobs for " +
                                std::to_string(stages_) + " stages");
  auto item = std::make_shared<Item>();
  item->jobs = std::move(jobs);
  if (stages_ == 1) {
    try {
      if (item->jobs[0]) item->jobs[0]();
    } catch (...) {
      item->error = std::current_exception();
    }
    item->done = true;
    std::lock_guard<std::mutex> lock(lock_);
    order_.push_back(std::move(item));
    return;
  }
  {
    std::lock_guard<std::mutex> lock(lock_);
    order_.push_back(item);
    queues_[0].push_back(std::move(item));
  }
  wake_.notify_all();
}

void OrderedStages::waitOldest() {
  std::shared_ptr<Item> item;
  {
    std::unique_lock<std::mutex> lock(lock_);
    if (order_.empty()) throw std::logic_error("OrderedStages::waitOldest(): no item is outstanding");
    item = order_.front();
    wake_.wait(lock, [&item]() { return item->done; });
    order_.pop_front();
  }
  if (item->error) std::rethrow_exception(item->error);
}

size_t OrderedStages::outstanding() const {
  std::lock_guard<std::mutex> lock(lock_);
  return order_.size();
}

}  // namespace miketalk
