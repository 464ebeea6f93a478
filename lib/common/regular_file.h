// SPDX-License-Identifier: LGPL-2.1-or-later
// Reading the files of a face model or a phone map: regular files only, and
// never more than a bound. A FIFO named like a model file would block open()
// or read() forever (the loader hung at NULL->READY), a symlink to /dev/zero
// would read without end; both are refused with a message naming the file.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

typedef struct _GMappedFile GMappedFile;

namespace miketalk {

// Opens `path` for reading without blocking (O_NONBLOCK, so a FIFO cannot
// stall the open) and checks that it is a regular file of at most
// `max_bytes`. Returns the descriptor (the caller closes it) and its size.
// Throws miketalk::Error naming `path`: "the <what> is missing", "... is a
// directory", "... is not a regular file (a FIFO)", "... is larger than".
int openRegularFile(const std::string& path, const std::string& what, uint64_t max_bytes, uint64_t* size);

// The whole of a regular file of at most `max_bytes`, read through one
// descriptor (what was checked is what is read).
std::vector<uint8_t> readRegularFile(const std::string& path, const std::string& what, uint64_t max_bytes);

// A read-only mapping of a regular file of at most `max_bytes`.
GMappedFile* mapRegularFile(const std::string& path, const std::string& what, uint64_t max_bytes);

}  // namespace miketalk
