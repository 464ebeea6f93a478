// SPDX-License-Identifier: LGPL-2.1-or-later
// In sanitizer builds, LeakSanitizer's check runs when the tests are done
// rather than at exit. Why: at exit OpenCV's TBB worker thread (made by the
// tests' parallel morphs) is being torn down while LeakSanitizer's tracer
// suspends the threads, and the tracer (clang 14's) then crashes: "Tracer
// caught signal 11 ... LeakSanitizer has encountered a fatal error", in 3 of
// 5 runs of this binary on the CI machine and here (scripts/ci-sanitize),
// with every test passed. When the tests are done every thread is still
// alive and idle. The check itself is the same, and a leak still fails the
// run; after it LeakSanitizer does not check again at exit.
#include <gtest/gtest.h>

#if defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(leak_sanitizer)
#define MIKETALK_LEAK_SANITIZER 1
#endif
#endif
#if !defined(MIKETALK_LEAK_SANITIZER) && defined(__SANITIZE_ADDRESS__)
#define MIKETALK_LEAK_SANITIZER 1
#endif

#ifdef MIKETALK_LEAK_SANITIZER
#include <sanitizer/lsan_interface.h>

namespace {

class LeakCheckWhenDone : public testing::Environment {
 public:
  void TearDown() override { __lsan_do_leak_check(); }
};

const testing::Environment* const kLeakCheck = testing::AddGlobalTestEnvironment(new LeakCheckWhenDone);

}  // namespace
#endif
