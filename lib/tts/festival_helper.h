// SPDX-License-Identifier: LGPL-2.1-or-later
// The body of miketalk-festival-helper: Festival in a process of its own,
// driven by FestivalEngine over two pipes (helper_protocol.h). A crash or a
// runaway in Festival takes only this process; the engine restarts it.
#pragma once

namespace miketalk {

// Starts Festival, announces its voices on `out_fd`, then serves requests
// read from `in_fd` until it reads end of file. Returns the exit status.
// `stack_top` is a variable in main's frame (the Scheme collector scans the
// C stack from there).
int runFestivalHelper(int in_fd, int out_fd, void* stack_top);

}  // namespace miketalk
