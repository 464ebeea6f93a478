// SPDX-License-Identifier: LGPL-2.1-or-later
// miketalk-festival-helper: Festival in its own process, spawned and owned by
// FestivalEngine (festival_helper.h). Not for people to run: its stdin and
// stdout carry the engine's binary protocol.
#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>

#include "tts/festival_helper.h"

namespace {

// Address space the helper may use: Festival with both Debian US voices
// loaded takes about 200 MB; a runaway utterance fails here (and the engine
// restarts us) rather than eating the host's memory. Sanitizer builds
// reserve terabytes of shadow memory, so they run without the bound.
constexpr rlim_t kAddressSpaceBytes = rlim_t(2) << 30;

bool sanitized() {
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
  return true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || __has_feature(memory_sanitizer)
  return true;
#else
  return false;
#endif
#else
  return false;
#endif
}

}  // namespace

int main() {
  // The engine's worker thread blocks SIGPIPE, and a child inherits the mask.
  sigset_t none;
  sigemptyset(&none);
  sigprocmask(SIG_SETMASK, &none, nullptr);
  // Die with the engine's process, whatever it dies of.
  prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (!sanitized()) {
    struct rlimit limit = {kAddressSpaceBytes, kAddressSpaceBytes};
    setrlimit(RLIMIT_AS, &limit);
  }
  // The protocol gets its own descriptors; Festival's prints to stdout go to
  // stderr instead of into the protocol.
  int in_fd = dup(STDIN_FILENO);
  int out_fd = dup(STDOUT_FILENO);
  if (in_fd < 0 || out_fd < 0) return 1;
  dup2(STDERR_FILENO, STDOUT_FILENO);
  int null_fd = open("/dev/null", O_RDONLY);
  if (null_fd >= 0) dup2(null_fd, STDIN_FILENO);
  std::signal(SIGPIPE, SIG_IGN);
  void* volatile stack_top = nullptr;
  return miketalk::runFestivalHelper(in_fd, out_fd, (void*)&stack_top);
}
