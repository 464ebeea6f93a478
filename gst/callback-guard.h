// SPDX-License-Identifier: LGPL-2.1-or-later
// No C++ exception may cross a GStreamer or GLib callback (DESIGN.md, "Threads
// and state"): unwinding through C frames is undefined behaviour, and an
// uncaught one aborts the host process. Every entry point of an element runs
// its body through one of these, which turn anything thrown into a
// GST_ELEMENT_ERROR naming what failed and return the callback's failure
// value.
#pragma once

#include <gst/gst.h>

#include <exception>
#include <new>

namespace miketalk {

inline void postCaughtError(GstElement* element, const char* what, const char* detail) noexcept {
  GST_ELEMENT_ERROR(element, CORE, FAILED, ("%s failed: %s", what, detail),
                    ("%s caught a C++ exception before it reached GStreamer", GST_ELEMENT_NAME(element)));
}

// Returns fn(), or `on_error` after posting an error when fn throws.
template <typename R, typename Fn>
R callGuarded(GstElement* element, const char* what, R on_error, Fn&& fn) noexcept {
  try {
    return fn();
  } catch (const std::bad_alloc&) {
    postCaughtError(element, what, "out of memory");
  } catch (const std::exception& e) {
    postCaughtError(element, what, e.what());
  } catch (...) {
    postCaughtError(element, what, "unknown exception");
  }
  return on_error;
}

// The same for callbacks that return nothing.
template <typename Fn>
void callGuardedVoid(GstElement* element, const char* what, Fn&& fn) noexcept {
  try {
    fn();
  } catch (const std::bad_alloc&) {
    postCaughtError(element, what, "out of memory");
  } catch (const std::exception& e) {
    postCaughtError(element, what, e.what());
  } catch (...) {
    postCaughtError(element, what, "unknown exception");
  }
}

}  // namespace miketalk
