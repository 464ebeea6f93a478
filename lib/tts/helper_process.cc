// SPDX-License-Identifier: LGPL-2.1-or-later
#include "tts/helper_process.h"

#include <fcntl.h>
#include <glib.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

#ifndef MIKETALK_FESTIVAL_HELPER_PATH
#error "meson defines MIKETALK_FESTIVAL_HELPER_PATH (libexecdir/miketalk-festival-helper)"
#endif

namespace miketalk {

std::string festivalHelperPath() {
  const char* env = std::getenv("MIKETALK_FESTIVAL_HELPER");
  return env && *env ? env : MIKETALK_FESTIVAL_HELPER_PATH;
}

std::string helperMallocTunables(const char* inherited) {
  constexpr const char* kHugePages = "glibc.malloc.hugetlb=1";
  if (inherited == nullptr || *inherited == '\0') return kHugePages;
  const std::string tunables = inherited;
  // Tunables are name=value pairs separated by colons.
  size_t start = 0;
  for (;;) {
    const size_t end = tunables.find(':', start);
    const std::string pair =
        tunables.substr(start, end == std::string::npos ? std::string::npos : end - start);
    if (pair.rfind("glibc.malloc.hugetlb=", 0) == 0) return tunables;
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return tunables + ":" + kHugePages;
}

HelperProcess::~HelperProcess() {
  if (running()) kill();
}

bool HelperProcess::spawn(std::string* error) {
  const std::string path = festivalHelperPath();
  gchar* argv[] = {const_cast<gchar*>(path.c_str()), nullptr};
  gchar** envp = g_get_environ();
  envp = g_environ_setenv(envp, "GLIBC_TUNABLES",
                          helperMallocTunables(g_environ_getenv(envp, "GLIBC_TUNABLES")).c_str(), TRUE);
  GError* gerror = nullptr;
  GPid pid = 0;
  gint in = -1, out = -1;
  const gboolean spawned = g_spawn_async_with_pipes(nullptr, argv, envp, G_SPAWN_DO_NOT_REAP_CHILD, nullptr,
                                                    nullptr, &pid, &in, &out, nullptr, &gerror);
  g_strfreev(envp);
  if (!spawned) {
    *error = "Could not start the Festival helper " + path + " (" +
             (gerror ? gerror->message : "unknown error") +
             "); reinstall gst-miketalk, or point MIKETALK_FESTIVAL_HELPER at miketalk-festival-helper.";
    g_clear_error(&gerror);
    return false;
  }
  fcntl(in, F_SETFD, FD_CLOEXEC);
  fcntl(out, F_SETFD, FD_CLOEXEC);
  pid_ = pid;
  to_helper_ = in;
  from_helper_ = out;
  return true;
}

bool HelperProcess::send(HelperMessage type, const std::string& payload) {
  return running() && writeFrame(to_helper_, type, payload);
}

bool HelperProcess::receive(Frame* out, const std::function<bool()>& abandon, int* status) {
  if (!running()) {
    *status = 0;
    return false;
  }
  for (;;) {
    struct pollfd p = {from_helper_, POLLIN, 0};
    int r = ::poll(&p, 1, 50);
    if (r < 0 && errno == EINTR) continue;
    if (r == 0) {
      if (abandon && abandon()) {
        *status = kill();
        return false;
      }
      continue;
    }
    break;
  }
  if (readFrame(from_helper_, out)) return true;
  // End of file (it died) or a frame we will not read: either way it goes.
  *status = kill();
  return false;
}

int HelperProcess::kill() {
  if (!running()) return 0;
  ::kill(pid_, SIGKILL);
  return reap();
}

int HelperProcess::reap() {
  close(to_helper_);
  close(from_helper_);
  to_helper_ = from_helper_ = -1;
  int status = 0;
  while (waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
  }
  g_spawn_close_pid(pid_);
  pid_ = -1;
  return status;
}

std::string describeExit(int status) {
  if (WIFSIGNALED(status)) {
    int sig = WTERMSIG(status);
    return "was killed by signal " + std::to_string(sig) + " (" + strsignal(sig) + ")";
  }
  if (WIFEXITED(status)) return "exited with status " + std::to_string(WEXITSTATUS(status));
  return "ended";
}

}  // namespace miketalk
