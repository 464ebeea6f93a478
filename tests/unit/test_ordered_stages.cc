// SPDX-License-Identifier: LGPL-2.1-or-later
// OrderedStages (lib/common/ordered_stages.h): every stage takes the items in
// the order submitted, an item's stages run in turn, errors end their item.
// No test depends on how the threads are scheduled: the orders checked are
// the ones the class guarantees whatever the timing.
#include <gtest/gtest.h>

#include <atomic>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "common/ordered_stages.h"

namespace miketalk {
namespace {

TEST(OrderedStages, EachStageSeesTheItemsInOrderAndAnItemsStagesRunInTurn) {
  constexpr int kItems = 200;
  OrderedStages stages(3);
  ASSERT_EQ(stages.stages(), 3);
  std::mutex lock;
  std::vector<std::vector<int>> seen(3);           // per stage: item numbers in the order run
  std::vector<std::vector<int>> progress(kItems);  // per item: the stages in the order run
  auto job = [&](int stage, int item) {
    return [&, stage, item]() {
      std::lock_guard<std::mutex> g(lock);
      seen[size_t(stage)].push_back(item);
      progress[size_t(item)].push_back(stage);
    };
  };
  int waited = 0;
  for (int i = 0; i < kItems; ++i) {
    stages.submit({job(0, i), job(1, i), job(2, i)});
    // Keep at most 4 outstanding, as vismorph keeps 3.
    while (stages.outstanding() > 4) {
      stages.waitOldest();
      std::lock_guard<std::mutex> g(lock);
      // The item waited for has been through all three stages.
      EXPECT_EQ(progress[size_t(waited)], (std::vector<int>{0, 1, 2})) << waited;
      ++waited;
    }
  }
  while (stages.outstanding() > 0) {
    stages.waitOldest();
    ++waited;
  }
  EXPECT_EQ(waited, kItems);
  std::vector<int> all(kItems);
  for (int i = 0; i < kItems; ++i) all[size_t(i)] = i;
  for (int s = 0; s < 3; ++s) EXPECT_EQ(seen[size_t(s)], all) << "stage " << s;
  for (int i = 0; i < kItems; ++i) EXPECT_EQ(progress[size_t(i)], (std::vector<int>{0, 1, 2})) << i;
}

TEST(OrderedStages, StagesRunOnThreadsOfTheirOwnBesideTheCaller) {
  OrderedStages stages(2);
  std::thread::id first, second;
  stages.submit(
      {[&]() { first = std::this_thread::get_id(); }, [&]() { second = std::this_thread::get_id(); }});
  stages.waitOldest();
  EXPECT_NE(first, std::this_thread::get_id());
  EXPECT_NE(second, std::this_thread::get_id());
  EXPECT_NE(first, second);
}

TEST(OrderedStages, OneStageRunsTheJobAtOnceInTheCallersThread) {
  OrderedStages stages(0);  // taken as 1
  ASSERT_EQ(stages.stages(), 1);
  std::thread::id ran;
  stages.submit({[&]() { ran = std::this_thread::get_id(); }});
  EXPECT_EQ(ran, std::this_thread::get_id());  // before waitOldest()
  EXPECT_EQ(stages.outstanding(), 1u);
  stages.waitOldest();
  EXPECT_EQ(stages.outstanding(), 0u);
}

TEST(OrderedStages, AStageThatThrowsEndsItsItemAndWaitOldestRethrowsIt) {
  OrderedStages stages(2);
  std::atomic<int> later{0};
  stages.submit({[]() { throw std::runtime_error("mouth failed"); }, [&]() { ++later; }});
  stages.submit({[]() {}, [&]() { later += 10; }});
  try {
    stages.waitOldest();
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "mouth failed");
  }
  stages.waitOldest();  // the next item is unaffected
  EXPECT_EQ(later.load(), 10);
}

TEST(OrderedStages, AnEmptyJobSkipsItsStage) {
  OrderedStages stages(2);
  int ran = 0;
  stages.submit({nullptr, [&]() { ++ran; }});
  stages.waitOldest();
  EXPECT_EQ(ran, 1);
}

TEST(OrderedStages, MisuseIsAClearError) {
  OrderedStages stages(2);
  try {
    stages.waitOldest();
    FAIL() << "no exception";
  } catch (const std::logic_error& e) {
    EXPECT_STREQ(e.what(), "OrderedStages::waitOldest(): no item is outstanding");
  }
  try {
    stages.submit({[]() {}});
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "OrderedStages::submit(): 1 jobs for 2 stages");
  }
}

TEST(OrderedStages, DestroyingRunsWhatWasSubmittedToItsEnd) {
  std::atomic<int> done{0};
  {
    OrderedStages stages(2);
    for (int i = 0; i < 20; ++i) stages.submit({[&]() { ++done; }, [&]() { ++done; }});
  }
  EXPECT_EQ(done.load(), 40);
}

}  // namespace
}  // namespace miketalk
