// SPDX-License-Identifier: LGPL-2.1-or-later
// Work items that pass through a fixed row of stages, each stage a thread of
// its own that takes the items in the order they were submitted: vismorph
// renders frame N+1's mouth while frame N's face is composited over its mouth
// and frame N-1 is converted and pushed (docs/vismorph.md, "Speed").
//
// Why stages and not whole frames side by side: the morphs keep caches of
// what consecutive frames share (prepared pairs, the multi-way morph's
// composed flow terms, the head's premultiplied rows). Two frame renderers
// each built every cache entry again: measured 22-40% more CPU than one
// (docs/vismorph.md). A stage sees every frame in order, as one renderer did,
// so its caches and its bytes are those of the one-thread path. Why not
// cv::parallel_for_ alone: splitting one frame's rows over the cores left them
// waiting for each other at each short stage's end (wall 1.36x CPU on two cores).
//
// Each item is a list of jobs, one per stage; job s of an item runs after job
// s - 1 of that item and after job s of the item before. A job that throws
// ends its item: its later stages do not run, and waitOldest() rethrows.
// With one stage there is no thread: submit() runs the jobs at once in the
// caller's thread, in turn (the single-threaded path).
#pragma once

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace miketalk {

class OrderedStages {
 public:
  using Job = std::function<void()>;

  // stages >= 1 (values below are taken as 1). With more than one, each
  // stage has a thread.
  explicit OrderedStages(int stages);
  // Waits for every submitted item to finish, then stops the threads.
  ~OrderedStages();
  OrderedStages(const OrderedStages&) = delete;
  OrderedStages& operator=(const OrderedStages&) = delete;

  int stages() const { return stages_; }

  // Queues an item: `jobs` has one job per stage (an empty std::function
  // skips that stage). Throws std::invalid_argument for another count.
  // Never blocks on the stages (the caller bounds how many it keeps
  // outstanding).
  void submit(std::vector<Job> jobs);

  // Waits until the oldest item submitted and not yet waited for has been
  // through every stage (or thrown), and forgets it; rethrows what it threw.
  // Throws std::logic_error when no item is outstanding.
  void waitOldest();

  // Items submitted and not yet waited for.
  size_t outstanding() const;

 private:
  struct Item {
    std::vector<Job> jobs;
    bool done = false;
    std::exception_ptr error;
  };
  void run(int stage);

  const int stages_;
  mutable std::mutex lock_;
  std::condition_variable wake_;  // a stage's queue has an item, an item is done, or stopping_
  std::vector<std::deque<std::shared_ptr<Item>>> queues_;  // per stage: items waiting for it
  std::deque<std::shared_ptr<Item>> order_;                // submitted, not waited for, oldest first
  bool stopping_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace miketalk
