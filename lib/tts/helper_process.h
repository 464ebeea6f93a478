// SPDX-License-Identifier: LGPL-2.1-or-later
// The miketalk-festival-helper child process of FestivalEngine: spawning it
// with two pipes, waiting for its frames without blocking past a check, and
// killing and reaping it. Used by the engine's worker thread only, which
// blocks SIGPIPE for itself (a write to a dead helper then fails with EPIPE
// instead of killing the host). The helper is spawned from that thread, and
// dies with it (PR_SET_PDEATHSIG): the worker lives as long as the process.
#pragma once

#include <sys/types.h>

#include <functional>
#include <string>

#include "tts/helper_protocol.h"

namespace miketalk {

// MIKETALK_FESTIVAL_HELPER when set (meson devenv and the tests point it at
// the build tree), else the installed one under libexecdir.
std::string festivalHelperPath();

// The GLIBC_TUNABLES the helper is started with: `inherited` (the caller's
// value, or null) with glibc.malloc.hugetlb=1 added, unless it already sets
// glibc.malloc.hugetlb (the caller's choice stands). Why: Festival's Scheme
// heap is one 2 M-cell (48 MB) block that init_storage links into its free
// list at start-up, touching every page of it; in 4 KiB pages that was about
// 160 ms of page faults on the way to the first utterance, in the
// transparent huge pages this asks glibc's malloc to madvise for, 17 ms
// (docs/festivalsrc.md, "Start-up: the Scheme heap"). Where the kernel's
// THP mode is `never` it changes nothing; glibc before 2.35 ignores the
// tunable.
std::string helperMallocTunables(const char* inherited);

class HelperProcess {
 public:
  HelperProcess() = default;
  ~HelperProcess();
  HelperProcess(const HelperProcess&) = delete;
  HelperProcess& operator=(const HelperProcess&) = delete;

  // Starts the helper. False with *error (naming the path) when it cannot.
  bool spawn(std::string* error);
  bool running() const { return pid_ > 0; }

  bool send(HelperMessage type, const std::string& payload);

  // Waits for the next frame. Every `check_ms` while waiting it calls
  // abandon(); when that returns true the helper is killed. False when the
  // helper died, was killed or sent something unreadable: it is then reaped
  // and *status says how it ended (waitpid status).
  bool receive(Frame* out, const std::function<bool()>& abandon, int* status);

  // SIGKILL and reap; returns the waitpid status.
  int kill();

 private:
  int reap();
  pid_t pid_ = -1;
  int to_helper_ = -1;
  int from_helper_ = -1;
};

// "killed by signal 11 (Segmentation fault)", "exited with status 2".
std::string describeExit(int status);

}  // namespace miketalk
