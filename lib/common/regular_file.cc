// SPDX-License-Identifier: LGPL-2.1-or-later
#include "common/regular_file.h"

#include <fcntl.h>
#include <glib.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "common/error.h"

namespace miketalk {
namespace {

const char* kindOf(mode_t mode) {
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a plain file";
}

// Closes a descriptor on every way out.
struct Fd {
  int fd = -1;
  ~Fd() {
    if (fd >= 0) close(fd);
  }
  int release() {
    int f = fd;
    fd = -1;
    return f;
  }
};

}  // namespace

int openRegularFile(const std::string& path, const std::string& what, uint64_t max_bytes, uint64_t* size) {
  Fd f;
  f.fd = open(path.c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
  if (f.fd < 0) {
    const int err = errno;
    if (err == ENOENT) throw Error("the " + what + " is missing; check the path", path);
    throw Error("cannot open the " + what + " (" + std::strerror(err) + ")", path);
  }
  struct stat st;
  if (fstat(f.fd, &st) != 0) throw Error("cannot read the " + what + " (" + std::strerror(errno) + ")", path);
  if (S_ISDIR(st.st_mode)) throw Error("the " + what + " is a directory, not a file", path);
  if (!S_ISREG(st.st_mode)) {
    throw Error("the " + what + " is " + kindOf(st.st_mode) +
                    ", not a regular file; model files must be plain files (copy the data into one)",
                path);
  }
  if (static_cast<uint64_t>(st.st_size) > max_bytes) {
    throw Error("the " + what + " is " + std::to_string(st.st_size) + " bytes, larger than the " +
                    std::to_string(max_bytes) + " bytes such a file may have",
                path);
  }
  // Regular files never block; reads go back to the ordinary mode.
  fcntl(f.fd, F_SETFL, fcntl(f.fd, F_GETFL) & ~O_NONBLOCK);
  *size = static_cast<uint64_t>(st.st_size);
  return f.release();
}

std::vector<uint8_t> readRegularFile(const std::string& path, const std::string& what, uint64_t max_bytes) {
  uint64_t size = 0;
  Fd f;
  f.fd = openRegularFile(path, what, max_bytes, &size);
  std::vector<uint8_t> bytes(static_cast<size_t>(size));
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = read(f.fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw Error("cannot read the " + what + " (" + std::strerror(errno) + ")", path);
    if (n == 0) break;  // shrank while read: what was there is what it holds
    done += static_cast<size_t>(n);
  }
  bytes.resize(done);
  // One byte more would mean it grew past its checked size: a file being
  // written is no model file.
  uint8_t extra;
  ssize_t more;
  do more = read(f.fd, &extra, 1);
  while (more < 0 && errno == EINTR);
  if (more > 0)
    throw Error("the " + what + " grew while it was read; do not change a model while it loads", path);
  return bytes;
}

GMappedFile* mapRegularFile(const std::string& path, const std::string& what, uint64_t max_bytes) {
  uint64_t size = 0;
  Fd f;
  f.fd = openRegularFile(path, what, max_bytes, &size);
  GError* error = nullptr;
  GMappedFile* mapped = g_mapped_file_new_from_fd(f.fd, FALSE, &error);
  if (mapped == nullptr) {
    std::string reason = error ? error->message : "unknown error";
    g_clear_error(&error);
    throw Error("cannot map the " + what + " (" + reason + ")", path);
  }
  return mapped;  // the mapping stays valid once the descriptor is closed
}

}  // namespace miketalk
